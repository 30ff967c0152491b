//! Every misuse returns fmi2Error, logs exactly one sentence with the expected and
//! actual values (through a real C-variadic logger), and leaves the model exactly as
//! it was while the state machine moves to the error state, as the standard says:
//! the saved FMU state (plant, experiment, outputs) is bit-identical before and
//! after except for its state bits, every value read back (in the error state, for
//! debugging) is the same, and restoring the FMU state saved before the call, the
//! standard's way back, lets the instance go on.

mod common;

use std::ffi::CString;
use std::ptr::{null, null_mut};

use attitude_fmu::fmu_state::Saved;
use common::*;

const MODEL: &str = "RigidSpacecraft";
const H: f64 = 0.01;

/// Runs `call`, which must be refused, and checks the one sentence, that the model
/// did not change and that the instance is in the error state; then restores the
/// FMU state saved before the call. Returns the sentence.
fn refused(inst: &Instance, what: &str, readable: bool, call: impl FnOnce() -> fmi2Status) -> String {
    let values_before = readable.then(|| inst.get_all());
    let before = inst.saved();
    let handle = inst.save();
    inst.log.take();
    let status = call();
    let records = inst.log.take();
    assert_eq!(status, ERROR, "{what}: status (log: {records:?})");
    let sentence = one_error_sentence(what, &records);
    let after = inst.saved();
    assert_eq!(
        after.machine_state,
        attitude_fmu::fmi2::legality::State::Error as u32,
        "{what}: the error state follows an fmi2Error"
    );
    assert_eq!(
        Saved {
            machine_state: before.machine_state,
            ..after
        },
        before,
        "{what}: the model changed"
    );
    if let Some(v) = values_before {
        assert_bits_eq(what, &inst.get_all(), &v);
    }
    inst.restore(handle);
    assert_eq!(
        inst.saved(),
        before,
        "{what}: restoring the FMU state did not bring the instance back"
    );
    sentence
}

fn setup(inst: &Instance, stop: Option<f64>) {
    let s = unsafe { (inst.fmu.SetupExperiment)(inst.c, 1, 1e-10, 0.0, stop.is_some() as i32, stop.unwrap_or(0.0)) };
    inst.ok("fmi2SetupExperiment", s);
}

fn initialize(inst: &Instance) {
    inst.ok("enter", unsafe { (inst.fmu.EnterInitializationMode)(inst.c) });
    inst.ok("exit", unsafe { (inst.fmu.ExitInitializationMode)(inst.c) });
}

fn stepping(fmu: &Fmu, stop: Option<f64>) -> Instance<'_> {
    let inst = Instance::new(fmu, MODEL);
    setup(&inst, stop);
    initialize(&inst);
    inst
}

fn contains(sentence: &str, parts: &[&str]) {
    for p in parts {
        assert!(sentence.contains(p), "{sentence:?} should contain {p:?}");
    }
}

#[test]
fn calls_out_of_order_are_refused_and_the_state_machine_stays() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu, MODEL);
    let f = &fmu;
    let m = refused(&inst, "DoStep in Instantiated", false, || unsafe {
        (f.DoStep)(inst.c, 0.0, H, 1)
    });
    assert_eq!(
        m,
        "fmi2DoStep is not allowed in state Instantiated; expected StepComplete."
    );
    refused(&inst, "Exit in Instantiated", false, || unsafe {
        (f.ExitInitializationMode)(inst.c)
    });
    refused(&inst, "Terminate in Instantiated", false, || unsafe {
        (f.Terminate)(inst.c)
    });
    let vr = [0u32];
    let mut v = [0.0];
    refused(&inst, "GetReal in Instantiated", false, || unsafe {
        (f.GetReal)(inst.c, vr.as_ptr(), 1, v.as_mut_ptr())
    });
    inst.ok("enter", unsafe { (f.EnterInitializationMode)(inst.c) });
    let m = refused(&inst, "Enter twice", true, || unsafe {
        (f.EnterInitializationMode)(inst.c)
    });
    contains(&m, &["state InitializationMode", "expected Instantiated"]);
    refused(&inst, "SetupExperiment in InitializationMode", true, || unsafe {
        (f.SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0)
    });
    refused(&inst, "DoStep in InitializationMode", true, || unsafe {
        (f.DoStep)(inst.c, 0.0, H, 1)
    });
    inst.ok("exit", unsafe { (f.ExitInitializationMode)(inst.c) });
    refused(&inst, "SetupExperiment in StepComplete", true, || unsafe {
        (f.SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0)
    });
    refused(&inst, "Exit in StepComplete", true, || unsafe {
        (f.ExitInitializationMode)(inst.c)
    });
    refused(&inst, "CancelStep in StepComplete", true, || unsafe {
        (f.CancelStep)(inst.c)
    });
    inst.ok("step", unsafe { (f.DoStep)(inst.c, 0.0, H, 1) });
    inst.ok("terminate", unsafe { (f.Terminate)(inst.c) });
    let m = refused(&inst, "DoStep in Terminated", true, || unsafe {
        (f.DoStep)(inst.c, H, H, 1)
    });
    contains(&m, &["fmi2DoStep", "Terminated", "StepComplete"]);
    refused(&inst, "Terminate twice", true, || unsafe { (f.Terminate)(inst.c) });
}

