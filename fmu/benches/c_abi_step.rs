//! The cost of the FMU through the C ABI of the packaged `.so`, for every model and
//! controller: one Co-Simulation communication step (`fmi2DoStep`, `fmi3DoStep`) and
//! one Model Exchange right-hand side as a solver asks for it (SetTime,
//! SetContinuousStates, GetDerivatives / GetContinuousStateDerivatives), beside the
//! in-process step (`Plant::advance_to`); and an importer's whole communication step
//! (Set every input, DoStep, Get every Real output: the states and the calculated
//! outputs). Each at the model's default experiment (its step size and tolerance).
//! Not a test; prints numbers (median of batches).
//!
//! Run: `cargo build --release --workspace && cargo bench -p attitude-fmu --bench c_abi_step`

#[path = "../tests/common/mod.rs"]
mod common;

use std::ffi::{CString, c_void};
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::time::Instant;

use attitude::integrator::Method;
use attitude::models::CatalogEntry;
use attitude_fmu::variables::Slot;
use common::*;
use libloading::Library;

// Short batches (tens of microseconds for most calls) so that on a shared machine the
// median is a batch the scheduler did not interrupt: a batch of 2,000 importer steps
// lasts milliseconds, as long as a time slice, and nearly every one was preempted.
const BATCH: usize = 200;
const BATCHES: usize = 600;

