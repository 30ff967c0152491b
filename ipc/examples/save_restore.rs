//! Save and restore: a plant's snapshot holds everything that determines its future,
//! so a plant restored from it, the same one or a new one of the same model, on this
//! server or a later one, continues bit for bit as the saved one did. Run beside
//! `attitude-plant-server`: `cargo run --release -p attitude-ipc --example save_restore`.

use attitude_ipc::{PlantClient, PlantHandle, PlantSpec};

/// 100 steps of 10 ms under a torque that changes every step; the outputs after each.
fn run(client: &mut PlantClient, plant: &mut PlantHandle) -> Result<Vec<Vec<f64>>, Box<dyn std::error::Error>> {
    let m_y = plant.layout().input_index("M_y").ok_or("no input M_y")?;
    let mut torque_n_m = vec![0.0; plant.layout().n_inputs()];
    let mut outputs = Vec::new();
    for k in 0..100 {
        torque_n_m[m_y] = 50.0 * (0.1 * k as f64).sin();
        outputs.push(client.step(plant, &torque_n_m, 0.01)?.to_vec());
    }
    Ok(outputs)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2 reports a missing config file as a warning; only errors matter here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut client = PlantClient::connect("attitude/plant")?;
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft"))?;
    run(&mut client, &mut plant)?;
    let snapshot = client.save(&plant)?;
    println!("saved at t = {} s: {} words", snapshot.time_s, snapshot.words.len());
    let first = run(&mut client, &mut plant)?;
    // Back to the snapshot in the same plant, and into a second plant of the model.
    client.restore(&mut plant, &snapshot)?;
    let again = run(&mut client, &mut plant)?;
    let mut other = client.create_plant(&PlantSpec::model("RigidSpacecraft"))?;
    client.restore(&mut other, &snapshot)?;
    let elsewhere = run(&mut client, &mut other)?;
    let same = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    };
    println!("restored in the same plant, bit for bit: {}", same(&first, &again));
    println!("restored in another plant, bit for bit: {}", same(&first, &elsewhere));
    println!("both end at t = {} s", plant.time_s());
    client.destroy(plant)?;
    client.destroy(other)?;
    Ok(())
}
