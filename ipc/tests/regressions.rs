//! One test per defect of issue 8 ("found by trying to break the server"), each
//! written before its fix and seen failing.

mod common;

use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use attitude_ipc::PlantClient;
use attitude_ipc::payload::{NamedValue, PlantRequest, PlantResponse, RequestKind, Status, encode_name};
use common::{CONTROLLER, ProcessGuard, unique_service};

const MODEL: &str = "RigidSpacecraft";

fn create_request(model: &[u8], overrides: &[(&[u8], f64)]) -> PlantRequest {
    let mut r = PlantRequest::new(RequestKind::CreatePlant);
    r.model[..model.len()].copy_from_slice(model);
    for (slot, (name, value)) in r.overrides.iter_mut().zip(overrides) {
        let mut n = [0u8; 32];
        n[..name.len()].copy_from_slice(name);
        *slot = NamedValue { name: n, value: *value };
    }
    r.n_overrides = overrides.len() as u32;
    r
}

/// Defect 1: two or more busy clients kept the server's inner receive loop going, so
/// SIGTERM, dead-node cleanup and orphan release waited until they stopped.
#[test]
fn signals_and_cleanup_run_while_six_clients_keep_the_server_busy() {
    let service = unique_service("busy");
    // Room for the six busy clients' plants and the controller's, and no more.
    let mut server = ProcessGuard::server_with(&service, &["--max-plants", "7"]);
    drop(PlantClient::connect(&service).expect("the server is up"));
    let stop = Arc::new(AtomicBool::new(false));
    let busy: Vec<_> = (0..6)
        .map(|_| {
            let (service, stop) = (service.clone(), stop.clone());
            std::thread::spawn(move || pipelining_client(&service, &stop))
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // A controller takes the last plant and dies; its plant must come back under load.
    let mut controller = ProcessGuard::of(
        Command::new(CONTROLLER)
            .args(["--service", &service, "--duration", "100000"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let mut probe = PlantClient::connect(&service).unwrap();
    let start = Instant::now();
    while probe.create_plant(MODEL, &[], None).is_ok_and(|p| probe.destroy_plant(p).is_ok()) {
        assert!(start.elapsed() < Duration::from_secs(10), "the controller never created its plant");
        std::thread::sleep(Duration::from_millis(10));
    }
    controller.kill_hard();
    let killed = Instant::now();
    let plant = loop {
        if let Ok(p) = probe.create_plant(MODEL, &[], None) {
            break p;
        }
        assert!(killed.elapsed() < Duration::from_secs(5), "the dead controller's plant was not released under load");
        std::thread::sleep(Duration::from_millis(20));
    };
    probe.destroy_plant(plant).unwrap();
    drop(probe);

    let stopping = Instant::now();
    let (status, stderr) = server.terminate(Duration::from_secs(20)).expect("the server stops on SIGTERM");
    let took = stopping.elapsed();
    stop.store(true, Ordering::Relaxed);
    busy.into_iter().for_each(|t| t.join().unwrap());
    assert!(status.success(), "{stderr}");
    assert!(took < Duration::from_secs(1), "SIGTERM took {took:?} under load");
}

/// A client that keeps two requests in flight (the service allows two per client),
/// so the server always finds one pending, for at most 20 s.
fn pipelining_client(service: &str, stop: &AtomicBool) {
    use iceoryx2::prelude::*;
    let node = NodeBuilder::new().config(&attitude_ipc::service::iceoryx2_config()).create::<ipc::Service>().unwrap();
    let name: ServiceName = service.try_into().unwrap();
    let svc = node.service_builder(&name).request_response::<PlantRequest, PlantResponse>().open().unwrap();
    let client = svc.client_builder().create().unwrap();
    let mut create = PlantRequest::new(RequestKind::CreatePlant);
    create.model = encode_name(MODEL).unwrap();
    let pending = client.send_copy(create).unwrap();
    let plant_id = loop {
        if let Some(r) = pending.receive().unwrap() {
            break r.plant_id;
        }
    };
    drop(pending);
    let mut step = PlantRequest::new(RequestKind::Step);
    step.plant_id = plant_id;
    // Long enough steps (about 1 ms each) that the other clients' next requests are
    // always waiting when one is answered.
    step.h_s = 10.0;
    step.n_values = 3;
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

/// Defect 2: plant ids were sequential and any client could step or destroy another
/// client's plant.
#[test]
fn plant_handles_are_unguessable_and_checked_against_their_owner() {
    let service = unique_service("owner");
    let _server = ProcessGuard::server(&service);
    let mut alice = PlantClient::connect(&service).unwrap();
    let mut mallory = PlantClient::connect(&service).unwrap();
    let a = alice.create_plant(MODEL, &[], None).unwrap();
    let b = alice.create_plant(MODEL, &[], None).unwrap();
    // Neither small nor consecutive: the high half of the handles differ.
    assert!((a.id() ^ b.id()) >> 32 != 0, "handles {} and {} are guessable", a.id(), b.id());
    let mut step = PlantRequest::new(RequestKind::Step);
    step.plant_id = a.id();
    step.h_s = 0.01;
    step.n_values = 3;
    let r = mallory.raw_request(&step).unwrap();
    assert_eq!(Status::from_code(r.status), Some(Status::UnknownPlant), "a foreign client stepped the plant");
    let mut destroy = PlantRequest::new(RequestKind::DestroyPlant);
    destroy.plant_id = a.id();
    let r = mallory.raw_request(&destroy).unwrap();
    assert_eq!(Status::from_code(r.status), Some(Status::UnknownPlant), "a foreign client destroyed the plant");
    let mut a = a;
    alice.step(&mut a, &[0.0; 3], 0.01).expect("the owner still steps it");
}

/// Defect 3: one request could run a million internal steps; one client could take
/// every plant.
#[test]
fn the_work_of_one_request_and_the_plants_of_one_client_are_bounded() {
    let service = unique_service("bounds");
    let _server = ProcessGuard::server_with(&service, &["--max-plants-per-client", "2", "--max-step-s", "10"]);
    let mut client = PlantClient::connect(&service).unwrap();
    let mut p = client.create_plant(MODEL, &[], None).unwrap();
    let _q = client.create_plant(MODEL, &[], None).unwrap();
    let err = client.create_plant(MODEL, &[], None).expect_err("a third plant is over the quota");
    assert!(err.to_string().contains("2 plants"), "{err}");
    let err = client.step(&mut p, &[0.0; 3], 1e5).expect_err("a step of 1e5 s is beyond the bound");
    assert!(err.to_string().contains("10 s"), "{err}");
}

/// Defect 5: names that are not UTF-8 were cut at the first bad byte and accepted.
#[test]
fn names_that_are_not_utf8_are_invalid_arguments() {
    let service = unique_service("utf8");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).unwrap();
    let r = client.raw_request(&create_request(b"RigidSpacecraft\xff", &[])).unwrap();
    assert_eq!(Status::from_code(r.status), Some(Status::InvalidArgument), "{}", r.message());
    let r = client.raw_request(&create_request(b"RigidSpacecraft", &[(b"J_xx\xff", 4000.0)])).unwrap();
    assert_eq!(Status::from_code(r.status), Some(Status::InvalidArgument), "{}", r.message());
    let mut describe = PlantRequest::new(RequestKind::Describe);
    describe.model = encode_name("RigidSpacecraft").unwrap();
    describe.model[3] = 0xc3; // a lone lead byte
    let r = client.raw_request(&describe).unwrap();
    assert_eq!(Status::from_code(r.status), Some(Status::InvalidArgument), "{}", r.message());
}

/// Defect 6: floats were printed in full (1e-300 as ~300 digits) and the message was
/// cut mid-number.
#[test]
fn messages_print_short_numbers_and_end_as_a_sentence() {
    let service = unique_service("short");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).unwrap();
    let overrides: &[(&[u8], f64)] = &[(b"q1", 1e-300), (b"q2", 0.0), (b"q3", 0.0), (b"q4", -2.5e-301)];
    let r = client.raw_request(&create_request(b"RigidSpacecraft", overrides)).unwrap();
    let m = r.message();
    assert_eq!(Status::from_code(r.status), Some(Status::InvalidState), "{m}");
    assert!(m.contains("1e-300") && m.contains("-2.5e-301"), "{m}");
    assert!(m.ends_with('.') && !m.ends_with(".."), "{m}");
}

/// Defect 7: "1 plants", messages ending "..", `--duration 0` printing NaN and
/// `--deadline-ms 0` accepted.
#[test]
fn small_ones() {
    let service = unique_service("small");
    let _server = ProcessGuard::server_with(&service, &["--max-plants", "1"]);
    let mut client = PlantClient::connect(&service).unwrap();
    let _p = client.create_plant(MODEL, &[], None).unwrap();
    let err = client.create_plant(MODEL, &[], None).unwrap_err().to_string();
    assert!(err.contains("1 plant") && !err.contains("1 plants"), "{err}");

    let out = Command::new(CONTROLLER).args(["--service", &service, "--deadline-ms", "0"]).output().unwrap();
    assert!(!out.status.success(), "--deadline-ms 0 was accepted");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--deadline-ms") && err.trim_end().ends_with('.') && !err.contains(".."), "{err}");

    let out = Command::new(CONTROLLER).args(["--service", &service, "--duration", "0"]).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!text.contains("NaN"), "{text}");

    // A refusal relayed by the controller ends with exactly one period.
    let out = Command::new(CONTROLLER).args(["--service", &service, "--step", "0.01"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && !err.contains(".."), "{err}");
    drop(client);
}