/// Median ns per call over the batches.
fn median_ns(mut call: impl FnMut(usize)) -> f64 {
    let mut k = 0;
    for _ in 0..BATCH {
        call(k);
        k += 1;
    }
    let mut samples: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..BATCH {
                call(k);
                k += 1;
            }
            start.elapsed().as_nanos() as f64 / BATCH as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

type Inst2 =
    unsafe extern "C" fn(*const i8, i32, *const i8, *const i8, *const fmi2CallbackFunctions, i32, i32) -> *mut c_void;
type Setup2 = unsafe extern "C" fn(*mut c_void, i32, f64, f64, i32, f64) -> i32;
type Simple = unsafe extern "C" fn(*mut c_void) -> i32;
type Free = unsafe extern "C" fn(*mut c_void);
type Step2 = unsafe extern "C" fn(*mut c_void, f64, f64, i32) -> i32;
type SetTime = unsafe extern "C" fn(*mut c_void, f64) -> i32;
type Vector = unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> i32;
type InstCs3 = unsafe extern "C" fn(
    *const i8,
    *const i8,
    *const i8,
    u8,
    u8,
    u8,
    u8,
    *const u32,
    usize,
    *mut c_void,
    *const c_void,
    *const c_void,
) -> *mut c_void;
type InstMe3 = unsafe extern "C" fn(*const i8, *const i8, *const i8, u8, u8, *mut c_void, *const c_void) -> *mut c_void;
type Enter3 = unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> i32;
type Step3 = unsafe extern "C" fn(*mut c_void, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> i32;
type Values2 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64) -> i32;
type Values3 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> i32;

/// A function of the library by name, as type `T`.
///
/// # Safety
/// `T` must be the function's type.
unsafe fn sym<T: Copy>(lib: &Library, name: &str) -> T {
    unsafe { *lib.get::<T>(name.as_bytes()).unwrap_or_else(|e| panic!("{name}: {e}")) }
}

/// Instantiates and initializes through FMI `standard`; returns the instance.
unsafe fn instance(lib: &Library, standard: u32, me: bool, e: &CatalogEntry) -> *mut c_void {
    let token = CString::new(attitude_fmu::guid::guid(e.description)).unwrap();
    let tol = e.description.default_experiment.tolerance;
    let callbacks = Box::leak(Capture::null_logger());
    unsafe {
        if standard == 2 {
            let inst: Inst2 = sym(lib, "fmi2Instantiate");
            let c = inst(
                c"bench".as_ptr(),
                i32::from(!me),
                token.as_ptr(),
                null(),
                callbacks,
                0,
                0,
            );
            let setup: Setup2 = sym(lib, "fmi2SetupExperiment");
            assert_eq!(setup(c, 1, tol, 0.0, 0, 0.0), 0);
            for f in [b"fmi2EnterInitializationMode".as_slice(), b"fmi2ExitInitializationMode"] {
                assert_eq!((*lib.get::<Simple>(f).unwrap())(c), 0);
            }
            if me {
                assert_eq!(sym::<Simple>(lib, "fmi2EnterContinuousTimeMode")(c), 0);
            }
            c
        } else {
            let c = if me {
                sym::<InstMe3>(lib, "fmi3InstantiateModelExchange")(
                    c"bench".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    0,
                    null_mut(),
                    null(),
                )
            } else {
                sym::<InstCs3>(lib, "fmi3InstantiateCoSimulation")(
                    c"bench".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    0,
                    0,
                    0,
                    null(),
                    0,
                    null_mut(),
                    null(),
                    null(),
                )
            };
            assert_eq!(
                sym::<Enter3>(lib, "fmi3EnterInitializationMode")(c, 1, tol, 0.0, 0, 0.0),
                0
            );
            assert_eq!(sym::<Simple>(lib, "fmi3ExitInitializationMode")(c), 0);
            if me {
                assert_eq!(sym::<Simple>(lib, "fmi3EnterContinuousTimeMode")(c), 0);
            }
            c
        }
    }
}

fn do_step(lib: &Library, standard: u32, e: &CatalogEntry) -> f64 {
    let h = e.description.default_experiment.step_size;
    unsafe {
        let c = instance(lib, standard, false, e);
        let ns = if standard == 2 {
            let step: Step2 = sym(lib, "fmi2DoStep");
            median_ns(|k| assert_eq!(step(c, k as f64 * h, h, 1), 0))
        } else {
            let step: Step3 = sym(lib, "fmi3DoStep");
            let (mut a, mut b, mut d, mut last) = (0, 0, 0, 0.0);
            median_ns(|k| assert_eq!(step(c, k as f64 * h, h, 1, &mut a, &mut b, &mut d, &mut last), 0))
        };
        let free: Free = if standard == 2 {
            sym(lib, "fmi2FreeInstance")
        } else {
            sym(lib, "fmi3FreeInstance")
        };
        free(c);
        ns
    }
}

/// The value references of the inputs and of every Real output (states, then
/// calculated outputs); the same in both standards.
fn loop_vrs(e: &CatalogEntry) -> (Vec<u32>, Vec<u32>) {
    let d = e.description;
    let l = attitude_fmu::fmi2::common::layout(d);
    let inputs = (0..d.inputs.len()).map(|i| l.vr(Slot::Input(i))).collect();
    let states = (0..d.states.len()).map(Slot::State);
    let outputs = states.chain((0..d.outputs.len()).map(Slot::Output));
    let real = outputs.filter(|s| l.ty(*s) == attitude::model::VariableType::Real);
    (inputs, real.map(|s| l.vr(s)).collect())
}

/// An importer's communication step: Set every input (to its start value), DoStep,
/// Get every Real output.
fn importer_step(lib: &Library, standard: u32, e: &CatalogEntry) -> f64 {
    let h = e.description.default_experiment.step_size;
    let (inputs, outputs) = loop_vrs(e);
    let u: Vec<f64> = e.description.inputs.iter().map(|v| v.start).collect();
    let mut y = vec![0.0; outputs.len()];
    let (ni, no) = (inputs.len(), outputs.len());
    unsafe {
        let c = instance(lib, standard, false, e);
        let ns = if standard == 2 {
            let (set, step, get): (Values2, Step2, Values2) =
                (sym(lib, "fmi2SetReal"), sym(lib, "fmi2DoStep"), sym(lib, "fmi2GetReal"));
            median_ns(|k| {
                assert_eq!(set(c, inputs.as_ptr(), ni, u.as_ptr().cast_mut()), 0);
                assert_eq!(step(c, k as f64 * h, h, 1), 0);
                assert_eq!(get(c, outputs.as_ptr(), no, y.as_mut_ptr()), 0);
            })
        } else {
            let (set, step, get): (Values3, Step3, Values3) = (
                sym(lib, "fmi3SetFloat64"),
                sym(lib, "fmi3DoStep"),
                sym(lib, "fmi3GetFloat64"),
            );
            let (mut a, mut b, mut d, mut last) = (0, 0, 0, 0.0);
            median_ns(|k| {
                assert_eq!(set(c, inputs.as_ptr(), ni, u.as_ptr().cast_mut(), ni), 0);
                assert_eq!(step(c, k as f64 * h, h, 1, &mut a, &mut b, &mut d, &mut last), 0);
                assert_eq!(get(c, outputs.as_ptr(), no, y.as_mut_ptr(), no), 0);
            })
        };
        black_box(&y);
        let free: Free = if standard == 2 {
            sym(lib, "fmi2FreeInstance")
        } else {
            sym(lib, "fmi3FreeInstance")
        };
        free(c);
        ns
    }
}

/// SetTime + SetContinuousStates + GetDerivatives: one right-hand side for a solver.
fn rhs(lib: &Library, standard: u32, e: &CatalogEntry) -> f64 {
    let d = e.description;
    let mut x = d.default_state();
    let mut dx = vec![0.0; x.len()];
    unsafe {
        let c = instance(lib, standard, true, e);
        let (time, states, derivatives): (SetTime, Vector, Vector) = if standard == 2 {
            (
                sym(lib, "fmi2SetTime"),
                sym(lib, "fmi2SetContinuousStates"),
                sym(lib, "fmi2GetDerivatives"),
            )
        } else {
            (
                sym(lib, "fmi3SetTime"),
                sym(lib, "fmi3SetContinuousStates"),
                sym(lib, "fmi3GetContinuousStateDerivatives"),
            )
        };
        let ns = median_ns(|k| {
            assert_eq!(time(c, k as f64 * 1e-6), 0);
            if let Some(v) = x.first_mut() {
                *v += 1e-12;
            }
            assert_eq!(states(c, x.as_mut_ptr(), x.len()), 0);
            assert_eq!(derivatives(c, dx.as_mut_ptr(), dx.len()), 0);
        });
        black_box(&dx);
        let free: Free = if standard == 2 {
            sym(lib, "fmi2FreeInstance")
        } else {
            sym(lib, "fmi3FreeInstance")
        };
        free(c);
        ns
    }
}

fn in_process(e: &CatalogEntry) -> f64 {
    let mut plant = (e.create)().unwrap();
    let x = e.description.default_experiment;
    plant.set_method(Method::Dopri5 { rtol: x.tolerance }).unwrap();
    median_ns(|k| plant.advance_to((k + 1) as f64 * x.step_size).unwrap())
}

fn main() {
    let path = packaged_library_path();
    let lib = unsafe { Library::new(&path) }.unwrap();
    println!(
        "median ns per call, batches of {BATCH}; each model at its default experiment; library {}",
        path.display()
    );
    println!(
        "{:<26} {:>9} {:>10} {:>10} {:>10} {:>11} {:>11} {:>11} {:>11}",
        "model",
        "step [s]",
        "in process",
        "fmi2DoStep",
        "fmi3DoStep",
        "fmi2 ME rhs",
        "fmi3 ME rhs",
        "fmi2 S+D+G",
        "fmi3 S+D+G"
    );
    for e in attitude_fmu::catalog::entries() {
        let row = (
            in_process(e),
            do_step(&lib, 2, e),
            do_step(&lib, 3, e),
            rhs(&lib, 2, e),
            rhs(&lib, 3, e),
            importer_step(&lib, 2, e),
            importer_step(&lib, 3, e),
        );
        println!(
            "{:<26} {:>9} {:>10.0} {:>10.0} {:>10.0} {:>11.0} {:>11.0} {:>11.0} {:>11.0}",
            e.description.name,
            e.description.default_experiment.step_size,
            row.0,
            row.1,
            row.2,
            row.3,
            row.4,
            row.5,
            row.6
        );
    }
}
