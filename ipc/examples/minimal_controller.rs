//! The smallest controller: connect to a running `attitude-plant-server`, create a
//! rigid spacecraft, damp its rates with M = -K omega for 10 s, print the result.
//! Run: `cargo run --release -p attitude-ipc --example minimal_controller`.

use attitude_ipc::PlantClient;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2 reports a missing config file as a warning; only errors matter here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut client = PlantClient::connect("attitude/plant")?;
    let mut plant = client.create_plant("RigidSpacecraft", &[("J_xx", 5000.0)], None)?;
    let gain_n_m_s = 2000.0;
    for _ in 0..1000 {
        let y = plant.outputs(); // states first (omega_x, omega_y, omega_z, q1..q4), then outputs
        let torque_n_m = [-gain_n_m_s * y[0], -gain_n_m_s * y[1], -gain_n_m_s * y[2]];
        client.step(&mut plant, &torque_n_m, 0.01)?; // exactly 10 ms with the torque held
    }
    let y = plant.outputs();
    println!("t = {} s, |omega| = {:e} rad/s", plant.time_s(), (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt());
    client.destroy_plant(plant)?;
    Ok(())
}
