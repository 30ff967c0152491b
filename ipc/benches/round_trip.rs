//! Round-trip latency of one plant step (set inputs, step, get outputs) for
//! RigidSpacecraft, in one run: the plant server in each waiting mode, a bare
//! iceoryx2 ping-pong of the same payload sizes (a server that only echoes), and a
//! Unix-domain-socket round trip of the same bytes running the same request handler;
//! then plants stepped per second, one request per step and in batches.
//!
//! Run with `cargo bench -p attitude-ipc --bench round_trip`. Environment: `STEPS`
//! (default 50000), `WARMUP` (default 5000). Not a pass/fail test: it prints a table.

use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use attitude_ipc::payload::{
    ControlKind, ControlRequest, ControlResponse, StepKind, StepRequest, StepResponse, encode_name,
};
use attitude_ipc::plants::{Limits, PlantTable};
use attitude_ipc::server::{ServerOptions, serve};
use attitude_ipc::service::{WaitMode, create_node, resolve_session};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
use iceoryx2::prelude::*;

const MODEL: &str = "RigidSpacecraft";
const H_S: f64 = 0.01;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// A small torque that changes every step, so the plant cannot reuse its derivative.
fn torque(k: usize) -> [f64; 3] {
    let s = (k as f64 * 0.01).sin();
    [s, -0.5 * s, 0.25]
}

struct Summary {
    name: String,
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
}

fn summarize(name: impl Into<String>, mut ns: Vec<u64>) -> Summary {
    ns.sort_unstable();
    let at = |p: f64| ns[((p * ns.len() as f64).ceil() as usize).clamp(1, ns.len()) - 1] as f64 / 1e3;
    Summary {
        name: name.into(),
        p50: at(0.50),
        p99: at(0.99),
        p999: at(0.999),
        max: *ns.last().unwrap() as f64 / 1e3,
    }
}

fn unique(tag: &str) -> String {
    static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    format!("attitude/bench/{tag}/{}-{n}", std::process::id())
}

// The payloads are #[repr(C)] with only integers, floats and byte arrays and no
// padding (pinned by static assertions in payload.rs), so every byte is defined and
// every byte pattern is a valid value: viewing them as bytes is sound.
fn bytes_of<T: Copy>(v: &T) -> &[u8] {
    unsafe { std::slice::from_raw_parts((v as *const T).cast::<u8>(), size_of::<T>()) }
}
fn bytes_of_mut<T: Copy>(v: &mut T) -> &mut [u8] {
    unsafe { std::slice::from_raw_parts_mut((v as *mut T).cast::<u8>(), size_of::<T>()) }
}

fn create_plant(table: &mut PlantTable) -> u64 {
    let mut create = ControlRequest::new(ControlKind::Create);
    create.model = encode_name(MODEL).unwrap();
    let mut resp = Box::new(ControlResponse::answering(&create));
    table.handle_control(1, &create, &mut resp);
    resp.handle
}

fn step_request(handle: u64, k: usize) -> StepRequest {
    let mut r = StepRequest::new(StepKind::Step);
    r.handle = handle;
    r.h_s = H_S;
    r.n_inputs = 3;
    r.inputs[..3].copy_from_slice(&torque(k));
    r.seq = k as u64;
    r
}

/// The plant step with outputs alone, in process: the floor under every transport.
fn bench_in_process(warmup: usize, steps: usize) -> Summary {
    let mut table = PlantTable::new(Limits::default());
    let handle = create_plant(&mut table);
    let mut ns = Vec::with_capacity(steps);
    for k in 0..warmup + steps {
        let req = step_request(handle, k);
        let start = Instant::now();
        let mut resp = StepResponse::answering(&req);
        table.handle_step(1, &req, &mut resp);
        std::hint::black_box(&resp);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
    }
    summarize("in process: step + outputs, no transport", ns)
}

