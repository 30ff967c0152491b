//! In-process cost of one 10 ms communication step of RigidSpacecraft at rtol 1e-10
//! (Ex. 13.2's tumbling body, DP5(4)), through the object-safe `Plant` as every
//! adapter calls it. Run: `cargo bench --bench step`.

use std::hint::black_box;
use std::time::Instant;

use attitude::integrator::Method;
use attitude::models::create_plant;

fn main() {
    let steps_per_batch = 10_000;
    let batches = 30;
    let mut plant = create_plant("RigidSpacecraft").unwrap().unwrap();
    plant.set_method(Method::Dopri5 { rtol: 1e-10 }).unwrap();
    let mut y = vec![0.0; 23];
    for _ in 0..20_000 {
        plant.step(0.01).unwrap();
    }
    let mut per_step_ns = Vec::with_capacity(batches);
    let evaluations_before = plant.stats().evaluations;
    for _ in 0..batches {
        let start = Instant::now();
        for _ in 0..steps_per_batch {
            plant.set_inputs(black_box(&[0.0, 0.0, 0.0])).unwrap();
            plant.step(black_box(0.01)).unwrap();
        }
        per_step_ns.push(start.elapsed().as_nanos() as f64 / steps_per_batch as f64);
    }
    let evaluations = (plant.stats().evaluations - evaluations_before) as f64 / (steps_per_batch * batches) as f64;
    per_step_ns.sort_by(f64::total_cmp);
    let start = Instant::now();
    for _ in 0..steps_per_batch {
        plant.step(0.01).unwrap();
        plant.all_outputs(&mut y);
    }
    let with_outputs = start.elapsed().as_nanos() as f64 / steps_per_batch as f64;
    black_box(&y);
    println!("RigidSpacecraft, 10 ms communication step, DP5(4) rtol 1e-10, in process:");
    println!("  step:               p50 {:.1} ns, min {:.1} ns, max {:.1} ns over {batches} batches of {steps_per_batch}", per_step_ns[batches / 2], per_step_ns[0], per_step_ns[batches - 1]);
    println!("  derivative evaluations per step: {evaluations:.2}");
    println!("  step + all 23 outputs: {with_outputs:.1} ns");
}
