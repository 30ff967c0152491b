//! For every model and controller, through the exported C functions of both
//! standards: an FMU state serialized mid-run restores into a freshly instantiated
//! instance and continues bit for bit, in Co-Simulation and in Model Exchange; a
//! serialized state with any corrupt field is refused with one sentence when it is
//! read, never accepted to fail later, and so is every one of its single-bit flips
//! (all of them, every model, both standards and interfaces: the checksum's work);
//! directional and adjoint derivatives are the
//! exact Jacobian, checked against central differences of the FMU's own
//! evaluations (fourth order) to 1e-6 relative.

mod common;

use std::ffi::{CString, c_void};
use std::ptr::{null, null_mut};

use attitude::models::CatalogEntry;
use attitude_fmu::fmi2::co_simulation::*;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi2::model_exchange::*;
use attitude_fmu::fmi3::co_simulation::*;
use attitude_fmu::fmi3::common::*;
use attitude_fmu::fmi3::model_exchange::*;
use attitude_fmu::fmi3::types::*;
use attitude_fmu::fmi3::values::*;
use attitude_fmu::fmu_state::Saved;

/// A named way of damaging a saved state.
type Corruption = Box<dyn Fn(&mut Saved)>;
use attitude_fmu::interface::Interface;
use attitude_fmu::snapshot;
use attitude_fmu::variables::{Layout, Slot};
use common::*;

const H: f64 = 0.01;
const OK3: fmi3Status = fmi3Status::fmi3OK;

fn token(e: &CatalogEntry) -> CString {
    CString::new(attitude_fmu::guid::guid(e.description)).unwrap()
}

/// Inputs away from their defaults, so every Jacobian column is exercised.
fn inputs(e: &CatalogEntry) -> Vec<f64> {
    e.description
        .inputs
        .iter()
        .enumerate()
        .map(|(i, v)| v.start + 0.2 * v.start.abs().max(v.nominal) * (1.0 + i as f64).cos())
        .collect()
}

fn input_vrs(l: &Layout) -> Vec<u32> {
    (0..l.description.inputs.len()).map(|i| l.vr(Slot::Input(i))).collect()
}

/// Everything readable as Real: states, outputs, derivatives.
fn real_vrs(l: &Layout) -> Vec<u32> {
    l.all()
        .filter(|(_, s)| l.ty(*s) == attitude::model::VariableType::Real && !matches!(s, Slot::Time))
        .map(|(vr, _)| vr)
        .collect()
}

// ------------------------------------------------------------------ one driver per standard and interface

/// The calls a test needs, whatever the standard.
trait Driver {
    fn layout(&self) -> Layout;
    fn get(&self, vrs: &[u32]) -> Vec<f64>;
    fn set(&self, vrs: &[u32], values: &[f64]);
    /// Co-Simulation: one communication step from `t`.
    fn step(&self, t: f64);
    /// Model Exchange: the derivatives at (t, x), set first.
    fn derivatives_at(&self, t: f64, x: &[f64]) -> Vec<f64>;
    fn completed(&self);
    fn serialize(&self) -> Vec<u8>;
    fn deserialize_into(&self, bytes: &[u8]) -> Result<(), String>;
    /// Deserializes with `incoming` in the state variable on entry; the new state.
    fn deserialize_over(&self, bytes: &[u8], incoming: *mut c_void) -> Result<*mut c_void, String>;
    /// Restores a state and frees it.
    fn restore_and_free(&self, state: *mut c_void);
    fn partial(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64], adjoint: bool) -> Vec<f64>;
}

struct Fmi2 {
    c: fmi2Component,
    log: Capture,
    layout: Layout,
}

