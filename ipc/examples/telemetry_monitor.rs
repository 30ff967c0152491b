//! A telemetry monitor: follows every step of every plant on the server (its outputs
//! after the step, published while anyone subscribes), prints the first samples with
//! the first outputs by name, and counts what the topic dropped while it was slow. Run
//! beside `attitude-plant-server` and a controller (`minimal_controller`):
//! `cargo run --release -p attitude-ipc --example telemetry_monitor -- 20`.

use std::time::{Duration, Instant};

use attitude_ipc::telemetry::TelemetryFeed;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2 reports a missing config file as a warning; only errors matter here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let wanted: u64 = std::env::args().nth(1).map_or(Ok(20), |n| n.parse())?;
    let feed = TelemetryFeed::open("attitude/plant", None, Duration::from_secs(10))?;
    let (mut received, mut lost, mut last) = (0u64, 0u64, None);
    let start = Instant::now();
    while received < wanted && start.elapsed() < Duration::from_secs(60) && !feed.stop_requested() {
        let Some(sample) = feed.receive()? else {
            std::thread::sleep(Duration::from_micros(200));
            continue;
        };
        // Samples are numbered over the whole topic: a gap is what it dropped.
        lost += last.map_or(0, |prev: u64| sample.sample.saturating_sub(prev + 1));
        last = Some(sample.sample);
        received += 1;
        // The outputs are the model's states, then its calculated outputs.
        let d = attitude::models::find(sample.model())
            .ok_or("a model the catalog does not know")?
            .description;
        let names = d.states.iter().chain(d.outputs).map(|v| v.name);
        let first: Vec<String> = names
            .zip(sample.outputs())
            .take(3)
            .map(|(n, v)| format!("{n} = {v:.6}"))
            .collect();
        let (plant, model) = (sample.plant, sample.model());
        println!("plant {plant} ({model}) t = {} s: {}", sample.t_s, first.join(", "));
    }
    println!("{received} samples received, {lost} lost");
    Ok(())
}
