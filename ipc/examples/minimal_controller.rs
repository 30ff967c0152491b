//! The smallest controller: connect to a running `attitude-plant-server`, create a
//! rigid spacecraft, damp its rates with M = -K omega for 10 s, print the result.
//! Run: `cargo run --release -p attitude-ipc --example minimal_controller`.

use attitude_ipc::{PlantClient, PlantSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2 reports a missing config file as a warning; only errors matter here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut client = PlantClient::connect("attitude/plant")?;
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft").with("J_xx", 5000.0))?;
    // Variables by name, from the layout the server sent back.
    let layout = plant.layout().clone();
    let omega = ["omega_x", "omega_y", "omega_z"].map(|n| layout.output_index(n).expect("a rate output"));
    let torque_at = ["M_x", "M_y", "M_z"].map(|n| layout.input_index(n).expect("a torque input"));
    let gain_n_m_s = 2000.0;
    let mut torque_n_m = vec![0.0; layout.n_inputs()];
    for _ in 0..1000 {
        for axis in 0..3 {
            torque_n_m[torque_at[axis]] = -gain_n_m_s * plant.outputs()[omega[axis]];
        }
        client.step(&mut plant, &torque_n_m, 0.01)?; // exactly 10 ms with the torque held
    }
    let rate = omega.iter().map(|i| plant.outputs()[*i].powi(2)).sum::<f64>().sqrt();
    println!("t = {} s, |omega| = {rate:e} rad/s", plant.time_s());
    client.destroy(plant)?;
    Ok(())
}
