//! The plant server: one iceoryx2 request-response service, busy-polled, answering
//! every client in lockstep from one [`PlantTable`].
//!
//! Busy polling is what makes iceoryx2 fast here (≈3 µs round trips against ≈20-30 µs
//! with event wake-ups), but an idle spinner burns a core. So the loop spins while
//! requests arrive and, after [`ServerOptions::spin_before_sleep`] without one, sleeps
//! [`ServerOptions::idle_sleep`] between polls. The first request after an idle spell
//! pays that sleep once; a controller stepping in lockstep keeps the server spinning.
//!
//! The loop checks for SIGINT/SIGTERM through `node.wait` (which installs iceoryx2's
//! handler), so the server ends cleanly and removes its resources; and it
//! periodically removes the resources of dead nodes (crashed clients) and destroys the
//! plants of clients that are gone.

use std::fmt::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use iceoryx2::node::{NodeCreationFailure, NodeWaitFailure};
use iceoryx2::port::ReceiveError;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::request_response::RequestResponseOpenOrCreateError;
use iceoryx2::service::port_factory::server::ServerCreateError;

use crate::payload::{MessageWriter, PlantRequest, PlantResponse, Status};
use crate::plants::PlantTable;
use crate::service::{IOX2_PREFIX, PlantServerPort, iceoryx2_config_with_prefix, limits};

/// How a server runs.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    /// iceoryx2 service name.
    pub service: String,
    /// Most clients (controllers) connected at once.
    pub max_clients: usize,
    /// Most plants alive at once.
    pub max_plants: usize,
    /// Spin this long after the last request before sleeping between polls.
    pub spin_before_sleep: Duration,
    /// Sleep between polls once idle.
    pub idle_sleep: Duration,
    /// Remove dead nodes' resources this often.
    pub cleanup_interval: Duration,
    /// Exit (cleanly) after this long without a request; `None` runs until a signal.
    pub exit_after_idle: Option<Duration>,
    /// iceoryx2 file prefix; clients must use the same one.
    pub iox2_prefix: String,
}

impl ServerOptions {
    /// Defaults for `service`.
    pub fn new(service: &str) -> Self {
        ServerOptions {
            service: service.to_string(),
            max_clients: limits::DEFAULT_CLIENTS,
            max_plants: 1024,
            spin_before_sleep: Duration::from_millis(10),
            idle_sleep: Duration::from_micros(50),
            cleanup_interval: Duration::from_secs(1),
            exit_after_idle: None,
            iox2_prefix: IOX2_PREFIX.to_string(),
        }
    }
}

/// Why the server could not start or had to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeError {
    /// The service name is not a valid iceoryx2 service name.
    InvalidServiceName,
    /// The iceoryx2 prefix is not a valid file name.
    InvalidPrefix,
    /// The iceoryx2 node could not be created.
    Node(NodeCreationFailure),
    /// The service could not be created or opened (another iceoryx2 version, or a
    /// service of the same name with other types or too few client slots).
    Service(RequestResponseOpenOrCreateError),
    /// The server port could not be created (another server is already serving).
    Port(ServerCreateError),
}

impl std::fmt::Display for ServeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServeError::InvalidServiceName => write!(f, "the service name is not a valid iceoryx2 service name"),
            ServeError::InvalidPrefix => write!(f, "the iceoryx2 prefix is not a valid file name"),
            ServeError::Node(e) => write!(f, "the iceoryx2 node could not be created: {e:?}"),
            ServeError::Service(e) => write!(f, "the service could not be created or opened: {e:?}"),
            ServeError::Port(e) => {
                write!(f, "the server port could not be created (is another server running?): {e:?}")
            }
        }
    }
}

impl std::error::Error for ServeError {}

/// Why a server that ran stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// SIGINT or SIGTERM.
    Signal,
    /// No request for [`ServerOptions::exit_after_idle`].
    Idle,
}

/// Counters a server keeps, reported when it stops.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ServerStats {
    /// Requests answered (including rejected ones).
    pub requests: u64,
    /// Responses that could not be sent (the client was gone).
    pub send_failures: u64,
    /// Receive calls that failed (a connection could not be set up).
    pub receive_failures: u64,
    /// Dead nodes whose resources were removed.
    pub cleanups: u64,
    /// Plants destroyed because the client that created them was gone.
    pub orphans_released: u64,
}

