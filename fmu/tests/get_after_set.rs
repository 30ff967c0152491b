//! Set, then Get, then DoStep, through the exported C functions of both standards,
//! for every model and controller: what a loop solver does to resolve the
//! feed-through between FMUs (OMSimulator, fmu-manipulation-toolbox's containers).
//! Every Get right after a Set returns OK, logs nothing (the instance logs with
//! `loggingOn`), and reads exactly what the library reads at the same point: the
//! outputs at the current time and state with the inputs just set, a controller's
//! torques following their new inputs at once and a plant's states where the last
//! step left them. The same holds in Initialization Mode, before the first step.

mod common;

use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::null;
use std::sync::Mutex;

use attitude::Plant;
use attitude::integrator::Method;
use attitude::model::VariableType;
use attitude::models::CatalogEntry;
use attitude_fmu::fmi2::co_simulation::fmi2DoStep;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi3::co_simulation::fmi3DoStep;
use attitude_fmu::fmi3::common::*;
use attitude_fmu::fmi3::types::*;
use attitude_fmu::fmi3::values::*;
use attitude_fmu::variables::{Layout, Slot};
use common::*;

/// Communication steps per model, at its default step size.
const STEPS: usize = 40;

/// Input `i` of `e` at step `k`: a different value at every step, about its start.
fn input(e: &CatalogEntry, i: usize, k: usize) -> f64 {
    let v = &e.description.inputs[i];
    v.start + 0.1 * v.start.abs().max(v.nominal) * (0.7 * k as f64 + 1.3 * i as f64).sin()
}

/// The value references of a kind of slot.
fn vrs(l: &Layout, kind: fn(Slot) -> bool) -> Vec<u32> {
    l.all().filter(|(_, s)| kind(*s)).map(|(vr, _)| vr).collect()
}

/// What the importer reads: the states and calculated outputs, by type.
fn outputs_of(l: &Layout, ty: VariableType) -> Vec<u32> {
    l.all()
        .filter(|(_, s)| matches!(s, Slot::State(_) | Slot::Output(_)) && l.ty(*s) == ty)
        .map(|(vr, _)| vr)
        .collect()
}

/// The library's plant for `e` at the FMU's experiment.
fn library_plant(e: &CatalogEntry) -> Box<dyn attitude::Linearize> {
    let mut plant = (e.create)().unwrap();
    let x = e.description.default_experiment;
    plant.set_method(Method::Dopri5 { rtol: x.tolerance }).unwrap();
    plant.set_time(x.start_time).unwrap();
    plant
}

/// The library's states and outputs (as the FMU's Real, Integer and Boolean reads
/// return them) in value-reference order.
fn library_outputs(plant: &mut dyn Plant) -> Vec<f64> {
    let d = plant.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    plant.all_outputs(&mut y);
    y
}

/// The FMU's reads, put back in value-reference order of the states and outputs.
fn merged(l: &Layout, reads: [(Vec<u32>, Vec<f64>); 3]) -> Vec<f64> {
    // States then calculated outputs, contiguous (a controller has no states).
    let first = l.vr(Slot::State(0));
    let n = l.description.states.len() + l.description.outputs.len();
    let mut y = vec![f64::NAN; n];
    for (vrs, values) in reads {
        for (vr, v) in vrs.iter().zip(values) {
            y[(*vr - first) as usize] = v;
        }
    }
    y
}

/// Compares bit for bit, naming the first variable that differs.
fn same(l: &Layout, what: &str, fmu: &[f64], library: &[f64]) {
    let first = l.vr(Slot::State(0));
    for (k, (a, b)) in fmu.iter().zip(library).enumerate() {
        let name = l.name(l.slot(first + k as u32).unwrap());
        assert_eq!(
            a.to_bits(),
            b.to_bits(),
            "{what}: {name} is {a:?} through the FMU, {b:?} in the library"
        );
    }
}

// ------------------------------------------------------------------ FMI 2.0

struct Fmi2Run<'a> {
    c: fmi2Component,
    l: Layout,
    log: &'a Capture,
}

