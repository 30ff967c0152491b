//! All 34 FMI 2.0 co-simulation functions and the packager's metadata symbols are
//! exported from the .so packaged in the FMU: checked with libloading (what an importer's loader
//! does) and with `nm -D --defined-only` (what the dynamic symbol table says).

mod common;

use std::process::Command;

use attitude_fmu::fmi2::functions::FUNCTION_NAMES;
use common::*;

const METADATA: [&str; 3] = ["attitude_fmu_model_count", "attitude_fmu_model_name", "attitude_fmu_model_description"];

#[test]
fn every_function_resolves_with_libloading() {
    let path = packaged_library_path();
    let lib = unsafe { libloading::Library::new(&path) }.unwrap();
    assert_eq!(FUNCTION_NAMES.len(), 34);
    for name in FUNCTION_NAMES.iter().chain(&METADATA) {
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
    let out = Command::new("nm").args(["-D", "--defined-only"]).arg(&path).output().expect("nm (binutils) must be installed");
    assert!(out.status.success(), "nm failed: {}", String::from_utf8_lossy(&out.stderr));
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
    for name in FUNCTION_NAMES.iter().chain(&METADATA) {
        assert!(exported.contains(name), "{name} is not a defined text symbol of {}", path.display());
    }
    let fmi2: Vec<&&str> = exported.iter().filter(|n| n.starts_with("fmi2")).collect();
    assert_eq!(fmi2.len(), 34, "exactly the 34 fmi2 functions, no more: {fmi2:?}");
}
