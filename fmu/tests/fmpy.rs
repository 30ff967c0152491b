//! FMPy as an independent importer: an .fmu is built here from the .so and the
//! generated XML, `fmpy.validate_fmu` must find no problems, and `simulate_fmu`
//! (co-simulation, start values, input ramps, 10 ms output interval) must agree
//! with the library's in-process run to 1e-12 relative (it is in fact bit-exact).
//!
//! The interpreter is `$ATTITUDE_PYTHON`, else `<workspace>/target/venv/bin/python`,
//! which the project's test script creates with `pip install fmpy`. Without either
//! the test fails: a missing oracle must not pass silently.

mod common;

use std::collections::HashMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use attitude::Plant;
use attitude::integrator::Method;
use attitude::model::VariableGroup;
use common::*;

const MODEL: &str = "RigidSpacecraft";
const STOP: f64 = 3.0;
const INTERVAL: f64 = 0.01;
const TOL: f64 = 1e-9;
const START: [(&str, f64); 7] =
    [("J_xx", 1200.0), ("J_yy", 1500.0), ("J_zz", 900.0), ("J_xy", 25.0), ("omega_x", 0.4), ("omega_y", -0.3), ("omega_z", 0.9)];
const RAMPS: [(&str, f64, f64); 3] = [("M_x", 0.5, 0.5), ("M_y", -1.0, 2.0), ("M_z", 0.0, 3.0)];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("ATTITUDE_PYTHON") {
        let p = PathBuf::from(p);
        assert!(p.exists(), "ATTITUDE_PYTHON = {} does not exist", p.display());
        return p;
    }
    let venv = workspace().join("target/venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with FMPy: {} does not exist and ATTITUDE_PYTHON is not set; run the project's test script \
         (it creates target/venv with `pip install fmpy`), or set ATTITUDE_PYTHON to an interpreter that has fmpy",
        venv.display()
    );
    venv
}

/// modelDescription.xml at the root and binaries/linux64/<model>.so, as the packager lays them out.
fn build_fmu(fmu: &Fmu, dir: &Path) -> PathBuf {
    let path = dir.join(format!("{MODEL}.fmu"));
    let mut zip = zip::ZipWriter::new(File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(fmu.xml(MODEL).as_bytes()).unwrap();
    zip.start_file(format!("binaries/linux64/{MODEL}.so"), options).unwrap();
    zip.write_all(&std::fs::read(&fmu.path).unwrap()).unwrap();
    zip.finish().unwrap();
    path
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

/// The in-process run on FMPy's communication grid (`simulateCS`), as CSV text.
fn reference_csv(names: &[String]) -> String {
    let mut plant = attitude::models::create_plant(MODEL).unwrap().unwrap();
    let d = plant.description();
    plant.set_method(Method::Dopri5 { rtol: TOL }).unwrap();
    plant.set_time(0.0).unwrap();
    for (n, v) in START {
        plant.set_by_name(n, v).unwrap();
    }
    let apply_inputs = |plant: &mut Box<dyn Plant>, time: f64| {
        for (n, v0, v1) in RAMPS {
            plant.set_by_name(n, fmpy_ramp(time, v0, v1)).unwrap();
        }
    };
    apply_inputs(&mut plant, 0.0);
    plant.apply_parameters().unwrap();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    let mut csv = format!("time,{}\n", names.join(","));
    let mut row = |plant: &mut Box<dyn Plant>, time: f64, csv: &mut String| {
        plant.all_outputs(&mut y);
        let values: Vec<String> = names
            .iter()
            .map(|n| match d.find(n).unwrap() {
                (VariableGroup::State, i) => format!("{:?}", y[i]),
                (VariableGroup::Output, i) => format!("{:?}", y[d.states.len() + i]),
                g => panic!("{n} is not an output: {g:?}"),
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

#[test]
fn fmpy_validates_and_simulates_like_the_library() {
    let python = python();
    let fmu = Fmu::load();
    let dir = profile_dir().join(format!("fmu-test-fmpy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fmu_path = build_fmu(&fmu, &dir);

    let xml = fmu.xml(MODEL);
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let outputs: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable") && n.attribute("causality") == Some("output"))
        .map(|n| n.attribute("name").unwrap().to_string())
        .collect();
    let reference = dir.join("reference.csv");
    std::fs::write(&reference, reference_csv(&outputs)).unwrap();

    let script = workspace().join("tests/fmpy_check.py");
    let mut cmd = Command::new(&python);
    cmd.arg(&script).arg(&fmu_path).arg(&reference);
    cmd.args(["--stop-time", &format!("{STOP:?}"), "--output-interval", &format!("{INTERVAL:?}"), "--tolerance", &format!("{TOL:?}")]);
    for (n, v) in START {
        cmd.args(["--start", &format!("{n}={v:?}")]);
    }
    for (n, v0, v1) in RAMPS {
        cmd.args(["--ramp", &format!("{n}={v0:?},{v1:?}")]);
    }
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{} failed ({:?})\nstdout: {stdout}\nstderr: {stderr}", script.display(), out.status);
    println!("{stdout}");
    let summary: HashMap<&str, &str> = stdout.split_whitespace().filter_map(|kv| kv.split_once('=')).collect();
    assert_eq!(summary["problems"], "0");
    assert_eq!(summary["rows"].parse::<usize>().unwrap(), (STOP / INTERVAL).round() as usize + 1);
    assert_eq!(summary["variables"].parse::<usize>().unwrap(), outputs.len());
    assert!(summary["max_rel"].parse::<f64>().unwrap() <= 1e-12, "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
