//! Log categories and resource locations through the exported functions: successful
//! calls log nothing until a debug category is switched on by SetDebugLogging (not by
//! `loggingOn` at instantiation, which libcosim always passes); each category is
//! honoured on its own; FMI 3.0 with `loggingOn = false` logs nothing at all; the
//! environment pointer comes back unchanged; and every form of resource location an
//! importer passes names the same folder, a bad one costing a warning, not the
//! instance.

mod common;

use std::ffi::{CStr, CString, c_void};
use std::path::PathBuf;
use std::ptr::null;
use std::sync::Mutex;

use attitude_fmu::fmi2::co_simulation::*;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi3::co_simulation::*;
use attitude_fmu::fmi3::common::*;
use attitude_fmu::fmi3::types::*;
use common::*;

fn token() -> CString {
    CString::new(attitude_fmu::guid::guid(
        attitude_fmu::catalog::get(0).unwrap().description,
    ))
    .unwrap()
}

fn fmi2_running(log: &Capture, location: *const std::ffi::c_char, logging_on: i32) -> fmi2Component {
    unsafe {
        let c = fmi2Instantiate(
            c"logs".as_ptr(),
            fmi2CoSimulation,
            token().as_ptr(),
            location,
            &*log.callbacks,
            0,
            logging_on,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        c
    }
}

#[test]
fn fmi2_categories_are_declared_and_honoured_one_by_one() {
    let log = Capture::new();
    let c = fmi2_running(&log, null(), 1);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), OK);
        assert!(
            log.take().is_empty(),
            "loggingOn = 1 at instantiation switches on no debug category"
        );
        for (category, steps) in [(c"logSteps", 1), (c"logEvents", 0)] {
            assert_eq!(fmi2SetDebugLogging(c, 1, 1, [category.as_ptr()].as_ptr()), OK);
            let t = if steps == 1 { 0.01 } else { 0.02 };
            assert_eq!(fmi2DoStep(c, t, 0.01, 1), OK);
            let r = log.take();
            assert_eq!(r.len(), steps, "{category:?}: {r:?}");
            assert!(r.iter().all(|r| r.category == category.to_str().unwrap()));
        }
        // Every category declared in the XML is accepted by name.
        let xml = attitude_fmu::fmi2::model_description::model_description_xml(
            attitude_fmu::catalog::get(0).unwrap().description,
        );
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let declared: Vec<CString> = doc
            .descendants()
            .filter(|n| n.has_tag_name("Category"))
            .map(|n| CString::new(n.attribute("name").unwrap()).unwrap())
            .collect();
        assert_eq!(declared.len(), 6);
        let ptrs: Vec<_> = declared.iter().map(|c| c.as_ptr()).collect();
        assert_eq!(fmi2SetDebugLogging(c, 1, ptrs.len(), ptrs.as_ptr()), OK);
        // Status categories switched off: a refusal is silent, and still refused.
        assert_eq!(fmi2SetDebugLogging(c, 0, 1, [c"logStatusError".as_ptr()].as_ptr()), OK);
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        assert!(log.take().is_empty());
        fmi2FreeInstance(c);
    }
}

static RECORDS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(env: *mut c_void, _status: fmi3Status, category: fmi3String, message: fmi3String) {
    assert_eq!(env as usize, 0xabc, "instanceEnvironment is passed back unchanged");
    let text = |p: fmi3String| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    RECORDS.lock().unwrap().push((text(category), text(message)));
}

fn take() -> Vec<(String, String)> {
    std::mem::take(&mut *RECORDS.lock().unwrap())
}

fn fmi3_cs(logging_on: u8, resource_path: *const std::ffi::c_char) -> fmi3Instance {
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"logs".as_ptr(),
            token().as_ptr(),
            resource_path,
            0,
            logging_on,
            0,
            0,
            null(),
            0,
            0xabc as *mut c_void,
            Some(logger),
            None,
        );
        assert!(!c.is_null());
        c
    }
}

