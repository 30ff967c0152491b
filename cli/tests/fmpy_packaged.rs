//! The FMU that `attitude fmu` packages, driven by FMPy as a user would, reproduces
//! the CSV that `attitude run` writes for the same scenario. The interpreter is
//! `$ATTITUDE_PYTHON`, else `target/venv/bin/python` (tests/run.sh installs FMPy there);
//! without one the test fails rather than passing silently.

mod support;

use std::process::Command;

use attitude_cli::csv::{format_number, read_csv};
use support::{python, workspace};

fn attitude(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_attitude"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "attitude {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn fmpy_simulating_the_packaged_fmu_reproduces_attitude_run() {
    let dir = std::env::temp_dir().join(format!("attitude-fmpy-packaged-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    attitude(&[
        "fmu",
        "--out",
        dir.to_str().unwrap(),
        "--lib",
        support::fmu_library().to_str().unwrap(),
    ]);
    let fmu = dir.join("RigidSpacecraft.fmu");
    let (stop, interval, tolerance) = ("8", "0.01", "1e-10");
    let csv = dir.join("ex13_2.csv");
    attitude(&[
        "run",
        "ex13_2",
        "--stop-time",
        stop,
        "--output-interval",
        interval,
        "--tolerance",
        tolerance,
        "--csv",
        csv.to_str().unwrap(),
    ]);
    // FMPy records outputs (states and calculated outputs), not inputs: drop those.
    let (names, rows) = read_csv(&std::fs::read_to_string(&csv).unwrap()).unwrap();
    let inputs = ["M_x", "M_y", "M_z"];
    let keep: Vec<usize> = (0..names.len())
        .filter(|&i| !inputs.contains(&names[i].as_str()))
        .collect();
    let mut text = keep
        .iter()
        .map(|&i| format!("\"{}\"", names[i]))
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    for row in &rows {
        text += &(keep
            .iter()
            .map(|&i| format_number(row[i]))
            .collect::<Vec<_>>()
            .join(",")
            + "\n");
    }
    let reference = dir.join("reference.csv");
    std::fs::write(&reference, text).unwrap();
    // Start values: the scenario's parameters and its initial state, exactly.
    let scenario = attitude::scenario::Scenario::load("ex13_2").unwrap();
    let d = scenario.model.description;
    let mut args = vec![
        workspace().join("tests/fmpy_check.py").display().to_string(),
        fmu.display().to_string(),
        reference.display().to_string(),
        format!("--stop-time={stop}"),
        format!("--output-interval={interval}"),
        format!("--tolerance={tolerance}"),
    ];
    for (v, x) in d
        .parameters
        .iter()
        .zip(&scenario.parameters)
        .chain(d.states.iter().zip(&scenario.initial_state()))
    {
        args.push(format!("--start={}={:?}", v.name, x));
    }
    let out = Command::new(python()).args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "FMPy check failed: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("problems=0") && stdout.contains(&format!("rows={}", rows.len())),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
