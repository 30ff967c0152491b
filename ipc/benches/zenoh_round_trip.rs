//! Round trip of one plant step (set inputs, step, get outputs of RigidSpacecraft) over
//! Zenoh between two network namespaces of this machine, beside the same server's
//! local (iceoryx2) round trip, with every remote step compared bit for bit with an
//! in-process twin.
//!
//! The benchmark makes the namespaces itself (`ip netns add`, a veth pair with
//! 10.231.0.1 and 10.231.0.2), so it needs root; it removes them when it ends, also
//! on a failure. The server (`attitude-plant-server --zenoh-listen tcp/10.231.0.1:PORT`)
//! runs in namespace A; the Zenoh client is this program again, run in namespace B.
//! Rows: the server's three waiting modes over TCP, TLS and QUIC with the hybrid server, and
//! for reference the local client and a Zenoh client on 127.0.0.1 in namespace A.
//!
//! Run with `cargo bench -p attitude-ipc --features zenoh --bench zenoh_round_trip`.
//! Environment: `STEPS` (default 20000), `WARMUP` (default 2000). Not a pass/fail
//! test: it prints a table and the machine's load before and after.

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../tests/common/network.rs"]
mod network;

use std::process::{Command, Stdio};
use std::time::Instant;

use attitude_ipc::zenoh::{ZenohClient, ZenohOptions};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use common::{ProcessGuard, SERVER, reference_plant, unique_prefix, unique_service};
use network::{Certificates, TempFile, certificates, free_tcp_port, free_udp_port};

const MODEL: &str = "RigidSpacecraft";
const H_S: f64 = 0.01;
const USER: &str = "bench";
const PASSWORD: &str = "a password for the benchmark";
const ADDRESS_A: &str = "10.231.0.1";

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// A small torque that changes every step, so the plant cannot reuse its derivative.
fn torque(k: usize) -> [f64; 3] {
    let s = (k as f64 * 0.01).sin();
    [s, -0.5 * s, 0.25]
}

/// Round-trip percentiles \[us\] and how many steps differed from the twin.
#[derive(Debug, Clone, Copy)]
struct Summary {
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
    steps: usize,
    differing: usize,
}

impl Summary {
    fn of(mut ns: Vec<u64>, differing: usize) -> Self {
        ns.sort_unstable();
        let at = |p: f64| ns[((p * ns.len() as f64).ceil() as usize).clamp(1, ns.len()) - 1] as f64 / 1e3;
        Summary {
            p50: at(0.50),
            p99: at(0.99),
            p999: at(0.999),
            max: *ns.last().unwrap() as f64 / 1e3,
            steps: ns.len(),
            differing,
        }
    }

    /// One line another process of this program parses back.
    fn line(&self) -> String {
        format!(
            "SUMMARY {} {} {} {} {} {}",
            self.p50, self.p99, self.p999, self.max, self.steps, self.differing
        )
    }

    fn parse(text: &str) -> Option<Self> {
        let line = text.lines().find(|l| l.starts_with("SUMMARY "))?;
        let f: Vec<f64> = line.split_whitespace().skip(1).filter_map(|w| w.parse().ok()).collect();
        (f.len() == 6).then(|| Summary {
            p50: f[0],
            p99: f[1],
            p999: f[2],
            max: f[3],
            steps: f[4] as usize,
            differing: f[5] as usize,
        })
    }
}

/// Steps a plant `warmup + steps` times through `step`, timing the last `steps` and
/// comparing every one with the in-process twin.
fn measure(warmup: usize, steps: usize, mut step: impl FnMut(&[f64]) -> Vec<f64>) -> Summary {
    let (mut twin, _) = reference_plant(MODEL, &[]);
    let mut want = vec![0.0; twin.description().states.len() + twin.description().outputs.len()];
    let mut ns = Vec::with_capacity(steps);
    let mut differing = 0;
    for k in 0..warmup + steps {
        let u = torque(k);
        let t0 = Instant::now();
        let got = step(&u);
        let dt = t0.elapsed();
        twin.set_inputs(&u).unwrap();
        twin.step(H_S).unwrap();
        twin.all_outputs(&mut want);
        if got.iter().zip(&want).any(|(g, w)| g.to_bits() != w.to_bits()) || got.len() != want.len() {
            differing += 1;
        }
        if k >= warmup {
            ns.push(dt.as_nanos() as u64);
        }
    }
    Summary::of(ns, differing)
}

