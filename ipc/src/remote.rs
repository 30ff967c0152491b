//! The lockstep protocol over publish-subscribe, for controllers on other hosts.
//!
//! iceoryx2's zenoh tunnel (`iox2 link tunnel zenoh`, 0.10) bridges publish-subscribe
//! and events between hosts but not request-response. So a server started with
//! `--remote` also serves two pairs of topics, `<service>/remote/{step,control}/
//! {request,response}`, carrying the same requests and responses as the two
//! request-response services, each wrapped with the sending client's random id. A
//! [`RemoteClient`] publishes a request and waits for the response with its id and
//! seq; with tunnels on both hosts the topics, and so the lockstep, reach across.
//! It is the one [`Client`] over a [`TunnelTransport`], with the same calls as a
//! [`crate::PlantClient`].
//!
//! A remote client has no iceoryx2 node the server can watch (through the tunnel it
//! is the tunnel's), so its plants are released after [`REMOTE_IDLE`] without a
//! request from it. Its plants are checked against its id like any client's; the
//! handle stays the capability. The tunnel itself does no authentication: run it only
//! between trusted hosts.

use std::fmt::Debug;
use std::hash::BuildHasher;
use std::time::{Duration, Instant};

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;

use crate::client::{Client, ClientOptions, Transport, deadline_passed};
use crate::client_error::{ConnectError, TransportError};
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};
use crate::service::{create_node, resolve_session};

/// How long a remote client may stay silent before its plants are released.
pub const REMOTE_IDLE: Duration = Duration::from_secs(60);
/// How often a blocked server started with `--remote` looks at the remote topics.
pub const REMOTE_POLL: Duration = Duration::from_millis(1);
/// How long a remote client spins on a response before it sleeps between polls.
pub const SPIN_BEFORE_SLEEP: Duration = Duration::from_micros(100);
/// Set in the owner key of a remote client, so it never equals a node id's.
pub const REMOTE_OWNER_BIT: u128 = 1 << 127;

/// A message of the publish-subscribe protocol: a request or a response with the id
/// of the remote client it is from or for.
pub trait Envelope: Debug + Copy + ZeroCopySend + 'static {
    /// The message inside, as the request-response services carry it.
    type Message;
    /// `message` in the envelope of remote client `client`.
    fn seal(client: u64, message: Self::Message) -> Self;
    /// The client's id and the message.
    fn open(&self) -> (u64, &Self::Message);
    /// The message, to fill in.
    fn message_mut(&mut self) -> &mut Self::Message;
    /// The `seq` of the message.
    fn seq(&self) -> u64;
}

macro_rules! envelope {
    ($name:ident, $type_name:literal, $field:ident: $inner:ty) => {
        /// A message of the publish-subscribe protocol: the client's id and the message.
        #[derive(Debug, Clone, Copy, ZeroCopySend)]
        #[type_name($type_name)]
        #[repr(C)]
        pub struct $name {
            /// The remote client's random id (nonzero).
            pub client: u64,
            /// Zero.
            pub reserved: u64,
            /// The message, as on the request-response services.
            pub $field: $inner,
        }

        impl Envelope for $name {
            type Message = $inner;
            fn seal(client: u64, $field: $inner) -> Self {
                $name {
                    client,
                    reserved: 0,
                    $field,
                }
            }
            fn open(&self) -> (u64, &$inner) {
                (self.client, &self.$field)
            }
            fn message_mut(&mut self) -> &mut $inner {
                &mut self.$field
            }
            fn seq(&self) -> u64 {
                self.$field.seq
            }
        }
    };
}

envelope!(RemoteStepRequest, "AttitudeRemoteStepRequestV2", request: StepRequest);
envelope!(RemoteStepResponse, "AttitudeRemoteStepResponseV2", response: StepResponse);
envelope!(RemoteControlRequest, "AttitudeRemoteControlRequestV2", request: ControlRequest);
envelope!(RemoteControlResponse, "AttitudeRemoteControlResponseV2", response: ControlResponse);

