//! A fuzz harness with a fixed seed and a bounded number of cases: random call
//! sequences with random, often hostile, arguments (value references out of range,
//! NaN and infinite values, NULL arrays, wrong lengths, steps backwards, corrupt
//! serialized states, unknown log categories) through the exported C functions of
//! both standards, in Co-Simulation and Model Exchange. Nothing may crash; every
//! status must be one the standard defines; a call that is refused (Error) or that
//! could not complete (Discard) must leave the model exactly as it was: its saved
//! FMU state is the same before and after, but for the state-machine bits.

mod common;

use std::ffi::{CString, c_void};
use std::ptr::{null, null_mut};

use attitude_fmu::fmi2::co_simulation::*;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi2::model_exchange::*;
use attitude_fmu::fmi3::co_simulation::*;
use attitude_fmu::fmi3::common::*;
use attitude_fmu::fmi3::model_exchange::*;
use attitude_fmu::fmi3::types::*;
use attitude_fmu::fmi3::values::*;
use attitude_fmu::fmu_state::Saved;
use attitude_fmu::snapshot;
use common::*;

const SEED: u64 = 0x5eed_a771_7bde_0001;
const SEQUENCES: usize = 60;
const CALLS: usize = 150;

/// xorshift64*: small, fast, and the same on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
    fn value(&mut self) -> f64 {
        let palette = [
            0.0,
            1.0,
            -1.0,
            0.5,
            1e-3,
            4000.0,
            std::f64::consts::FRAC_1_SQRT_2,
            1e308,
            -1e308,
            1e308,
            1e-300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.5,
        ];
        if self.chance(50) {
            (self.next() as f64 / u64::MAX as f64 - 0.5) * 2.0
        } else {
            self.pick(&palette)
        }
    }
    fn vrs(&mut self, count: usize) -> Vec<u32> {
        (0..self.below(5))
            .map(|_| {
                if self.chance(85) {
                    self.below(count) as u32
                } else {
                    self.pick(&[count as u32, count as u32 + 7, u32::MAX])
                }
            })
            .collect()
    }
    fn step(&mut self) -> f64 {
        self.pick(&[0.01, 0.01, 0.01, 0.001, 0.5, -0.01, 0.0, 1e-300, f64::NAN, 1e3])
    }
}

/// A model-level fingerprint of a saved state: everything but the state machine, as
/// text (so NaN outputs not yet recomputed compare equal to themselves).
fn model_part(s: &Saved) -> String {
    format!(
        "{:?}",
        Saved {
            machine_state: 0,
            ..s.clone()
        }
    )
}

// ------------------------------------------------------------------ FMI 2.0

unsafe fn saved2(c: fmi2Component, guid: &str) -> Option<Saved> {
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        if fmi2GetFMUstate(c, &mut s) != OK {
            return None;
        }
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), OK);
        let mut b = vec![0u8; n];
        assert_eq!(fmi2SerializeFMUstate(c, s, b.as_mut_ptr().cast(), n), OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        Some(snapshot::deserialize(guid, &b).unwrap())
    }
}