impl Fmi2 {
    fn new(e: &'static CatalogEntry, interface: Interface, initialize: bool) -> Fmi2 {
        let log = Capture::new();
        let kind = if interface == Interface::CoSimulation {
            fmi2CoSimulation
        } else {
            fmi2ModelExchange
        };
        let c = unsafe {
            fmi2Instantiate(
                c"state".as_ptr(),
                kind,
                token(e).as_ptr(),
                null(),
                &*log.callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        let d = Fmi2 {
            c,
            log,
            layout: attitude_fmu::fmi2::common::layout(e.description),
        };
        if initialize {
            d.ok(unsafe { fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0) });
            d.ok(unsafe { fmi2EnterInitializationMode(c) });
            d.set(&input_vrs(&d.layout), &inputs(e));
            d.ok(unsafe { fmi2ExitInitializationMode(c) });
            if interface == Interface::ModelExchange {
                d.ok(unsafe { fmi2EnterContinuousTimeMode(c) });
            }
        }
        d
    }

    fn ok(&self, s: fmi2Status) {
        assert_eq!(s, OK, "{:?}", self.log.take());
    }
}

impl Drop for Fmi2 {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

impl Driver for Fmi2 {
    fn layout(&self) -> Layout {
        self.layout
    }
    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![0.0; vrs.len()];
        self.ok(unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) });
        v
    }
    fn set(&self, vrs: &[u32], values: &[f64]) {
        self.ok(unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) });
    }
    fn step(&self, t: f64) {
        self.ok(unsafe { fmi2DoStep(self.c, t, H, 1) });
    }
    fn derivatives_at(&self, t: f64, x: &[f64]) -> Vec<f64> {
        self.ok(unsafe { fmi2SetTime(self.c, t) });
        self.ok(unsafe { fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()) });
        let mut dx = vec![0.0; x.len()];
        self.ok(unsafe { fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()) });
        dx
    }
    fn completed(&self) {
        let (mut a, mut b) = (0, 0);
        self.ok(unsafe { fmi2CompletedIntegratorStep(self.c, 1, &mut a, &mut b) });
    }
    fn serialize(&self) -> Vec<u8> {
        unsafe {
            let mut s: fmi2FMUstate = null_mut();
            self.ok(fmi2GetFMUstate(self.c, &mut s));
            let mut n = 0;
            self.ok(fmi2SerializedFMUstateSize(self.c, s, &mut n));
            let mut b = vec![0u8; n];
            self.ok(fmi2SerializeFMUstate(self.c, s, b.as_mut_ptr().cast(), n));
            self.ok(fmi2FreeFMUstate(self.c, &mut s));
            b
        }
    }
    fn deserialize_into(&self, bytes: &[u8]) -> Result<(), String> {
        unsafe {
            let mut s: fmi2FMUstate = null_mut();
            if fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) != OK {
                return Err(one_error_sentence("deserialize", &self.log.take()));
            }
            self.ok(fmi2SetFMUstate(self.c, s));
            self.ok(fmi2FreeFMUstate(self.c, &mut s));
            Ok(())
        }
    }
    fn deserialize_over(&self, bytes: &[u8], incoming: *mut c_void) -> Result<*mut c_void, String> {
        let mut s: fmi2FMUstate = incoming;
        if unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) } != OK {
            return Err(one_error_sentence("deserialize", &self.log.take()));
        }
        Ok(s)
    }
    fn restore_and_free(&self, mut state: *mut c_void) {
        self.ok(unsafe { fmi2SetFMUstate(self.c, state) });
        self.ok(unsafe { fmi2FreeFMUstate(self.c, &mut state) });
    }
    fn partial(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64], adjoint: bool) -> Vec<f64> {
        assert!(!adjoint, "FMI 2.0 has no adjoint derivatives");
        let mut out = vec![0.0; unknowns.len()];
        self.ok(unsafe {
            fmi2GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        });
        out
    }
}

struct Fmi3 {
    c: fmi3Instance,
    layout: Layout,
    /// What the instance logged that was not OK, in order (its environment pointer).
    log: Box<std::sync::Mutex<Vec<String>>>,
}

unsafe extern "C" fn log3(env: *mut c_void, status: fmi3Status, _category: fmi3String, message: fmi3String) {
    if status != OK3 {
        let message = unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy();
        let log = unsafe { &*env.cast::<std::sync::Mutex<Vec<String>>>() };
        log.lock().unwrap().push(format!("fmi3 {status:?}: {message}"));
    }
}

