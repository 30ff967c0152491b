//! What a server opens before it serves: its node, the step and control services
//! with their server ports, the doorbell it sleeps on and the telemetry topic. Each
//! failure is a [`ServeError`] saying what to do (the Zenoh ingress's too).

use std::fmt::Debug;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{publish_subscribe, request_response};

use super::ServerOptions;
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};
use crate::service::{
    ControlServerPort, StepServerPort, control_service_name, create_node, limits, resolve_session, server_wake_name,
    step_service_name, telemetry_service_name,
};
use crate::session::Session;
use crate::telemetry::TelemetrySample;

/// Why a server could not start. Each is one sentence (without its period) saying
/// what to do.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ServeError {
    /// `max_clients` is outside what a server can be configured for.
    #[error("a server serves 1 to {max} clients but {asked} were asked for")]
    MaxClients {
        /// The number asked for.
        asked: usize,
        /// The most a server takes ([`limits::MAX_CLIENTS`]).
        max: usize,
    },
    /// The user's session (root directory and prefix) cannot be used.
    #[error("{0}")]
    Session(String),
    /// A service name built from the service is not one iceoryx2 accepts.
    #[error("\"{name}\" is not a valid iceoryx2 service name")]
    InvalidServiceName {
        /// The name.
        name: String,
    },
    /// A service exists with settings this server cannot use.
    #[error(
        "the {what} service could not be created or opened ({cause}); is a server of another version or with other limits running?"
    )]
    Service {
        /// Which service ("step", "telemetry", ...).
        what: &'static str,
        /// iceoryx2's reason.
        cause: String,
    },
    /// A server already serves this service.
    #[error("the server port could not be created ({cause}); is another server running on this service?")]
    AnotherServer {
        /// iceoryx2's reason.
        cause: String,
    },
    /// The Zenoh options cannot be served as they are (the sentence says why).
    #[error("{0}")]
    ZenohOptions(String),
    /// The Zenoh ingress could not start (the sentence says why).
    #[error("{0}")]
    ZenohStart(String),
    /// Zenoh options were given to a server built without the `zenoh` feature.
    #[error("this server was built without Zenoh; build attitude-ipc with --features zenoh to use --zenoh-listen")]
    ZenohUnavailable,
}

type RequestResponse<Q, R> = request_response::PortFactory<ipc::Service, Q, (), R, ()>;

/// Everything a running server owns besides the table.
pub(super) struct Ports {
    pub(super) session: Session,
    pub(super) node: Node<ipc::Service>,
    pub(super) step: StepServerPort,
    pub(super) control: ControlServerPort,
    pub(super) step_service: RequestResponse<StepRequest, StepResponse>,
    pub(super) control_service: RequestResponse<ControlRequest, ControlResponse>,
    pub(super) wake_listener: Listener<ipc::Service>,
    pub(super) telemetry_service: publish_subscribe::PortFactory<ipc::Service, TelemetrySample, ()>,
    pub(super) telemetry: Publisher<ipc::Service, TelemetrySample, ()>,
}

/// How many clients and nodes the services are created for.
#[derive(Clone, Copy)]
struct Sizes {
    clients: usize,
    nodes: usize,
}

/// Opens everything `options` asks for.
pub(super) fn open_ports(options: &ServerOptions) -> Result<Ports, ServeError> {
    if !(1..=limits::MAX_CLIENTS).contains(&options.max_clients) {
        return Err(ServeError::MaxClients {
            asked: options.max_clients,
            max: limits::MAX_CLIENTS,
        });
    }
    let session = resolve_session(options.iox2_prefix.as_deref()).map_err(ServeError::Session)?;
    let node = create_node(&session, "attitude-plant-server").map_err(ServeError::Session)?;
    let sizes = Sizes {
        clients: options.max_clients,
        nodes: options.max_clients + limits::EXTRA_NODES,
    };
    let service = &options.service;
    let step_service = open_request_response(&node, &step_service_name(service), sizes, "step")?;
    let control_service = open_request_response(&node, &control_service_name(service), sizes, "control")?;
    let step = server_port(&step_service)?;
    let control = server_port(&control_service)?;
    let wake_listener = open_doorbell(&node, service, sizes)?;
    let telemetry_service = open_telemetry(&node, service, sizes)?;
    let telemetry = telemetry_service
        .publisher_builder()
        .create()
        .map_err(|err| service_error("telemetry publisher", &err))?;
    Ok(Ports {
        session,
        node,
        step,
        control,
        step_service,
        control_service,
        wake_listener,
        telemetry_service,
        telemetry,
    })
}

fn service_name(name: &str) -> Result<ServiceName, ServeError> {
    ServiceName::new(name).map_err(|_| ServeError::InvalidServiceName { name: name.to_string() })
}

fn service_error(what: &'static str, cause: &dyn Debug) -> ServeError {
    ServeError::Service {
        what,
        cause: format!("{cause:?}"),
    }
}

/// Opens or creates the step or the control service (`what`) with the server's limits.
fn open_request_response<Q: Debug + ZeroCopySend, R: Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &str,
    sizes: Sizes,
    what: &'static str,
) -> Result<RequestResponse<Q, R>, ServeError> {
    node.service_builder(&service_name(name)?)
        .request_response::<Q, R>()
        .max_active_requests_per_client(limits::ACTIVE_REQUESTS_PER_CLIENT)
        .max_response_buffer_size(limits::RESPONSE_BUFFER)
        .max_servers(limits::SERVERS)
        .max_clients(sizes.clients)
        .max_nodes(sizes.nodes)
        .open_or_create()
        .map_err(|err| service_error(what, &err))
}

fn server_port<Q: Debug + ZeroCopySend, R: Debug + ZeroCopySend>(
    service: &RequestResponse<Q, R>,
) -> Result<Server<ipc::Service, Q, (), R, ()>, ServeError> {
    service
        .server_builder()
        .create()
        .map_err(|err| ServeError::AnotherServer {
            cause: format!("{err:?}"),
        })
}

/// The listener of the event clients ring when the server may be asleep.
fn open_doorbell(node: &Node<ipc::Service>, service: &str, sizes: Sizes) -> Result<Listener<ipc::Service>, ServeError> {
    node.service_builder(&service_name(&server_wake_name(service))?)
        .event()
        .max_notifiers(2 * sizes.clients + limits::EXTRA_NODES)
        .max_listeners(2)
        .max_nodes(sizes.nodes)
        .open_or_create()
        .map_err(|err| service_error("wake-server event", &err))?
        .listener_builder()
        .create()
        .map_err(|err| service_error("wake-server listener", &err))
}

fn open_telemetry(
    node: &Node<ipc::Service>,
    service: &str,
    sizes: Sizes,
) -> Result<publish_subscribe::PortFactory<ipc::Service, TelemetrySample, ()>, ServeError> {
    node.service_builder(&service_name(&telemetry_service_name(service))?)
        .publish_subscribe::<TelemetrySample>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(limits::TELEMETRY_BUFFER)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(limits::TELEMETRY_SUBSCRIBERS)
        .max_nodes(sizes.nodes)
        .open_or_create()
        .map_err(|err| service_error("telemetry", &err))
}
