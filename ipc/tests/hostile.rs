//! Defects found by attacking the server after those of `regressions.rs` were fixed:
//! each test was written before its fix and seen failing. Every test has its own prefix, so no
//! other test's dead-node cleanup or load reaches it.

mod common;

use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use attitude_ipc::payload::{ControlKind, ControlRequest, Status, StepKind, StepRequest, StepResponse, Wake};
use attitude_ipc::service::{create_node, resolve_session, step_service_name, wake_service_name};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec, RequestError, WaitMode};
use common::{ProcessGuard, SERVER, remove_prefix_leftovers, unique_prefix, unique_service};
use iceoryx2::prelude::*;

const MODEL: &str = "RigidSpacecraft";

/// A server on its own prefix, and the options its clients connect with.
fn server(tag: &str, extra: &[&str]) -> (ProcessGuard, String, ClientOptions) {
    let prefix = unique_prefix(tag);
    let service = unique_service(tag);
    let mut args = vec!["--iox2-prefix", prefix.as_str()];
    args.extend_from_slice(extra);
    let server = ProcessGuard::server_with(&service, &args);
    let options = ClientOptions {
        iox2_prefix: Some(prefix),
        ..ClientOptions::default()
    };
    (server, service, options)
}

/// A plant spinning so fast that a step of `h` seconds takes the integrator about
/// 2e5 * h internal steps (measured; the integrator gives up at a million).
fn fast_plant() -> PlantSpec<'static> {
    PlantSpec::model(MODEL).with("omega_x", 1e4).with("omega_y", 1e4)
}

/// A batch multiplied the work one request may cause by its 64 plants: a batch of
/// plants with fast dynamics kept the server from every other client (and from
/// SIGTERM) for 64 times the integrator's own bound, 15 s here.
#[test]
fn a_batch_of_plants_is_bounded_in_work_not_only_in_plants() {
    let (_server, service, options) = server("heavy-batch", &[]);
    // The batch's million internal steps take about a second of a free core; on a
    // loaded machine more than the default deadline of a second.
    let patient = ClientOptions {
        deadline: Duration::from_secs(20),
        ..options.clone()
    };
    let mut client = PlantClient::connect_with(&service, patient).unwrap();
    let plants: Vec<_> = (0..8).map(|_| client.create_plant(&fast_plant()).unwrap()).collect();
    let mut batch = ControlRequest::new(ControlKind::BatchStep);
    batch.h_s = 1.0;
    batch.n_handles = plants.len() as u32;
    for (slot, p) in batch.handles.iter_mut().zip(&plants) {
        *slot = p.handle();
    }
    let r = client.raw_control(&batch).unwrap();
    let statuses: Vec<Option<Status>> = r.statuses[..plants.len()]
        .iter()
        .map(|s| Status::from_code(*s))
        .collect();
    let stepped = statuses.iter().take_while(|s| **s == Some(Status::Ok)).count();
    assert!(
        (1..plants.len()).contains(&stepped),
        "the batch's 8 plants (about 2e5 internal steps each) were all stepped: {statuses:?}"
    );
    assert!(
        statuses[stepped..].iter().all(|s| *s == Some(Status::TooMuchWork)),
        "{statuses:?}"
    );
    assert!(
        r.times_s[stepped..plants.len()].iter().all(|t| *t == 0.0),
        "a refused plant moved"
    );
    let m = r.message();
    assert!(
        m.contains("limit of 1000000 per batch") && m.ends_with('.') && !m.contains(": It"),
        "{m}"
    );
    // A refused plant is whole and steps alone.
    let mut last = plants.into_iter().next_back().unwrap();
    client.step(&mut last, &[], 0.01).expect("a refused plant steps alone");
}

