//! The library's examples (`examples/`) run and print what their headers say.
//! `cargo test` builds them (into target/<profile>/examples/) before it runs this.

use std::path::PathBuf;
use std::process::Command;

/// Runs example `name` and returns what it printed.
fn example(name: &str) -> String {
    let test = std::env::current_exe().expect("the test knows its path");
    // target/<profile>/deps/examples-<hash> -> target/<profile>/examples/<name>
    let path: PathBuf = test
        .parent()
        .and_then(|deps| deps.parent())
        .expect("the test runs from target/<profile>/deps")
        .join("examples")
        .join(name);
    assert!(
        path.exists(),
        "no example {}; `cargo test` builds the examples (a filter such as --test examples does not)",
        path.display()
    );
    let out = Command::new(&path).output().expect("the example runs");
    assert!(
        out.status.success(),
        "{name} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("the example prints text")
}

/// The lines of `text` whose fields are all numbers, as numbers.
fn numeric_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter_map(|l| {
            l.split_whitespace()
                .map(|f| f.parse().ok())
                .collect::<Option<Vec<f64>>>()
        })
        .filter(|row| !row.is_empty())
        .collect()
}

#[test]
fn step_plant_keeps_the_angular_momentum_once_the_torque_is_off() {
    let rows = numeric_rows(&example("step_plant"));
    assert_eq!(rows.len(), 9, "a row every 0.5 s from 0 to 4 s");
    let h = |t: f64| rows.iter().find(|r| r[0] == t).expect("a row at t")[4];
    assert!((h(1.0) - h(0.0)).abs() > 1.0, "the torque changed |H|");
    for r in rows.iter().filter(|r| r[0] >= 1.0) {
        assert!(
            (r[4] - h(1.0)).abs() <= 1e-9 * h(1.0),
            "|H| drifts without torque: {r:?}"
        );
    }
}

#[test]
fn linearise_modes_finds_the_pitch_libration_of_the_closed_form() {
    let out = example("linearise_modes");
    let field = |prefix: &str, k: usize| -> f64 {
        let line = out
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no line {prefix:?} in {out}"));
        line[prefix.len()..].split_whitespace().nth(k).unwrap().parse().unwrap()
    };
    let linear = field("pitch libration ", 0);
    let closed_form = field("pitch libration by eq. 13.97:", 0);
    assert!((linear - closed_form).abs() <= 1e-9 * closed_form, "{out}");
    assert_eq!(out.lines().filter(|l| l.starts_with("roll-yaw")).count(), 2, "{out}");
}

#[test]
fn scenario_from_code_spins_up_by_the_impulse_over_the_inertia() {
    let rows = numeric_rows(&example("scenario_from_code"));
    assert_eq!(rows.len(), 7, "a row every 0.5 s from 0 to 3 s");
    // 85 N m for 1 s about z on J_zz = 850 kg m^2.
    for r in rows.iter().filter(|r| r[0] >= 1.0) {
        assert!((r[1] - 0.1).abs() < 1e-12, "{r:?}");
    }
    assert_eq!(rows[0][1], 0.0);
}
