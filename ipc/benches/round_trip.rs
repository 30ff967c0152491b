//! Round-trip latency of one plant step: iceoryx2 request-response (both sides
//! busy-polling) against a Unix-domain socket carrying the same request and
//! response bytes, with the same plant step on the server side, in one run.
//!
//! Run with `cargo bench -p attitude-ipc`. Environment: `STEPS` (default 50000),
//! `WARMUP` (default 5000). Not a pass/fail test: it prints a table.

use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use attitude_ipc::payload::{PlantRequest, PlantResponse, RequestKind, encode_name};
use attitude_ipc::plants::PlantTable;
use attitude_ipc::server::{ServerOptions, serve};
use attitude_ipc::{ClientOptions, PlantClient};

const MODEL: &str = "RigidSpacecraft";
const H_S: f64 = 0.01;
const REQUEST_BYTES: usize = size_of::<PlantRequest>();
const RESPONSE_BYTES: usize = size_of::<PlantResponse>();

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// A small torque that changes every step, so the plant cannot reuse its derivative.
fn torque(k: usize) -> [f64; 3] {
    let s = (k as f64 * 0.01).sin();
    [s, -0.5 * s, 0.25]
}

struct Summary {
    name: &'static str,
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
    mean: f64,
}

fn summarize(name: &'static str, mut ns: Vec<u64>) -> Summary {
    ns.sort_unstable();
    let at = |p: f64| ns[((p * ns.len() as f64).ceil() as usize).clamp(1, ns.len()) - 1] as f64 / 1e3;
    let mean = ns.iter().sum::<u64>() as f64 / ns.len() as f64 / 1e3;
    Summary { name, p50: at(0.50), p99: at(0.99), p999: at(0.999), max: *ns.last().unwrap() as f64 / 1e3, mean }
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

fn create_request() -> PlantRequest {
    let mut r = PlantRequest::new(RequestKind::CreatePlant);
    r.model = encode_name(MODEL).unwrap();
    r
}

fn step_request(plant_id: u64, k: usize) -> PlantRequest {
    let mut r = PlantRequest::new(RequestKind::Step);
    r.plant_id = plant_id;
    r.h_s = H_S;
    r.n_values = 3;
    r.values[..3].copy_from_slice(&torque(k));
    r.seq = k as u64;
    r
}

/// The plant step alone, in process: the floor under every transport.
fn bench_in_process(warmup: usize, steps: usize) -> Summary {
    let mut table = PlantTable::new(1);
    let create = create_request();
    let mut resp = PlantResponse::answering(&create);
    table.handle(&create, &mut resp);
    let id = resp.plant_id;
    let mut ns = Vec::with_capacity(steps);
    for k in 0..warmup + steps {
        let req = step_request(id, k);
        let start = Instant::now();
        let mut resp = PlantResponse::answering(&req);
        table.handle(&req, &mut resp);
        std::hint::black_box(&resp);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
    }
    summarize("in process (plant step only)", ns)
}

fn bench_iceoryx2(warmup: usize, steps: usize) -> Summary {
    let service = format!("attitude/bench/{}-{}", std::process::id(), Instant::now().elapsed().as_nanos());
    let (ready_tx, ready_rx) = mpsc::channel();
    let server_service = service.clone();
    let server = std::thread::spawn(move || {
        let mut options = ServerOptions::new(&server_service);
        options.exit_after_idle = Some(Duration::from_millis(500));
        serve(&options, || ready_tx.send(()).unwrap()).expect("the server runs");
    });
    ready_rx.recv().unwrap();
    let mut client = PlantClient::connect_with(&service, ClientOptions::default()).expect("connects");
    let mut plant = client.create_plant(MODEL, &[], None).expect("creates");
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
    client.destroy_plant(plant).unwrap();
    drop(client);
    server.join().unwrap();
    summarize("iceoryx2 req-resp, busy-poll / busy-poll", ns)
}

/// The UDS server: reads a request, runs the same handler, writes the response.
fn uds_serve(mut stream: UnixStream, spin: bool) {
    stream.set_nonblocking(spin).unwrap();
    let mut table = PlantTable::new(4);
    let mut req = PlantRequest::new(RequestKind::Step);
    loop {
        if !read_all(&mut stream, bytes_of_mut(&mut req)) {
            return;
        }
        let mut resp = PlantResponse::answering(&req);
        table.handle(&req, &mut resp);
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
    let create = create_request();
    let mut resp = PlantResponse::answering(&create);
    write_all(&mut stream, bytes_of(&create));
    assert!(read_all(&mut stream, bytes_of_mut(&mut resp)));
    assert_eq!(resp.status, 0);
    let id = resp.plant_id;
    let mut ns = Vec::with_capacity(steps);
    for k in 0..warmup + steps {
        let req = step_request(id, k);
        let start = Instant::now();
        write_all(&mut stream, bytes_of(&req));
        assert!(read_all(&mut stream, bytes_of_mut(&mut resp)));
        std::hint::black_box(&resp);
        if k >= warmup {
            ns.push(start.elapsed().as_nanos() as u64);
        }
        assert_eq!(resp.seq, req.seq);
    }
    drop(stream);
    server.join().unwrap();
    let _ = std::fs::remove_file(&path);
    summarize(name, ns)
}

fn main() {
    // Quiet iceoryx2's "no config file" warning.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let warmup = env_usize("WARMUP", 5000);
    let steps = env_usize("STEPS", 50_000);
    println!(
        "plant step round trip: {MODEL}, h = {H_S} s, {steps} steps after {warmup} warm-up; \
         request {REQUEST_BYTES} B, response {RESPONSE_BYTES} B; {} CPUs",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let results = [
        bench_in_process(warmup, steps),
        bench_iceoryx2(warmup, steps),
        bench_uds(warmup, steps, false, "UDS stream, blocking / blocking"),
        bench_uds(warmup, steps, true, "UDS stream, busy-poll / busy-poll"),
    ];
    println!();
    println!(
        "| {:<42} | {:>8} | {:>8} | {:>9} | {:>9} | {:>8} |",
        "transport (server / client)", "p50 us", "p99 us", "p99.9 us", "max us", "mean us"
    );
    println!("|{:-<44}|{:->10}|{:->10}|{:->11}|{:->11}|{:->10}|", "", "", "", "", "", "");
    for r in &results {
        println!(
            "| {:<42} | {:>8.2} | {:>8.2} | {:>9.2} | {:>9.1} | {:>8.2} |",
            r.name, r.p50, r.p99, r.p999, r.max, r.mean
        );
    }
}
