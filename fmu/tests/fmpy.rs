//! FMPy as an independent importer, for every model and controller in both
//! standards: `validate_fmu` finds no problems in any FMU; `simulate_fmu` in
//! Co-Simulation (start values, input ramps, 10 ms output interval) agrees with the
//! library's in-process run to 1e-12 relative (it is in fact bit-exact); and in Model
//! Exchange FMPy's CVODE, an independent integrator, agrees with a tight in-process
//! run to 1e-6 relative, the tolerance asked for here. Start values of inputs given
//! as a user gives them (`simulate_fmu(start_values=...)`, set in Instantiated) work
//! in both standards and equal the same values held as an input signal.
//!
//! The FMUs are the ones `attitude fmu --fmi all` packaged from the library under
//! test. The interpreter is `$ATTITUDE_PYTHON`, else target/venv (tests/run.sh).

mod common;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use attitude::Plant;
use attitude::integrator::Method;
use attitude::model::VariableGroup;
use attitude::models::CatalogEntry;
use common::*;

const STOP: f64 = 3.0;
const INTERVAL: f64 = 0.01;
/// Co-Simulation tolerance (our integrator, in the FMU and in process alike).
const CS_TOL: f64 = 1e-9;
/// Model Exchange: CVODE's relative tolerance, the in-process reference's, and the
/// agreement asked for. CVODE's global error is some hundred times its tolerance
/// (1.3e-6 on AircraftLateral's yaw rate at 1e-10), so it runs at 1e-12.
const ME_TOL: f64 = 1e-12;
const REFERENCE_TOL: f64 = 1e-13;
const ME_AGREEMENT: f64 = 1e-6;

/// Each input ramps from start + a tenth of its scale to start - a tenth; in Model
/// Exchange it is held at the first value.
fn ramp(entry: &CatalogEntry, i: usize) -> (f64, f64) {
    let v = &entry.description.inputs[i];
    let a = 0.1 * v.start.abs().max(v.nominal);
    (v.start + a, v.start - a)
}

/// FMPy's input interpolation (`fmpy.simulation.Input.interpolate`), operation for
/// operation, so the inputs are the same doubles.
fn fmpy_ramp(time: f64, v0: f64, v1: f64) -> f64 {
    let (t0, t1) = (0.0, STOP);
    if time <= t0 {
        return v0;
    }
    if time > t1 {
        return v1;
    }
    let w0 = (t1 - time) / (t1 - t0);
    let w1 = 1.0 - w0;
    w0 * v0 + w1 * v1
}

fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The names FMPy records: every state and calculated output.
fn recorded(entry: &CatalogEntry) -> Vec<&'static str> {
    let d = entry.description;
    d.states.iter().chain(d.outputs).map(|v| v.name).collect()
}

/// The in-process run on FMPy's communication grid (`simulateCS`), as CSV text.
fn reference_csv(entry: &CatalogEntry, model_exchange: bool) -> String {
    let d = entry.description;
    let mut plant: Box<dyn Plant> = (entry.create)().unwrap();
    let tol = if model_exchange { REFERENCE_TOL } else { CS_TOL };
    plant.set_method(Method::Dopri5 { rtol: tol }).unwrap();
    plant.set_time(0.0).unwrap();
    let apply_inputs = |plant: &mut Box<dyn Plant>, time: f64| {
        for i in 0..d.inputs.len() {
            let (v0, v1) = ramp(entry, i);
            let value = if model_exchange { v0 } else { fmpy_ramp(time, v0, v1) };
            plant.set_input(i, value).unwrap();
        }
    };
    apply_inputs(&mut plant, 0.0);
    plant.apply_parameters().unwrap();
    let names = recorded(entry);
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    let mut csv = format!("time,{}\n", names.join(","));
    let mut row = |plant: &mut Box<dyn Plant>, time: f64, csv: &mut String| {
        plant.all_outputs(&mut y);
        let values: Vec<String> = names
            .iter()
            .map(|n| match d.find(n).unwrap() {
                (VariableGroup::State, i) => format!("{:?}", y[i]),
                (VariableGroup::Output, i) => format!("{:?}", y[d.states.len() + i]),
                g => panic!("{n} is not recorded: {g:?}"),
            })
            .collect();
        csv.push_str(&format!("{time:?},{}\n", values.join(",")));
    };
    let mut time = 0.0;
    row(&mut plant, time, &mut csv);
    let mut n_steps = 0u32;
    while !(time > STOP || isclose(time, STOP)) {
        let mut next = 0.0 + f64::from(n_steps + 1) * INTERVAL;
        if next > STOP && !isclose(next, STOP) {
            next = STOP;
        }
        let h = next - time;
        apply_inputs(&mut plant, time);
        plant.advance_to(time + h).unwrap();
        time = next;
        n_steps += 1;
        row(&mut plant, time, &mut csv);
    }
    csv
}

