//! All 44 FMI 2.0 functions (Model Exchange and Co-Simulation), all 75 FMI 3.0
//! functions and the packager's metadata symbols are exported from the .so packaged
//! in the FMU: checked with libloading (what an importer's loader does) and with
//! `nm -D --defined-only` (what the dynamic symbol table says).

mod common;

use std::process::Command;

use common::*;

const METADATA: [&str; 4] = [
    "attitude_fmu_model_count",
    "attitude_fmu_model_name",
    "attitude_fmu_model_description",
    "attitude_fmu_model_description_xml",
];

fn all_names() -> Vec<&'static str> {
    attitude_fmu::fmi2::function_names()
        .chain(attitude_fmu::fmi3::function_names())
        .chain(METADATA)
        .collect()
}

#[test]
fn every_function_resolves_with_libloading() {
    let path = packaged_library_path();
    let lib = unsafe { libloading::Library::new(&path) }.unwrap();
    assert_eq!(attitude_fmu::fmi2::function_names().count(), 44);
    assert_eq!(attitude_fmu::fmi3::function_names().count(), 75);
    for name in all_names() {
        let sym: Result<libloading::Symbol<*const std::ffi::c_void>, _> = unsafe { lib.get(name.as_bytes()) };
        assert!(sym.is_ok(), "{name} is not exported from {}", path.display());
    }
    // The typed loader resolves them all too.
    let fmu = Fmu::load();
    let version = unsafe { std::ffi::CStr::from_ptr((fmu.GetVersion)()) };
    assert_eq!(version.to_str().unwrap(), "2.0");
    let platform = unsafe { std::ffi::CStr::from_ptr((fmu.GetTypesPlatform)()) };
    assert_eq!(platform.to_str().unwrap(), "default");
}

#[test]
fn every_function_is_in_the_dynamic_symbol_table() {
    let path = packaged_library_path();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&path)
        .output()
        .expect("nm (binutils) must be installed");
    assert!(
        out.status.success(),
        "nm failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    // Lines are "<address> <type> <name>"; exported functions have type T.
    let exported: Vec<&str> = text
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let (_, kind, name) = (f.next()?, f.next()?, f.next()?);
            (kind == "T").then_some(name)
        })
        .collect();
    for name in all_names() {
        assert!(
            exported.contains(&name),
            "{name} is not a defined text symbol of {}",
            path.display()
        );
    }
    let fmi2: Vec<&&str> = exported.iter().filter(|n| n.starts_with("fmi2")).collect();
    assert_eq!(fmi2.len(), 44, "exactly the 44 fmi2 functions, no more: {fmi2:?}");
    let fmi3: Vec<&&str> = exported.iter().filter(|n| n.starts_with("fmi3")).collect();
    assert_eq!(fmi3.len(), 75, "exactly the 75 fmi3 functions, no more: {fmi3:?}");
}