#[test]
fn instantiate_refuses_a_wrong_guid_type_or_name_with_one_sentence() {
    let fmu = Fmu::load();
    let xml = fmu.xml(MODEL);
    let guid = CString::new(guid_of(&xml)).unwrap();
    let log = Capture::new();
    let cases: [(&str, fmi2String, fmi2Type, fmi2String, &[&str]); 4] = [
        // A '%' in the GUID proves the message is never used as a format string.
        (
            "wrong GUID",
            c"inst".as_ptr(),
            fmi2CoSimulation,
            c"{%s%n%s-bogus}".as_ptr(),
            &["{%s%n%s-bogus}", "expected fmuGUID to be the GUID of one of", MODEL],
        ),
        ("NULL GUID", c"inst".as_ptr(), fmi2CoSimulation, null(), &["fmuGUID"]),
        (
            "unknown interface",
            c"inst".as_ptr(),
            7,
            guid.as_ptr(),
            &["fmuType", "but it was 7"],
        ),
        (
            "empty name",
            c"".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            &["instanceName"],
        ),
    ];
    for (what, name, kind, g, parts) in cases {
        let c = unsafe { (fmu.Instantiate)(name, kind, g, null(), &*log.callbacks, 0, 0) };
        assert!(c.is_null(), "{what}");
        let m = one_error_sentence(what, &log.take());
        contains(&m, parts);
    }
    // NULL callbacks: nothing to log to, still NULL and no crash.
    let c = unsafe { (fmu.Instantiate)(c"inst".as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
    // The logger gets the instance name and the environment back (checked by the C shim).
    let c = unsafe {
        (fmu.Instantiate)(
            c"100%s".as_ptr(),
            fmi2CoSimulation,
            c"{x}".as_ptr(),
            null(),
            &*log.callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert_eq!(log.take()[0].instance, "100%s");
}

#[test]
fn null_pointers_are_refused() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, None);
    let f = &fmu;
    let c = inst.c;
    let vr = [0u32, 1];
    let mut v = [0.0; 2];
    // A NULL instance cannot log (no logger), but must not crash.
    assert_eq!(unsafe { (f.DoStep)(null_mut(), 0.0, H, 1) }, ERROR);
    assert_eq!(
        unsafe { (f.GetReal)(null_mut(), vr.as_ptr(), 2, v.as_mut_ptr()) },
        ERROR
    );
    assert_eq!(unsafe { (f.Terminate)(null_mut()) }, ERROR);
    unsafe { (f.FreeInstance)(null_mut()) };
    let m = refused(&inst, "GetReal NULL vr", true, || unsafe {
        (f.GetReal)(c, null(), 2, v.as_mut_ptr())
    });
    contains(&m, &["vr array of 2 elements", "NULL"]);
    refused(&inst, "GetReal NULL value", true, || unsafe {
        (f.GetReal)(c, vr.as_ptr(), 2, null_mut())
    });
    refused(&inst, "SetReal NULL vr", true, || unsafe {
        (f.SetReal)(c, null(), 2, v.as_ptr())
    });
    refused(&inst, "SetReal NULL value", true, || unsafe {
        (f.SetReal)(c, vr.as_ptr(), 2, null())
    });
    refused(&inst, "GetInteger NULL value", true, || unsafe {
        (f.GetInteger)(c, vr.as_ptr(), 1, null_mut())
    });
    refused(&inst, "SetString NULL value", true, || unsafe {
        (f.SetString)(c, vr.as_ptr(), 1, null())
    });
    refused(&inst, "GetFMUstate NULL", true, || unsafe {
        (f.GetFMUstate)(c, null_mut())
    });
    refused(&inst, "SetFMUstate NULL", true, || unsafe {
        (f.SetFMUstate)(c, null_mut())
    });
    refused(&inst, "FreeFMUstate NULL", true, || unsafe {
        (f.FreeFMUstate)(c, null_mut())
    });
    let mut size = 0usize;
    refused(&inst, "SerializedFMUstateSize NULL state", true, || unsafe {
        (f.SerializedFMUstateSize)(c, null_mut(), &mut size)
    });
    refused(&inst, "DeSerialize NULL bytes", true, || unsafe {
        (f.DeSerializeFMUstate)(c, null(), 10, &mut null_mut())
    });
    let bytes = inst.serialized();
    refused(&inst, "DeSerialize NULL state pointer", true, || unsafe {
        (f.DeSerializeFMUstate)(c, bytes.as_ptr().cast(), bytes.len(), null_mut())
    });
    let mut s: fmi2FMUstate = null_mut();
    inst.ok("get", unsafe { (f.GetFMUstate)(c, &mut s) });
    refused(&inst, "SerializedFMUstateSize NULL size", true, || unsafe {
        (f.SerializedFMUstateSize)(c, s, null_mut())
    });
    refused(&inst, "Serialize NULL buffer", true, || unsafe {
        (f.SerializeFMUstate)(c, s, null_mut(), bytes.len())
    });
    refused(&inst, "Serialize wrong size", true, || unsafe {
        let mut buf = vec![0u8; bytes.len() + 1];
        (f.SerializeFMUstate)(c, s, buf.as_mut_ptr().cast(), buf.len())
    });
    let mut kind = OK;
    refused(&inst, "GetStatus NULL value", true, || unsafe {
        (f.GetStatus)(c, fmi2DoStepStatus, null_mut())
    });
    refused(&inst, "GetRealStatus NULL value", true, || unsafe {
        (f.GetRealStatus)(c, fmi2LastSuccessfulTime, null_mut())
    });
    assert_eq!(unsafe { (f.GetStatus)(c, fmi2PendingStatus, &mut kind) }, DISCARD);
    refused(&inst, "SetDebugLogging NULL categories", true, || unsafe {
        (f.SetDebugLogging)(c, 1, 2, null())
    });
    inst.ok("free state", unsafe { (f.FreeFMUstate)(c, &mut s) });
}

#[test]
fn bad_values_and_value_references_are_refused() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, None);
    let (f, c) = (&fmu, inst.c);
    let n = inst.vrs.len() as u32;
    let m_x = inst.vr("M_x");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let m = refused(&inst, "SetReal non-finite", true, || unsafe {
            (f.SetReal)(c, [m_x].as_ptr(), 1, [bad].as_ptr())
        });
        contains(&m, &["the value", "for M_x (vr", "is not finite."]);
        assert!(m.len() < 80, "short numbers: {m}");
    }
    // All or nothing: a good value before a bad one is not applied either.
    let m_y = inst.vr("M_y");
    refused(&inst, "SetReal partly bad", true, || unsafe {
        (f.SetReal)(c, [m_x, m_y].as_ptr(), 2, [5.0, f64::NAN].as_ptr())
    });
    refused(&inst, "SetReal partly unknown", true, || unsafe {
        (f.SetReal)(c, [m_x, n].as_ptr(), 2, [5.0, 1.0].as_ptr())
    });
    let mut v = [0.0; 2];
    let m = refused(&inst, "GetReal unknown vr", true, || unsafe {
        (f.GetReal)(c, [0, n + 7].as_ptr(), 2, v.as_mut_ptr())
    });
    contains(&m, &[&format!("below {n}"), &format!("vr[1] was {}", n + 7)]);
    // A Real variable through the Integer and Boolean functions: refused by type.
    let mut i = [0i32];
    let m = refused(&inst, "GetInteger of a Real", true, || unsafe {
        (f.GetInteger)(c, [0].as_ptr(), 1, i.as_mut_ptr())
    });
    contains(&m, &["expected an Integer variable", "is Real."]);
    refused(&inst, "SetBoolean of a Real", true, || unsafe {
        (f.SetBoolean)(c, [0].as_ptr(), 1, [1].as_ptr())
    });
    let mut s = [null()];
    refused(&inst, "GetString", true, || unsafe {
        (f.GetString)(c, [0].as_ptr(), 1, s.as_mut_ptr())
    });
    // Empty requests are fine.
    inst.ok("empty GetInteger", unsafe { (f.GetInteger)(c, null(), 0, null_mut()) });
    inst.ok("empty SetReal", unsafe { (f.SetReal)(c, null(), 0, null()) });
    let cats = [c"logNonsense".as_ptr()];
    let m = refused(&inst, "unknown log category", true, || unsafe {
        (f.SetDebugLogging)(c, 1, 1, cats.as_ptr())
    });
    contains(&m, &["logNonsense", "logStatusError"]);
}