/// The client side, run in a namespace: `--zenoh-client LOCATOR SERVICE [CA]`.
fn run_client(args: &[String]) {
    // RUST_LOG=zenoh=debug shows why a link closed, when one does.
    zenoh::try_init_log_from_env();
    let (warmup, steps) = (env_usize("WARMUP", 2000), env_usize("STEPS", 20000));
    let mut options = ZenohOptions::new(&args[0])
        .with_service(&args[1])
        .with_credentials(USER, PASSWORD);
    if let Some(ca) = args.get(2) {
        options = options.with_tls_root_ca(ca);
    }
    let mut client = ZenohClient::connect_with(options).expect("connects over Zenoh");
    let mut plant = client.create_plant(&PlantSpec::model(MODEL)).expect("creates");
    let mut k = 0;
    let summary = measure(warmup, steps, |u| {
        k += 1;
        match client.step(&mut plant, u, H_S) {
            Ok(y) => y.to_vec(),
            Err(e) => {
                // One line the parent reports, instead of a table without this row.
                println!("failed at step {k}: {e}");
                std::process::exit(1);
            }
        }
    });
    println!("{}", summary.line());
}

/// Two network namespaces joined by a veth pair, removed on drop.
struct Namespaces {
    a: String,
    b: String,
}

impl Namespaces {
    fn create() -> Self {
        let tag = std::process::id() % 100_000;
        let (a, b) = (format!("att-za-{tag}"), format!("att-zb-{tag}"));
        let namespaces = Namespaces { a, b };
        let (va, vb) = (format!("vza{tag}"), format!("vzb{tag}"));
        ip(&["netns", "add", &namespaces.a]);
        ip(&["netns", "add", &namespaces.b]);
        ip(&["link", "add", &va, "type", "veth", "peer", "name", &vb]);
        ip(&["link", "set", &va, "netns", &namespaces.a]);
        ip(&["link", "set", &vb, "netns", &namespaces.b]);
        for (ns, dev, addr) in [
            (&namespaces.a, &va, format!("{ADDRESS_A}/30")),
            (&namespaces.b, &vb, "10.231.0.2/30".to_string()),
        ] {
            ip(&["-n", ns, "addr", "add", &addr, "dev", dev]);
            ip(&["-n", ns, "link", "set", dev, "up"]);
            ip(&["-n", ns, "link", "set", "lo", "up"]);
        }
        namespaces
    }

    fn command(&self, ns: &str, program: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns, program]);
        c
    }
}

impl Drop for Namespaces {
    fn drop(&mut self) {
        // Deleting a namespace deletes the veth end in it, and with it the pair.
        for ns in [&self.a, &self.b] {
            let _ = Command::new("ip").args(["netns", "del", ns]).status();
        }
    }
}

fn ip(args: &[&str]) {
    let ok = Command::new("ip").args(args).status().is_ok_and(|s| s.success());
    assert!(ok, "ip {args:?} failed");
}

/// A server in namespace A listening on `tcp/ADDRESS_A:P`, `tls/ADDRESS_A:P+1`... as
/// `listen` says, with `wait`.
struct Server {
    _process: ProcessGuard,
    service: String,
    prefix: String,
}

fn start_server(ns: &Namespaces, wait: &str, listen: &[String], tls: &Certificates, users: &TempFile) -> Server {
    let (service, prefix) = (unique_service("zenoh-bench"), unique_prefix("zenoh_bench"));
    let mut command = ns.command(&ns.a, SERVER);
    command.args([
        "--service",
        &service,
        "--iox2-prefix",
        &prefix,
        "--wait",
        wait,
        "--no-telemetry",
    ]);
    command.args(["--exit-after-idle", "60", "--zenoh-credentials", users.path()]);
    command.args([
        "--zenoh-tls-certificate",
        tls.server_certificate.path(),
        "--zenoh-tls-private-key",
        tls.server_key.path(),
    ]);
    for endpoint in listen {
        command.args(["--zenoh-listen", endpoint]);
    }
    let process = command.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let server = Server {
        _process: ProcessGuard::of_server_on(process, &prefix),
        service,
        prefix,
    };
    // The local services are up once a local client connects.
    drop(local_client(&server));
    server
}

