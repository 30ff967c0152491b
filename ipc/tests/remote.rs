//! The lockstep protocol over publish-subscribe (for the zenoh tunnel): every
//! catalog model steps through it exactly as in process, and a plant is checked
//! against its remote owner.
//!
//! Through the tunnel itself: `tunnel_between_two_network_namespaces` runs when the
//! tunnel binary is at `$ATTITUDE_ZENOH_TUNNEL` (build it with `cargo install
//! iceoryx2-integrations-zenoh-link-tunnel-cli@0.10.0`, about 400 crates) and the
//! test runs as root (it makes two network namespaces joined by a veth pair);
//! otherwise it prints why it did not run.

mod common;

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use attitude::models::CATALOG;
use attitude_ipc::payload::Status;
use attitude_ipc::remote::RemoteClient;
use attitude_ipc::session::euid;
use attitude_ipc::{ClientOptions, PlantSpec};
use common::{
    ProcessGuard, assert_bits_equal, reference_plant, remove_prefix_leftovers, unique_prefix, unique_service,
};

#[test]
fn every_model_steps_over_the_publish_subscribe_pair_as_in_process() {
    let service = unique_service("remote");
    let _server = ProcessGuard::server_with(&service, &["--remote"]);
    drop(attitude_ipc::PlantClient::connect(&service).expect("the server is up"));
    let mut client = RemoteClient::connect(&service, &ClientOptions::default()).unwrap();
    let mut intruder = RemoteClient::connect(&service, &ClientOptions::default()).unwrap();
    for entry in CATALOG {
        let d = entry.description;
        let mut plant = client.create_plant(&PlantSpec::model(d.name)).expect("creates");
        let (mut twin, y0) = reference_plant(d.name, &[]);
        assert_bits_equal("start", plant.outputs(), &y0);
        let mut y = y0.clone();
        for k in 0..100 {
            let u: Vec<f64> = (0..d.inputs.len()).map(|i| 0.01 * ((k + i) as f64).cos()).collect();
            let got = client.step(&mut plant, &u, 0.01).expect("steps").to_vec();
            twin.set_inputs(&u).unwrap();
            twin.step(0.01).unwrap();
            twin.all_outputs(&mut y);
            assert_bits_equal(&format!("{} step {k}", d.name), &got, &y);
        }
        let mut stolen = plant.clone();
        let err = intruder
            .step(&mut stolen, &vec![0.0; d.inputs.len()], 0.01)
            .unwrap_err();
        assert_eq!(err.status(), Some(Status::UnknownPlant), "{err}");
        client.destroy(plant).unwrap();
    }
}

/// The tunnel binary, if one was given.
fn tunnel_binary() -> Option<PathBuf> {
    std::env::var_os("ATTITUDE_ZENOH_TUNNEL")
        .map(PathBuf::from)
        .filter(|p| p.exists())
}

/// Two network namespaces joined by a veth pair, removed on drop.
struct Namespaces {
    a: String,
    b: String,
}

impl Namespaces {
    fn create() -> Self {
        let tag = std::process::id() % 100_000;
        let (a, b) = (format!("att-a-{tag}"), format!("att-b-{tag}"));
        let ip = |args: &[&str]| {
            let ok = Command::new("ip").args(args).status().is_ok_and(|s| s.success());
            assert!(ok, "ip {args:?} failed");
        };
        ip(&["netns", "add", &a]);
        ip(&["netns", "add", &b]);
        let (va, vb) = (format!("va{tag}"), format!("vb{tag}"));
        ip(&["link", "add", &va, "type", "veth", "peer", "name", &vb]);
        ip(&["link", "set", &va, "netns", &a]);
        ip(&["link", "set", &vb, "netns", &b]);
        for (ns, dev, addr) in [(&a, &va, "10.231.0.1/30"), (&b, &vb, "10.231.0.2/30")] {
            ip(&["-n", ns, "addr", "add", addr, "dev", dev]);
            ip(&["-n", ns, "link", "set", dev, "up"]);
            ip(&["-n", ns, "link", "set", "lo", "up"]);
        }
        Namespaces { a, b }
    }

    fn run(&self, ns: &str, program: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns, program]);
        c
    }
}

impl Drop for Namespaces {
    fn drop(&mut self) {
        for ns in [&self.a, &self.b] {
            let _ = Command::new("ip").args(["netns", "del", ns]).status();
        }
    }
}

