//! The cost of one 10 ms communication step of RigidSpacecraft at tolerance 1e-10:
//! through the C ABI (dlopen the built .so, fmi2DoStep) and in process
//! (`attitude::models::create_plant`, `advance_to`). Not a test; prints numbers.
//!
//! Run: `cargo bench -p attitude-fmu --bench c_abi_step`

#[path = "../tests/common/mod.rs"]
mod common;

use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;

use attitude::integrator::Method;
use common::*;

const MODEL: &str = "RigidSpacecraft";
const H: f64 = 0.01;
const TOL: f64 = 1e-10;
const STEPS: usize = 200_000;
const BATCH: usize = 1_000;

/// Mean ns per step over all steps, and the median of the per-batch means.
fn report(what: &str, batches: &[f64]) {
    let mean = batches.iter().sum::<f64>() / batches.len() as f64;
    let mut sorted = batches.to_vec();
    sorted.sort_by(f64::total_cmp);
    let p50 = sorted[sorted.len() / 2];
    let (min, max) = (sorted[0], sorted[sorted.len() - 1]);
    println!("{what:<44} mean {mean:8.1} ns/step   p50 {p50:8.1}   min {min:8.1}   max {max:8.1}   ({} steps)", batches.len() * BATCH);
}

fn time_batches(mut step: impl FnMut(usize)) -> Vec<f64> {
    let mut batches = Vec::with_capacity(STEPS / BATCH);
    for b in 0..STEPS / BATCH {
        let start = Instant::now();
        for k in b * BATCH..(b + 1) * BATCH {
            step(k);
        }
        batches.push(start.elapsed().as_nanos() as f64 / BATCH as f64);
    }
    batches
}

fn c_abi(fmu: &Fmu, with_io: bool) -> Vec<f64> {
    let guid = CString::new(guid_of(&fmu.xml(MODEL))).unwrap();
    let callbacks = Capture::null_logger();
    let vrs = value_references(&fmu.xml(MODEL));
    let d = attitude::models::find(MODEL).unwrap().description;
    // The states and the calculated outputs, by name from the XML.
    let outputs: Vec<u32> = d.states.iter().chain(d.outputs).map(|v| vrs.iter().find(|(n, _)| n == v.name).unwrap().1).collect();
    let inputs: Vec<u32> = ["M_x", "M_y", "M_z"].iter().map(|n| vrs.iter().find(|(v, _)| v == n).unwrap().1).collect();
    unsafe {
        let c = (fmu.Instantiate)(c"bench".as_ptr(), fmi2CoSimulation, guid.as_ptr(), std::ptr::null(), &*callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((fmu.SetupExperiment)(c, 1, TOL, 0.0, 0, 0.0), OK);
        assert_eq!((fmu.EnterInitializationMode)(c), OK);
        assert_eq!((fmu.ExitInitializationMode)(c), OK);
        let mut y = vec![0.0; outputs.len()];
        let u = [0.0; 3];
        let batches = time_batches(|k| {
            if with_io {
                assert_eq!((fmu.SetReal)(c, inputs.as_ptr(), 3, u.as_ptr()), OK);
            }
            assert_eq!((fmu.DoStep)(c, k as f64 * H, H, 1), OK);
            if with_io {
                assert_eq!((fmu.GetReal)(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr()), OK);
            }
        });
        black_box(&y);
        (fmu.FreeInstance)(c);
        batches
    }
}

fn in_process(with_outputs: bool) -> Vec<f64> {
    let mut plant = attitude::models::create_plant(MODEL).unwrap().unwrap();
    plant.set_method(Method::Dopri5 { rtol: TOL }).unwrap();
    let d = plant.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    let batches = time_batches(|k| {
        plant.advance_to(k as f64 * H + H).unwrap();
        if with_outputs {
            plant.all_outputs(&mut y);
        }
    });
    black_box(&y);
    batches
}

fn main() {
    // `cargo bench` passes --bench; nothing to filter here.
    let fmu = Fmu::load();
    println!("RigidSpacecraft, Dopri5 rtol {TOL:e}, communication step {H} s, batches of {BATCH} steps; library {}", fmu.path.display());
    // A warm-up pass of each, then the measured ones.
    for _ in 0..2 {
        let _ = in_process(true);
    }
    report("C ABI: fmi2DoStep", &c_abi(&fmu, false));
    report("C ABI: SetReal(3) + fmi2DoStep + GetReal(all)", &c_abi(&fmu, true));
    report("in process: advance_to", &in_process(false));
    report("in process: advance_to + all_outputs", &in_process(true));
}