#[test]
fn set_rules_follow_causality_and_state() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu, MODEL);
    let (f, c) = (&fmu, inst.c);
    let (j, w, m_x, t_rot) = (inst.vr("J_xx"), inst.vr("omega_x"), inst.vr("M_x"), inst.vr("T_rot"));
    let set = |vr: u32, v: f64| unsafe { (f.SetReal)(c, &vr, 1, &v) };
    // Instantiated: parameters, states and inputs (as importers set start values),
    // never calculated outputs.
    inst.ok("J_xx in Instantiated", set(j, 5000.0));
    inst.ok("omega_x in Instantiated", set(w, 0.2));
    inst.ok("M_x in Instantiated", set(m_x, 0.5));
    let m = refused(&inst, "output in Instantiated", false, || set(t_rot, 1.0));
    contains(&m, &["T_rot", "a calculated output", "state Instantiated"]);
    setup(&inst, None);
    inst.ok("enter", unsafe { (f.EnterInitializationMode)(c) });
    assert_eq!(inst.get(&[m_x]), [0.5], "the input set in Instantiated");
    inst.ok("J_xx in InitializationMode", set(j, 4500.0));
    inst.ok("omega_x in InitializationMode", set(w, 0.25));
    inst.ok("M_x in InitializationMode", set(m_x, 1.0));
    let m = refused(&inst, "output in InitializationMode", true, || set(t_rot, 1.0));
    contains(&m, &["T_rot", "a calculated output", "expected no state"]);
    let m = refused(&inst, "derivative in InitializationMode", true, || {
        set(inst.vr("der(omega_x)"), 1.0)
    });
    contains(&m, &["der(omega_x)", "a state derivative"]);
    // The calculated outputs in initialization mode already use the parameters set.
    let t = inst.get(&[t_rot])[0];
    let d = attitude::models::find(MODEL).unwrap().description;
    let (w0, w1, w2) = (0.25, d.states[1].start, d.states[2].start);
    let expected = 0.5 * (4500.0 * w0 * w0 + 7500.0 * w1 * w1 + 8500.0 * w2 * w2);
    assert!(
        (t - expected).abs() <= 1e-12 * expected,
        "T_rot = {t}, expected {expected}"
    );
    inst.ok("exit", unsafe { (f.ExitInitializationMode)(c) });
    // StepComplete: inputs only (parameters are fixed). A Get right after a Set, with
    // no step in between, is answered (importers' loop solvers rely on it): the input
    // just set, the state where it was, and nothing logged.
    let omega_before = inst.get(&[w])[0];
    inst.log.take();
    inst.ok("M_x in StepComplete", set(m_x, 2.0));
    assert_eq!(inst.get(&[m_x, w]), [2.0, omega_before]);
    assert!(inst.log.take().is_empty(), "a Get after a Set logs nothing");
    inst.ok("step", unsafe { (f.DoStep)(c, 0.0, 0.01, 1) });
    let m = refused(&inst, "parameter in StepComplete", true, || set(j, 1.0));
    contains(
        &m,
        &[
            "J_xx",
            "a parameter",
            "state StepComplete",
            "expected Instantiated or InitializationMode",
        ],
    );
    let m = refused(&inst, "state in StepComplete", true, || set(w, 1.0));
    contains(
        &m,
        &[
            "omega_x",
            "a state",
            "expected Instantiated, InitializationMode or ContinuousTimeMode",
        ],
    );
}