/// One random FMI 2.0 call; returns its status and name.
unsafe fn call2(
    rng: &mut Rng,
    c: fmi2Component,
    kept: &mut fmi2FMUstate,
    count: usize,
    nx: usize,
    guid: &str,
) -> (fmi2Status, &'static str) {
    let vrs = rng.vrs(count);
    let n = vrs.len();
    let vr_ptr = if rng.chance(5) { null() } else { vrs.as_ptr() };
    let values: Vec<f64> = (0..n).map(|_| rng.value()).collect();
    let ints: Vec<i32> = (0..n).map(|_| rng.pick(&[0, 1, 3, -1, i32::MAX])).collect();
    let mut out = vec![0.0; n.max(nx) + 1];
    let mut iout = vec![0i32; n + 1];
    let mut x: Vec<f64> = (0..nx)
        .map(|_| if rng.chance(90) { 0.5 } else { rng.value() })
        .collect();
    let wrong = if rng.chance(10) { nx + 1 } else { nx };
    unsafe {
        match rng.below(22) {
            0 => (
                fmi2SetupExperiment(
                    c,
                    rng.below(2) as i32,
                    rng.pick(&[1e-10, 1e-6, 0.0, -1.0, 1e-300, f64::NAN]),
                    rng.pick(&[0.0, 0.0, 1.0, f64::NAN, 1e9]),
                    rng.below(2) as i32,
                    rng.pick(&[10.0, 0.5, -1.0, f64::INFINITY]),
                ),
                "SetupExperiment",
            ),
            1 => (fmi2EnterInitializationMode(c), "EnterInitializationMode"),
            2 => (fmi2ExitInitializationMode(c), "ExitInitializationMode"),
            3 => (fmi2Terminate(c), "Terminate"),
            4 if rng.chance(60) => (fmi2Reset(c), "Reset"),
            5 => (fmi2GetReal(c, vr_ptr, n, out.as_mut_ptr()), "GetReal"),
            6 | 7 => (fmi2SetReal(c, vr_ptr, n, values.as_ptr()), "SetReal"),
            8 => (fmi2SetInteger(c, vr_ptr, n, ints.as_ptr()), "SetInteger"),
            9 => (fmi2GetBoolean(c, vr_ptr, n, iout.as_mut_ptr()), "GetBoolean"),
            10 | 11 => {
                let t = if rng.chance(80) { attitude_time2(c) } else { rng.value() };
                (fmi2DoStep(c, t, rng.step(), 1), "DoStep")
            }
            12 => (
                fmi2SetTime(
                    c,
                    if rng.chance(70) {
                        attitude_time2(c) + 0.01
                    } else {
                        rng.value()
                    },
                ),
                "SetTime",
            ),
            13 => (fmi2SetContinuousStates(c, x.as_ptr(), wrong), "SetContinuousStates"),
            14 => (fmi2GetDerivatives(c, x.as_mut_ptr(), wrong), "GetDerivatives"),
            15 => (fmi2EnterContinuousTimeMode(c), "EnterContinuousTimeMode"),
            16 => {
                let (mut a, mut b) = (0, 0);
                (
                    fmi2CompletedIntegratorStep(c, 1, &mut a, if rng.chance(5) { null_mut() } else { &mut b }),
                    "CompletedIntegratorStep",
                )
            }
            17 => {
                let knowns = rng.vrs(count);
                let seed: Vec<f64> = knowns.iter().map(|_| rng.value()).collect();
                (
                    fmi2GetDirectionalDerivative(
                        c,
                        vrs.as_ptr(),
                        n,
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    ),
                    "GetDirectionalDerivative",
                )
            }
            18 => {
                let cats = [c"logEvents".as_ptr(), c"logNonsense".as_ptr(), null()];
                let k = rng.below(3);
                (
                    fmi2SetDebugLogging(c, rng.below(2) as i32, k, cats.as_ptr()),
                    "SetDebugLogging",
                )
            }
            19 => {
                if !kept.is_null() {
                    attitude_fmu::fmu_state::FmuState::free(*kept);
                    *kept = null_mut();
                }
                (fmi2GetFMUstate(c, kept), "GetFMUstate")
            }
            20 => (fmi2SetFMUstate(c, *kept), "SetFMUstate"),
            _ => {
                // A serialized state of this instance with random bytes flipped.
                let Some(s) = saved2(c, guid) else { return (OK, "skip") };
                let mut bytes = snapshot::serialize(guid, &s).unwrap();
                for _ in 0..rng.below(3) {
                    let k = rng.below(bytes.len());
                    bytes[k] ^= 1 << rng.below(8);
                }
                let mut other: fmi2FMUstate = null_mut();
                let status = fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), &mut other);
                if !other.is_null() {
                    attitude_fmu::fmu_state::FmuState::free(other);
                }
                (status, "DeSerializeFMUstate")
            }
        }
    }
}

