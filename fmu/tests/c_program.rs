//! A C importer (tests/c/rate_damping.c), compiled with gcc and linked against the
//! built .so, damps RigidSpacecraft's body rates with M = -K omega at 10 ms steps.
//! It must exit 0 (|omega| fell by more than 100x, its variadic logger saw one
//! sentence per misuse), and its final rates must equal, bit for bit, the same
//! loop run in process.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

use attitude::integrator::Method;
use common::*;

const MODEL: &str = "RigidSpacecraft";
const GAIN: f64 = 2000.0; // N m per rad/s
const STEPS: usize = 3000; // 30 s at 10 ms
const H: f64 = 0.01;

fn in_process_final_rates() -> [f64; 3] {
    let mut plant = attitude::models::create_plant(MODEL).unwrap().unwrap();
    plant.set_method(Method::Dopri5 { rtol: 1e-10 }).unwrap();
    plant.set_time(0.0).unwrap();
    plant.apply_parameters().unwrap();
    for k in 0..STEPS {
        let w = [plant.state()[0], plant.state()[1], plant.state()[2]];
        plant.set_inputs(&w.map(|x| -GAIN * x)).unwrap();
        let t = k as f64 * H;
        plant.advance_to(t + H).unwrap();
    }
    [plant.state()[0], plant.state()[1], plant.state()[2]]
}

#[test]
fn c_importer_damps_the_rates() {
    let fmu = Fmu::load();
    let xml = fmu.xml(MODEL);
    let vrs = value_references(&xml);
    let vr = |n: &str| vrs.iter().find(|(name, _)| name == n).unwrap().1.to_string();
    let lib = library_path();
    let lib_dir = lib.parent().unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/c/rate_damping.c");
    let dir = profile_dir().join("fmu-test-c");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join(format!("rate_damping-{}", std::process::id()));
    let out = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(&source)
        .arg(format!("-L{}", lib_dir.display()))
        .arg("-l:libattitude_fmu.so")
        .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
        .arg("-lm")
        .output()
        .expect("gcc must be installed");
    assert!(
        out.status.success(),
        "gcc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let run = Command::new(&exe)
        .arg(guid_of(&xml))
        .args(["omega_x", "omega_y", "omega_z", "M_x", "M_y", "M_z"].map(vr))
        .arg(GAIN.to_string())
        .arg(STEPS.to_string())
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&exe);
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.success(),
        "rate_damping exited with {:?}\nstdout: {stdout}\nstderr: {stderr}",
        run.status
    );
    println!("{stdout}");

    let values: HashMap<&str, f64> = stdout
        .split_whitespace()
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k, v.parse().unwrap()))
        .collect();
    assert_eq!(values["steps"], STEPS as f64);
    assert_eq!(values["failures"], 0.0);
    assert_eq!(values["t_end"], STEPS as f64 * H);
    // Two misuse sentences (wrong GUID, early DoStep) and nothing else.
    assert_eq!(values["log_messages"], 2.0, "stderr: {stderr}");
    let d = attitude::models::find(MODEL).unwrap().description;
    let w0 = d.states[..3].iter().map(|v| v.start * v.start).sum::<f64>().sqrt();
    assert_eq!(values["omega0_norm"], w0);
    assert!(values["ratio"] > 100.0, "|omega| fell only {}x", values["ratio"]);
    let w = in_process_final_rates();
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let c = values[format!("omega_end_{axis}").as_str()];
        assert_eq!(
            c.to_bits(),
            w[i].to_bits(),
            "omega_{axis}: C importer {c:e}, in process {:e}",
            w[i]
        );
    }
}
