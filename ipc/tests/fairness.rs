//! Service fair in time, not only in order (issue 15 item 3): a light controller
//! beside two neighbours whose steps each take the integrator a large fraction of a
//! second. Written before the server worked long requests in slices and seen failing:
//! the light controller then waited for a whole neighbour's request at a time (its
//! 1 s deadline passed, or it got a handful of steps through). The round trips are
//! printed; their figures on a quiet machine are in BENCHMARKS.md (speed is measured
//! there, never asserted here).
//!
//! Every client here waits as a client does by default (busy-poll). A busy-polling
//! neighbour stops spinning once its request has taken 50 us and sleeps between
//! polls, so the cores are left to the server working on the neighbours' requests
//! and to the light client; the neighbours still ask for as much work as before,
//! which is the scenario. A neighbour that spins on a core of its own accord
//! (its own loop, not a wait for the server) competes with the server and the light
//! client through the operating system's scheduler, which no server can prevent.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use common::{ProcessGuard, remove_prefix_leftovers, unique_prefix, unique_service};

/// A plant spinning so fast that a step of `h` seconds takes the integrator about
/// 2e5 * h internal steps.
fn spinning_plant() -> PlantSpec<'static> {
    PlantSpec::model("RigidSpacecraft")
        .with("omega_x", 1e4)
        .with("omega_y", 1e4)
}

/// Steps a light plant by 1 ms, one request at a time, while `busy` neighbours are
/// in their heavy requests; returns each round trip.
fn light_round_trips(client: &mut PlantClient, busy: &AtomicUsize) -> Vec<Duration> {
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    let mut trips = Vec::new();
    while busy.load(Ordering::SeqCst) > 0 {
        let start = Instant::now();
        client
            .step(&mut plant, &[], 1e-3)
            .unwrap_or_else(|e| panic!("a light step beside the heavy neighbours failed: {e}"));
        trips.push(start.elapsed());
        std::thread::sleep(Duration::from_micros(500));
    }
    trips
}

#[test]
fn a_light_controller_is_answered_while_two_neighbours_take_long_steps() {
    let prefix = unique_prefix("fair");
    let service = unique_service("fair");
    let _server = ProcessGuard::server_with(&service, &["--iox2-prefix", prefix.as_str()]);
    let options = ClientOptions {
        iox2_prefix: Some(prefix.clone()),
        ..ClientOptions::default()
    };
    let mut light = PlantClient::connect_with(&service, options.clone()).unwrap();
    let busy = Arc::new(AtomicUsize::new(0));
    let started = Arc::new(AtomicUsize::new(0));
    let neighbours: Vec<_> = (0..2)
        .map(|_| {
            let (service, busy, started) = (service.clone(), busy.clone(), started.clone());
            let patient = ClientOptions {
                deadline: Duration::from_secs(60),
                ..options.clone()
            };
            std::thread::spawn(move || {
                let mut client = PlantClient::connect_with(&service, patient).unwrap();
                let mut plant = client.create_plant(&spinning_plant()).unwrap();
                busy.fetch_add(1, Ordering::SeqCst);
                started.fetch_add(1, Ordering::SeqCst);
                let start = Instant::now();
                // Two steps of about 8e5 internal steps each, under the budget of 1e6.
                for _ in 0..2 {
                    client
                        .step(&mut plant, &[], 4.0)
                        .expect("a heavy step within the budget");
                }
                busy.fetch_sub(1, Ordering::SeqCst);
                start.elapsed()
            })
        })
        .collect();
    while started.load(Ordering::SeqCst) < 2 {
        std::thread::sleep(Duration::from_millis(1));
    }
    let trips = light_round_trips(&mut light, &busy);
    let heavy: Vec<Duration> = neighbours.into_iter().map(|t| t.join().unwrap()).collect();
    remove_prefix_leftovers(&prefix);
    let mut sorted = trips.clone();
    sorted.sort();
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
    eprintln!(
        "light round trips beside two heavy neighbours ({heavy:?}): {} steps, p50 {:?}, p99 {:?}, max {:?}",
        sorted.len(),
        at(0.5),
        at(0.99),
        sorted.last().unwrap()
    );
    // Answered between the neighbours' slices, so many times per heavy request: at
    // least 20 a second of them even on a loaded machine. Served in order only, it
    // got one step between two heavy requests (four in all), or its deadline passed.
    let shortest = heavy.iter().min().unwrap().as_secs_f64();
    let want = (20.0 * shortest).max(10.0) as usize;
    assert!(
        trips.len() >= want,
        "only {} light steps in {shortest:.2} s of heavy neighbours (want {want})",
        trips.len()
    );
}