impl Fmi3 {
    fn new(e: &'static CatalogEntry, interface: Interface, initialize: bool) -> Fmi3 {
        let t = token(e);
        let log = Box::new(std::sync::Mutex::new(Vec::new()));
        let env = (&*log as *const std::sync::Mutex<Vec<String>>)
            .cast_mut()
            .cast::<c_void>();
        let c = unsafe {
            match interface {
                Interface::CoSimulation => fmi3InstantiateCoSimulation(
                    c"state".as_ptr(),
                    t.as_ptr(),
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
                ),
                Interface::ModelExchange => {
                    fmi3InstantiateModelExchange(c"state".as_ptr(), t.as_ptr(), null(), 0, 1, env, Some(log3))
                }
            }
        };
        assert!(!c.is_null());
        let d = Fmi3 {
            c,
            layout: attitude_fmu::fmi3::common::layout(e.description),
            log,
        };
        if initialize {
            assert_eq!(unsafe { fmi3EnterInitializationMode(c, 1, 1e-10, 0.0, 0, 0.0) }, OK3);
            d.set(&input_vrs(&d.layout), &inputs(e));
            assert_eq!(unsafe { fmi3ExitInitializationMode(c) }, OK3);
            if interface == Interface::ModelExchange {
                assert_eq!(unsafe { fmi3EnterContinuousTimeMode(c) }, OK3);
            }
        }
        d
    }
}

impl Drop for Fmi3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

impl Driver for Fmi3 {
    fn layout(&self) -> Layout {
        self.layout
    }
    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) },
            OK3
        );
        v
    }
    fn set(&self, vrs: &[u32], values: &[f64]) {
        assert_eq!(
            unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) },
            OK3
        );
    }
    fn step(&self, t: f64) {
        let (mut a, mut b, mut c) = (0, 0, 0);
        let mut last = 0.0;
        assert_eq!(
            unsafe { fmi3DoStep(self.c, t, H, 1, &mut a, &mut b, &mut c, &mut last) },
            OK3
        );
        assert_eq!(last, t + H);
    }
    fn derivatives_at(&self, t: f64, x: &[f64]) -> Vec<f64> {
        assert_eq!(unsafe { fmi3SetTime(self.c, t) }, OK3);
        assert_eq!(unsafe { fmi3SetContinuousStates(self.c, x.as_ptr(), x.len()) }, OK3);
        let mut dx = vec![0.0; x.len()];
        assert_eq!(
            unsafe { fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), dx.len()) },
            OK3
        );
        dx
    }
    fn completed(&self) {
        let (mut a, mut b) = (0, 0);
        assert_eq!(unsafe { fmi3CompletedIntegratorStep(self.c, 1, &mut a, &mut b) }, OK3);
    }
    fn serialize(&self) -> Vec<u8> {
        unsafe {
            let mut s: fmi3FMUState = null_mut();
            assert_eq!(fmi3GetFMUState(self.c, &mut s), OK3);
            let mut n = 0;
            assert_eq!(fmi3SerializedFMUStateSize(self.c, s, &mut n), OK3);
            let mut b = vec![0u8; n];
            assert_eq!(fmi3SerializeFMUState(self.c, s, b.as_mut_ptr(), n), OK3);
            assert_eq!(fmi3FreeFMUState(self.c, &mut s), OK3);
            b
        }
    }
    fn deserialize_into(&self, bytes: &[u8]) -> Result<(), String> {
        unsafe {
            let mut s: fmi3FMUState = null_mut();
            if fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut s) != OK3 {
                let logged = std::mem::take(&mut *self.log.lock().unwrap());
                assert_eq!(logged.len(), 1, "one sentence: {logged:?}");
                return Err(logged[0].clone());
            }
            assert_eq!(fmi3SetFMUState(self.c, s), OK3);
            assert_eq!(fmi3FreeFMUState(self.c, &mut s), OK3);
            Ok(())
        }
    }
    fn deserialize_over(&self, bytes: &[u8], incoming: *mut c_void) -> Result<*mut c_void, String> {
        let mut s: fmi3FMUState = incoming;
        if unsafe { fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut s) } != OK3 {
            return Err(std::mem::take(&mut *self.log.lock().unwrap()).join(" "));
        }
        Ok(s)
    }
    fn restore_and_free(&self, mut state: *mut c_void) {
        assert_eq!(unsafe { fmi3SetFMUState(self.c, state) }, OK3);
        assert_eq!(unsafe { fmi3FreeFMUState(self.c, &mut state) }, OK3);
    }
    fn partial(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64], adjoint: bool) -> Vec<f64> {
        let mut out = vec![0.0; if adjoint { knowns.len() } else { unknowns.len() }];
        let f = if adjoint {
            fmi3GetAdjointDerivative
        } else {
            fmi3GetDirectionalDerivative
        };
        let s = unsafe {
            f(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, OK3);
        out
    }
}

