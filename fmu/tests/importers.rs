//! The FMUs and SSP packages `attitude fmu` writes, through importers nobody here
//! wrote (tests/fmi_importers.py): FMPy validates every FMU of both standards;
//! libcosim (Open Simulation Platform, FMI 2.0) closes every loop wired by hand,
//! with several instances of one FMU in one execution, and loaded from our `.ssp`;
//! FMPy's SSP support runs the same packages; FMPy's cross-check validation accepts
//! the cross-check artifacts and a simulation of every FMU matches its reference.

mod common;

use std::ffi::OsStr;
use std::path::PathBuf;

use common::*;

fn fmus(version: u32) -> Vec<PathBuf> {
    model_names()
        .iter()
        .map(|m| packaged_all().join(format!("fmus/fmi{version}/{m}.fmu")))
        .collect()
}

/// Every `.ssp` written, with its plant and controller names (`<Plant>_<Controller>.ssp`).
fn systems() -> Vec<(PathBuf, String, String)> {
    let dir = packaged_all().join("ssp");
    let mut found: Vec<(PathBuf, String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension() == Some(OsStr::new("ssp")))
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            let (plant, controller) = stem.split_once('_').expect("<Plant>_<Controller>.ssp");
            (p.clone(), plant.to_string(), controller.to_string())
        })
        .collect();
    found.sort();
    assert!(
        !found.is_empty(),
        "attitude fmu --system wrote no closed loop into {}",
        dir.display()
    );
    found
}

#[test]
fn fmpy_validates_every_fmu_of_both_standards() {
    let all: Vec<PathBuf> = fmus(2).into_iter().chain(fmus(3)).collect();
    let args: Vec<&OsStr> = all.iter().map(|p| p.as_os_str()).collect();
    let s = summary(&run_python(
        "fmi_importers.py",
        &[&[OsStr::new("validate")], &args[..]].concat(),
    ));
    assert_eq!(s["problems"], "0");
    assert_eq!(s["fmus"].parse::<usize>().unwrap(), 2 * model_names().len());
}

#[test]
fn every_plant_a_controller_is_designed_for_is_a_system() {
    // One system per pair a controller is designed for, all of them there.
    let names: Vec<String> = systems().iter().map(|(_, p, c)| format!("{p}_{c}")).collect();
    let designed: Vec<String> = attitude::controllers::DESIGNED_FOR
        .iter()
        .flat_map(|(c, plants)| plants.iter().map(move |p| format!("{p}_{c}")))
        .collect();
    for d in &designed {
        assert!(names.contains(d), "no system {d} among {names:?}");
    }
    assert_eq!(names.len(), designed.len(), "{names:?}");
    for (ssp, plant, controller) in systems() {
        let mut archive = zip::ZipArchive::new(std::fs::File::open(&ssp).unwrap()).unwrap();
        for entry in [
            "SystemStructure.ssd".to_string(),
            format!("resources/{plant}.fmu"),
            format!("resources/{controller}.fmu"),
        ] {
            assert!(archive.by_name(&entry).is_ok(), "{} has no {entry}", ssp.display());
        }
    }
}

#[test]
fn libcosim_closes_every_loop_wired_by_hand_with_two_instances_of_each_fmu() {
    for (_, plant, controller) in systems() {
        let p = packaged_all().join(format!("fmus/fmi2/{plant}.fmu"));
        let c = packaged_all().join(format!("fmus/fmi2/{controller}.fmu"));
        let stdout = run_python(
            "fmi_importers.py",
            &[OsStr::new("libcosim-loops"), p.as_os_str(), c.as_os_str()],
        );
        println!("{plant} + {controller}: {stdout}");
        let s = summary(&stdout);
        assert_eq!(s["instances"], "4");
        assert_eq!(
            s["distinct"], "1",
            "the two loops started apart and must not be the same run"
        );
    }
}

#[test]
fn libcosim_runs_every_ssp_package_as_it_is() {
    for (ssp, ..) in systems() {
        let stdout = run_python("fmi_importers.py", &[OsStr::new("libcosim-ssp"), ssp.as_os_str()]);
        println!("{}: {stdout}", ssp.display());
        assert_eq!(summary(&stdout)["instances"], "2");
    }
}

/// The package's parameter values reach libcosim's plant: a copy with one inertia
/// doubled runs apart from the package as it is. (libcosim applies a ParameterSet to
/// parameters and inputs only; the states' start values it skips with a warning
/// "Non-input causality", so a package starts from the FMUs' own start values, which
/// are what it holds.)
#[test]
fn libcosim_applies_every_packages_parameter_values() {
    for (ssp, ..) in systems() {
        let stdout = run_python(
            "fmi_importers.py",
            &[OsStr::new("libcosim-ssp-binding"), ssp.as_os_str()],
        );
        println!("{}: {stdout}", ssp.display());
        let distance: f64 = summary(&stdout)["doubled_state_distance"].parse().unwrap();
        assert!(
            distance > 0.0,
            "{}: the doubled parameter changed nothing",
            ssp.display()
        );
    }
}

#[test]
fn fmpy_runs_every_ssp_package_as_it_is() {
    for (ssp, ..) in systems() {
        let stdout = run_python("fmi_importers.py", &[OsStr::new("fmpy-ssp"), ssp.as_os_str()]);
        println!("{}: {stdout}", ssp.display());
        // FMPy sums its steps, so 60 s at 10 ms ends after 6000 or 6001 of them.
        assert!(summary(&stdout)["rows"].parse::<usize>().unwrap() >= 6000);
    }
}

#[test]
fn fmpy_cross_check_validation_accepts_the_artifacts_and_the_references() {
    let dir = packaged_all().join("cross-check");
    let stdout = run_python("fmi_importers.py", &[OsStr::new("cross-check"), dir.as_os_str()]);
    println!("{stdout}");
    let s = summary(&stdout);
    assert_eq!(s["problems"], "0");
    // Every model, in FMI 2.0 and 3.0, Co-Simulation and Model Exchange.
    assert_eq!(s["simulated"].parse::<usize>().unwrap(), 4 * model_names().len());
}
