//! Server and client lifecycle: one server per service, and the plants of a
//! controller that crashed are destroyed by the server.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use attitude_ipc::PlantClient;
use attitude_ipc::payload::{PlantRequest, RequestKind, Status};
use common::{CONTROLLER, ProcessGuard, SERVER, unique_service};

/// Whether plant 1 (the first id a fresh server gives out) exists, by a probe that
/// changes nothing: a step with no inputs, refused as "wrong input count" if it does.
fn first_plant_exists(client: &mut PlantClient) -> bool {
    let mut probe = PlantRequest::new(RequestKind::Step);
    probe.plant_id = 1;
    probe.h_s = 0.01;
    Status::from_code(client.raw_request(&probe).unwrap().status) != Some(Status::UnknownPlant)
}

/// Waits until the controller has created its plant.
fn wait_for_first_plant(client: &mut PlantClient) {
    let start = Instant::now();
    while !first_plant_exists(client) {
        assert!(start.elapsed() < Duration::from_secs(20), "the controller never created its plant");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_second_server_on_the_same_service_refuses_to_start() {
    let service = unique_service("second");
    let _first = ProcessGuard::server(&service);
    // Wait until the first server serves, so the second one meets it.
    let client = PlantClient::connect(&service).expect("the first server is up");
    let out = Command::new(SERVER).args(["--service", &service, "--exit-after-idle", "5"]).output().unwrap();
    assert!(!out.status.success(), "a second server started");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("another server"), "{stderr}");
    drop(client);
}

#[test]
fn plants_of_a_killed_controller_are_destroyed() {
    let service = unique_service("orphan");
    let _server = ProcessGuard::server_with(&service, &["--max-plants", "1"]);
    let controller = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "100000"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut controller = ProcessGuard::of(controller);
    let mut client = PlantClient::connect(&service).expect("connects");
    wait_for_first_plant(&mut client);

    // The controller dies; the server notices within a cleanup interval (1 s).
    controller.kill_hard();
    let killed = Instant::now();
    while first_plant_exists(&mut client) {
        assert!(killed.elapsed() < Duration::from_secs(10), "the dead controller's plant was never destroyed");
        std::thread::sleep(Duration::from_millis(20));
    }
    // Its slot is free again.
    client.create_plant("RigidSpacecraft", &[], None).expect("the released slot can be used");
}

#[test]
fn sigterm_stops_a_busy_server_cleanly_and_the_controller_reports_it() {
    let service = unique_service("sigterm");
    let mut server = ProcessGuard::server(&service);
    let controller = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "100000", "--deadline-ms", "500"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut controller = ProcessGuard::of(controller);
    // Wait until the controller is stepping (its plant exists), then stop the server.
    let mut client = PlantClient::connect(&service).expect("connects");
    wait_for_first_plant(&mut client);
    drop(client);
    let stopping = Instant::now();
    let (status, stderr) = server.terminate(Duration::from_secs(5)).expect("the busy server stops on SIGTERM");
    assert!(status.success(), "server exit {status:?}: {stderr}");
    assert!(stderr.contains("stopped on a signal"), "{stderr}");
    assert!(stopping.elapsed() < Duration::from_secs(2), "stopping took {:?}", stopping.elapsed());

    // The controller's next step fails with a sentence instead of hanging.
    let child = controller.child.take().unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("attitude-pd-controller: the step failed"), "{err}");
}
