//! Telemetry: `attitude-plant-monitor` follows every step of a controller's plant
//! and records exactly the outputs the controller got; a subscriber that never reads
//! does not slow or stop the loop.

mod common;

use std::fs::File;
use std::io::BufReader;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use attitude_ipc::record::read_record;
use attitude_ipc::service::{create_node, resolve_session, telemetry_service_name};
use attitude_ipc::telemetry::TelemetrySample;
use common::{CONTROLLER, MONITOR, ProcessGuard, unique_path, unique_service};
use iceoryx2::prelude::*;

/// Waits until `n` subscribers are on the service's telemetry topic.
fn wait_for_subscribers(service: &str, n: usize) {
    let node = create_node(&resolve_session(None).unwrap(), "telemetry-watch").unwrap();
    let name = ServiceName::new(&telemetry_service_name(service)).unwrap();
    let start = Instant::now();
    loop {
        if let Ok(topic) = node
            .service_builder(&name)
            .publish_subscribe::<TelemetrySample>()
            .open()
            && topic.dynamic_config().number_of_subscribers() >= n
        {
            // The server looks at the subscriber count every millisecond.
            std::thread::sleep(Duration::from_millis(20));
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the monitor never subscribed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn the_monitor_records_every_step_the_controller_saw() {
    let service = unique_service("telemetry");
    let _server = ProcessGuard::server(&service);
    drop(attitude_ipc::PlantClient::connect(&service).unwrap());
    let csv = unique_path("telemetry", "csv");
    let record = unique_path("telemetry-record", "csv");
    let monitor = Command::new(MONITOR)
        .args(["--service", &service, "--count", "200", "--duration", "60", "--csv"])
        .arg(&csv)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut monitor = ProcessGuard::of(monitor);
    wait_for_subscribers(&service, 1);
    // 200 steps of 10 ms, fewer than the monitor's buffer holds: the loop never waits
    // for telemetry, so a monitor given no CPU during a longer run (a loaded CI
    // machine) would lose the oldest by design, which another test covers.
    const { assert!(200 < attitude_ipc::service::limits::TELEMETRY_BUFFER) };
    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "2", "--step", "0.01", "--record"])
        .arg(&record)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = monitor.child.take().unwrap().wait_with_output().unwrap();
    let summary = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{summary}");
    assert!(summary.contains("200 samples received, 0 lost."), "{summary}");

    let steps = read_record(BufReader::new(File::open(&record).unwrap())).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let n_in = 3;
    assert_eq!(
        &header[3..],
        &steps.columns[n_in..].iter().map(String::as_str).collect::<Vec<_>>()[..]
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 200);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[1], "RigidSpacecraft");
        let t: f64 = row[2].parse().unwrap();
        assert_eq!(t.to_bits(), steps.rows[k][0].to_bits(), "time of sample {k}");
        for (i, v) in row[3..].iter().enumerate() {
            let v: f64 = v.parse().unwrap();
            assert_eq!(
                v.to_bits(),
                steps.rows[k][1 + n_in + i].to_bits(),
                "sample {k}, output {i}"
            );
        }
    }
    std::fs::remove_file(&csv).ok();
    std::fs::remove_file(&record).ok();
}

#[test]
fn a_subscriber_that_never_reads_does_not_block_the_loop() {
    let service = unique_service("stalled");
    let _server = ProcessGuard::server(&service);
    drop(attitude_ipc::PlantClient::connect(&service).unwrap());
    let node = create_node(&resolve_session(None).unwrap(), "stalled-subscriber").unwrap();
    let name = ServiceName::new(&telemetry_service_name(&service)).unwrap();
    let topic = node
        .service_builder(&name)
        .publish_subscribe::<TelemetrySample>()
        .open()
        .unwrap();
    let stalled = topic.subscriber_builder().create().unwrap();
    wait_for_subscribers(&service, 1);
    // 3000 steps, ten times the subscriber's buffer, and the loop never waits for it.
    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "30"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut kept = 0;
    let mut last = None;
    while let Some(s) = stalled.receive().unwrap() {
        kept += 1;
        last = Some(s.sample);
    }
    // It kept the newest samples (safe overflow) and lost the oldest.
    assert_eq!(kept, attitude_ipc::service::limits::TELEMETRY_BUFFER);
    assert!(last.unwrap() >= 2999, "the newest sample is {last:?}");
}
