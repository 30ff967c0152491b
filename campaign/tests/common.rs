//! What the campaign tests share: campaigns from TOML text and output directories
//! of their own under the target directory.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use attitude_campaign::Campaign;
use attitude_campaign::engine::{Report, run_local};

/// target/<profile>: the test executable is target/<profile>/deps/<test>-<hash>.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps")
        .to_path_buf()
}

/// A fresh directory for one test's outputs.
pub fn out_dir(name: &str) -> PathBuf {
    let dir = profile_dir()
        .join("campaign-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The campaign of `text`, relative paths from the crate's folder.
pub fn campaign(text: &str) -> Campaign {
    Campaign::from_toml(text, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Runs `c` into `dir` on `threads` threads, with no progress shown.
pub fn run(c: &Campaign, dir: &Path, threads: usize) -> Report {
    run_local(c, dir, threads, false, &AtomicBool::new(false), &mut |_| {}).unwrap()
}

/// A closed loop of every kind of dispersion, metric and requirement: Ex. 13.2's
/// body brought to rest by the catalog's PD law, 10 s.
pub const CLOSED_LOOP: &str = r#"
name = "closed_loop"
scenario = "ex13_2"
runs = 24
seed = 7
stop_time = 10.0
step = 0.01

[controller]
catalog = "AttitudePdController"
parameters = { omega_n = 0.4 }

[[dispersion]]
kind = "inertia"
moments = { distribution = "normal", sigma = 0.1, relative = true }
axes = { distribution = "normal", sigma = 0.05 }

[[dispersion]]
variable = "omega_x"
distribution = "uniform"
low = -0.05
high = 0.05

[[dispersion]]
variable = "omega_z"
distribution = "truncated_normal"
sigma = 0.1
low = -0.1
high = 0.2
relative = true

[[dispersion]]
variable = "controller.zeta"
distribution = "normal"
sigma = 0.05

[[dispersion]]
kind = "attitude"
angle = { distribution = "uniform", low = 0.0, high = 0.5 }

[[metric]]
name = "settling"
variable = "attitude_error"
kind = "settling_time"
bound = 0.05

[[metric]]
name = "final_rate"
variable = "omega_x"
kind = "final"

[[metric]]
name = "peak_torque"
variable = "M_x"
kind = "max_abs"

[[metric]]
name = "late_error"
variable = "attitude_error"
kind = "integral_abs"
window = [5.0, 10.0]

[[metric]]
name = "least_energy"
variable = "T_rot"
kind = "min"

[[requirement]]
metric = "settling"
max = 9.0

[[requirement]]
metric = "peak_torque"
max = 1500.0

[output]
envelopes = ["attitude_error", "omega_z"]
envelope_points = 21
envelope_runs = 16
worst = 5
"#;

/// The bytes of every output file of `dir` (runs.parquet, summary.json, figures),
/// by name.
pub fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = vec![
        (
            "runs.parquet".to_string(),
            std::fs::read(dir.join("runs.parquet")).unwrap(),
        ),
        (
            "summary.json".to_string(),
            std::fs::read(dir.join("summary.json")).unwrap(),
        ),
    ];
    let mut figures: Vec<_> = std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    figures.sort();
    for f in figures {
        files.push((
            f.file_name().unwrap().to_string_lossy().into_owned(),
            std::fs::read(&f).unwrap(),
        ));
    }
    files
}