impl Fmi2Run<'_> {
    fn ok(&self, what: &str, status: fmi2Status) {
        let records = self.log.take();
        assert_eq!(status, OK, "{what}: {records:?}");
        assert!(records.is_empty(), "{what} logs nothing: {records:?}");
    }

    fn set_inputs(&self, e: &CatalogEntry, k: usize, what: &str) -> Vec<f64> {
        let inputs = vrs(&self.l, |s| matches!(s, Slot::Input(_)));
        let u: Vec<f64> = (0..inputs.len()).map(|i| input(e, i, k)).collect();
        self.ok(what, unsafe {
            fmi2SetReal(self.c, inputs.as_ptr(), inputs.len(), u.as_ptr())
        });
        u
    }

    fn get_outputs(&self, what: &str) -> Vec<f64> {
        let (real, int, boolean) = (
            outputs_of(&self.l, VariableType::Real),
            outputs_of(&self.l, VariableType::Integer),
            outputs_of(&self.l, VariableType::Boolean),
        );
        let mut r = vec![0.0; real.len()];
        let (mut i, mut b) = (vec![0; int.len()], vec![0; boolean.len()]);
        unsafe {
            self.ok(what, fmi2GetReal(self.c, real.as_ptr(), real.len(), r.as_mut_ptr()));
            self.ok(what, fmi2GetInteger(self.c, int.as_ptr(), int.len(), i.as_mut_ptr()));
            self.ok(
                what,
                fmi2GetBoolean(self.c, boolean.as_ptr(), boolean.len(), b.as_mut_ptr()),
            );
        }
        let as_f64 = |v: Vec<i32>| v.into_iter().map(f64::from).collect();
        merged(&self.l, [(real, r), (int, as_f64(i)), (boolean, as_f64(b))])
    }
}

fn fmi2_loop(e: &'static CatalogEntry) {
    let d = e.description;
    let x = d.default_experiment;
    let log = Capture::new();
    let guid = CString::new(attitude_fmu::guid::guid(d)).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"loop".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &*log.callbacks,
            0,
            1,
        )
    };
    assert!(!c.is_null(), "{}: {:?}", d.name, log.take());
    log.take();
    let run = Fmi2Run {
        c,
        l: attitude_fmu::fmi2::common::layout(d),
        log: &log,
    };
    let mut plant = library_plant(e);
    unsafe {
        run.ok("setup", fmi2SetupExperiment(c, 1, x.tolerance, x.start_time, 0, 0.0));
        run.ok("enter", fmi2EnterInitializationMode(c));
    }
    let what = format!("{}: Set then Get in Initialization Mode", d.name);
    plant.set_inputs(&run.set_inputs(e, 0, &what)).unwrap();
    same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
    run.ok("exit", unsafe { fmi2ExitInitializationMode(c) });
    let mut t = x.start_time;
    for k in 1..=STEPS {
        let what = format!("{}: Set then Get before step {k} (FMI 2.0)", d.name);
        plant.set_inputs(&run.set_inputs(e, k, &what)).unwrap();
        same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
        run.ok(&what, unsafe { fmi2DoStep(c, t, x.step_size, 1) });
        plant.advance_to(t + x.step_size).unwrap();
        t += x.step_size;
    }
    let what = format!("{}: Get after the last step", d.name);
    same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn fmi2_set_get_do_step_reads_what_the_library_reads_for_every_model() {
    for e in attitude_fmu::catalog::entries() {
        fmi2_loop(e);
    }
}

// ------------------------------------------------------------------ FMI 3.0

/// The FMI 3.0 logger: every message into the `Mutex<Vec<String>>` behind the
/// instance environment.
unsafe extern "C" fn logger3(env: *mut c_void, _: fmi3Status, category: *const c_char, message: *const c_char) {
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    let sink = unsafe { &*env.cast::<Mutex<Vec<String>>>() };
    sink.lock()
        .unwrap()
        .push(format!("{}: {}", text(category), text(message)));
}

struct Fmi3Run<'a> {
    c: fmi3Instance,
    l: Layout,
    log: &'a Mutex<Vec<String>>,
}

