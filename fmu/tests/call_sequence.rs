//! The FMPy-like call sequence through the built .so equals, bit for bit, the same
//! run through `attitude::models::create_plant` in process; FMU states restore and
//! continue bit-identically, also serialized into a freshly instantiated instance.

mod common;

use attitude::integrator::Method;
use attitude::model::VariableGroup;
use attitude::{Plant, PlantError};
use common::*;

const MODEL: &str = "RigidSpacecraft";
const T0: f64 = 0.5;
const H: f64 = 0.01;
const TOL: f64 = 1e-9;
const PARAMETERS: [(&str, f64); 6] = [
    ("J_xx", 1200.0),
    ("J_yy", 1500.0),
    ("J_zz", 900.0),
    ("J_xy", 15.0),
    ("J_xz", -7.0),
    ("J_yz", 3.0),
];
const STATES: [(&str, f64); 4] = [("omega_x", 0.3), ("omega_y", -0.1), ("omega_z", 0.7), ("q3", 0.2)];

/// Body torque [N m] over time [s]: smooth and different on each axis.
fn torque(t: f64) -> [(&'static str, f64); 3] {
    [
        ("M_x", 2.0 * (0.7 * t).sin()),
        ("M_y", -1.5 * (1.3 * t).cos()),
        ("M_z", 0.25 * t),
    ]
}

/// Every variable by name from an in-process plant (states and outputs as FMI reads them).
fn plant_values(plant: &mut dyn Plant, names: &[(String, u32)]) -> Vec<f64> {
    let d = plant.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    plant.all_outputs(&mut y);
    let mut dx = vec![0.0; d.states.len()];
    plant.derivatives(&mut dx).expect("derivatives");
    names
        .iter()
        .map(
            |(n, _)| match n.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
                Some(state) => dx[d.find(state).unwrap().1],
                None => match d.find(n).unwrap() {
                    (VariableGroup::State, i) => y[i],
                    (VariableGroup::Output, i) => y[d.states.len() + i],
                    (VariableGroup::Input, i) => plant.inputs()[i],
                    (VariableGroup::Parameter, i) => plant.parameters()[i],
                },
            },
        )
        .collect()
}

fn in_process(steps: usize, names: &[(String, u32)]) -> Result<Vec<Vec<f64>>, PlantError> {
    let mut plant = attitude::models::create_plant(MODEL).expect("model in the catalog")?;
    plant.set_method(Method::Dopri5 { rtol: TOL })?;
    plant.set_time(T0)?;
    for (n, v) in PARAMETERS.iter().chain(&STATES) {
        plant.set_by_name(n, *v)?;
    }
    for (n, v) in torque(T0) {
        plant.set_by_name(n, v)?;
    }
    plant.apply_parameters()?;
    // The run starts: STATES' q3 leaves the quaternion off unit norm, normalised here.
    plant.start_from_state()?;
    let mut rows = vec![plant_values(plant.as_mut(), names)];
    for k in 0..steps {
        let t = T0 + k as f64 * H;
        for (n, v) in torque(t) {
            plant.set_by_name(n, v)?;
        }
        plant.advance_to(t + H)?;
        rows.push(plant_values(plant.as_mut(), names));
    }
    Ok(rows)
}

/// An instance created with loggingOn = true, initialized.
fn initialized_with_logging(fmu: &Fmu) -> Instance<'_> {
    let inst = Instance::new_logging(fmu, MODEL, true);
    inst.ok("fmi2SetupExperiment", unsafe {
        (fmu.SetupExperiment)(inst.c, 1, TOL, T0, 0, 0.0)
    });
    inst.ok("fmi2EnterInitializationMode", unsafe {
        (fmu.EnterInitializationMode)(inst.c)
    });
    inst.ok("fmi2ExitInitializationMode", unsafe {
        (fmu.ExitInitializationMode)(inst.c)
    });
    inst
}

