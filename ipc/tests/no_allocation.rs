//! A step allocates nothing in this crate's code: not in the request handler, not in
//! the client, not in the server loop. Counted by a global allocator that records
//! allocations made on threads that opted in (tests run in parallel threads).
//!
//! iceoryx2 0.10 itself allocates one small `Rc` per loan (`ChunkMutSharedState::new`
//! under `Client::loan_uninit` and `ActiveRequest::loan_uninit`, and one for the
//! `ActiveRequest`): 1 per request in the client and 2 in the server. Those are
//! pinned exactly, so any allocation this crate adds to the hot path fails here.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use attitude_ipc::payload::{
    ControlKind, ControlRequest, ControlResponse, StepKind, StepRequest, StepResponse, encode_name,
};
use attitude_ipc::plants::{Limits, PlantTable};
use attitude_ipc::server::{ServerOptions, serve};
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
    /// This thread's allocations go to [`SERVER_COUNT`], readable from other threads.
    static SERVER_THREAD: Cell<bool> = const { Cell::new(false) };
}

static SERVER_COUNT: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|n| n.set(n.get() + 1));
        }
        if SERVER_THREAD.with(|c| c.get()) {
            SERVER_COUNT.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn start_counting() {
    COUNT.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
}

fn stop_counting() -> u64 {
    COUNTING.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

fn torque(k: usize) -> [f64; 3] {
    [(k as f64 * 0.1).sin(), 0.5, -0.25]
}

#[test]
fn the_request_handler_steps_without_allocating() {
    let mut table = PlantTable::new(Limits::default());
    let mut create = ControlRequest::new(ControlKind::Create);
    create.model = encode_name("RigidSpacecraft").unwrap();
    let mut resp = Box::new(ControlResponse::answering(&create));
    table.handle_control(1, &create, &mut resp);
    let mut step = StepRequest::new(StepKind::Step);
    step.handle = resp.handle;
    step.h_s = 0.01;
    step.n_inputs = 3;
    start_counting();
    for k in 0..1000 {
        step.inputs[..3].copy_from_slice(&torque(k));
        let mut resp = StepResponse::answering(&step);
        table.handle_step(1, &step, &mut resp);
        assert_eq!(resp.status, 0, "{}", resp.message());
        // The next step starts where this one ended.
        step.t_start_s = resp.t_s;
    }
    assert_eq!(stop_counting(), 0);
}

/// Runs a server thread that counts its allocations into [`SERVER_COUNT`] and a
/// client that counts its own, and returns both for `steps` steps after `warmup`
/// steps. The warm-up keeps connection setup out (a server retries connecting a
/// client that is still being created, allocating on each try).
fn server_and_client_allocations(warmup: usize, steps: usize) -> (u64, u64) {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let service = format!("attitude/test/noalloc/{}-{t}", std::process::id());
    let (ready_tx, ready_rx) = mpsc::channel();
    let server_service = service.clone();
    let server = std::thread::spawn(move || {
        let mut options = ServerOptions::new(&server_service);
        options.exit_after_idle = Some(Duration::from_millis(300));
        // No dead-node cleanup during the run: it is periodic housekeeping, not a step.
        options.cleanup_interval = Duration::from_secs(3600);
        serve(&options, |_| {
            SERVER_THREAD.with(|c| c.set(true));
            ready_tx.send(()).unwrap();
        })
        .expect("serves");
    });
    ready_rx.recv().unwrap();
    let mut client = PlantClient::connect_with(&service, ClientOptions::default()).unwrap();
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    for k in 0..warmup {
        client.step(&mut plant, &torque(k), 0.01).unwrap();
    }
    // Lockstep: once a response is here, the server has made that request's allocations.
    let server_before = SERVER_COUNT.load(Ordering::SeqCst);
    start_counting();
    for k in 0..steps {
        client.step(&mut plant, &torque(k), 0.01).unwrap();
    }
    let client_count = stop_counting();
    let server_count = SERVER_COUNT.load(Ordering::SeqCst) - server_before;
    client.destroy(plant).unwrap();
    drop(client);
    server.join().unwrap();
    (server_count, client_count)
}

/// Heap allocations iceoryx2 0.10 makes per request-response round trip, per side.
const IOX2_CLIENT_ALLOCATIONS_PER_REQUEST: u64 = 1;
const IOX2_SERVER_ALLOCATIONS_PER_REQUEST: u64 = 2;

#[test]
fn client_and_server_loop_add_no_allocation_to_iceoryx2s() {
    let (server, client) = server_and_client_allocations(100, 1000);
    assert_eq!(
        client,
        1000 * IOX2_CLIENT_ALLOCATIONS_PER_REQUEST,
        "client allocations in 1000 steps"
    );
    assert_eq!(
        server,
        1000 * IOX2_SERVER_ALLOCATIONS_PER_REQUEST,
        "server allocations in 1000 steps"
    );
}
