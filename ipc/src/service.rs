//! Where server and clients meet: the iceoryx2 configuration, the service name and
//! the service's settings, in one place so both sides agree.

use iceoryx2::config::Config;
use iceoryx2::port::client::Client;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use crate::payload::{PlantRequest, PlantResponse};

/// The service name the server and the controller use when given none, so that
/// `attitude-plant-server` and `attitude-pd-controller` started without arguments meet.
pub const DEFAULT_SERVICE: &str = "attitude/plant";

/// The iceoryx2 file prefix (`global.prefix`). It names the iceoryx2 version because
/// processes of different iceoryx2 versions on one prefix corrupt each other's
/// services and cleanup (0.9.999 against 0.10.0 was seen to orphan resources), and
/// it names this project so that unrelated iceoryx2 users do not share our namespace.
pub const IOX2_PREFIX: &str = "attitude_iox2v0_10_";

/// Where to meet, as both binaries take it on the command line (`--service`,
/// `--iox2-prefix`); one definition so server and controllers cannot drift apart.
#[derive(Debug, Clone, clap::Args)]
pub struct ServiceArgs {
    /// iceoryx2 service name shared by the server and its controllers.
    #[arg(long, default_value = DEFAULT_SERVICE)]
    pub service: String,
    /// iceoryx2 file prefix, to isolate from other installations (server and
    /// controllers must agree; keep it specific to the iceoryx2 version).
    #[arg(long, default_value = IOX2_PREFIX)]
    pub iox2_prefix: String,
}

/// The server port type.
pub type PlantServerPort = Server<ipc::Service, PlantRequest, (), PlantResponse, ()>;
/// The client port type.
pub type PlantClientPort = Client<ipc::Service, PlantRequest, (), PlantResponse, ()>;

/// The iceoryx2 configuration of every node of this crate: the global configuration
/// (config files are honoured) with the version-specific [`IOX2_PREFIX`].
pub fn iceoryx2_config() -> Config {
    iceoryx2_config_with_prefix(IOX2_PREFIX).expect("the default prefix is a valid file name")
}

/// The configuration with another prefix, to isolate a test or an installation from
/// every other process (dead-node cleanup by any process on a prefix affects all of
/// its services). `None` if the prefix is not a valid file name.
pub fn iceoryx2_config_with_prefix(prefix: &str) -> Option<Config> {
    let mut config = Config::global_config().clone();
    config.global.prefix = FileName::new(prefix.as_bytes()).ok()?;
    Some(config)
}

/// Settings the server creates the service with. Requests are strictly lockstep, so
/// a client needs one active request; the second slot lets a client that gave up on a
/// late response (deadline) send the next request before the server drops the first.
pub mod limits {
    /// Active requests per client.
    pub const ACTIVE_REQUESTS_PER_CLIENT: usize = 2;
    /// Responses buffered per client.
    pub const RESPONSE_BUFFER: usize = 2;
    /// Exactly one server: plant ids are local to a server, so a second server on the
    /// same service would answer requests for plants it does not have.
    pub const SERVERS: usize = 1;
    /// Default number of clients (controllers) at once; `--max-clients` overrides it.
    pub const DEFAULT_CLIENTS: usize = 64;
    /// Nodes besides the clients: the server, and tools that open the service.
    pub const EXTRA_NODES: usize = 4;
}