/// Instantiate, SetupExperiment, start values, initialization: as FMPy does it.
fn initialized(fmu: &Fmu, stop: Option<f64>) -> Instance<'_> {
    let inst = Instance::new(fmu, MODEL);
    let s = unsafe { (fmu.SetupExperiment)(inst.c, 1, TOL, T0, stop.is_some() as i32, stop.unwrap_or(0.0)) };
    inst.ok("fmi2SetupExperiment", s);
    for (n, v) in PARAMETERS.iter().chain(&STATES) {
        inst.set(n, *v);
    }
    inst.ok("fmi2EnterInitializationMode", unsafe {
        (fmu.EnterInitializationMode)(inst.c)
    });
    for (n, v) in torque(T0) {
        inst.set(n, v);
    }
    inst.ok("fmi2ExitInitializationMode", unsafe {
        (fmu.ExitInitializationMode)(inst.c)
    });
    inst
}

fn step(inst: &Instance, k: usize) -> Vec<f64> {
    let t = T0 + k as f64 * H;
    for (n, v) in torque(t) {
        inst.set(n, v);
    }
    inst.ok("fmi2DoStep", unsafe { (inst.fmu.DoStep)(inst.c, t, H, 1) });
    inst.get_all()
}

#[test]
fn fmpy_like_sequence_equals_the_in_process_run_bit_for_bit() {
    let fmu = Fmu::load();
    let steps = 400;
    let inst = initialized(&fmu, Some(T0 + steps as f64 * H));
    let reference = in_process(steps, &inst.vrs).unwrap();
    assert_bits_eq("t0", &inst.get_all(), &reference[0]);
    for k in 0..steps {
        assert_bits_eq(&format!("step {k}"), &step(&inst, k), &reference[k + 1]);
    }
    // The run did something: the body rates changed under the torque.
    let w = inst.vr("omega_x") as usize;
    assert!((reference[steps][w] - reference[0][w]).abs() > 1e-3);
    let mut t = 0.0;
    inst.ok("fmi2GetRealStatus", unsafe {
        (fmu.GetRealStatus)(inst.c, fmi2LastSuccessfulTime, &mut t)
    });
    assert_eq!(t, T0 + (steps - 1) as f64 * H + H);
    let mut terminated = 1;
    inst.ok("fmi2GetBooleanStatus", unsafe {
        (fmu.GetBooleanStatus)(inst.c, fmi2Terminated, &mut terminated)
    });
    assert_eq!(terminated, 0);
    assert!(inst.log.take().is_empty(), "successful calls log nothing");
    let mut status = OK;
    assert_eq!(
        unsafe { (fmu.GetStatus)(inst.c, fmi2DoStepStatus, &mut status) },
        DISCARD
    );
    let mut r = 0.0;
    assert_eq!(
        unsafe { (fmu.GetRealStatus)(inst.c, fmi2DoStepStatus, &mut r) },
        DISCARD
    );
    inst.ok("fmi2Terminate", unsafe { (fmu.Terminate)(inst.c) });
    let discards = inst.log.take();
    assert_eq!(discards.len(), 2, "each Discard says why: {discards:?}");
}