#[test]
fn step_arguments_are_checked() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, Some(0.05));
    let (f, c) = (&fmu, inst.c);
    for h in [0.0, -H, f64::NAN, f64::INFINITY] {
        let m = refused(&inst, "bad h", true, || unsafe { (f.DoStep)(c, 0.0, h, 1) });
        contains(&m, &["expected communicationStepSize > 0", &format!("{h:?}")]);
    }
    let m = refused(&inst, "wrong communication point", true, || unsafe {
        (f.DoStep)(c, 0.02, H, 1)
    });
    contains(&m, &["expected currentCommunicationPoint = 0.0", "but it was 0.02"]);
    inst.ok("step", unsafe { (f.DoStep)(c, 0.0, H, 1) });
    let m = refused(&inst, "stale communication point", true, || unsafe {
        (f.DoStep)(c, 0.0, H, 1)
    });
    contains(&m, &["expected currentCommunicationPoint = 0.01", "but it was 0.0"]);
    // Within the relative tolerance: accepted (n*h versus a running sum).
    inst.ok("close point", unsafe { (f.DoStep)(c, 0.01 * (1.0 + 1e-15), H, 1) });
    let m = refused(&inst, "past stopTime", true, || unsafe { (f.DoStep)(c, 0.02, 0.1, 1) });
    contains(&m, &["stopTime = 0.05", "but it was 0.12"]);
    inst.ok("up to stopTime", unsafe { (f.DoStep)(c, 0.02, 0.03, 1) });
}