fn attitude_time2(c: fmi2Component) -> f64 {
    unsafe { &*c.cast::<attitude_fmu::fmi2::shell::Component>() }
        .instance
        .time()
}

#[test]
fn fmi2_random_call_sequences_never_crash_and_refusals_change_nothing() {
    let mut rng = Rng(SEED);
    let mut counts = [0usize; 6];
    for sequence in 0..SEQUENCES {
        let e = attitude_fmu::catalog::get(rng.below(attitude_fmu::catalog::count())).unwrap();
        let guid = attitude_fmu::guid::guid(e.description);
        let token = CString::new(guid.clone()).unwrap();
        let log = Capture::new();
        let kind = rng.pick(&[fmi2CoSimulation, fmi2ModelExchange]);
        let c = unsafe {
            fmi2Instantiate(
                c"fuzz".as_ptr(),
                kind,
                token.as_ptr(),
                null(),
                &*log.callbacks,
                0,
                rng.below(2) as i32,
            )
        };
        assert!(!c.is_null());
        let vars = attitude_fmu::fmi2::common::layout(e.description);
        let mut kept: fmi2FMUstate = null_mut();
        // Running again after a refusal, most of the time, so the calls reach the
        // running states and not only the error state.
        let run = || unsafe {
            assert_eq!(fmi2Reset(c), OK);
            assert_eq!(fmi2SetupExperiment(c, 1, 1e-8, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            if kind == fmi2ModelExchange {
                assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
            }
        };
        if rng.chance(80) {
            run();
        }
        for k in 0..CALLS {
            let before = unsafe { saved2(c, &guid) };
            let (status, name) =
                unsafe { call2(&mut rng, c, &mut kept, vars.count(), e.description.states.len(), &guid) };
            let code = status as i32;
            assert!(
                (0..=4).contains(&code),
                "sequence {sequence} call {k} {name}: status {code} is not one of FMI 2.0's"
            );
            counts[code as usize] += 1;
            if matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Discard)
                && let (Some(b), Some(a)) = (&before, unsafe { saved2(c, &guid) })
            {
                assert_eq!(
                    model_part(&a),
                    model_part(b),
                    "sequence {sequence} call {k}: a refused {name} changed the model"
                );
            }
            for r in log.take() {
                one_sentence(name, &r.message);
            }
            if status == fmi2Status::fmi2Error && rng.chance(70) {
                run();
                log.take();
            }
        }
        unsafe {
            if !kept.is_null() {
                attitude_fmu::fmu_state::FmuState::free(kept);
            }
            fmi2FreeInstance(c);
        }
    }
    println!("FMI 2.0 statuses OK/Warning/Discard/Error/Fatal: {counts:?}");
    // The sequences reach successes, discards and refusals alike.
    assert!(counts[0] > 1000 && counts[2] > 0 && counts[3] > 500, "{counts:?}");
}

// ------------------------------------------------------------------ FMI 3.0

unsafe extern "C" fn log3(env: *mut c_void, status: fmi3Status, _c: fmi3String, message: fmi3String) {
    assert_eq!(env as usize, 0xf022, "the instance environment comes back unchanged");
    let m = unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy();
    assert!((0..=4).contains(&(status as i32)));
    one_sentence("fmi3 message", &m);
}

unsafe fn saved3(c: fmi3Instance, guid: &str) -> Option<Saved> {
    unsafe {
        let mut s: fmi3FMUState = null_mut();
        if fmi3GetFMUState(c, &mut s) != fmi3Status::fmi3OK {
            return None;
        }
        let mut n = 0;
        assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut n), fmi3Status::fmi3OK);
        let mut b = vec![0u8; n];
        assert_eq!(fmi3SerializeFMUState(c, s, b.as_mut_ptr(), n), fmi3Status::fmi3OK);
        assert_eq!(fmi3FreeFMUState(c, &mut s), fmi3Status::fmi3OK);
        Some(snapshot::deserialize(guid, &b).unwrap())
    }
}