#[test]
fn reset_returns_to_the_xml_defaults_and_runs_again_identically() {
    let fmu = Fmu::load();
    let inst = initialized(&fmu, None);
    let first: Vec<Vec<f64>> = (0..20).map(|k| step(&inst, k)).collect();
    inst.ok("fmi2Reset", unsafe { (fmu.Reset)(inst.c) });
    // Just instantiated: DoStep is illegal (and puts the instance in the error state,
    // from which Reset comes back), parameters settable, defaults back.
    assert_eq!(unsafe { (fmu.DoStep)(inst.c, T0, H, 1) }, ERROR);
    inst.log.take();
    inst.ok("fmi2Reset after the error", unsafe { (fmu.Reset)(inst.c) });
    let d = attitude::models::find(MODEL).unwrap().description;
    inst.ok("fmi2EnterInitializationMode", unsafe {
        (fmu.EnterInitializationMode)(inst.c)
    });
    let (j, w) = (inst.vr("J_xx"), inst.vr("omega_x"));
    assert_eq!(inst.get(&[j, w]), [d.parameters[0].start, d.states[0].start]);
    inst.ok("fmi2Reset", unsafe { (fmu.Reset)(inst.c) });
    let s = unsafe { (fmu.SetupExperiment)(inst.c, 1, TOL, T0, 0, 0.0) };
    inst.ok("fmi2SetupExperiment", s);
    for (n, v) in PARAMETERS.iter().chain(&STATES) {
        inst.set(n, *v);
    }
    inst.ok("enter", unsafe { (fmu.EnterInitializationMode)(inst.c) });
    for (n, v) in torque(T0) {
        inst.set(n, v);
    }
    inst.ok("exit", unsafe { (fmu.ExitInitializationMode)(inst.c) });
    for (k, row) in first.iter().enumerate() {
        assert_bits_eq(&format!("after reset, step {k}"), &step(&inst, k), row);
    }
}

#[test]
fn get_and_set_fmu_state_continue_bit_identically() {
    let fmu = Fmu::load();
    let inst = initialized(&fmu, None);
    for k in 0..100 {
        step(&inst, k);
    }
    let at_save = inst.get_all();
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    inst.ok("fmi2GetFMUstate", unsafe { (fmu.GetFMUstate)(inst.c, &mut s) });
    assert!(!s.is_null());
    let continued: Vec<Vec<f64>> = (100..150).map(|k| step(&inst, k)).collect();
    inst.ok("fmi2SetFMUstate", unsafe { (fmu.SetFMUstate)(inst.c, s) });
    assert_bits_eq("restored", &inst.get_all(), &at_save);
    for (i, row) in continued.iter().enumerate() {
        assert_bits_eq(&format!("replayed step {}", 100 + i), &step(&inst, 100 + i), row);
    }
    // Overwriting an existing state in place, then freeing it.
    inst.ok("fmi2GetFMUstate again", unsafe { (fmu.GetFMUstate)(inst.c, &mut s) });
    inst.ok("fmi2FreeFMUstate", unsafe { (fmu.FreeFMUstate)(inst.c, &mut s) });
    assert!(s.is_null());
    inst.ok("fmi2FreeFMUstate of NULL", unsafe {
        (fmu.FreeFMUstate)(inst.c, &mut s)
    });
}