#[test]
fn a_failing_step_and_bad_parameters_leave_the_instance_usable() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, None);
    let (f, c) = (&fmu, inst.c);
    inst.ok("a first step", unsafe { (f.DoStep)(c, 0.0, H, 1) });
    // A torque so large the rates overflow within the step: Discard, with the
    // instance at its last successful time and the real cause named.
    inst.set("M_x", 1e308);
    inst.set("M_y", 1e308);
    let before = inst.saved();
    let handle = inst.save();
    inst.log.take();
    assert_eq!(unsafe { (f.DoStep)(c, H, H, 1) }, DISCARD);
    let records = inst.log.take();
    assert_eq!(records.len(), 1, "{records:?}");
    assert_eq!(
        (records[0].status, records[0].category.as_str()),
        (DISCARD as i32, "logStatusDiscard")
    );
    let m = one_sentence("failing step", &records[0].message);
    contains(
        &m,
        &[
            "the step from t = 0.01 s to 0.02 s was not taken",
            "overflows",
            "stays at t = 0.01 s",
        ],
    );
    assert!(!m.contains("too small"), "{m}");
    let mut t = 0.0;
    inst.ok("last successful time", unsafe {
        (f.GetRealStatus)(c, fmi2LastSuccessfulTime, &mut t)
    });
    assert_eq!(t, H);
    let mut terminated = 0;
    inst.ok("terminated", unsafe {
        (f.GetBooleanStatus)(c, fmi2Terminated, &mut terminated)
    });
    assert_eq!(
        terminated, fmi2True,
        "after a Discard the slave cannot step on from stepFailed"
    );
    let after = inst.saved();
    assert_eq!(
        after.machine_state,
        attitude_fmu::fmi2::legality::State::StepFailed as u32
    );
    assert_eq!(
        Saved {
            machine_state: before.machine_state,
            ..after
        },
        before
    );
    let y = inst.get_all();
    assert!(y.iter().all(|v| v.is_finite()), "never NaN after a Discard");
    // Restoring the state before the step, with a sane torque, goes on.
    inst.restore(handle);
    inst.set("M_x", 0.0);
    inst.set("M_y", 0.0);
    inst.ok("step after the failure", unsafe { (f.DoStep)(c, H, H, 1) });

    // Parameters are checked as a whole when initialization ends. An FMU state holding
    // them could not be restored (restore checks every field), so Reset is the way back.
    let inst = Instance::new(&fmu, MODEL);
    setup(&inst, None);
    inst.set("J_xx", -4000.0);
    inst.ok("enter", unsafe { (f.EnterInitializationMode)(inst.c) });
    inst.log.take();
    assert_eq!(unsafe { (f.ExitInitializationMode)(inst.c) }, ERROR);
    let m = one_error_sentence("inadmissible parameters", &inst.log.take());
    contains(
        &m,
        &[
            "fmi2ExitInitializationMode",
            "parameters are not admissible",
            "positive definite",
        ],
    );
    inst.ok("reset", unsafe { (f.Reset)(inst.c) });
    setup(&inst, None);
    inst.set("J_xx", 4000.0);
    initialize(&inst);

    // So is the initial state.
    let inst = Instance::new(&fmu, MODEL);
    for q in ["q1", "q2", "q3", "q4"] {
        inst.set(q, 0.0);
    }
    inst.ok("enter", unsafe { (f.EnterInitializationMode)(inst.c) });
    inst.log.take();
    assert_eq!(unsafe { (f.ExitInitializationMode)(inst.c) }, ERROR);
    let m = one_error_sentence("zero quaternion", &inst.log.take());
    contains(&m, &["initial state is not admissible", "quaternion"]);
    inst.ok("reset", unsafe { (f.Reset)(inst.c) });
    refused(&inst, "bad tolerance", false, || unsafe {
        (f.SetupExperiment)(inst.c, 1, 0.0, 0.0, 0, 0.0)
    });
}

