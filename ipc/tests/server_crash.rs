//! A crashed (SIGKILLed) server: the client's next request ends with a deadline
//! error within its deadline instead of hanging; a new server cleans the stale
//! resources when it starts; the client reconnects, creates its plant again, restores
//! the snapshot it saved, and continues bit for bit as if nothing had happened.
//!
//! The test runs on an iceoryx2 prefix of its own: any other process on the prefix
//! would clean up the dead server too (on its own node creation), and the client
//! would then see `ServerGone` instead of the deadline.

mod common;

use std::time::{Duration, Instant};

use attitude::models::CATALOG;
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec, RequestError, TransportError};
use common::{ProcessGuard, assert_bits_equal, remove_prefix_leftovers, unique_prefix, unique_service};

#[test]
fn killed_server_is_reported_within_the_deadline_and_a_restart_continues_bit_for_bit() {
    let service = unique_service("crash");
    let prefix = unique_prefix("crash");
    let model = CATALOG[0].description.name;
    let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let options = ClientOptions {
        deadline: Duration::from_millis(300),
        iox2_prefix: Some(prefix.clone()),
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(&service, options).expect("connects");
    let mut plant = client.create_plant(&PlantSpec::model(model)).expect("creates");
    let u: Vec<f64> = (0..plant.layout().n_inputs())
        .map(|i| 0.01 * (i as f64 + 1.0))
        .collect();
    for _ in 0..5 {
        client.step(&mut plant, &u, 0.01).expect("steps");
    }
    let snapshot = client.save(&plant).expect("saves");
    // What the plant does next, had the server lived.
    let mut expected = Vec::new();
    for _ in 0..5 {
        expected.push(client.step(&mut plant, &u, 0.01).expect("steps").to_vec());
    }

    server.kill_hard();
    let start = Instant::now();
    let err = client.step(&mut plant, &u, 0.01).expect_err("no server to answer");
    let waited = start.elapsed();
    match err {
        RequestError::Transport(TransportError::Deadline {
            waited,
            dead_nodes_removed,
        }) => {
            assert!(waited >= Duration::from_millis(300));
            assert!(dead_nodes_removed >= 1, "the dead server's node was not cleaned up");
        }
        other => panic!("expected a deadline error, got {other}"),
    }
    assert!(waited < Duration::from_secs(2), "the step took {waited:?}");
    let message = err.to_string();
    assert!(
        message.contains("no response within") && message.contains("restart"),
        "{message}"
    );

    // A new server on the same service; the client reconnects and continues.
    let mut restarted = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut fresh = loop {
        let attempt = client
            .reconnect()
            .map_err(|e| e.to_string())
            .and_then(|()| client.create_plant(&PlantSpec::model(model)).map_err(|e| e.to_string()));
        match attempt {
            Ok(p) => break p,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => panic!("the restarted server was not found: {e}"),
        }
    };
    client
        .restore(&mut fresh, &snapshot)
        .expect("restores on the new server");
    for (k, want) in expected.iter().enumerate() {
        let got = client
            .step(&mut fresh, &u, 0.01)
            .expect("steps on the restarted server");
        assert_bits_equal(&format!("step {k} after the restart"), got, want);
    }
    drop(client);
    restarted.terminate(Duration::from_secs(3));
    remove_prefix_leftovers(&prefix);
}
