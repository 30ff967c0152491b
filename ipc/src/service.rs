//! Where server and clients meet: the iceoryx2 configuration, the service names and
//! settings, and how each side waits, in one place so both sides agree.

use std::time::Duration;

use iceoryx2::config::Config;
use iceoryx2::port::client::Client;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};
use crate::session::{self, Session};

/// The service name the server and the controllers use when given none.
pub const DEFAULT_SERVICE: &str = "attitude/plant";

/// How one side of the service waits for the other.
///
/// Busy polling gives the lowest latency (a round trip of a few microseconds) at the
/// price of a core; blocking gives up the CPU and pays an event wake-up (tens of
/// microseconds here); the hybrid spins for a while and then blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WaitMode {
    /// Spin on the response (a client) or on the service (a server).
    BusyPoll,
    /// Block on an event until woken.
    Blocking,
    /// Spin for a while, then block.
    Hybrid,
}

/// Where to meet and how, as every binary takes it on the command line.
#[derive(Debug, Clone, clap::Args)]
pub struct ServiceArgs {
    /// iceoryx2 service name shared by the server and its controllers.
    #[arg(long, default_value = DEFAULT_SERVICE)]
    pub service: String,
    /// iceoryx2 file prefix (server and controllers must agree). By default each
    /// user has a private one (with the uid and a random token in it).
    #[arg(long)]
    pub iox2_prefix: Option<String>,
}

impl ServiceArgs {
    /// The session these arguments name: the user's own, with the given prefix if any.
    pub fn session(&self) -> Result<Session, String> {
        resolve_session(self.iox2_prefix.as_deref())
    }
}

/// The user's session, with `prefix` instead of the user's own prefix if given.
pub fn resolve_session(prefix: Option<&str>) -> Result<Session, String> {
    match prefix {
        Some(p) => session::session_with_prefix(p),
        None => session::user_session(),
    }
}

/// The step service (hot path) of `service`.
pub fn step_service_name(service: &str) -> String {
    format!("{service}/step")
}
/// The control service of `service`.
pub fn control_service_name(service: &str) -> String {
    format!("{service}/control")
}
/// The event a client notifies when the server may be blocked.
pub fn server_wake_name(service: &str) -> String {
    format!("{service}/wake-server")
}
/// The event the server notifies after answering a client that blocks.
pub fn wake_service_name(service: &str, client_tag: u64) -> String {
    format!("{service}/wake/{client_tag:016x}")
}
/// The telemetry topic of `service`.
pub fn telemetry_service_name(service: &str) -> String {
    format!("{service}/telemetry")
}

/// The step service's server port.
pub type StepServerPort = Server<ipc::Service, StepRequest, (), StepResponse, ()>;
/// The step service's client port.
pub type StepClientPort = Client<ipc::Service, StepRequest, (), StepResponse, ()>;
/// The control service's server port.
pub type ControlServerPort = Server<ipc::Service, ControlRequest, (), ControlResponse, ()>;
/// The control service's client port.
pub type ControlClientPort = Client<ipc::Service, ControlRequest, (), ControlResponse, ()>;

/// The iceoryx2 configuration of every node of this crate: the global configuration
/// (config files are honoured) with the session's root and prefix.
pub fn iceoryx2_config(session: &Session) -> Result<Config, String> {
    let mut config = Config::global_config().clone();
    config.global.prefix = FileName::new(session.prefix.as_bytes())
        .map_err(|_| format!("the iceoryx2 prefix {:?} is not a valid file name", session.prefix))?;
    let root = session.root.to_str().ok_or("the session directory is not UTF-8")?;
    let root = iceoryx2::prelude::Path::new(root.as_bytes())
        .map_err(|_| format!("the session directory {root} is not a valid iceoryx2 path"))?;
    config.global.set_root_path(&root);
    Ok(config)
}

/// Creates an iceoryx2 node of the session: makes or checks the session's management
/// segment first, so that iceoryx2 never makes it open to others and a damaged or
/// foreign one is refused in a sentence instead of hanging (`session::management`),
/// and makes the prefix's files private after.
pub fn create_node(session: &Session, name: &str) -> Result<Node<ipc::Service>, String> {
    session::management::prepare(&session.prefix).map_err(|damage| {
        format!(
            "{damage}; stop the processes of this session and remove that file (the default session moves by itself)"
        )
    })?;
    let config = iceoryx2_config(session)?;
    let node = NodeBuilder::new()
        .config(&config)
        .name(
            &name
                .try_into()
                .map_err(|_| format!("{name} is not a valid node name"))?,
        )
        .create::<ipc::Service>()
        .map_err(|e| {
            format!(
                "the iceoryx2 node could not be created ({e:?}) in {}",
                session.root.display()
            )
        })?;
    session::make_segments_private(&session.prefix);
    Ok(node)
}

/// Settings the server creates the services with.
pub mod limits {
    /// Active requests per client and service. Requests are lockstep, so a client needs
    /// one; the second lets a client that gave up on a late response (deadline) send
    /// the next request before the server drops the first.
    pub const ACTIVE_REQUESTS_PER_CLIENT: usize = 2;
    /// Responses buffered per client.
    pub const RESPONSE_BUFFER: usize = 2;
    /// Exactly one server: handles are local to a server, so a second server on the
    /// same service would answer requests for plants it does not have.
    pub const SERVERS: usize = 1;
    /// Default number of clients (controllers) at once; `--max-clients` overrides it.
    pub const DEFAULT_CLIENTS: usize = 64;
    /// Most clients a server may be configured for. iceoryx2 sizes its shared memory
    /// by this number when it creates the services (about 1 MB per client, mapped
    /// sparsely), and a size beyond /dev/shm crashed the server with SIGBUS when the
    /// pages were touched.
    pub const MAX_CLIENTS: usize = 1024;
    /// Nodes besides the clients: the server, monitors, tools that open the service.
    pub const EXTRA_NODES: usize = 8;
    /// Telemetry subscribers (monitors, loggers) at once.
    pub const TELEMETRY_SUBSCRIBERS: usize = 16;
    /// Telemetry samples a subscriber buffers before the oldest is overwritten.
    pub const TELEMETRY_BUFFER: usize = 256;
}

/// How long a blocked server waits before it looks at signals and housekeeping.
pub const SERVER_BLOCK_TIMEOUT: Duration = Duration::from_millis(20);