fn make(e: &'static CatalogEntry, standard: u32, interface: Interface, initialize: bool) -> Box<dyn Driver> {
    if standard == 2 {
        Box::new(Fmi2::new(e, interface, initialize))
    } else {
        Box::new(Fmi3::new(e, interface, initialize))
    }
}

fn states(d: &dyn Driver) -> Vec<u32> {
    let l = d.layout();
    (0..l.description.states.len()).map(|i| l.vr(Slot::State(i))).collect()
}

/// One explicit midpoint step of the importer's own solver (Model Exchange).
fn me_step(d: &dyn Driver, t: f64) {
    let xs = states(d);
    let x = d.get(&xs);
    let k1 = d.derivatives_at(t, &x);
    let mid: Vec<f64> = x.iter().zip(&k1).map(|(x, k)| x + 0.5 * H * k).collect();
    let k2 = d.derivatives_at(t + 0.5 * H, &mid);
    let next: Vec<f64> = x.iter().zip(&k2).map(|(x, k)| x + H * k).collect();
    d.derivatives_at(t + H, &next);
    d.completed();
}

fn advance(d: &dyn Driver, interface: Interface, k: usize) {
    let t = k as f64 * H;
    if interface == Interface::CoSimulation {
        d.step(t)
    } else {
        me_step(d, t)
    }
}

#[test]
fn a_serialized_state_restores_into_a_fresh_instance_and_continues_bit_for_bit() {
    for e in attitude_fmu::catalog::entries() {
        for standard in [2, 3] {
            for interface in [Interface::CoSimulation, Interface::ModelExchange] {
                let what = format!("{} FMI {standard} {interface:?}", e.description.name);
                let a = make(e, standard, interface, true);
                let vrs = real_vrs(&a.layout());
                for k in 0..50 {
                    advance(a.as_ref(), interface, k);
                    a.get(&vrs);
                }
                let bytes = a.serialize();
                let continued: Vec<Vec<f64>> = (50..100)
                    .map(|k| {
                        advance(a.as_ref(), interface, k);
                        a.get(&vrs)
                    })
                    .collect();
                // Just instantiated, nothing set up, as fmusim restores a state.
                let b = make(e, standard, interface, false);
                b.deserialize_into(&bytes).unwrap_or_else(|m| panic!("{what}: {m}"));
                for (i, row) in continued.iter().enumerate() {
                    advance(b.as_ref(), interface, 50 + i);
                    assert_bits_eq(&format!("{what}, step {}", 50 + i), &b.get(&vrs), row);
                }
            }
        }
    }
}

#[test]
fn every_corrupt_field_of_a_serialized_state_is_refused_when_read() {
    for e in attitude_fmu::catalog::entries() {
        let guid = attitude_fmu::guid::guid(e.description);
        for standard in [2, 3] {
            let a = make(e, standard, Interface::CoSimulation, true);
            for k in 0..5 {
                advance(a.as_ref(), Interface::CoSimulation, k);
            }
            let vrs = real_vrs(&a.layout());
            a.get(&vrs);
            let good = snapshot::deserialize(&guid, &a.serialize()).unwrap();
            let has_quaternion = e.description.states.iter().any(|v| v.name == "q4");
            let mut cases: Vec<(&str, Corruption)> = vec![
                ("step-size memory", Box::new(|s| s.plant.dopri5.next_step = f64::NAN)),
                (
                    "controller memory",
                    Box::new(|s| s.plant.dopri5.ln_previous_error = f64::INFINITY),
                ),
                ("saved time", Box::new(|s| s.plant.time = f64::NAN)),
                (
                    "stop time before the current time",
                    Box::new(|s| s.stop_time = Some(s.plant.time - 1.0)),
                ),
                (
                    "start time after the current time",
                    Box::new(|s| s.start_time = s.plant.time + 1.0),
                ),
                ("foreign model", Box::new(|s| s.plant.model = "SomethingElse".into())),
                ("other standard", Box::new(|s| s.standard = 5 - s.standard)),
                ("other interface", Box::new(|s| s.interface = Interface::ModelExchange)),
                ("state bits", Box::new(|s| s.machine_state = 0x3)),
                (
                    "parameter",
                    Box::new(|s| {
                        if let Some(p) = s.plant.parameters.first_mut() {
                            *p = f64::NAN
                        } else {
                            s.plant.time = f64::NAN
                        }
                    }),
                ),
            ];
            if !good.outputs.is_empty() {
                cases.push(("saved output", Box::new(|s| s.outputs[0] = f64::NAN)));
                cases.push((
                    "angle reference",
                    Box::new(|s| s.plant.angle_reference.as_mut().unwrap()[0] = f64::INFINITY),
                ));
            }
            if has_quaternion {
                cases.push((
                    "zero quaternion",
                    Box::new(|s| s.plant.state.iter_mut().for_each(|x| *x = 0.0)),
                ));
            }
            for (what, corrupt) in cases {
                let mut s = good.clone();
                corrupt(&mut s);
                let bytes = snapshot::serialize(&guid, &s).unwrap();
                let fresh = make(e, standard, Interface::CoSimulation, false);
                assert!(
                    fresh.deserialize_into(&bytes).is_err(),
                    "{} FMI {standard}: a state with a corrupt {what} was accepted",
                    e.description.name
                );
            }
            // A state of another model, and of another format version.
            let other = snapshot::serialize("{00000000-0000-8000-8000-000000000000}", &good).unwrap();
            assert!(
                make(e, standard, Interface::CoSimulation, false)
                    .deserialize_into(&other)
                    .is_err()
            );
            let mut bytes = snapshot::serialize(&guid, &good).unwrap();
            bytes[8] = bytes[8].wrapping_add(1);
            assert!(
                make(e, standard, Interface::CoSimulation, false)
                    .deserialize_into(&bytes)
                    .is_err()
            );
        }
    }
}

