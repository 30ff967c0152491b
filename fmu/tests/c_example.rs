//! The C example a user copies (fmu/examples/c/spin_up.c), compiled with gcc and run
//! on RigidSpacecraft.fmu as the packager writes it, unzipped: it must exit 0 without
//! a log message, and the body rates and angular momentum it prints must equal, bit
//! for bit, the same torque applied to the model in process.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use attitude::integrator::Method;
use common::*;

const MODEL: &str = "RigidSpacecraft";
const TORQUE: f64 = 250.0; // N m about the body z axis
const STEPS: usize = 400;

/// The packaged RigidSpacecraft.fmu, unzipped into a folder of its own.
fn unzipped_fmu() -> PathBuf {
    let so = packaged_library_path();
    let fmu = so.with_file_name(format!("{MODEL}.fmu"));
    let dir = so.with_file_name("unzipped");
    let _ = std::fs::remove_dir_all(&dir);
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).expect("the packaged FMU")).unwrap();
    archive.extract(&dir).expect("the FMU unzips");
    dir
}

/// The example, compiled as its header says.
fn compiled_example() -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/c/spin_up.c");
    let dir = profile_dir().join("fmu-test-c");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join(format!("spin_up-{}", std::process::id()));
    let out = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(&source)
        .arg("-ldl")
        .output()
        .expect("gcc must be installed");
    assert!(
        out.status.success(),
        "gcc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// The same run in process: (omega_x, omega_y, omega_z, H_norm).
fn in_process() -> [f64; 4] {
    let d = attitude::models::find(MODEL).unwrap().description;
    let e = &d.default_experiment;
    let mut plant = attitude::models::create_plant(MODEL).unwrap().unwrap();
    let m_z = d.inputs.iter().position(|v| v.name == "M_z").unwrap();
    let h_norm = d.outputs.iter().position(|v| v.name == "H_norm").unwrap();
    plant.set_method(Method::Dopri5 { rtol: e.tolerance }).unwrap();
    plant.set_time(e.start_time).unwrap();
    plant.apply_parameters().unwrap();
    for k in 0..STEPS {
        plant.set_input(m_z, TORQUE).unwrap();
        plant.advance_to(k as f64 * e.step_size + e.step_size).unwrap();
    }
    let mut outputs = vec![0.0; d.outputs.len()];
    plant.outputs(&mut outputs);
    let x = plant.state();
    [x[0], x[1], x[2], outputs[h_norm]]
}

#[test]
fn the_c_example_spins_the_spacecraft_up_as_the_model_does_in_process() {
    let (fmu, exe) = (unzipped_fmu(), compiled_example());
    let run = Command::new(&exe)
        .arg(&fmu)
        .arg(TORQUE.to_string())
        .arg(STEPS.to_string())
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&exe);
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.success(),
        "spin_up exited with {:?}\nstdout: {stdout}\nstderr: {stderr}",
        run.status
    );
    assert!(stderr.is_empty(), "a correct run logs nothing, but: {stderr}");
    let values: HashMap<&str, f64> = stdout
        .split_whitespace()
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k, v.parse().unwrap()))
        .collect();
    assert_eq!(values["steps"], STEPS as f64);
    let expected = in_process();
    for (name, want) in ["omega_x", "omega_y", "omega_z", "H_norm"].iter().zip(expected) {
        let got = values[name];
        assert_eq!(
            got.to_bits(),
            want.to_bits(),
            "{name}: C example {got:e}, in process {want:e}"
        );
    }
    let omega_z0 = attitude::models::find(MODEL).unwrap().description.states[2].start;
    assert!(
        values["omega_z"] > omega_z0,
        "a positive torque about z spins the body up about z"
    );
}