/// The server looked at signals and housekeeping only after answering every request
/// of a turn: with many clients each sending a heavy step (a fraction of a second
/// each), SIGTERM waited for the whole turn, seconds.
#[test]
fn sigterm_stops_a_server_within_one_request_of_a_turn_of_heavy_requests() {
    let (mut server, service, options) = server("heavy-turn", &[]);
    let options = ClientOptions {
        wait: WaitMode::Blocking,
        deadline: Duration::from_secs(120),
        ..options
    };
    let clients = 24;
    let answered = Arc::new(AtomicUsize::new(0));
    let first_round = Arc::new(AtomicUsize::new(0));
    let threads: Vec<_> = (0..clients)
        .map(|_| {
            let (service, options) = (service.clone(), options.clone());
            let (answered, first_round) = (answered.clone(), first_round.clone());
            std::thread::spawn(move || {
                let mut client = PlantClient::connect_with(&service, options).unwrap();
                // Fails after the integrator's million internal steps, and is undone.
                let mut plant = client.create_plant(&fast_plant().with("omega_z", 1e4)).unwrap();
                let mut first = true;
                loop {
                    match client.step(&mut plant, &[], 10.0) {
                        Err(RequestError::Rejected(_)) => {}
                        _ => return, // the server went
                    }
                    answered.fetch_add(1, Ordering::Relaxed);
                    if std::mem::take(&mut first) {
                        first_round.fetch_add(1, Ordering::Relaxed);
                    }
                }
            })
        })
        .collect();
    let start = Instant::now();
    // Once every client was answered once, each turn holds all of them; SIGTERM right
    // after an answer then lands early in a turn.
    while first_round.load(Ordering::Relaxed) < clients {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the clients were not all answered"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let seen = answered.load(Ordering::Relaxed);
    while answered.load(Ordering::Relaxed) == seen {
        std::thread::sleep(Duration::from_millis(1));
    }
    let stopping = Instant::now();
    let (status, stderr) = server.terminate(Duration::from_secs(60)).expect("the server stops");
    let took = stopping.elapsed();
    threads.into_iter().for_each(|t| t.join().unwrap());
    assert!(status.success(), "{stderr}");
    // One heavy request is about 0.25 s here; the turn it interrupted held 23 more.
    assert!(
        took < Duration::from_secs(2),
        "SIGTERM took {took:?} amid {clients} clients' heavy requests"
    );
    remove_prefix_leftovers(options.iox2_prefix.as_deref().unwrap());
}

/// One client could fill the server's table of wake tags with made-up tags, after
/// which no other client that blocks was ever woken (each of its requests then took
/// its own 10 ms timeout instead of microseconds).
#[test]
fn a_client_making_up_wake_tags_cannot_keep_the_others_from_being_woken() {
    let (_server, service, options) = server("wake-flood", &["--max-clients", "4"]);
    drop(PlantClient::connect_with(&service, options.clone()).unwrap());
    let session = resolve_session(options.iox2_prefix.as_deref()).unwrap();
    let step_port = |node: &Node<ipc::Service>| {
        let name = ServiceName::new(&step_service_name(&service)).unwrap();
        let svc = node
            .service_builder(&name)
            .request_response::<StepRequest, StepResponse>()
            .open()
            .unwrap();
        svc.client_builder().create().unwrap()
    };
    let ask = |port: &attitude_ipc::service::StepClientPort, tag: u64| {
        let mut r = StepRequest::new(StepKind::GetOutputs);
        r.wake = Wake {
            wake: 1,
            reserved: 0,
            client_tag: tag,
        };
        let pending = port.send_copy(r).unwrap();
        let start = Instant::now();
        while pending.receive().unwrap().is_none() {
            assert!(start.elapsed() < Duration::from_secs(10), "no answer");
        }
    };
    // The flooder: 40 made-up tags, over the table's 16 (4 per client).
    let flooder = create_node(&session, "wake-flooder").unwrap();
    let flooder_port = step_port(&flooder);
    for tag in 1..=40u64 {
        ask(&flooder_port, tag.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    }
    // An honest blocking client: its own wake event, and one request.
    let honest = create_node(&session, "honest-client").unwrap();
    let tag = 0x5eed_0000_0000_0001;
    let name = ServiceName::new(&wake_service_name(&service, tag)).unwrap();
    let event = honest
        .service_builder(&name)
        .event()
        .max_notifiers(2)
        .max_listeners(1)
        .create()
        .unwrap();
    let listener = event.listener_builder().create().unwrap();
    let honest_port = step_port(&honest);
    ask(&honest_port, tag);
    let mut woken = false;
    let _ = listener.timed_wait(|_| woken = true, Duration::from_secs(5));
    assert!(
        woken,
        "the honest client was never woken after another filled the wake table"
    );
    drop((flooder_port, honest_port, listener, event));
    drop((flooder, honest));
}

/// `--max-clients` was unbounded: iceoryx2 sizes shared memory by it, and 1e8
/// crashed the server with SIGBUS, leaving 40 GB of sparse segments in /dev/shm.
#[test]
fn an_absurd_max_clients_is_refused_with_a_sentence() {
    let prefix = unique_prefix("max-clients");
    let service = unique_service("max-clients");
    let out = Command::new(SERVER)
        .args([
            "--service",
            &service,
            "--iox2-prefix",
            &prefix,
            "--exit-after-idle",
            "0.1",
            "--max-clients",
            "5000",
        ])
        .output()
        .unwrap();
    remove_prefix_leftovers(&prefix);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "--max-clients 5000 was accepted: {err}");
    assert!(err.contains("--max-clients") && err.contains("1..=1024"), "{err}");
    let refused = attitude_ipc::serve(
        &attitude_ipc::ServerOptions {
            max_clients: 5000,
            ..attitude_ipc::ServerOptions::new(&service)
        },
        |_| {},
    );
    let e = refused.expect_err("the library refuses it too").to_string();
    assert!(e.contains("1 to 1024 clients"), "{e}");
}

/// A long XDG_RUNTIME_DIR (here 50 bytes) made every server fail with iceoryx2's
/// "ResourceCreationFailed" and a sentence blaming another server: the event sockets
/// in the session directory had paths longer than a Unix socket takes.
#[test]
fn a_long_runtime_directory_is_not_used_for_the_session() {
    let runtime = std::path::PathBuf::from(format!(
        "/tmp/attitude-a-rather-long-runtime-directory-{:06}",
        std::process::id()
    ));
    std::fs::create_dir_all(&runtime).unwrap();
    std::fs::set_permissions(&runtime, std::os::unix::fs::PermissionsExt::from_mode(0o700)).unwrap();
    let prefix = unique_prefix("long-runtime");
    let out = Command::new(SERVER)
        .env("XDG_RUNTIME_DIR", &runtime)
        .args([
            "--service",
            &unique_service("long-runtime"),
            "--iox2-prefix",
            &prefix,
            "--exit-after-idle",
            "0.2",
        ])
        .output()
        .unwrap();
    let used = runtime.join("attitude-iox2").exists();
    let _ = std::fs::remove_dir_all(&runtime);
    remove_prefix_leftovers(&prefix);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!used, "the session directory was put where its sockets do not fit");
}