fn time3(c: fmi3Instance) -> f64 {
    unsafe { &*c.cast::<attitude_fmu::fmi3::shell::Component>() }
        .instance
        .time()
}

unsafe fn call3(
    rng: &mut Rng,
    c: fmi3Instance,
    kept: &mut fmi3FMUState,
    count: usize,
    nx: usize,
) -> (fmi3Status, &'static str) {
    let vrs = rng.vrs(count);
    let n = vrs.len();
    let vr_ptr = if rng.chance(5) { null() } else { vrs.as_ptr() };
    let n_values = if rng.chance(10) { n + 1 } else { n };
    let values: Vec<f64> = (0..n_values).map(|_| rng.value()).collect();
    let ints: Vec<i32> = (0..n_values).map(|_| rng.pick(&[0, 1, 3, -1])).collect();
    let bytes: Vec<u8> = (0..n_values).map(|_| rng.pick(&[0u8, 1, 2, 255])).collect();
    let mut out = vec![0.0; n_values.max(nx) + 2];
    let mut bout = vec![0u8; n_values + 1];
    let x: Vec<f64> = (0..nx)
        .map(|_| if rng.chance(90) { 0.5 } else { rng.value() })
        .collect();
    let wrong = if rng.chance(10) { nx + 1 } else { nx };
    let (mut f1, mut f2, mut f3, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe {
        match rng.below(20) {
            0 => (
                fmi3EnterInitializationMode(
                    c,
                    rng.below(2) as u8,
                    rng.pick(&[1e-10, 0.0, 1e-300, f64::NAN]),
                    rng.pick(&[0.0, 0.0, f64::NAN, 1e9]),
                    rng.below(2) as u8,
                    rng.pick(&[10.0, -1.0]),
                ),
                "EnterInitializationMode",
            ),
            1 => (fmi3ExitInitializationMode(c), "ExitInitializationMode"),
            2 => (fmi3Terminate(c), "Terminate"),
            3 if rng.chance(60) => (fmi3Reset(c), "Reset"),
            4 => (fmi3GetFloat64(c, vr_ptr, n, out.as_mut_ptr(), n_values), "GetFloat64"),
            5 | 6 => (fmi3SetFloat64(c, vr_ptr, n, values.as_ptr(), n_values), "SetFloat64"),
            7 => (fmi3SetInt32(c, vr_ptr, n, ints.as_ptr(), n_values), "SetInt32"),
            8 => (fmi3SetBoolean(c, vr_ptr, n, bytes.as_ptr(), n_values), "SetBoolean"),
            9 => (fmi3GetBoolean(c, vr_ptr, n, bout.as_mut_ptr(), n_values), "GetBoolean"),
            10 | 11 => {
                let t = if rng.chance(80) { time3(c) } else { rng.value() };
                (
                    fmi3DoStep(
                        c,
                        t,
                        rng.step(),
                        1,
                        &mut f1,
                        &mut f2,
                        &mut f3,
                        if rng.chance(5) { null_mut() } else { &mut last },
                    ),
                    "DoStep",
                )
            }
            12 => (
                fmi3SetTime(c, if rng.chance(70) { time3(c) + 0.01 } else { rng.value() }),
                "SetTime",
            ),
            13 => (fmi3SetContinuousStates(c, x.as_ptr(), wrong), "SetContinuousStates"),
            14 => (
                fmi3GetContinuousStateDerivatives(c, out.as_mut_ptr(), wrong),
                "GetContinuousStateDerivatives",
            ),
            15 => (fmi3EnterContinuousTimeMode(c), "EnterContinuousTimeMode"),
            16 => (
                fmi3CompletedIntegratorStep(c, 1, &mut f1, &mut f2),
                "CompletedIntegratorStep",
            ),
            17 => {
                let knowns = rng.vrs(count);
                let seed: Vec<f64> = (0..if rng.chance(50) { knowns.len() } else { n })
                    .map(|_| rng.value())
                    .collect();
                let adjoint = rng.chance(50);
                let f = if adjoint {
                    fmi3GetAdjointDerivative
                } else {
                    fmi3GetDirectionalDerivative
                };
                let n_out = if adjoint { knowns.len() } else { n };
                (
                    f(
                        c,
                        vrs.as_ptr(),
                        n,
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        seed.len(),
                        out.as_mut_ptr(),
                        n_out,
                    ),
                    "partial derivative",
                )
            }
            18 => {
                if !kept.is_null() {
                    attitude_fmu::fmu_state::FmuState::free(*kept);
                    *kept = null_mut();
                }
                (fmi3GetFMUState(c, kept), "GetFMUState")
            }
            _ => (fmi3SetFMUState(c, *kept), "SetFMUState"),
        }
    }
}

#[test]
fn fmi3_random_call_sequences_never_crash_and_refusals_change_nothing() {
    let mut rng = Rng(SEED ^ 3);
    let mut counts = [0usize; 5];
    for sequence in 0..SEQUENCES {
        let e = attitude_fmu::catalog::get(rng.below(attitude_fmu::catalog::count())).unwrap();
        let guid = attitude_fmu::guid::guid(e.description);
        let token = CString::new(guid.clone()).unwrap();
        let env = 0xf022 as *mut c_void;
        let c = unsafe {
            if rng.chance(50) {
                fmi3InstantiateCoSimulation(
                    c"fuzz".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    1,
                    0,
                    0,
                    null(),
                    0,
                    env,
                    Some(log3),
                    None,
                )
            } else {
                fmi3InstantiateModelExchange(c"fuzz".as_ptr(), token.as_ptr(), null(), 0, 1, env, Some(log3))
            }
        };
        assert!(!c.is_null());
        let vars = attitude_fmu::fmi3::common::layout(e.description);
        let mut kept: fmi3FMUState = null_mut();
        let run = || unsafe {
            assert_eq!(fmi3Reset(c), fmi3Status::fmi3OK);
            assert_eq!(fmi3EnterInitializationMode(c, 1, 1e-8, 0.0, 0, 0.0), fmi3Status::fmi3OK);
            assert_eq!(fmi3ExitInitializationMode(c), fmi3Status::fmi3OK);
            // Model Exchange goes on to Continuous-Time Mode; Co-Simulation refuses it.
            fmi3EnterContinuousTimeMode(c);
        };
        if rng.chance(80) {
            run();
        }
        for k in 0..CALLS {
            let before = unsafe { saved3(c, &guid) };
            let (status, name) = unsafe { call3(&mut rng, c, &mut kept, vars.count(), e.description.states.len()) };
            let code = status as i32;
            assert!(
                (0..=4).contains(&code),
                "sequence {sequence} call {k} {name}: status {code} is not one of FMI 3.0's"
            );
            counts[code as usize] += 1;
            if matches!(status, fmi3Status::fmi3Error | fmi3Status::fmi3Discard)
                && let (Some(b), Some(a)) = (&before, unsafe { saved3(c, &guid) })
            {
                assert_eq!(
                    model_part(&a),
                    model_part(b),
                    "sequence {sequence} call {k}: a refused {name} changed the model"
                );
            }
            if status == fmi3Status::fmi3Error && rng.chance(70) {
                run();
            }
        }
        unsafe {
            if !kept.is_null() {
                attitude_fmu::fmu_state::FmuState::free(kept);
            }
            fmi3FreeInstance(c);
        }
    }
    println!("FMI 3.0 statuses OK/Warning/Discard/Error/Fatal: {counts:?}");
    assert!(counts[0] > 1000 && counts[2] > 0 && counts[3] > 500, "{counts:?}");
}