impl Fmi3Run<'_> {
    fn ok(&self, what: &str, status: fmi3Status) {
        let records = std::mem::take(&mut *self.log.lock().unwrap());
        assert_eq!(status, fmi3Status::fmi3OK, "{what}: {records:?}");
        assert!(records.is_empty(), "{what} logs nothing: {records:?}");
    }

    fn set_inputs(&self, e: &CatalogEntry, k: usize, what: &str) -> Vec<f64> {
        let inputs = vrs(&self.l, |s| matches!(s, Slot::Input(_)));
        let u: Vec<f64> = (0..inputs.len()).map(|i| input(e, i, k)).collect();
        let n = inputs.len();
        self.ok(what, unsafe {
            fmi3SetFloat64(self.c, inputs.as_ptr(), n, u.as_ptr(), n)
        });
        u
    }

    fn get_outputs(&self, what: &str) -> Vec<f64> {
        let (real, int, boolean) = (
            outputs_of(&self.l, VariableType::Real),
            outputs_of(&self.l, VariableType::Integer),
            outputs_of(&self.l, VariableType::Boolean),
        );
        let (nr, ni, nb) = (real.len(), int.len(), boolean.len());
        let (mut r, mut i, mut b) = (vec![0.0; nr], vec![0; ni], vec![fmi3False; nb]);
        unsafe {
            self.ok(what, fmi3GetFloat64(self.c, real.as_ptr(), nr, r.as_mut_ptr(), nr));
            self.ok(what, fmi3GetInt32(self.c, int.as_ptr(), ni, i.as_mut_ptr(), ni));
            self.ok(what, fmi3GetBoolean(self.c, boolean.as_ptr(), nb, b.as_mut_ptr(), nb));
        }
        let i = i.into_iter().map(f64::from).collect();
        let b = b.into_iter().map(f64::from).collect();
        merged(&self.l, [(real, r), (int, i), (boolean, b)])
    }
}

fn fmi3_loop(e: &'static CatalogEntry) {
    let d = e.description;
    let x = d.default_experiment;
    let log = Box::new(Mutex::new(Vec::new()));
    let env = (&*log as *const Mutex<Vec<String>>).cast_mut().cast::<c_void>();
    let token = CString::new(attitude_fmu::guid::guid(d)).unwrap();
    let c = unsafe {
        attitude_fmu::fmi3::common::fmi3InstantiateCoSimulation(
            c"loop".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            1,
            0,
            0,
            null(),
            0,
            env,
            Some(logger3),
            None,
        )
    };
    assert!(!c.is_null(), "{}: {:?}", d.name, log.lock().unwrap());
    let run = Fmi3Run {
        c,
        l: attitude_fmu::fmi3::common::layout(d),
        log: &log,
    };
    let mut plant = library_plant(e);
    run.ok("enter", unsafe {
        fmi3EnterInitializationMode(c, 1, x.tolerance, x.start_time, 0, 0.0)
    });
    let what = format!("{}: Set then Get in Initialization Mode (FMI 3.0)", d.name);
    plant.set_inputs(&run.set_inputs(e, 0, &what)).unwrap();
    same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
    run.ok("exit", unsafe { fmi3ExitInitializationMode(c) });
    let mut t = x.start_time;
    let (mut event, mut terminate, mut early, mut last) = (0, 0, 0, 0.0);
    for k in 1..=STEPS {
        let what = format!("{}: Set then Get before step {k} (FMI 3.0)", d.name);
        plant.set_inputs(&run.set_inputs(e, k, &what)).unwrap();
        same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
        let status = unsafe { fmi3DoStep(c, t, x.step_size, 1, &mut event, &mut terminate, &mut early, &mut last) };
        run.ok(&what, status);
        plant.advance_to(t + x.step_size).unwrap();
        t += x.step_size;
    }
    let what = format!("{}: Get after the last step (FMI 3.0)", d.name);
    same(&run.l, &what, &run.get_outputs(&what), &library_outputs(&mut *plant));
    unsafe { fmi3FreeInstance(c) };
}

#[test]
fn fmi3_set_get_do_step_reads_what_the_library_reads_for_every_model() {
    for e in attitude_fmu::catalog::entries() {
        fmi3_loop(e);
    }
}
