//! `attitude fmu --cross-check DIR`: the artifacts of the FMI cross-check repository
//! (FMI-CROSS-CHECK-RULES 4.1), for every model and controller, standard and
//! interface: `fmus/<2.0|3.0>/<cs|me>/<platform>/attitude/<version>/<Model>/` with
//! `<Model>.fmu`, `<Model>_ref.opt`, `<Model>_ref.csv` (time and at most ten
//! outputs, states first), `<Model>_in.csv` where the model has inputs, and a README.
//!
//! The reference is the library's own run of the default experiment (Dormand-Prince
//! 5(4) at its tolerance) with each input a sine about its start value, sampled at
//! the output step and held over it. At most 1000 output steps keep the files far
//! below the rules' 1 MB.

use std::path::{Path, PathBuf};

use attitude::ModelDescription;
use attitude::integrator::Method;
use attitude::models::CatalogEntry;
use attitude_cli::csv::format_number;

use super::archive::Library;

/// Outputs in the reference at most (the rules ask for about ten).
const MAX_OUTPUTS: usize = 10;
/// Output steps at most.
const MAX_STEPS: f64 = 1000.0;

/// The experiment of the reference: start, stop and output step [s], tolerance.
pub struct Experiment {
    start: f64,
    stop: f64,
    step: f64,
    tolerance: f64,
}

fn experiment(d: &ModelDescription) -> Experiment {
    let e = d.default_experiment;
    let step = e.step_size.max((e.stop_time - e.start_time) / MAX_STEPS);
    Experiment {
        start: e.start_time,
        stop: e.stop_time,
        step,
        tolerance: e.tolerance,
    }
}

/// Input `i` at time `t` [s]: a sine of a tenth of the input's scale about its start,
/// with a period that differs per input so no two are alike.
pub fn input_signal(d: &ModelDescription, i: usize, t: f64) -> f64 {
    let v = &d.inputs[i];
    let amplitude = 0.1 * v.start.abs().max(v.nominal);
    let period = (d.default_experiment.stop_time - d.default_experiment.start_time) / (1.0 + i as f64);
    v.start + amplitude * (std::f64::consts::TAU * t / period).sin()
}

fn csv_line(values: impl Iterator<Item = f64>) -> String {
    values.map(format_number).collect::<Vec<_>>().join(",") + "\n"
}

/// The reference run: (header, rows) of the outputs, and the input CSV.
fn reference(entry: &CatalogEntry, x: &Experiment) -> Result<(String, String), String> {
    let d = entry.description;
    let mut plant = (entry.create)().map_err(|e| e.to_string())?;
    plant
        .set_method(Method::Dopri5 { rtol: x.tolerance })
        .map_err(|e| e.to_string())?;
    plant.set_time(x.start).map_err(|e| e.to_string())?;
    let names: Vec<&str> = d
        .states
        .iter()
        .chain(d.outputs)
        .map(|v| v.name)
        .take(MAX_OUTPUTS)
        .collect();
    let quoted = |names: &[&str]| names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(",");
    let mut out = format!("\"time\",{}\n", quoted(&names));
    let input_names: Vec<&str> = d.inputs.iter().map(|v| v.name).collect();
    let mut inputs = format!("\"time\",{}\n", quoted(&input_names));
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    let n = ((x.stop - x.start) / x.step).round() as usize;
    for k in 0..=n {
        let t = x.start + k as f64 * x.step;
        let u: Vec<f64> = (0..d.inputs.len()).map(|i| input_signal(d, i, t)).collect();
        plant.set_inputs(&u).map_err(|e| e.to_string())?;
        inputs += &csv_line(std::iter::once(t).chain(u.iter().copied()));
        plant.all_outputs(&mut y);
        out += &csv_line(std::iter::once(t).chain(y[..names.len()].iter().copied()));
        if k < n {
            plant
                .advance_to(x.start + (k + 1) as f64 * x.step)
                .map_err(|e| format!("the reference run of {} failed: {e}", d.name))?;
        }
    }
    Ok((out, inputs))
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Writes every model's artifacts for `versions`; returns the model folders.
pub fn write(library: &Library, root: &Path, versions: &[u32], model: Option<&str>) -> Result<Vec<PathBuf>, String> {
    let mut dirs = Vec::new();
    let entries = attitude::models::CATALOG.iter().chain(attitude::controllers::CATALOG);
    for entry in entries.filter(|e| model.is_none_or(|m| m == e.description.name)) {
        let d = entry.description;
        let x = experiment(d);
        let (reference_csv, input_csv) = reference(entry, &x)?;
        for &version in versions {
            let platform = library.platform().folder(version);
            for kind in ["cs", "me"] {
                let dir = root.join(format!(
                    "fmus/{version}.0/{kind}/{platform}/attitude/{}/{}",
                    env!("CARGO_PKG_VERSION"),
                    d.name
                ));
                std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
                library.write_this_platform(&dir, d.name, version)?;
                let opt = format!(
                    "StartTime,{:?}\nStopTime,{:?}\nStepSize,{:?}\nRelTol,{:e}\n",
                    x.start, x.stop, x.step, x.tolerance
                );
                write_file(&dir.join(format!("{}_ref.opt", d.name)), &opt)?;
                write_file(&dir.join(format!("{}_ref.csv", d.name)), &reference_csv)?;
                if !d.inputs.is_empty() {
                    write_file(&dir.join(format!("{}_in.csv", d.name)), &input_csv)?;
                }
                let readme = format!(
                    "# {}\n\n{}\n\nReference: the attitude library's own run of the default experiment (Dormand-Prince 5(4), \
                     relative tolerance {:e}), inputs sampled from {}_in.csv at each output step and held over it.\n",
                    d.name, d.description, x.tolerance, d.name
                );
                write_file(&dir.join("README.md"), &readme)?;
                dirs.push(dir);
            }
        }
    }
    if dirs.is_empty() {
        return Err(format!(
            "no model {} to write cross-check artifacts for",
            model.unwrap_or("")
        ));
    }
    Ok(dirs)
}
