//! The lockstep protocol over publish-subscribe, for controllers on other hosts.
//!
//! iceoryx2's zenoh tunnel (`iox2 link tunnel zenoh`, 0.10) bridges publish-subscribe
//! and events between hosts but not request-response. So a server started with
//! `--remote` also serves two pairs of topics, `<service>/remote/{step,control}/
//! {request,response}`, carrying the same requests and responses as the two
//! request-response services, each wrapped with the sending client's random id. A
//! [`RemoteClient`] publishes a request and waits for the response with its id and
//! seq; with tunnels on both hosts the topics, and so the lockstep, reach across.
//!
//! A remote client has no iceoryx2 node the server can watch (through the tunnel it
//! is the tunnel's), so its plants are released after [`REMOTE_IDLE`] without a
//! request from it. Its plants are checked against its id like any client's; the
//! handle stays the capability. The tunnel itself does no authentication: run it only
//! between trusted hosts.

// The errors carry the server's sentence inline (256 B) so they stay `Copy` and a
// failed step allocates nothing; returning them by value is the price.
#![allow(clippy::result_large_err)]
use std::fmt::Debug;
use std::time::{Duration, Instant};

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;

use crate::client::{ClientOptions, PlantHandle, PlantSpec, handle_from_create};
use crate::client_error::{ConnectError, Rejection, RequestError, TransportError};
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, MAX_INPUTS, NamedValue, Status, StepKind, StepRequest, StepResponse,
    encode_name,
};
use crate::service::{create_node, resolve_session};

/// How long a remote client may stay silent before its plants are released.
pub const REMOTE_IDLE: Duration = Duration::from_secs(60);
/// How often a blocked server started with `--remote` looks at the remote topics.
pub const REMOTE_POLL: Duration = Duration::from_millis(1);
/// How long a remote client spins on a response before it sleeps between polls.
pub const SPIN_BEFORE_SLEEP: Duration = Duration::from_micros(100);
/// Set in the owner key of a remote client, so it never equals a node id's.
pub const REMOTE_OWNER_BIT: u128 = 1 << 127;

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
        let e = |what: &str, err: &dyn Debug| format!("the remote {what} port could not be created ({err:?})");
        Ok(RemotePorts {
            step_requests: topic::<RemoteStepRequest>(node, &sq)?
                .subscriber_builder()
                .create()
                .map_err(|x| e("step", &x))?,
            step_responses: topic::<RemoteStepResponse>(node, &sr)?
                .publisher_builder()
                .create()
                .map_err(|x| e("step", &x))?,
            control_requests: topic::<RemoteControlRequest>(node, &cq)?
                .subscriber_builder()
                .create()
                .map_err(|x| e("control", &x))?,
            control_responses: topic::<RemoteControlResponse>(node, &cr)?
                .publisher_builder()
                .create()
                .map_err(|x| e("control", &x))?,
        })
    }
}

/// A controller's connection over the publish-subscribe protocol: the same lockstep
/// as [`crate::PlantClient`], for a server reached through a tunnel.
pub struct RemoteClient {
    step_requests: Publisher<ipc::Service, RemoteStepRequest, ()>,
    step_responses: Subscriber<ipc::Service, RemoteStepResponse, ()>,
    control_requests: Publisher<ipc::Service, RemoteControlRequest, ()>,
    control_responses: Subscriber<ipc::Service, RemoteControlResponse, ()>,
    node: Node<ipc::Service>,
    id: u64,
    seq: u64,
    deadline: Duration,
    step: Box<RemoteStepRequest>,
    control: Box<RemoteControlRequest>,
    control_reply: Box<ControlResponse>,
}

impl RemoteClient {
    /// Opens the topics of `service` in the session `options` names. There is no
    /// server to wait for (a tunnel may bring it later): the first request's deadline
    /// tells whether one answers.
    pub fn connect(service: &str, options: &ClientOptions) -> Result<Self, ConnectError> {
        let err = |s: String| ConnectError(s);
        let session = resolve_session(options.iox2_prefix.as_deref()).map_err(err)?;
        let node = create_node(&session, "attitude-remote-client").map_err(err)?;
        let [sq, sr, cq, cr] = topic_names(service);
        let e = |err: &dyn Debug| ConnectError(format!("a remote port could not be created ({err:?})"));
        let step_requests = topic::<RemoteStepRequest>(&node, &sq)
            .map_err(err)?
            .publisher_builder()
            .create()
            .map_err(|x| e(&x))?;
        let step_responses = topic::<RemoteStepResponse>(&node, &sr)
            .map_err(err)?
            .subscriber_builder()
            .create()
            .map_err(|x| e(&x))?;
        let control_requests = topic::<RemoteControlRequest>(&node, &cq)
            .map_err(err)?
            .publisher_builder()
            .create()
            .map_err(|x| e(&x))?;
        let control_responses = topic::<RemoteControlResponse>(&node, &cr)
            .map_err(err)?
            .subscriber_builder()
            .create()
            .map_err(|x| e(&x))?;
        let id = std::hash::BuildHasher::hash_one(
            &std::collections::hash_map::RandomState::new(),
            (std::process::id(), Instant::now()),
        ) | 1;
        Ok(RemoteClient {
            step_requests,
            step_responses,
            control_requests,
            control_responses,
            node,
            id,
            seq: 0,
            deadline: options.deadline,
            step: Box::new(RemoteStepRequest {
                client: id,
                reserved: 0,
                request: StepRequest::new(StepKind::Step),
            }),
            control: Box::new(RemoteControlRequest {
                client: id,
                reserved: 0,
                request: ControlRequest::new(ControlKind::Create),
            }),
            control_reply: Box::new(ControlResponse::answering(&ControlRequest::new(ControlKind::Create))),
        })
    }