/// A step whose client timed out while the server was stopped (SIGSTOP) was carried
/// out when the server resumed: the client was told it failed, and the plant moved.
/// Now the request carries its deadline and is dropped once it has passed.
#[test]
fn a_step_whose_client_gave_up_while_the_server_was_stopped_is_not_carried_out() {
    let (server, service, options) = server("stopped", &[]);
    let quick = ClientOptions {
        deadline: Duration::from_millis(300),
        ..options.clone()
    };
    let mut client = PlantClient::connect_with(&service, quick).unwrap();
    let mut plant = client.create_plant(&PlantSpec::model(MODEL)).unwrap();
    client.step(&mut plant, &[], 0.01).unwrap();
    let t = plant.time_s();
    let pid = server.id().to_string();
    let kill = |signal: &str| assert!(Command::new("kill").args([signal, &pid]).status().unwrap().success());
    kill("-STOP");
    let lost = client.step(&mut plant, &[], 0.01);
    kill("-CONT");
    assert!(lost.is_err(), "a step answered by a stopped server: {lost:?}");
    assert_eq!(plant.time_s(), t, "the client's plant moved on a failed step");
    std::thread::sleep(Duration::from_millis(100));
    client.get_outputs(&mut plant).unwrap();
    assert_eq!(plant.time_s(), t, "the step the client gave up on was carried out");
    client.step(&mut plant, &[], 0.01).unwrap();
    assert!(plant.time_s() > t, "the plant did not step after the server resumed");
}

/// Nodes that open the service up to its limit made the next client's connection
/// fail as "the server speaks another protocol version"; the cause is that the
/// service has as many nodes as it was made for (ExceedsMaxNumberOfNodes).
#[test]
fn a_node_flood_is_named_for_its_cause() {
    let (_server, service, options) = server("node-flood", &["--max-clients", "1"]);
    drop(PlantClient::connect_with(&service, options.clone()).unwrap());
    let session = resolve_session(options.iox2_prefix.as_deref()).unwrap();
    let name = ServiceName::new(&step_service_name(&service)).unwrap();
    let mut flood = Vec::new();
    let refused = loop {
        assert!(flood.len() < 64, "64 nodes opened a service made for 1 client");
        let node = create_node(&session, "node-flooder").unwrap();
        let opened = node
            .service_builder(&name)
            .request_response::<StepRequest, StepResponse>()
            .open();
        match opened {
            Ok(svc) => flood.push((node, svc)),
            Err(_) => {
                break PlantClient::connect_with(&service, options.clone())
                    .err()
                    .expect("a client beyond the nodes");
            }
        }
    };
    let m = refused.to_string();
    assert!(
        m.contains("ExceedsMaxNumberOfNodes") && !m.contains("protocol version"),
        "{m}"
    );
}