/// The state argument of DeSerialize is output only in both standards: whatever it
/// holds on entry (junk, as in an uninitialised variable, or a live state) is neither
/// read nor overwritten; a new state comes back, and the live one keeps what it held.
#[test]
fn deserialize_returns_a_new_state_whatever_the_state_variable_held() {
    for e in attitude_fmu::catalog::entries() {
        for standard in [2, 3] {
            let what = format!("{} FMI {standard}", e.description.name);
            let a = make(e, standard, Interface::CoSimulation, true);
            let early = a.serialize();
            for k in 0..5 {
                advance(a.as_ref(), Interface::CoSimulation, k);
            }
            let late = a.serialize();
            let mut junk = [0x5a5a_5a5a_5a5a_5a5au64; 16];
            let from_junk = a
                .deserialize_over(&late, junk.as_mut_ptr().cast())
                .unwrap_or_else(|m| panic!("{what}, junk on entry: {m}"));
            assert_ne!(from_junk, junk.as_mut_ptr().cast(), "{what}: junk came back");
            a.restore_and_free(from_junk);
            let live = a.deserialize_over(&early, null_mut()).unwrap();
            let fresh = a
                .deserialize_over(&late, live)
                .unwrap_or_else(|m| panic!("{what}, live state on entry: {m}"));
            assert_ne!(fresh, live, "{what}: the live state was overwritten in place");
            a.restore_and_free(live);
            assert_eq!(a.serialize(), early, "{what}: the live state changed");
            a.restore_and_free(fresh);
            assert_eq!(a.serialize(), late, "{what}: the new state is not the one read");
        }
    }
}

/// Every single-bit flip of a serialized state mid-run, of every model in both
/// standards and interfaces, read into a fresh instance: each is refused with one
/// sentence (the checksum's, or the framing's where the flip hits it), none gives a
/// state to restore; after them all the state itself still restores there.
#[test]
fn no_single_bit_flip_of_a_serialized_state_is_accepted() {
    let mut flips = 0;
    for e in attitude_fmu::catalog::entries() {
        for standard in [2, 3] {
            for interface in [Interface::CoSimulation, Interface::ModelExchange] {
                let what = format!("{} FMI {standard} {interface:?}", e.description.name);
                let a = make(e, standard, interface, true);
                for k in 0..5 {
                    advance(a.as_ref(), interface, k);
                }
                a.get(&real_vrs(&a.layout()));
                let bytes = a.serialize();
                let fresh = make(e, standard, interface, false);
                for bit in 0..8 * bytes.len() {
                    let mut flipped = bytes.clone();
                    flipped[bit / 8] ^= 1 << (bit % 8);
                    let refusal = fresh.deserialize_into(&flipped).err();
                    assert!(refusal.is_some(), "{what}: bit {bit} flipped was accepted");
                    flips += 1;
                }
                fresh.deserialize_into(&bytes).unwrap_or_else(|m| panic!("{what}: {m}"));
            }
        }
    }
    println!("{flips} single-bit flips, none accepted");
}