    /// Sets the deadline of one request (a tunnel adds milliseconds).
    pub fn set_deadline(&mut self, deadline: Duration) {
        self.deadline = deadline.max(Duration::from_micros(1));
    }

    fn control_exchange(&mut self) -> Result<(), RequestError> {
        self.seq += 1;
        self.control.request.seq = self.seq;
        self.control_requests
            .send_copy(*self.control)
            .map_err(|_| TransportError::NoServer)?;
        let start = Instant::now();
        loop {
            while let Some(s) = self.control_responses.receive().map_err(TransportError::Receive)? {
                if s.client == self.id && s.response.seq == self.seq {
                    *self.control_reply = s.response;
                    let r = &*self.control_reply;
                    if r.status != Status::Ok as u32 {
                        return Err(RequestError::Rejected(Rejection::new(r.status, &r.message)));
                    }
                    return Ok(());
                }
            }
            if start.elapsed() >= self.deadline {
                let cleanup = self.node.try_cleanup_dead_nodes();
                return Err(TransportError::Deadline {
                    waited: start.elapsed(),
                    dead_nodes_removed: cleanup.cleanups,
                }
                .into());
            }
            deliver_to_late_subscribers(&self.control_requests);
            std::thread::sleep(Duration::from_micros(50));
        }
    }

    /// Creates a plant as `spec` says (the reply carries its layout).
    pub fn create_plant(&mut self, spec: &PlantSpec<'_>) -> Result<PlantHandle, RequestError> {
        let r = &mut self.control.request;
        *r = ControlRequest::new(ControlKind::Create);
        r.model = encode_name(spec.model).map_err(|e| RequestError::NameTooLong { len: e.len })?;
        for (slot, (name, value)) in r.overrides.iter_mut().zip(&spec.overrides) {
            *slot = NamedValue {
                name: encode_name(name).map_err(|e| RequestError::NameTooLong { len: e.len })?,
                value: *value,
            };
        }
        r.n_overrides = spec.overrides.len().min(r.overrides.len()) as u32;
        r.rtol = spec.rtol.unwrap_or(0.0);
        self.control_exchange()?;
        handle_from_create(&self.control_reply, spec.model)
    }

    /// Destroys `plant`.
    pub fn destroy(&mut self, plant: PlantHandle) -> Result<(), RequestError> {
        self.control.request = ControlRequest::new(ControlKind::Destroy);
        self.control.request.handle = plant.handle();
        self.control_exchange()
    }

    /// Holds `inputs` over `h_s` seconds and advances `plant`; returns its outputs.
    pub fn step<'h>(
        &mut self,
        plant: &'h mut PlantHandle,
        inputs: &[f64],
        h_s: f64,
    ) -> Result<&'h [f64], RequestError> {
        if inputs.len() > MAX_INPUTS {
            return Err(RequestError::Count {
                what: "inputs",
                got: inputs.len(),
                want: MAX_INPUTS,
            });
        }
        self.seq += 1;
        let r = &mut self.step.request;
        r.seq = self.seq;
        r.handle = plant.handle();
        r.h_s = h_s;
        r.n_inputs = inputs.len() as u32;
        r.inputs[..inputs.len()].copy_from_slice(inputs);
        self.step_requests
            .send_copy(*self.step)
            .map_err(|_| TransportError::NoServer)?;
        let start = Instant::now();
        let mut polls = 0u32;
        loop {
            while let Some(s) = self.step_responses.receive().map_err(TransportError::Receive)? {
                if s.client != self.id || s.response.seq != self.seq {
                    continue; // another client's, or a late one of ours
                }
                let resp: &StepResponse = &s.response;
                if resp.status != Status::Ok as u32 {
                    return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
                }
                plant
                    .set_outputs(resp.t_s, resp.outputs())
                    .map_err(|_| TransportError::Malformed)?;
                return Ok(plant.outputs());
            }
            polls = polls.wrapping_add(1);
            if !polls.is_multiple_of(64) {
                core::hint::spin_loop();
                continue;
            }
            let waited = start.elapsed();
            if waited >= self.deadline {
                let cleanup = self.node.try_cleanup_dead_nodes();
                return Err(TransportError::Deadline {
                    waited,
                    dead_nodes_removed: cleanup.cleanups,
                }
                .into());
            }
            deliver_to_late_subscribers(&self.step_requests);
            // Beyond a local round trip the answer comes through a tunnel (milliseconds):
            // leave the CPU to it.
            if waited >= SPIN_BEFORE_SLEEP {
                std::thread::sleep(Duration::from_micros(50));
            }
        }
    }
}