#[test]
fn a_tolerance_no_step_can_meet_is_refused_when_set() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu, MODEL);
    let m = refused(&inst, "tolerance 1e-300", false, || unsafe {
        (fmu.SetupExperiment)(inst.c, 1, 1e-300, 0.0, 0, 0.0)
    });
    contains(&m, &["1e-300", "double precision"]);
}

#[test]
fn a_communication_point_may_differ_by_a_few_ulps_only() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu, MODEL);
    let t0 = 1e9;
    inst.ok("setup", unsafe { (fmu.SetupExperiment)(inst.c, 1, 1e-10, t0, 0, 0.0) });
    initialize(&inst);
    let m = refused(&inst, "1e-4 s off at 1e9 s", true, || unsafe {
        (fmu.DoStep)(inst.c, t0 + 1e-4, H, 1)
    });
    contains(
        &m,
        &[
            "expected currentCommunicationPoint = 1000000000.0",
            "but it was 1000000000.0001",
        ],
    );
    // Two ulps are the same point.
    let close = f64::from_bits(t0.to_bits() + 2);
    inst.ok("two ulps off", unsafe { (fmu.DoStep)(inst.c, close, H, 1) });
}

#[test]
fn setup_experiment_arguments_are_checked() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu, MODEL);
    let (f, c) = (&fmu, inst.c);
    for tol in [0.0, -1e-6, f64::NAN] {
        let m = refused(&inst, "bad tolerance", false, || unsafe {
            (f.SetupExperiment)(c, 1, tol, 0.0, 0, 0.0)
        });
        contains(&m, &["the tolerance cannot be used", "positive"]);
    }
    let m = refused(&inst, "stop before start", false, || unsafe {
        (f.SetupExperiment)(c, 0, 0.0, 2.0, 1, 1.0)
    });
    contains(&m, &["expected stopTime >= startTime = 2.0", "but it was 1.0"]);
    refused(&inst, "infinite start", false, || unsafe {
        (f.SetupExperiment)(c, 0, 0.0, f64::INFINITY, 0, 0.0)
    });
    for stop in [f64::INFINITY, f64::NAN] {
        let m = refused(&inst, "stop time not finite", false, || unsafe {
            (f.SetupExperiment)(c, 0, 0.0, 0.0, 1, stop)
        });
        contains(&m, &["expected a finite stopTime", "stopTimeDefined = false"]);
    }
}

