//! A controller FMU closing a campaign's loop: the project's own AttitudePdController,
//! packaged by `attitude fmu` as FMI 2.0 and 3.0 co-simulation FMUs and loaded by the
//! campaign's importer, flies the loop of the catalog's law bit for bit: the same
//! runs.parquet, summary.json, figures and trajectories.

mod support;

use std::path::{Path, PathBuf};

use support::{attitude, fmu_library};

fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_BIN_EXE_attitude"))
        .parent()
        .unwrap()
        .join("campaign-cli-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn spec(controller: &str) -> String {
    format!(
        r#"
name = "pd_loop"
scenario = "ex13_2"
runs = 12
seed = 5
stop_time = 20.0
step = 0.01

[controller]
{controller}
parameters = {{ omega_n = 0.35 }}

[[dispersion]]
kind = "inertia"
moments = {{ distribution = "normal", sigma = 0.05, relative = true }}
axes = {{ distribution = "normal", sigma = 0.02 }}

[[dispersion]]
kind = "attitude"
angle = {{ distribution = "uniform", low = 0.0, high = 0.6 }}

[[dispersion]]
variable = "controller.zeta"
distribution = "uniform"
low = 0.6
high = 1.1

[[metric]]
name = "settling"
variable = "attitude_error"
kind = "settling_time"
bound = 0.01

[[metric]]
name = "peak_torque"
variable = "M_y"
kind = "max_abs"

[[requirement]]
metric = "settling"
max = 16.0

[output]
envelopes = ["attitude_error", "M_x"]
"#
    )
}

fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut names = vec![
        "runs.parquet".to_string(),
        "summary.json".to_string(),
        "run-7.csv".to_string(),
    ];
    let mut figures: Vec<String> = std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| format!("figures/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    figures.sort();
    names.extend(figures);
    names
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap()))
        .collect()
}

#[test]
fn fmi2_and_fmi3_controller_fmus_fly_the_catalog_laws_loop_bit_for_bit() {
    let dir = folder("fmu_loop");
    let fmus = dir.join("fmus");
    let (ok, _, stderr) = attitude(&[
        "fmu",
        "--out",
        fmus.to_str().unwrap(),
        "--fmi",
        "all",
        "--model",
        "AttitudePdController",
        "--lib",
        fmu_library().to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let mut results = Vec::new();
    for (name, controller) in [
        ("catalog", "catalog = \"AttitudePdController\"".to_string()),
        (
            "fmi2",
            format!("fmu = {:?}", fmus.join("fmi2/AttitudePdController.fmu")),
        ),
        (
            "fmi3",
            format!("fmu = {:?}", fmus.join("fmi3/AttitudePdController.fmu")),
        ),
    ] {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, spec(&controller)).unwrap();
        let out = dir.join(name);
        let (ok, stdout, stderr) = attitude(&["campaign", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(ok, "{name}: {stderr}");
        assert!(stdout.contains("12 of 12 runs, 0 failed to run"), "{name}: {stdout}");
        let (ok, _, stderr) = attitude(&["campaign", "rerun", out.to_str().unwrap(), "--run", "7"]);
        assert!(ok, "{name}: {stderr}");
        results.push((name, outputs(&out)));
    }
    let (_, expected) = &results[0];
    for (name, got) in &results[1..] {
        assert_eq!(got.len(), expected.len());
        for ((file, a), (_, b)) in expected.iter().zip(got) {
            assert!(a == b, "{file} of the {name} FMU's loop differs from the catalog law's");
        }
    }
}

#[test]
fn an_fmu_that_cannot_close_the_loop_is_refused_by_name() {
    let dir = folder("fmu_refused");
    let fmus = dir.join("fmus");
    let lib = fmu_library();
    let (ok, _, stderr) = attitude(&[
        "fmu",
        "--out",
        fmus.to_str().unwrap(),
        "--model",
        "ReactionWheelController",
        "--lib",
        lib.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let path = dir.join("spec.toml");
    let controller = format!("fmu = {:?}", fmus.join("ReactionWheelController.fmu"));
    std::fs::write(&path, spec(&controller)).unwrap();
    let (ok, _, stderr) = attitude(&[
        "campaign",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("commands u_1, which the plant RigidSpacecraft has no input of"),
        "{stderr}"
    );
    std::fs::write(&path, spec("fmu = \"no_such.fmu\"")).unwrap();
    let (ok, _, stderr) = attitude(&[
        "campaign",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(
        !ok && stderr.contains("no_such.fmu") && stderr.lines().count() == 1,
        "{stderr}"
    );
}