fn fmu_path(version: u32, model: &str) -> PathBuf {
    packaged_all().join(format!("fmus/fmi{version}/{model}.fmu"))
}

fn check(entry: &CatalogEntry, version: u32, model_exchange: bool, dir: &Path) {
    let d = entry.description;
    let kind = if model_exchange {
        "ModelExchange"
    } else {
        "CoSimulation"
    };
    let reference = dir.join(format!("{}-fmi{version}-{kind}.csv", d.name));
    std::fs::write(&reference, reference_csv(entry, model_exchange)).unwrap();
    let mut args: Vec<String> = vec![
        fmu_path(version, d.name).display().to_string(),
        reference.display().to_string(),
        format!("--stop-time={STOP:?}"),
        format!("--output-interval={INTERVAL:?}"),
        format!("--tolerance={:?}", if model_exchange { ME_TOL } else { CS_TOL }),
        format!("--fmi-type={kind}"),
        format!("--max-rel={:?}", if model_exchange { ME_AGREEMENT } else { 1e-12 }),
    ];
    for (i, v) in d.inputs.iter().enumerate() {
        let (v0, v1) = ramp(entry, i);
        args.push(if model_exchange {
            format!("--ramp={}={v0:?},{v0:?}", v.name)
        } else {
            format!("--ramp={}={v0:?},{v1:?}", v.name)
        });
    }
    let args: Vec<&OsStr> = args.iter().map(OsStr::new).collect();
    let stdout = run_python("fmpy_check.py", &args);
    let s = summary(&stdout);
    println!("{} FMI {version} {kind}: {stdout}", d.name);
    assert_eq!(s["problems"], "0");
    assert_eq!(
        s["rows"].parse::<usize>().unwrap(),
        (STOP / INTERVAL).round() as usize + 1
    );
    assert_eq!(s["variables"].parse::<usize>().unwrap(), recorded(entry).len());
}

fn scratch(name: &str) -> PathBuf {
    let dir = profile_dir().join(format!("fmu-test-fmpy-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn fmpy_co_simulation_of_every_fmu_equals_the_library() {
    let dir = scratch("cs");
    for entry in attitude_fmu::catalog::entries() {
        for version in [2, 3] {
            check(entry, version, false, &dir);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fmpy_model_exchange_with_cvode_agrees_with_the_library() {
    let dir = scratch("me");
    for entry in attitude_fmu::catalog::entries() {
        for version in [2, 3] {
            check(entry, version, true, &dir);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fmpy_start_values_of_inputs_work_in_both_standards() {
    let mut args: Vec<String> = vec![format!("{:?}", 0.5), format!("{INTERVAL:?}")];
    for entry in attitude_fmu::catalog::entries() {
        for version in [2, 3] {
            args.push(fmu_path(version, entry.description.name).display().to_string());
        }
    }
    let args: Vec<&OsStr> = args.iter().map(OsStr::new).collect();
    let stdout = run_python_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fmpy_start_values.py"),
        &args,
    );
    let s = summary(&stdout);
    assert_eq!(s["fmus"], (2 * attitude_fmu::catalog::entries().count()).to_string());
    let inputs: usize = attitude_fmu::catalog::entries()
        .map(|e| e.description.inputs.len())
        .sum();
    assert_eq!(s["inputs"], (2 * inputs).to_string());
}