fn local_client(server: &Server) -> PlantClient {
    let options = ClientOptions {
        iox2_prefix: Some(server.prefix.clone()),
        wait: attitude_ipc::WaitMode::Hybrid,
        ..ClientOptions::default()
    };
    PlantClient::connect_with(&server.service, options).expect("the server is up")
}

/// Runs the Zenoh client in namespace `in_ns` against `locator`: its summary, or what it
/// printed instead.
fn remote_client(
    ns: &Namespaces,
    in_ns: &str,
    locator: &str,
    service: &str,
    ca: Option<&TempFile>,
) -> Result<Summary, String> {
    let me = std::env::current_exe().unwrap();
    let mut command = ns.command(in_ns, me.to_str().unwrap());
    command.args(["--zenoh-client", locator, service]);
    if let Some(ca) = ca {
        command.arg(ca.path());
    }
    let out = command.stderr(Stdio::inherit()).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    Summary::parse(&text).ok_or_else(|| text.trim().to_string())
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn row(name: &str, summary: &Result<Summary, String>) {
    match summary {
        Ok(s) => println!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.0} | {} |",
            s.p50, s.p99, s.p999, s.max, s.differing
        ),
        Err(said) => println!("| {name} | {said} | | | | |"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    if let Some(at) = args.iter().position(|a| a == "--zenoh-client") {
        return run_client(&args[at + 1..]);
    }
    if attitude_ipc::session::euid() != 0 {
        println!("zenoh_round_trip: not run: network namespaces need root");
        return;
    }
    let (warmup, steps) = (env_usize("WARMUP", 2000), env_usize("STEPS", 20000));
    println!("load average before: {}", load());
    let ns = Namespaces::create();
    let tls = certificates("zenoh-bench", &[ADDRESS_A, "localhost"]);
    let users = TempFile::with("zenoh-bench", "users", &format!("{USER}:{PASSWORD}\n"));
    let (tcp_port, tls_port, quic_port) = (free_tcp_port(), free_tcp_port(), free_udp_port());
    let listen = [
        format!("tcp/{ADDRESS_A}:{tcp_port}"),
        format!("tls/{ADDRESS_A}:{tls_port}"),
        format!("tcp/127.0.0.1:{tcp_port}"),
        format!("quic/{ADDRESS_A}:{quic_port}"),
    ];
    println!(
        "\n{steps} round trips after {warmup} warm-up, {MODEL}, h = {H_S} s; every remote step compared with an in-process twin\n"
    );
    println!(
        "| round trip (server wait: where) | p50 µs | p99 µs | p99.9 µs | max µs | steps differing from the twin |"
    );
    println!("|---|---|---|---|---|---|");
    for wait in ["hybrid", "blocking", "busy-poll"] {
        let server = start_server(&ns, wait, &listen, &tls, &users);
        let tcp = remote_client(&ns, &ns.b, &listen[0], &server.service, None);
        row(&format!("{wait}: Zenoh TCP, namespace B to A"), &tcp);
        if wait == "hybrid" {
            let secure = remote_client(&ns, &ns.b, &listen[1], &server.service, Some(&tls.ca));
            row(&format!("{wait}: Zenoh TLS, namespace B to A"), &secure);
            let quic = remote_client(&ns, &ns.b, &listen[3], &server.service, Some(&tls.ca));
            row(&format!("{wait}: Zenoh QUIC, namespace B to A"), &quic);
            let loopback = remote_client(&ns, &ns.a, &listen[2], &server.service, None);
            row(&format!("{wait}: Zenoh TCP, 127.0.0.1 in namespace A"), &loopback);
        }
        let mut local = local_client(&server);
        let mut plant = local.create_plant(&PlantSpec::model(MODEL)).unwrap();
        let summary = Ok(measure(warmup, steps, |u| {
            local.step(&mut plant, u, H_S).unwrap().to_vec()
        }));
        row(
            &format!("{wait}: local iceoryx2 client (hybrid), same server"),
            &summary,
        );
    }
    println!("\nload average after: {}", load());
}
