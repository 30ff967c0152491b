//! One test per defect found by trying to break the server, each written before its
//! fix and seen failing (`hostile.rs` has the next round, `second_user.rs` the
//! sessions of several users).

mod common;

use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use attitude_ipc::payload::{
    ControlKind, ControlRequest, ControlResponse, NamedValue, Status, StepKind, StepRequest, StepResponse, encode_name,
};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use common::{CONTROLLER, ProcessGuard, remove_prefix_leftovers, unique_prefix, unique_service};

const MODEL: &str = "RigidSpacecraft";

fn create_request(model: &[u8], overrides: &[(&[u8], f64)]) -> ControlRequest {
    let mut r = ControlRequest::new(ControlKind::Create);
    r.model[..model.len()].copy_from_slice(model);
    for (slot, (name, value)) in r.overrides.iter_mut().zip(overrides) {
        let mut n = [0u8; 32];
        n[..name.len()].copy_from_slice(name);
        *slot = NamedValue { name: n, value: *value };
    }
    r.n_overrides = overrides.len() as u32;
    r
}

/// Two or more busy clients kept the server's inner receive loop going, so
/// SIGTERM, dead-node cleanup and orphan release waited until they stopped.
#[test]
fn signals_and_cleanup_run_while_six_clients_keep_the_server_busy() {
    // A prefix of its own: a process is killed here, and no other test's nodes share it.
    let prefix = unique_prefix("busy");
    let service = unique_service("busy");
    let options = ClientOptions {
        iox2_prefix: Some(prefix.clone()),
        ..ClientOptions::default()
    };
    // Room for the six busy clients' plants and the controller's, and no more.
    let mut server = ProcessGuard::server_with(&service, &["--max-plants", "7", "--iox2-prefix", &prefix]);
    drop(PlantClient::connect_with(&service, options.clone()).expect("the server is up"));
    let stop = Arc::new(AtomicBool::new(false));
    let busy: Vec<_> = (0..6)
        .map(|_| {
            let (service, prefix, stop) = (service.clone(), prefix.clone(), stop.clone());
            std::thread::spawn(move || pipelining_client(&service, &prefix, &stop))
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    // A controller takes the last plant and dies; its plant must come back under load.
    let mut controller = ProcessGuard::of(
        Command::new(CONTROLLER)
            .args(["--service", &service, "--duration", "100000", "--iox2-prefix", &prefix])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    // The controller's plant is the server's seventh: wait for its telemetry.
    wait_for_telemetry_of_plant(&service, &prefix, 7, &mut controller);
    let mut probe = PlantClient::connect_with(&service, options).unwrap();
    controller.kill_hard();
    let killed = Instant::now();
    let plant = loop {
        if let Ok(p) = probe.create_plant(&PlantSpec::model(MODEL)) {
            break p;
        }
        assert!(
            killed.elapsed() < Duration::from_secs(5),
            "the dead controller's plant was not released under load"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    probe.destroy(plant).unwrap();
    drop(probe);

    let stopping = Instant::now();
    let (status, stderr) = server
        .terminate(Duration::from_secs(20))
        .expect("the server stops on SIGTERM");
    let took = stopping.elapsed();
    stop.store(true, Ordering::Relaxed);
    busy.into_iter().for_each(|t| t.join().unwrap());
    remove_prefix_leftovers(&prefix);
    assert!(status.success(), "{stderr}");
    assert!(took < Duration::from_secs(1), "SIGTERM took {took:?} under load");
}

/// Waits until the server publishes a step of plant `number`.
fn wait_for_telemetry_of_plant(service: &str, prefix: &str, number: u64, controller: &mut ProcessGuard) {
    use attitude_ipc::service::{create_node, resolve_session, telemetry_service_name};
    use attitude_ipc::telemetry::TelemetrySample;
    use iceoryx2::prelude::*;
    let node = create_node(&resolve_session(Some(prefix)).unwrap(), "telemetry-probe").unwrap();
    let name = ServiceName::new(&telemetry_service_name(service)).unwrap();
    let topic = node
        .service_builder(&name)
        .publish_subscribe::<TelemetrySample>()
        .open()
        .unwrap();
    let subscriber = topic.subscriber_builder().create().unwrap();
    let start = Instant::now();
    loop {
        while let Some(s) = subscriber.receive().unwrap() {
            if s.plant == number {
                return;
            }
        }
        if start.elapsed() > Duration::from_secs(10) {
            let (_, err) = controller.terminate(Duration::from_secs(1)).unwrap_or_default();
            panic!("plant {number} never stepped: {err}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A client that keeps two requests in flight (the service allows two per client),
/// so the server always finds one pending, for at most 20 s.
fn pipelining_client(service: &str, prefix: &str, stop: &AtomicBool) {
    use attitude_ipc::service::{control_service_name, create_node, resolve_session, step_service_name};
    use iceoryx2::prelude::*;
    let node = create_node(&resolve_session(Some(prefix)).unwrap(), "pipelining-client").unwrap();
    let open = |name: String| ServiceName::new(&name).unwrap();
    let control = node
        .service_builder(&open(control_service_name(service)))
        .request_response::<ControlRequest, ControlResponse>()
        .open()
        .unwrap();
    let step_service = node
        .service_builder(&open(step_service_name(service)))
        .request_response::<StepRequest, StepResponse>()
        .open()
        .unwrap();
    let control_client = control.client_builder().create().unwrap();
    let client = step_service.client_builder().create().unwrap();
    let create = create_request(MODEL.as_bytes(), &[]);
    let pending = control_client.send_copy(create).unwrap();
    let handle = loop {
        if let Some(r) = pending.receive().unwrap() {
            break r.handle;
        }
    };
    drop(pending);
    let mut step = StepRequest::new(StepKind::Step);
    step.handle = handle;
    // Long enough steps (about 1 ms each) that the other clients' next requests are
    // always waiting when one is answered.
    step.h_s = 10.0;
    let mut in_flight = std::collections::VecDeque::new();
    let start = Instant::now();
    while !stop.load(Ordering::Relaxed) && start.elapsed() < Duration::from_secs(20) {
        while in_flight.len() < 2 {
            match client.send_copy(step) {
                Ok(p) => in_flight.push_back(p),
                Err(_) => return,
            }
        }
        let front = in_flight.front().unwrap();
        let connected = front.is_connected();
        // Receive after the connection check: the server answers before it lets go.
        match front.receive() {
            Ok(Some(_)) => {
                in_flight.pop_front();
            }
            Ok(None) if connected => {}
            _ => return,
        }
    }
}

/// Plant ids were sequential and any client could step or destroy another
/// client's plant.
#[test]
fn plant_handles_are_unguessable_and_checked_against_their_owner() {
    let service = unique_service("owner");
    let _server = ProcessGuard::server(&service);
    let mut alice = PlantClient::connect(&service).unwrap();
    let mut mallory = PlantClient::connect(&service).unwrap();
    let mut a = alice.create_plant(&PlantSpec::model(MODEL)).unwrap();
    let b = alice.create_plant(&PlantSpec::model(MODEL)).unwrap();
    // Neither small nor consecutive: the high half of the handles differ.
    assert!(
        (a.handle() ^ b.handle()) >> 32 != 0,
        "handles {} and {} are guessable",
        a.handle(),
        b.handle()
    );
    let mut step = StepRequest::new(StepKind::Step);
    step.handle = a.handle();
    step.h_s = 0.01;
    let r = mallory.raw_step(&step).unwrap();
    assert_eq!(
        Status::from_code(r.status),
        Some(Status::UnknownPlant),
        "a foreign client stepped the plant"
    );
    let mut destroy = ControlRequest::new(ControlKind::Destroy);
    destroy.handle = a.handle();
    let r = mallory.raw_control(&destroy).unwrap();
    assert_eq!(
        Status::from_code(r.status),
        Some(Status::UnknownPlant),
        "a foreign client destroyed the plant"
    );
    alice.step(&mut a, &[0.0; 3], 0.01).expect("the owner still steps it");
}

/// One request could run a million internal steps; one client could take
/// every plant.
#[test]
fn the_work_of_one_request_and_the_plants_of_one_client_are_bounded() {
    let service = unique_service("bounds");
    let _server = ProcessGuard::server_with(&service, &["--max-plants-per-client", "2", "--max-step-s", "10"]);
    let mut client = PlantClient::connect(&service).unwrap();
    let mut p = client.create_plant(&PlantSpec::model(MODEL)).unwrap();
    let _q = client.create_plant(&PlantSpec::model(MODEL)).unwrap();
    let err = client
        .create_plant(&PlantSpec::model(MODEL))
        .expect_err("a third plant is over the quota");
    assert!(err.to_string().contains("2 plants"), "{err}");
    let err = client
        .step(&mut p, &[0.0; 3], 1e5)
        .expect_err("a step of 1e5 s is beyond the bound");
    assert!(err.to_string().contains("10 s"), "{err}");
}

/// Names that are not UTF-8 were cut at the first bad byte and accepted.
#[test]
fn names_that_are_not_utf8_are_invalid_arguments() {
    let service = unique_service("utf8");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).unwrap();
    let r = client
        .raw_control(&create_request(b"RigidSpacecraft\xff", &[]))
        .unwrap();
    assert_eq!(
        Status::from_code(r.status),
        Some(Status::InvalidArgument),
        "{}",
        r.message()
    );
    let r = client
        .raw_control(&create_request(b"RigidSpacecraft", &[(b"J_xx\xff", 4000.0)]))
        .unwrap();
    assert_eq!(
        Status::from_code(r.status),
        Some(Status::InvalidArgument),
        "{}",
        r.message()
    );
    let mut describe = ControlRequest::new(ControlKind::Describe);
    describe.model = encode_name("RigidSpacecraft").unwrap();
    describe.model[3] = 0xc3; // a lone lead byte
    let r = client.raw_control(&describe).unwrap();
    assert_eq!(
        Status::from_code(r.status),
        Some(Status::InvalidArgument),
        "{}",
        r.message()
    );
}

/// Floats were printed in full (1e-300 as ~300 digits) and the message was
/// cut mid-number.
#[test]
fn messages_print_short_numbers_and_end_as_a_sentence() {
    let service = unique_service("short");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).unwrap();
    let overrides: &[(&[u8], f64)] = &[(b"q1", 1e-300), (b"q2", 0.0), (b"q3", 0.0), (b"q4", -2.5e-301)];
    let r = client
        .raw_control(&create_request(b"RigidSpacecraft", overrides))
        .unwrap();
    let m = r.message();
    assert_eq!(Status::from_code(r.status), Some(Status::InvalidState), "{m}");
    assert!(m.contains("1e-300") && m.contains("-2.5e-301"), "{m}");
    assert!(m.ends_with('.') && !m.ends_with(".."), "{m}");
}

/// "1 plants", messages ending "..", `--duration 0` printing NaN and
/// `--deadline-ms 0` accepted.
#[test]
fn small_ones() {
    let service = unique_service("small");
    let _server = ProcessGuard::server_with(&service, &["--max-plants", "1"]);
    let mut client = PlantClient::connect(&service).unwrap();
    let _p = client.create_plant(&PlantSpec::model(MODEL)).unwrap();
    let err = client.create_plant(&PlantSpec::model(MODEL)).unwrap_err().to_string();
    assert!(err.contains("1 plant") && !err.contains("1 plants"), "{err}");

    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--deadline-ms", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "--deadline-ms 0 was accepted");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--deadline-ms") && err.contains("not in 1.."), "{err}");

    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "0"])
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("NaN"), "{text}");

    // A refusal relayed by the controller ends with exactly one period.
    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--step", "0.01"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && !err.contains(".."), "{err}");
    drop(client);
}
