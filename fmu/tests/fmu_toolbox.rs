//! The FMUs and SSP packages `attitude fmu` writes, through fmu-manipulation-toolbox
//! (tests/requirements/fmi-importers.txt; driven by fmu/tests/fmu_toolbox.py):
//! its checker accepts every FMU of both standards, and every SSP package built into
//! one of its containers (which set inputs and read outputs before each step) runs
//! under FMPy to the package's stop time, settles at the controller's reference and
//! ends where libcosim's run of the same package ends.

mod common;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use common::*;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fmu_toolbox.py")
}

#[test]
fn the_toolboxs_checker_accepts_every_fmu_of_both_standards() {
    let fmus: Vec<PathBuf> = ["fmi2", "fmi3"]
        .iter()
        .flat_map(|v| {
            model_names()
                .into_iter()
                .map(move |m| packaged_all().join(format!("fmus/{v}/{m}.fmu")))
        })
        .collect();
    let args: Vec<&OsStr> = std::iter::once(OsStr::new("check"))
        .chain(fmus.iter().map(|p| p.as_os_str()))
        .collect();
    let s = summary(&run_python_file(&script(), &args));
    assert_eq!(s["problems"], "0");
    assert_eq!(s["fmus"].parse::<usize>().unwrap(), 2 * model_names().len());
}

#[test]
fn every_ssp_package_runs_in_a_container_to_its_stop_time_and_ends_where_libcosim_does() {
    let dir = packaged_all().join("ssp");
    let mut packages: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension() == Some(OsStr::new("ssp")))
        .collect();
    packages.sort();
    assert!(!packages.is_empty(), "no SSP package in {}", dir.display());
    for ssp in packages {
        let stdout = run_python_file(&script(), &[OsStr::new("container"), ssp.as_os_str()]);
        let line = stdout.lines().find(|l| l.starts_with("stop_s=")).unwrap_or_default();
        println!("{}: {line}", ssp.display());
        let s = summary(line);
        let steps: usize = s["steps"].parse().unwrap();
        assert_eq!(s["rows"].parse::<usize>().unwrap(), steps + 1, "to the stop time");
        assert!(s["apart"].parse::<f64>().unwrap() <= 1e-9, "{line}");
    }
}