#[test]
fn directional_and_adjoint_derivatives_are_the_exact_jacobian() {
    for e in attitude_fmu::catalog::entries() {
        for standard in [2, 3] {
            for interface in [Interface::ModelExchange, Interface::CoSimulation] {
                let what = format!("{} FMI {standard} {interface:?}", e.description.name);
                let d = make(e, standard, interface, true);
                let l = d.layout();
                let dd = l.description;
                if interface == Interface::ModelExchange {
                    // Away from the start, where nothing is special.
                    for k in 0..3 {
                        me_step(d.as_ref(), k as f64 * H);
                    }
                } else {
                    d.step(0.0);
                }
                let unknowns: Vec<u32> = l
                    .all()
                    .filter(|(_, s)| {
                        matches!(s, Slot::Derivative(_) | Slot::Output(_) | Slot::State(_))
                            && l.ty(*s) == attitude::model::VariableType::Real
                    })
                    .map(|(vr, _)| vr)
                    .collect();
                let knowns: Vec<u32> = states(d.as_ref()).into_iter().chain(input_vrs(&l)).collect();
                // Column j of the Jacobian, exact.
                let exact: Vec<Vec<f64>> = (0..knowns.len())
                    .map(|j| {
                        let seed: Vec<f64> = (0..knowns.len()).map(|k| f64::from(u8::from(k == j))).collect();
                        d.partial(&unknowns, &knowns, &seed, false)
                    })
                    .collect();
                if standard == 3 {
                    // The adjoint with a unit seed on unknown i is row i.
                    for i in 0..unknowns.len() {
                        let seed: Vec<f64> = (0..unknowns.len()).map(|k| f64::from(u8::from(k == i))).collect();
                        let row = d.partial(&unknowns, &knowns, &seed, true);
                        for j in 0..knowns.len() {
                            assert_eq!(row[j].to_bits(), exact[j][i].to_bits(), "{what}: adjoint ({i}, {j})");
                        }
                    }
                }
                if interface == Interface::CoSimulation {
                    continue;
                }
                // Central differences of the FMU's own Model Exchange evaluations.
                let xs = states(d.as_ref());
                let (x0, u0) = (d.get(&xs), d.get(&input_vrs(&l)));
                let t = 3.0 * H;
                let eval = |x: &[f64], u: &[f64]| {
                    d.set(&input_vrs(&l), u);
                    d.derivatives_at(t, x);
                    d.get(&unknowns)
                };
                // Fourth-order central differences (truncation O(h^4), so 1e-6 is the
                // Jacobian's error, not the difference scheme's).
                for j in 0..knowns.len() {
                    let nominal = if j < xs.len() {
                        dd.states[j].nominal
                    } else {
                        dd.inputs[j - xs.len()].nominal
                    };
                    let value = if j < xs.len() { x0[j] } else { u0[j - xs.len()] };
                    // Small against the value itself too: a norm of a near-zero vector
                    // curves on the scale of the vector.
                    let step = 1e-4 * value.abs().clamp(1e-2 * nominal, nominal);
                    let at = |k: f64| {
                        let (mut x, mut u) = (x0.clone(), u0.clone());
                        if j < xs.len() {
                            x[j] += k * step
                        } else {
                            u[j - xs.len()] += k * step
                        }
                        eval(&x, &u)
                    };
                    let (p2, p1, m1, m2) = (at(2.0), at(1.0), at(-1.0), at(-2.0));
                    for i in 0..unknowns.len() {
                        let fd = (-p2[i] + 8.0 * p1[i] - 8.0 * m1[i] + m2[i]) / (12.0 * step);
                        let ex = exact[j][i];
                        // 1e-6 relative, plus the rounding of the four evaluations.
                        let rounding = 10.0 * f64::EPSILON * p1[i].abs().max(m1[i].abs()).max(1.0) / step;
                        assert!(
                            (ex - fd).abs() <= 1e-6 * ex.abs().max(1e-3) + rounding,
                            "{what}: d(vr {})/d(vr {}) = {ex:e}, central difference {fd:e}",
                            unknowns[i],
                            knowns[j]
                        );
                    }
                }
                eval(&x0, &u0);
            }
        }
    }
}