fn bench_server(warmup: usize, steps: usize, server_wait: WaitMode, client_wait: WaitMode) -> Summary {
    let service = unique("server");
    let (ready_tx, ready_rx) = mpsc::channel();
    let server_service = service.clone();
    let server = std::thread::spawn(move || {
        let mut options = ServerOptions::new(&server_service);
        options.wait = server_wait;
        options.spin = Duration::from_micros(200);
        options.exit_after_idle = Some(Duration::from_millis(500));
        serve(&options, |_| ready_tx.send(()).unwrap()).expect("the server runs");
    });
    ready_rx.recv().unwrap();
    let options = ClientOptions {
        wait: client_wait,
        ..ClientOptions::default()
    };
    let mut client = PlantClient::connect_with(&service, options).expect("connects");
    let mut plant = client.create_plant(&PlantSpec::model(MODEL)).expect("creates");
    let mut ns = Vec::with_capacity(steps);
    for k in 0..warmup + steps {
        let u = torque(k);
        let start = Instant::now();
        let y = client.step(&mut plant, &u, H_S).expect("steps");
        std::hint::black_box(y);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
    }
    client.destroy(plant).unwrap();
    drop(client);
    server.join().unwrap();
    let name = |m: WaitMode| match m {
        WaitMode::BusyPoll => "busy-poll",
        WaitMode::Blocking => "blocking",
        WaitMode::Hybrid => "hybrid",
    };
    summarize(
        format!("plant server, {} / {}", name(server_wait), name(client_wait)),
        ns,
    )
}

/// A bare iceoryx2 request-response ping-pong with the step service's payload types
/// and sizes: the server copies the request's seq into a response and sends it.
fn bench_bare_iceoryx2(warmup: usize, steps: usize) -> Summary {
    let service = unique("bare");
    let (ready_tx, ready_rx) = mpsc::channel();
    let server_service = service.clone();
    let total = warmup + steps;
    let server = std::thread::spawn(move || {
        let node = create_node(&resolve_session(None).unwrap(), "bare-server").unwrap();
        let svc = node
            .service_builder(&ServiceName::new(&server_service).unwrap())
            .request_response::<StepRequest, StepResponse>()
            .open_or_create()
            .unwrap();
        let server = svc.server_builder().create().unwrap();
        ready_tx.send(()).unwrap();
        let mut answered = 0;
        while answered < total {
            if let Some(active) = server.receive().unwrap() {
                let mut loan = active.loan_uninit().unwrap();
                let r = loan.payload_mut().write(StepResponse::answering(&active));
                r.n_outputs = 23;
                // SAFETY: written in full just above.
                unsafe { loan.assume_init() }.send().unwrap();
                answered += 1;
            }
        }
    });
    ready_rx.recv().unwrap();
    let node = create_node(&resolve_session(None).unwrap(), "bare-client").unwrap();
    let svc = node
        .service_builder(&ServiceName::new(&service).unwrap())
        .request_response::<StepRequest, StepResponse>()
        .open_or_create()
        .unwrap();
    let client = svc.client_builder().create().unwrap();
    let mut ns = Vec::with_capacity(steps);
    for k in 0..total {
        let req = step_request(1, k);
        let start = Instant::now();
        let pending = client.send_copy(req).unwrap();
        let out: StepResponse = loop {
            if let Some(r) = pending.receive().unwrap() {
                break *r;
            }
        };
        std::hint::black_box(&out);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
    }
    server.join().unwrap();
    summarize("bare iceoryx2 ping-pong, same payloads", ns)
}

/// The UDS server: reads a request, runs the same handler, writes the response.
fn uds_serve(mut stream: UnixStream, spin: bool) {
    stream.set_nonblocking(spin).unwrap();
    let mut table = PlantTable::new(Limits::default());
    let handle = create_plant(&mut table);
    let mut req = StepRequest::new(StepKind::Step);
    loop {
        if !read_all(&mut stream, bytes_of_mut(&mut req)) {
            return;
        }
        req.handle = handle;
        let mut resp = StepResponse::answering(&req);
        table.handle_step(1, &req, &mut resp);
        write_all(&mut stream, bytes_of(&resp));
    }
}

/// read_exact that also works on a non-blocking socket by spinning; false on EOF.
fn read_all(stream: &mut UnixStream, mut buf: &mut [u8]) -> bool {
    while !buf.is_empty() {
        match stream.read(buf) {
            Ok(0) => return false,
            Ok(n) => buf = &mut buf[n..],
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::hint::spin_loop(),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => panic!("read failed: {e}"),
        }
    }
    true
}

fn write_all(stream: &mut UnixStream, mut buf: &[u8]) {
    while !buf.is_empty() {
        match stream.write(buf) {
            Ok(n) => buf = &buf[n..],
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::hint::spin_loop(),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => panic!("write failed: {e}"),
        }
    }
}

