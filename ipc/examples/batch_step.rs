//! A formation in one request per step: four rigid spacecraft created with different
//! rates, their rates damped by M = -K omega, all four stepped together by one batch
//! request per 10 ms (a plant the server refuses is undone alone and named in the
//! error). Run beside `attitude-plant-server`:
//! `cargo run --release -p attitude-ipc --example batch_step`.

use attitude_ipc::{PlantClient, PlantHandle, PlantSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2 reports a missing config file as a warning; only errors matter here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut client = PlantClient::connect("attitude/plant")?;
    let rates_rad_s = [0.1, 0.2, 0.3, 0.4];
    let mut formation: Vec<PlantHandle> = Vec::new();
    for w in rates_rad_s {
        formation.push(client.create_plant(&PlantSpec::model("RigidSpacecraft").with("omega_z", w))?);
    }
    // Variables by name, from the layout the server sent back (the same for all four).
    let layout = formation[0].layout().clone();
    let omega = ["omega_x", "omega_y", "omega_z"].map(|n| layout.output_index(n).expect("a rate output"));
    let torque_at = ["M_x", "M_y", "M_z"].map(|n| layout.input_index(n).expect("a torque input"));
    let gain_n_m_s = 2000.0;
    let mut torques_n_m = vec![vec![0.0; layout.n_inputs()]; formation.len()];
    for _ in 0..1000 {
        for (torque, plant) in torques_n_m.iter_mut().zip(&formation) {
            for axis in 0..3 {
                torque[torque_at[axis]] = -gain_n_m_s * plant.outputs()[omega[axis]];
            }
        }
        let inputs: Vec<&[f64]> = torques_n_m.iter().map(Vec::as_slice).collect();
        let mut plants: Vec<&mut PlantHandle> = formation.iter_mut().collect();
        client.batch_step(&mut plants, &inputs, 0.01)?; // every plant 10 ms with its torque held
    }
    for (k, plant) in formation.iter().enumerate() {
        let rate = omega.iter().map(|i| plant.outputs()[*i].powi(2)).sum::<f64>().sqrt();
        println!(
            "plant {k}: t = {} s, |omega| = {rate:e} rad/s (from {} rad/s)",
            plant.time_s(),
            rates_rad_s[k]
        );
    }
    for plant in formation {
        client.destroy(plant)?;
    }
    Ok(())
}