/// The names of the four topics of `service`.
pub fn topic_names(service: &str) -> [String; 4] {
    ["step/request", "step/response", "control/request", "control/response"].map(|t| format!("{service}/remote/{t}"))
}

/// Opens or creates a topic with the settings both sides (and both tunnels) use.
pub fn topic<T: Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>, String> {
    let service_name =
        ServiceName::new(name).map_err(|_| format!("\"{name}\" is not a valid iceoryx2 service name"))?;
    node.service_builder(&service_name)
        .publish_subscribe::<T>()
        .enable_safe_overflow(true)
        // A subscriber connects to a new publisher lazily; the history hands it what
        // was sent before (a remote client's first request, a response to it).
        .history_size(4)
        .subscriber_max_buffer_size(16)
        .max_publishers(16)
        .max_subscribers(16)
        .max_nodes(32)
        .open_or_create()
        .map_err(|e| format!("the topic {name} could not be opened or created ({e:?})"))
}

/// Hands a request still in `publisher`'s history to a subscriber that appeared after
/// it was sent: iceoryx2 delivers its history to a new subscriber only when the
/// publisher next updates its connections, and a client that waits for its answer
/// sends nothing more. Without this, a request sent before the server's subscriber
/// existed (a server still starting, a tunnel that relays lazily) was never
/// delivered and its client waited out its deadline.
pub fn deliver_to_late_subscribers<T: Debug + ZeroCopySend>(publisher: &Publisher<ipc::Service, T, ()>) {
    // A failure is a connection not made yet; the next call tries again.
    let _ = publisher.update_connections();
}

/// The server's side: subscribers for requests, publishers for responses.
pub struct RemotePorts {
    /// Step requests from remote clients.
    pub step_requests: Subscriber<ipc::Service, RemoteStepRequest, ()>,
    /// Step responses to remote clients.
    pub step_responses: Publisher<ipc::Service, RemoteStepResponse, ()>,
    /// Control requests from remote clients.
    pub control_requests: Subscriber<ipc::Service, RemoteControlRequest, ()>,
    /// Control responses to remote clients.
    pub control_responses: Publisher<ipc::Service, RemoteControlResponse, ()>,
}

impl RemotePorts {
    /// Opens the server's ports of `service`'s topics.
    pub fn open(node: &Node<ipc::Service>, service: &str) -> Result<Self, String> {
        let [sq, sr, cq, cr] = topic_names(service);
        Ok(RemotePorts {
            step_requests: subscriber(node, &sq)?,
            step_responses: publisher(node, &sr)?,
            control_requests: subscriber(node, &cq)?,
            control_responses: publisher(node, &cr)?,
        })
    }
}

/// A publisher on the topic `name`.
fn publisher<T: Envelope>(node: &Node<ipc::Service>, name: &str) -> Result<Publisher<ipc::Service, T, ()>, String> {
    topic::<T>(node, name)?
        .publisher_builder()
        .create()
        .map_err(|e| port_error(name, &e))
}

/// A subscriber of the topic `name`.
fn subscriber<T: Envelope>(node: &Node<ipc::Service>, name: &str) -> Result<Subscriber<ipc::Service, T, ()>, String> {
    topic::<T>(node, name)?
        .subscriber_builder()
        .create()
        .map_err(|e| port_error(name, &e))
}

fn port_error(name: &str, cause: &dyn Debug) -> String {
    format!("the remote port of the topic {name} could not be created ({cause:?})")
}

/// The remote client: the lockstep protocol over the publish-subscribe pair, with
/// the same calls as [`crate::PlantClient`], for a server reached through a tunnel.
pub type RemoteClient = Client<TunnelTransport>;

impl Client<TunnelTransport> {
    /// Opens the topics of `service` in the session `options` names. There is no
    /// server to wait for (a tunnel may bring it later): the first request's deadline
    /// tells whether one answers.
    pub fn connect(service: &str, options: &ClientOptions) -> Result<Self, ConnectError> {
        TunnelTransport::connect(service, options).map(Client::new)
    }
}