fn bench_uds(warmup: usize, steps: usize, spin: bool, name: &'static str) -> Summary {
    let path = std::env::temp_dir().join(format!("attitude-bench-{}-{}.sock", std::process::id(), spin));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path).unwrap();
    let server = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        uds_serve(stream, spin);
    });
    let mut stream = UnixStream::connect(&path).unwrap();
    stream.set_nonblocking(spin).unwrap();
    let mut resp = StepResponse::answering(&StepRequest::new(StepKind::Step));
    let mut ns = Vec::with_capacity(steps);
    for k in 0..warmup + steps {
        let req = step_request(0, k);
        let start = Instant::now();
        write_all(&mut stream, bytes_of(&req));
        assert!(read_all(&mut stream, bytes_of_mut(&mut resp)));
        std::hint::black_box(&resp);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
        assert_eq!((resp.seq, resp.status), (req.seq, 0), "{}", resp.message());
    }
    drop(stream);
    server.join().unwrap();
    let _ = std::fs::remove_file(&path);
    summarize(name, ns)
}

/// Plants stepped per second through one busy-polled server: `plants` plants, one
/// request per step, or one batch request per round of all plants.
fn plants_per_second(plants: usize, rounds: usize, batch: bool) -> f64 {
    let service = unique("throughput");
    let (ready_tx, ready_rx) = mpsc::channel();
    let server_service = service.clone();
    let server = std::thread::spawn(move || {
        let mut options = ServerOptions::new(&server_service);
        options.wait = WaitMode::BusyPoll;
        options.telemetry = false;
        options.exit_after_idle = Some(Duration::from_millis(500));
        serve(&options, |_| ready_tx.send(()).unwrap()).expect("the server runs");
    });
    ready_rx.recv().unwrap();
    let mut client = PlantClient::connect(&service).expect("connects");
    let mut handles: Vec<_> = (0..plants)
        .map(|_| client.create_plant(&PlantSpec::model(MODEL)).unwrap())
        .collect();
    let start = Instant::now();
    for k in 0..rounds {
        let u = torque(k);
        if batch {
            let inputs: Vec<&[f64]> = vec![&u[..]; plants];
            let mut refs: Vec<&mut _> = handles.iter_mut().collect();
            client.batch_step(&mut refs, &inputs, H_S).unwrap();
        } else {
            for h in handles.iter_mut() {
                client.step(h, &u, H_S).unwrap();
            }
        }
    }
    let rate = (plants * rounds) as f64 / start.elapsed().as_secs_f64();
    drop(client);
    server.join().unwrap();
    rate
}

fn main() {
    // Quiet iceoryx2's "no config file" warning.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let warmup = env_usize("WARMUP", 5000);
    let steps = env_usize("STEPS", 50_000);
    println!(
        "plant step round trip: {MODEL}, h = {H_S} s, {steps} steps after {warmup} warm-up; request {} B, response {} B; {} CPUs",
        size_of::<StepRequest>(),
        size_of::<StepResponse>(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let blocking_steps = steps.min(20_000);
    let results = [
        bench_in_process(warmup, steps),
        bench_bare_iceoryx2(warmup, steps),
        bench_server(warmup, steps, WaitMode::BusyPoll, WaitMode::BusyPoll),
        bench_server(warmup, steps, WaitMode::Hybrid, WaitMode::Hybrid),
        bench_server(warmup.min(2000), blocking_steps, WaitMode::Hybrid, WaitMode::Blocking),
        bench_server(warmup.min(2000), blocking_steps, WaitMode::Blocking, WaitMode::Blocking),
        bench_uds(warmup, steps, false, "UDS stream, blocking / blocking"),
        bench_uds(warmup, steps, true, "UDS stream, busy-poll / busy-poll"),
    ];
    println!();
    println!(
        "| {:<44} | {:>8} | {:>8} | {:>9} | {:>9} |",
        "round trip (server / client)", "p50 us", "p99 us", "p99.9 us", "max us"
    );
    println!("|{:-<46}|{:->10}|{:->10}|{:->11}|{:->11}|", "", "", "", "", "");
    for r in &results {
        println!(
            "| {:<44} | {:>8.2} | {:>8.2} | {:>9.2} | {:>9.1} |",
            r.name, r.p50, r.p99, r.p999, r.max
        );
    }
    println!();
    let rounds = env_usize("ROUNDS", 2000);
    for (plants, batch) in [(1, false), (16, false), (16, true), (64, true)] {
        let how = if batch {
            "one batch request per round"
        } else {
            "one request per step"
        };
        println!(
            "plants stepped per second, {plants} plants, {how}: {:.0}",
            plants_per_second(plants, rounds, batch)
        );
    }
}