#[test]
fn a_serialized_state_restores_into_a_fresh_instance() {
    let fmu = Fmu::load();
    let inst = initialized(&fmu, None);
    for k in 0..100 {
        step(&inst, k);
    }
    let bytes = inst.serialized();
    let continued: Vec<Vec<f64>> = (100..160).map(|k| step(&inst, k)).collect();

    // Just instantiated, nothing set up: as fmusim restores a state.
    let fresh = Instance::new(&fmu, MODEL);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let status = unsafe { (fmu.DeSerializeFMUstate)(fresh.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
    fresh.ok("fmi2DeSerializeFMUstate", status);
    fresh.ok("fmi2SetFMUstate", unsafe { (fmu.SetFMUstate)(fresh.c, s) });
    fresh.ok("fmi2FreeFMUstate", unsafe { (fmu.FreeFMUstate)(fresh.c, &mut s) });
    for (i, row) in continued.iter().enumerate() {
        assert_bits_eq(
            &format!("fresh instance, step {}", 100 + i),
            &step(&fresh, 100 + i),
            row,
        );
    }
    assert!(fresh.log.take().is_empty());
}

#[test]
fn instances_are_independent() {
    let fmu = Fmu::load();
    let a = initialized(&fmu, None);
    let b = initialized(&fmu, None);
    for k in 0..30 {
        step(&a, k);
    }
    let rows_b: Vec<Vec<f64>> = (0..30).map(|k| step(&b, k)).collect();
    let c = initialized(&fmu, None);
    for (k, row) in rows_b.iter().enumerate() {
        assert_bits_eq(&format!("third instance, step {k}"), &step(&c, k), row);
    }
}

#[test]
fn a_null_logger_is_accepted_and_misuse_still_fails_cleanly() {
    let fmu = Fmu::load();
    let xml = fmu.xml(MODEL);
    let guid = std::ffi::CString::new(guid_of(&xml)).unwrap();
    let callbacks = Capture::null_logger();
    unsafe {
        let bad = (fmu.Instantiate)(
            c"x".as_ptr(),
            fmi2CoSimulation,
            c"{nope}".as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            1,
        );
        assert!(bad.is_null());
        let c = (fmu.Instantiate)(
            c"quiet".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!((fmu.DoStep)(c, 0.0, H, 1), ERROR);
        let vr = [9999u32];
        let mut v = [0.0];
        assert_eq!((fmu.SetReal)(c, vr.as_ptr(), 1, v.as_ptr()), ERROR);
        assert_eq!((fmu.Reset)(c), OK);
        assert_eq!((fmu.SetReal)(c, vr.as_ptr(), 1, v.as_ptr()), ERROR);
        assert_eq!((fmu.Reset)(c), OK);
        assert_eq!((fmu.SetupExperiment)(c, 1, 1e-8, 0.0, 0, 0.0), OK);
        assert_eq!((fmu.EnterInitializationMode)(c), OK);
        assert_eq!((fmu.ExitInitializationMode)(c), OK);
        assert_eq!((fmu.DoStep)(c, 0.0, H, 1), OK);
        assert_eq!((fmu.GetReal)(c, [0u32].as_ptr(), 1, v.as_mut_ptr()), OK);
        assert_eq!(
            (fmu.GetDirectionalDerivative)(
                c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            OK
        );
        assert_eq!(
            (fmu.GetDirectionalDerivative)(
                c,
                std::ptr::null(),
                1,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            ERROR
        );
        (fmu.FreeInstance)(c);
    }
}

#[test]
fn debug_messages_appear_only_when_switched_on_by_set_debug_logging() {
    let fmu = Fmu::load();
    // loggingOn at instantiation (as libcosim passes it) switches on no debug category.
    let inst = initialized_with_logging(&fmu);
    step(&inst, 0);
    assert!(inst.log.take().is_empty());
    inst.ok("fmi2SetDebugLogging", unsafe {
        (fmu.SetDebugLogging)(inst.c, 1, 0, std::ptr::null())
    });
    step(&inst, 1);
    let records = inst.log.take();
    assert_eq!(records.len(), 1, "{records:?}");
    assert_eq!((records[0].status, records[0].category.as_str()), (0, "logSteps"));
    assert_eq!(records[0].instance, "test-RigidSpacecraft");
    let cats = [c"logStatusError".as_ptr()];
    inst.ok("fmi2SetDebugLogging", unsafe {
        (fmu.SetDebugLogging)(inst.c, 1, 1, cats.as_ptr())
    });
    step(&inst, 2);
    assert!(
        inst.log.take().is_empty(),
        "logSteps is not among the enabled categories"
    );
    // Switched off: the status categories stay, debug ones go.
    inst.ok("fmi2SetDebugLogging", unsafe {
        (fmu.SetDebugLogging)(inst.c, 0, 0, std::ptr::null())
    });
    step(&inst, 3);
    assert!(inst.log.take().is_empty());
}

#[test]
fn the_library_survives_load_and_unload_cycles() {
    // FMPy unloads the binary after every simulation; nothing may depend on staying loaded.
    let mut last = None;
    for _ in 0..5 {
        let fmu = Fmu::load();
        let inst = initialized(&fmu, None);
        let rows: Vec<Vec<f64>> = (0..10).map(|k| step(&inst, k)).collect();
        if let Some(previous) = &last {
            assert_eq!(&rows, previous);
        }
        last = Some(rows);
        drop(inst);
        drop(fmu);
    }
}