#[test]
fn unsupported_functions_log_one_sentence() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, None);
    let (f, c) = (&fmu, inst.c);
    let vr = [0u32];
    let mut v = [0.0];
    let m = refused(&inst, "directional derivative", true, || unsafe {
        (f.GetDirectionalDerivative)(c, vr.as_ptr(), 1, vr.as_ptr(), 1, [1.0].as_ptr(), v.as_mut_ptr())
    });
    contains(
        &m,
        &["expected a state derivative, an output or a state as unknown", "J_xx"],
    );
    refused(&inst, "input derivatives", true, || unsafe {
        (f.SetRealInputDerivatives)(c, vr.as_ptr(), 1, [1].as_ptr(), [1.0].as_ptr())
    });
    refused(&inst, "output derivatives", true, || unsafe {
        (f.GetRealOutputDerivatives)(c, vr.as_ptr(), 1, [1].as_ptr(), v.as_mut_ptr())
    });
    refused(&inst, "cancel step", true, || unsafe { (f.CancelStep)(c) });
    let mut i = 0;
    let mut s = null();
    inst.log.take();
    assert_eq!(unsafe { (f.GetIntegerStatus)(c, fmi2DoStepStatus, &mut i) }, DISCARD);
    assert_eq!(unsafe { (f.GetStringStatus)(c, fmi2PendingStatus, &mut s) }, DISCARD);
    assert_eq!(unsafe { (f.GetBooleanStatus)(c, fmi2DoStepStatus, &mut i) }, DISCARD);
    // A Discard is not an error: the state stays, and each one says why.
    let records = inst.log.take();
    assert_eq!(records.len(), 3, "{records:?}");
    assert!(
        records
            .iter()
            .all(|r| r.category == "logStatusDiscard" && r.status == DISCARD as i32)
    );
    inst.ok("still stepping", unsafe { (f.DoStep)(c, 0.0, H, 1) });
}

#[test]
fn foreign_and_corrupt_fmu_states_are_refused() {
    let fmu = Fmu::load();
    let inst = stepping(&fmu, None);
    let (f, c) = (&fmu, inst.c);
    let bytes = inst.serialized();
    let deserialize = |b: &[u8]| unsafe {
        let mut s: fmi2FMUstate = null_mut();
        (f.DeSerializeFMUstate)(c, b.as_ptr().cast(), b.len(), &mut s)
    };
    let m = refused(&inst, "truncated", true, || deserialize(&bytes[..bytes.len() - 3]));
    contains(&m, &["bytes but the size was"]);
    let mut bad = bytes.clone();
    bad[0] ^= 0xff;
    refused(&inst, "bad magic", true, || deserialize(&bad));
    let mut bad = bytes.clone();
    bad[20] ^= 0x01; // inside the GUID: damage, which the checksum catches
    let m = refused(&inst, "damaged GUID", true, || deserialize(&bad));
    contains(&m, &["checksum", "damaged"]);
    // The same GUID with the checksum written for it: a well-formed state of another
    // model, refused for its GUID.
    let n = bad.len() - 8;
    let sum = attitude_fmu::guid::fnv1a(attitude_fmu::guid::FNV_OFFSET_BASIS, &bad[..n]);
    bad[n..].copy_from_slice(&sum.to_le_bytes());
    let m = refused(&inst, "other GUID", true, || deserialize(&bad));
    contains(&m, &["GUID"]);
    // A pointer that is not an FMU state of ours.
    let mut junk = [0u64; 16];
    refused(&inst, "foreign FMUstate", true, || unsafe {
        (f.SetFMUstate)(c, junk.as_mut_ptr().cast())
    });
}
