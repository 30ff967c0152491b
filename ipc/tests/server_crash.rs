//! A crashed (SIGKILLed) server: the client's next step ends with a deadline error
//! instead of hanging, and after the client's dead-node cleanup a restarted server
//! on the same service is found.
//!
//! The test runs on an iceoryx2 prefix of its own: any other process on the prefix
//! would clean up the dead server too (on its own node creation), and the client
//! would then see `ServerGone` instead of the deadline.

mod common;

use std::time::{Duration, Instant};

use attitude_ipc::{ClientOptions, PlantClient, StepError, TransportError};
use common::{ProcessGuard, remove_prefix_leftovers, unique_prefix, unique_service};

#[test]
fn killed_server_gives_deadline_error_and_restart_is_found() {
    let service = unique_service("crash");
    let prefix = unique_prefix("crash");
    let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let options =
        ClientOptions { deadline: Duration::from_millis(300), iox2_prefix: prefix.clone(), ..ClientOptions::default() };
    let mut client = PlantClient::connect_with(&service, options).expect("connects");
    let mut plant = client.create_plant("RigidSpacecraft", &[], None).expect("creates");
    client.step(&mut plant, &[0.0, 0.0, 0.0], 0.01).expect("steps");

    server.kill_hard();
    let start = Instant::now();
    let err = client.step(&mut plant, &[0.0, 0.0, 0.0], 0.01).expect_err("no server to answer");
    let waited = start.elapsed();
    match err {
        StepError::Transport(TransportError::Deadline { waited, dead_nodes_removed }) => {
            assert!(waited >= Duration::from_millis(300));
            assert!(dead_nodes_removed >= 1, "the dead server's node was not cleaned up");
        }
        other => panic!("expected a deadline error, got {other}"),
    }
    assert!(waited < Duration::from_secs(3), "the step took {waited:?}");
    let message = err.to_string();
    assert!(message.contains("no response within"), "{message}");

    // The dead node is gone; a new server on the same service serves this client.
    let mut restarted = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut fresh = loop {
        match client.create_plant("RigidSpacecraft", &[], None) {
            Ok(p) => break p,
            Err(e) if Instant::now() < deadline => {
                let _ = e;
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => panic!("the restarted server was not found: {e}"),
        }
    };
    client.step(&mut fresh, &[0.0, 0.0, 0.0], 0.01).expect("steps on the restarted server");
    drop(client);
    restarted.terminate(Duration::from_secs(3));
    remove_prefix_leftovers(&prefix);
}
