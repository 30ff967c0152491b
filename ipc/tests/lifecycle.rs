//! Server and client lifecycle: one server per service; the plants of a controller
//! that crashed are destroyed by the server; SIGINT and SIGTERM stop a busy server
//! cleanly, leaving nothing of its own in /dev/shm or the iceoryx2 root.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use attitude_ipc::session::{euid, remove_prefix_leftovers, session_with_prefix};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use common::{CONTROLLER, ProcessGuard, SERVER, unique_prefix, unique_service};

const MODEL: &str = "RigidSpacecraft";

#[test]
fn a_second_server_on_the_same_service_refuses_to_start() {
    let service = unique_service("second");
    let _first = ProcessGuard::server(&service);
    // Wait until the first server serves, so the second one meets it.
    let client = PlantClient::connect(&service).expect("the first server is up");
    let out = Command::new(SERVER)
        .args(["--service", &service, "--exit-after-idle", "5"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "a second server started");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("another server"), "{stderr}");
    drop(client);
}

/// Waits until the server publishes a step of any plant of `service` in the session
/// of `prefix`: the controller has created its plant and steps it. (Probing by
/// creating plants of our own would take the one free slot just when the controller
/// asks for it, and the controller then exits refused.)
fn wait_for_a_step(service: &str, prefix: &str) {
    use attitude_ipc::service::{create_node, resolve_session, telemetry_service_name};
    use attitude_ipc::telemetry::TelemetrySample;
    use iceoryx2::prelude::*;
    let node = create_node(&resolve_session(Some(prefix)).unwrap(), "telemetry-probe").unwrap();
    let name = ServiceName::new(&telemetry_service_name(service)).unwrap();
    let start = Instant::now();
    let topic = loop {
        if let Ok(t) = node
            .service_builder(&name)
            .publish_subscribe::<TelemetrySample>()
            .open()
        {
            break t;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the server never offered telemetry"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let subscriber = topic.subscriber_builder().create().unwrap();
    while subscriber.receive().unwrap().is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the controller never stepped its plant"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn plants_of_a_killed_controller_are_reclaimed() {
    // A prefix of its own, so that no other test's processes share the session.
    let prefix = unique_prefix("orphan");
    let service = unique_service("orphan");
    let _server = ProcessGuard::server_with(&service, &["--max-plants", "1", "--iox2-prefix", &prefix]);
    let controller = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "100000", "--iox2-prefix", &prefix])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut controller = ProcessGuard::of(controller);
    let options = ClientOptions {
        iox2_prefix: Some(prefix.clone()),
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(&service, options).expect("connects");
    wait_for_a_step(&service, &prefix);

    // The controller dies; the server notices at its next cleanup (every 1 s) and
    // removes the dead node's plant then: within two seconds on a quiet machine
    // (ipc/README.md), longer on a loaded one. The bound only keeps a failure from
    // hanging.
    controller.kill_hard();
    let killed = Instant::now();
    let plant = loop {
        if let Ok(p) = client.create_plant(&PlantSpec::model(MODEL)) {
            break p;
        }
        assert!(
            killed.elapsed() < Duration::from_secs(30),
            "the dead controller's plant was not reclaimed within 30 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    client.destroy(plant).unwrap();
    drop(client);
    drop(_server);
    remove_prefix_leftovers(&prefix);
}

/// The files of `prefix` in /dev/shm.
fn shm_files(prefix: &str) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .filter(|n| n.starts_with(prefix))
                .collect()
        })
        .unwrap_or_default()
}

/// The files under the session root that belong to `prefix`.
fn root_files(prefix: &str) -> Vec<String> {
    let root = session_with_prefix(prefix).unwrap().root;
    let mut found = Vec::new();
    let mut stack = vec![root];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            if e.file_name().to_string_lossy().starts_with(prefix) {
                found.push(p.display().to_string());
            }
        }
    }
    found
}

#[test]
fn sigterm_and_sigint_stop_a_busy_server_cleanly_and_leave_nothing_behind() {
    for signal in ["-TERM", "-INT"] {
        let service = unique_service("signal");
        let prefix = unique_prefix("signal");
        let mut server = ProcessGuard::server_with(&service, &["--iox2-prefix", &prefix]);
        let controller = Command::new(CONTROLLER)
            .args([
                "--service",
                &service,
                "--iox2-prefix",
                &prefix,
                "--duration",
                "100000",
                "--deadline-ms",
                "500",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut controller = ProcessGuard::of(controller);
        let options = ClientOptions {
            iox2_prefix: Some(prefix.clone()),
            ..ClientOptions::default()
        };
        let mut probe = PlantClient::connect_with(&service, options).expect("connects");
        // Wait until the controller steps: the server then sends telemetry-free steps.
        std::thread::sleep(Duration::from_millis(300));
        let _ = probe.create_plant(&PlantSpec::model(MODEL)).unwrap();
        drop(probe);
        let stopping = Instant::now();
        let (status, stderr) = server
            .signal(signal, Duration::from_secs(5))
            .expect("the busy server stops on the signal");
        assert!(status.success(), "server exit {status:?}: {stderr}");
        assert!(stderr.contains("stopped on a signal"), "{stderr}");
        assert!(
            stopping.elapsed() < Duration::from_secs(1),
            "stopping took {:?}",
            stopping.elapsed()
        );

        // The controller's next step fails with a sentence instead of hanging.
        let out = controller.child.take().unwrap().wait_with_output().unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("attitude-pd-controller: the step failed") && err.trim_end().ends_with('.'),
            "{err}"
        );
        assert!(!err.contains(".."), "{err}");

        // Nothing is left but iceoryx2's management segment of the prefix (kept by
        // design: it numbers the nodes of every later process of the prefix).
        let left: Vec<String> = shm_files(&prefix)
            .into_iter()
            .filter(|n| !n.ends_with(".global_mgmt"))
            .collect();
        assert!(left.is_empty(), "left in /dev/shm: {left:?}");
        let left = root_files(&prefix);
        assert!(left.is_empty(), "left in the iceoryx2 root: {left:?}");
        let mgmt = shm_files(&prefix);
        for name in &mgmt {
            use std::os::unix::fs::MetadataExt;
            let m = std::fs::metadata(format!("/dev/shm/{name}")).unwrap();
            assert_eq!(
                (m.mode() & 0o077, m.uid()),
                (0, euid()),
                "{name} is open to other users"
            );
        }
        remove_prefix_leftovers(&prefix);
    }
}
