//! Steps a plant of the catalog as every adapter does: Example 13.2's tumbling
//! spacecraft (`RigidSpacecraft` at its defaults), pushed by 100 N m about body z for
//! its first second and then left alone. Prints the body rates and the magnitude of
//! the angular momentum every half second: |H| changes under the torque and then
//! stays, while the rates keep tumbling.
//!
//! Run: `cargo run --release --example step_plant`

use attitude::models::create_plant;

/// The torque about body z [N m] and how long it acts [s].
const TORQUE: f64 = 100.0;
const TORQUE_UNTIL: f64 = 1.0;

fn main() -> Result<(), attitude::PlantError> {
    let mut plant = create_plant("RigidSpacecraft").expect("RigidSpacecraft is in the catalog")?;
    let d = plant.description();
    let h_norm = d
        .outputs
        .iter()
        .position(|v| v.name == "H_norm")
        .expect("an output H_norm");
    let mut outputs = vec![0.0; d.outputs.len()];
    println!(
        "{:>5} {:>12} {:>12} {:>12} {:>16}",
        "t s", "omega_x", "omega_y", "omega_z", "|H| N m s"
    );
    for _ in 0..=8 {
        plant.outputs(&mut outputs);
        // The state is in the description's order: omega_x, omega_y, omega_z, q1..q4.
        let omega = &plant.state()[..3];
        println!(
            "{:>5.2} {:>12.8} {:>12.8} {:>12.8} {:>16.9}",
            plant.time(),
            omega[0],
            omega[1],
            omega[2],
            outputs[h_norm]
        );
        // An input holds its value over a step until it is set again.
        let torque = if plant.time() < TORQUE_UNTIL { TORQUE } else { 0.0 };
        plant.set_by_name("M_z", torque)?;
        plant.step(0.5)?;
    }
    Ok(())
}