#[test]
fn fmi3_logging_follows_logging_on_and_set_debug_logging() {
    let _one = RECORDS.lock().map(|mut r| r.clear());
    unsafe {
        // loggingOn = false: no call of the logger at all, not even for a refusal.
        let quiet = fmi3_cs(0, null());
        assert_eq!(fmi3ExitInitializationMode(quiet), fmi3Status::fmi3Error);
        assert!(take().is_empty());
        fmi3FreeInstance(quiet);
        // loggingOn = true: refusals are logged, successful calls are not.
        let c = fmi3_cs(1, null());
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Status::fmi3Error);
        let r = take();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].0, "logStatusError");
        assert_eq!(fmi3Reset(c), fmi3Status::fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, 1, 1e-10, 0.0, 0, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Status::fmi3OK);
        let (mut a, mut b, mut d, mut t) = (0, 0, 0, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.01, 1, &mut a, &mut b, &mut d, &mut t),
            fmi3Status::fmi3OK
        );
        assert!(take().is_empty());
        assert_eq!(
            fmi3SetDebugLogging(c, 1, 1, [c"logSteps".as_ptr()].as_ptr()),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            fmi3DoStep(c, 0.01, 0.01, 1, &mut a, &mut b, &mut d, &mut t),
            fmi3Status::fmi3OK
        );
        let r = take();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].0, "logSteps");
        // All off: nothing, not even errors.
        assert_eq!(fmi3SetDebugLogging(c, 0, 0, null()), fmi3Status::fmi3OK);
        assert_eq!(
            fmi3DoStep(c, 0.5, 0.01, 1, &mut a, &mut b, &mut d, &mut t),
            fmi3Status::fmi3Error
        );
        assert!(take().is_empty());
        fmi3FreeInstance(c);
    }
}

fn resources2(c: fmi2Component) -> Option<PathBuf> {
    unsafe { &*c.cast::<attitude_fmu::fmi2::shell::Component>() }
        .instance
        .resources()
        .cloned()
}

#[test]
fn every_form_of_resource_location_names_the_same_folder() {
    let expected = Some(PathBuf::from("/tmp/an fmu/resources"));
    for uri in [
        c"file:///tmp/an%20fmu/resources",
        c"file:/tmp/an%20fmu/resources",
        c"file://localhost/tmp/an%20fmu/resources",
    ] {
        let log = Capture::new();
        let c = fmi2_running(&log, uri.as_ptr(), 0);
        assert_eq!(resources2(c), expected, "{uri:?}");
        assert!(log.take().is_empty());
        unsafe { fmi2FreeInstance(c) };
    }
    // Missing, or not a file URI: no resources, and for a bad one a warning, but the
    // instance works (the models read no resources).
    for (uri, warnings) in [
        (null(), 0),
        (c"".as_ptr(), 0),
        (c"http://example.org/r".as_ptr(), 1),
        (c"file:///bad%zz".as_ptr(), 1),
    ] {
        let log = Capture::new();
        let c = fmi2_running(&log, uri, 0);
        assert_eq!(resources2(c), None);
        let r = log.take();
        assert_eq!(r.len(), warnings, "{r:?}");
        assert!(r.iter().all(|r| r.category == "logStatusWarning" && r.status == 1));
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 1) }, OK);
        unsafe { fmi2FreeInstance(c) };
    }
    for path in [c"/tmp/an fmu/resources/", c"/tmp/an fmu/resources"] {
        let c = fmi3_cs(1, path.as_ptr());
        let found = unsafe { &*c.cast::<attitude_fmu::fmi3::shell::Component>() }
            .instance
            .resources()
            .cloned();
        assert_eq!(found, expected, "{path:?}");
        unsafe { fmi3FreeInstance(c) };
    }
    let c = fmi3_cs(1, null());
    assert_eq!(
        unsafe { &*c.cast::<attitude_fmu::fmi3::shell::Component>() }
            .instance
            .resources(),
        None
    );
    unsafe { fmi3FreeInstance(c) };
}