#[test]
fn tunnel_between_two_network_namespaces() {
    let Some(tunnel) = tunnel_binary() else {
        println!("remote: the tunnel test did not run: set ATTITUDE_ZENOH_TUNNEL to an iox2-link-tunnel-zenoh binary");
        return;
    };
    if euid() != 0 {
        println!("remote: the tunnel test did not run: network namespaces need root");
        return;
    }
    let ns = Namespaces::create();
    // Host A: the server and a tunnel listening on its veth address; host B: a
    // tunnel connecting to it and the controller. Separate prefixes keep the two
    // "hosts" apart in /dev/shm, which network namespaces do not separate.
    let (prefix_a, prefix_b) = (unique_prefix("host_a"), unique_prefix("host_b"));
    let service = unique_service("tunnel");
    let server = ns
        .run(&ns.a, common::SERVER)
        .args([
            "--service",
            &service,
            "--iox2-prefix",
            &prefix_a,
            "--remote",
            "--exit-after-idle",
            "60",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let _server = ProcessGuard::of(server);
    // Each tunnel reads its iceoryx2 configuration (the session's root, its host's
    // prefix) from ./config/iceoryx2.toml and its zenoh configuration from -z.
    let root = attitude_ipc::session::session_with_prefix(&prefix_a).unwrap().root;
    let dirs = RemovedOnDrop(std::cell::RefCell::new(Vec::new()));
    let spawn_tunnel = |ns_name: &str, prefix: &str, zenoh: &str| {
        let dir = common::unique_path("tunnel", "d");
        std::fs::create_dir_all(dir.join("config")).unwrap();
        let iox2 = format!("[global]\nroot-path = \"{}\"\nprefix = \"{prefix}\"\n", root.display());
        std::fs::write(dir.join("config/iceoryx2.toml"), iox2).unwrap();
        std::fs::write(dir.join("zenoh.json5"), zenoh).unwrap();
        dirs.0.borrow_mut().push(dir.clone());
        let mut c = ns.run(ns_name, tunnel.to_str().unwrap());
        c.args([
            "-z",
            "zenoh.json5",
            "--allow",
            &format!("{service}/*"),
            "--reactive",
            "--poll",
            "1",
        ])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
        ProcessGuard::of(c.spawn().unwrap())
    };
    let scouting = "scouting: { multicast: { enabled: false } }";
    let _tunnel_a = spawn_tunnel(
        &ns.a,
        &prefix_a,
        &format!("{{ mode: \"peer\", listen: {{ endpoints: [\"tcp/10.231.0.1:7447\"] }}, {scouting} }}"),
    );
    let _tunnel_b = spawn_tunnel(
        &ns.b,
        &prefix_b,
        &format!("{{ mode: \"peer\", connect: {{ endpoints: [\"tcp/10.231.0.1:7447\"] }}, {scouting} }}"),
    );
    let options = ClientOptions {
        iox2_prefix: Some(prefix_b.clone()),
        deadline: Duration::from_secs(2),
        ..ClientOptions::default()
    };
    let mut client = RemoteClient::connect(&service, &options).unwrap();
    let model = CATALOG[0].description.name;
    let start = Instant::now();
    let mut plant = loop {
        match client.create_plant(&PlantSpec::model(model)) {
            Ok(p) => break p,
            Err(e) if start.elapsed() < Duration::from_secs(30) => {
                let _ = e;
            }
            Err(e) => panic!("no answer through the tunnel: {e}"),
        }
    };
    let (mut twin, _) = reference_plant(model, &[]);
    let mut y = vec![0.0; plant.outputs().len()];
    let mut rtt = Vec::new();
    for k in 0..200 {
        let u: Vec<f64> = (0..plant.layout().n_inputs())
            .map(|i| 0.01 * ((k + i) as f64).sin())
            .collect();
        let t0 = Instant::now();
        let got = client
            .step(&mut plant, &u, 0.01)
            .expect("steps through the tunnel")
            .to_vec();
        rtt.push(t0.elapsed());
        twin.set_inputs(&u).unwrap();
        twin.step(0.01).unwrap();
        twin.all_outputs(&mut y);
        assert_bits_equal(&format!("step {k} through the tunnel"), &got, &y);
    }
    rtt.sort();
    println!(
        "remote: 200 round trips through the zenoh tunnel: p50 {:?}, p99 {:?}",
        rtt[100], rtt[198]
    );
    drop(client);
    remove_prefix_leftovers(&prefix_a);
    remove_prefix_leftovers(&prefix_b);
}

/// Directories removed when the test ends, also when it fails.
struct RemovedOnDrop(std::cell::RefCell<Vec<PathBuf>>);

impl Drop for RemovedOnDrop {
    fn drop(&mut self) {
        for d in self.0.borrow().iter() {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
