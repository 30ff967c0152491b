//! Two importers written here in other languages, compiled in the test: a C program
//! (gcc, tests/c/closed_loop.c) closes the PD loop on the plant through the FMI 2.0
//! and the FMI 3.0 Co-Simulation APIs, and a C++ program (g++, tests/c/me_loop.cpp)
//! closes it through Model Exchange with its own Runge-Kutta 4, again in both
//! standards. Both dlopen the packaged `.so`, save the FMU states half way and
//! restore them (the C program into fresh instances, from the serialized bytes), and
//! must reach the reference attitude with the restored run bit-identical.
//!
//! Every loop the catalogs close is run: each controller with every plant it is
//! designed for, connected by name (the same rule as `attitude fmu --system`).

mod common;

use std::path::Path;
use std::process::Command;

use attitude::models::CatalogEntry;
use attitude_fmu::variables::Slot;
use common::*;

const STEPS: usize = 6000; // 60 s at 10 ms

fn compile(compiler: &str, source: &str, flags: &[&str]) -> std::path::PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/c").join(source);
    let dir = profile_dir().join("fmu-test-c");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join(format!(
        "{}-{}",
        source.file_stem().unwrap().to_string_lossy(),
        std::process::id()
    ));
    let out = Command::new(compiler)
        .args(flags)
        .args(["-Wall", "-Wextra", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(&source)
        .args(["-ldl", "-lm"])
        .output()
        .unwrap_or_else(|e| panic!("{compiler} must be installed: {e}"));
    assert!(
        out.status.success(),
        "{compiler} failed on {}:\n{}",
        source.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Plant/controller pairs closing a loop, as the SSP writer finds them; every pair a
/// controller is designed for must close by names.
fn loops() -> Vec<(&'static CatalogEntry, &'static CatalogEntry)> {
    let mut found = Vec::new();
    for p in attitude::models::CATALOG {
        for c in attitude::controllers::CATALOG {
            let (pd, cd) = (p.description, c.description);
            if !attitude::controllers::designed_for(cd.name, pd.name) {
                continue;
            }
            let measured = |n: &str| pd.states.iter().chain(pd.outputs).any(|v| v.name == n);
            let actuated = |n: &str| pd.inputs.iter().any(|v| v.name == n);
            assert!(
                cd.inputs.iter().all(|v| measured(v.name))
                    && !cd.outputs.is_empty()
                    && cd.outputs.iter().all(|v| actuated(v.name)),
                "{} is designed for {} but their names do not close the loop",
                cd.name,
                pd.name
            );
            found.push((p, c));
        }
    }
    assert!(!found.is_empty());
    found
}

/// The arguments after STEPS: the number of commands N, then the plant's measured
/// signals and commanded inputs, the controller's inputs and outputs, by name (the same
/// in FMI 2 and 3), then every state of the plant (the C++ program integrates them).
fn value_references(plant: &CatalogEntry, controller: &CatalogEntry) -> Vec<String> {
    let (pl, cl) = (
        attitude_fmu::fmi2::common::layout(plant.description),
        attitude_fmu::fmi2::common::layout(controller.description),
    );
    let by_name = |l: &attitude_fmu::variables::Layout, name: &str| {
        l.all().find(|(_, s)| l.name(*s) == name).map(|(vr, _)| vr).unwrap()
    };
    let cd = controller.description;
    let mut v: Vec<u32> = cd.inputs.iter().map(|x| by_name(&pl, x.name)).collect();
    v.extend(cd.outputs.iter().map(|x| by_name(&pl, x.name)));
    v.extend((0..cd.inputs.len()).map(|i| cl.vr(Slot::Input(i))));
    v.extend((0..cd.outputs.len()).map(|i| cl.vr(Slot::Output(i))));
    assert_eq!(
        cd.inputs.len(),
        7,
        "the programs are written for 7 measured signals (rates and quaternion)"
    );
    v.extend((0..plant.description.states.len()).map(|i| pl.vr(Slot::State(i))));
    std::iter::once(cd.outputs.len().to_string())
        .chain(v.iter().map(u32::to_string))
        .collect()
}

fn run(exe: &Path) {
    for (plant, controller) in loops() {
        let guid = |e: &CatalogEntry| attitude_fmu::guid::guid(e.description);
        let out = Command::new(exe)
            .arg(packaged_library_path())
            .args([guid(plant), guid(controller), STEPS.to_string()])
            .args(value_references(plant, controller))
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{} on {} + {} exited {:?}\nstdout: {stdout}\nstderr: {stderr}",
            exe.display(),
            plant.description.name,
            controller.description.name,
            out.status
        );
        println!("{} + {}: {stdout}", plant.description.name, controller.description.name);
        let s = summary(&stdout);
        for v in [2, 3] {
            assert_eq!(s[&format!("fmi{v}_restored_bit_identical")], "1");
            assert!(s[&format!("fmi{v}_error_rad")].parse::<f64>().unwrap() < 1e-3);
        }
        assert_eq!(s["failures"], "0");
    }
    let _ = std::fs::remove_file(exe);
}

#[test]
fn a_c_program_closes_the_loop_in_co_simulation_of_both_standards() {
    run(&compile("gcc", "closed_loop.c", &["-std=c99"]));
}

#[test]
fn a_cpp_program_closes_the_loop_in_model_exchange_of_both_standards() {
    run(&compile("g++", "me_loop.cpp", &["-std=c++17"]));
}