/// The publish-subscribe pair of topics as a transport: a request goes out in an
/// envelope with this client's random id, and the response is the one on the
/// response topic with that id and the request's seq.
pub struct TunnelTransport {
    step_requests: Publisher<ipc::Service, RemoteStepRequest, ()>,
    step_responses: Subscriber<ipc::Service, RemoteStepResponse, ()>,
    control_requests: Publisher<ipc::Service, RemoteControlRequest, ()>,
    control_responses: Subscriber<ipc::Service, RemoteControlResponse, ()>,
    node: Node<ipc::Service>,
    id: u64,
    deadline: Duration,
}

impl TunnelTransport {
    /// Opens the client's ports of the topics of `service` in the session `options` names.
    pub fn connect(service: &str, options: &ClientOptions) -> Result<Self, ConnectError> {
        let session = resolve_session(options.iox2_prefix.as_deref()).map_err(ConnectError::Session)?;
        let node = create_node(&session, "attitude-remote-client").map_err(ConnectError::Session)?;
        let [sq, sr, cq, cr] = topic_names(service);
        let id = std::collections::hash_map::RandomState::new().hash_one((std::process::id(), Instant::now())) | 1;
        Ok(TunnelTransport {
            step_requests: publisher(&node, &sq).map_err(ConnectError::Remote)?,
            step_responses: subscriber(&node, &sr).map_err(ConnectError::Remote)?,
            control_requests: publisher(&node, &cq).map_err(ConnectError::Remote)?,
            control_responses: subscriber(&node, &cr).map_err(ConnectError::Remote)?,
            node,
            id,
            deadline: options.deadline,
        })
    }

    /// Publishes `request` in this client's envelope and waits for the envelope that
    /// answers it on `responses`.
    fn exchange<Q: Envelope, R: Envelope>(
        &self,
        requests: &Publisher<ipc::Service, Q, ()>,
        responses: &Subscriber<ipc::Service, R, ()>,
        request: &Q::Message,
        response: &mut R::Message,
    ) -> Result<(), TransportError>
    where
        Q::Message: Copy,
        R::Message: Copy,
    {
        let envelope = Q::seal(self.id, *request);
        let seq = envelope.seq();
        requests.send_copy(envelope).map_err(|_| TransportError::NoServer)?;
        let start = Instant::now();
        let mut polls = 0u32;
        loop {
            while let Some(sample) = responses.receive().map_err(TransportError::Receive)? {
                let (client, message) = sample.open();
                // Another client's, or a late one of ours: not the answer.
                if client == self.id && sample.seq() == seq {
                    *response = *message;
                    return Ok(());
                }
            }
            polls = polls.wrapping_add(1);
            if !polls.is_multiple_of(64) {
                core::hint::spin_loop();
                continue;
            }
            let waited = start.elapsed();
            if waited >= self.deadline {
                return Err(deadline_passed(&self.node, waited));
            }
            deliver_to_late_subscribers(requests);
            // Beyond a local round trip the answer comes through a tunnel (milliseconds):
            // leave the CPU to it.
            if waited >= SPIN_BEFORE_SLEEP {
                std::thread::sleep(Duration::from_micros(50));
            }
        }
    }
}

impl Transport for TunnelTransport {
    fn step(&mut self, request: &mut StepRequest, response: &mut StepResponse) -> Result<(), TransportError> {
        self.exchange(&self.step_requests, &self.step_responses, request, response)
    }

    fn control(&mut self, request: &mut ControlRequest, response: &mut ControlResponse) -> Result<(), TransportError> {
        self.exchange(&self.control_requests, &self.control_responses, request, response)
    }

    fn deadline(&self) -> Duration {
        self.deadline
    }

    fn set_deadline(&mut self, deadline: Duration) {
        self.deadline = deadline.max(Duration::from_micros(1));
    }
}