/// Serves until a signal or idleness stops it. `on_ready` runs once the server port
/// exists, so a caller can tell clients to start.
pub fn serve(options: &ServerOptions, on_ready: impl FnOnce()) -> Result<(StopReason, ServerStats), ServeError> {
    let name: ServiceName = options.service.as_str().try_into().map_err(|_| ServeError::InvalidServiceName)?;
    let node = NodeBuilder::new()
        .config(&iceoryx2_config_with_prefix(&options.iox2_prefix).ok_or(ServeError::InvalidPrefix)?)
        .name(&"attitude-plant-server".try_into().expect("a valid node name"))
        .create::<ipc::Service>()
        .map_err(ServeError::Node)?;
    let service = node
        .service_builder(&name)
        .request_response::<PlantRequest, PlantResponse>()
        .max_active_requests_per_client(limits::ACTIVE_REQUESTS_PER_CLIENT)
        .max_response_buffer_size(limits::RESPONSE_BUFFER)
        .max_servers(limits::SERVERS)
        .max_clients(options.max_clients)
        .max_nodes(options.max_clients + limits::EXTRA_NODES)
        .open_or_create()
        .map_err(ServeError::Service)?;
    let server: PlantServerPort = service.server_builder().create().map_err(ServeError::Port)?;
    let mut table = PlantTable::new(options.max_plants);
    let mut live_clients: Vec<u128> = Vec::with_capacity(options.max_clients);
    let mut stats = ServerStats::default();
    // Installs iceoryx2's SIGINT/SIGTERM handler before the first request.
    if node.wait(Duration::ZERO).is_err() {
        return Ok((StopReason::Signal, stats));
    }
    on_ready();

    let mut last_request = Instant::now();
    let mut last_cleanup = Instant::now();
    let mut polls: u32 = 0;
    loop {
        let mut answered = false;
        loop {
            match server.receive() {
                Ok(Some(active)) => {
                    let request: &PlantRequest = &active;
                    let mut response = PlantResponse::answering(request);
                    let owner = active.origin().value();
                    // Plants catch model panics themselves; this catches our own bugs, so
                    // that one bad request cannot take every controller's plant down.
                    let handled = catch_unwind(AssertUnwindSafe(|| table.handle_from(owner, request, &mut response)));
                    if handled.is_err() {
                        response = PlantResponse::answering(request);
                        response.status = Status::Internal as u32;
                        let _ = write!(
                            MessageWriter::new(&mut response.message),
                            "The server failed internally while answering this request."
                        );
                    }
                    // A client that vanished mid-request is its own problem, not the server's.
                    if active.send_copy(response).is_err() {
                        stats.send_failures += 1;
                    }
                    stats.requests += 1;
                    answered = true;
                }
                Ok(None) => break,
                Err(ReceiveError::ExceedsMaxBorrows | ReceiveError::ConnectionFailure(_)) => {
                    stats.receive_failures += 1;
                    break;
                }
            }
        }
        polls = polls.wrapping_add(1);
        if answered {
            // Reading the clock costs ~25 ns; only do it when something changed.
            last_request = Instant::now();
        }
        // Signals, idleness and cleanup every 64 polls (a few µs when idle, every 64
        // requests when busy, so a controller that never pauses cannot block SIGTERM).
        if !polls.is_multiple_of(64) {
            if !answered {
                core::hint::spin_loop();
            }
            continue;
        }
        match node.wait(Duration::ZERO) {
            Ok(()) => {}
            Err(NodeWaitFailure::TerminationRequest | NodeWaitFailure::Interrupt) => {
                return Ok((StopReason::Signal, stats));
            }
        }
        let now = Instant::now();
        let idle = now - last_request;
        if let Some(limit) = options.exit_after_idle
            && idle >= limit
        {
            return Ok((StopReason::Idle, stats));
        }
        if now - last_cleanup >= options.cleanup_interval {
            let state = node.try_cleanup_dead_nodes();
            stats.cleanups += state.cleanups;
            // Clients that crashed are gone from the service after the cleanup above;
            // clients that disconnected are gone already. Their plants go with them.
            live_clients.clear();
            service.dynamic_config().list_clients(|c| {
                live_clients.push(c.client_id.value());
                CallbackProgression::Continue
            });
            stats.orphans_released += table.release_orphans(|owner| live_clients.contains(&owner)) as u64;
            last_cleanup = now;
        }
        if idle >= options.spin_before_sleep {
            // Sleeping through node.wait also wakes on SIGINT (EINTR).
            if node.wait(options.idle_sleep).is_err() {
                return Ok((StopReason::Signal, stats));
            }
        }
    }
}
