//! What a [`Client`](super::Client) needs of whatever carries its requests.

use std::time::Duration;

use iceoryx2::prelude::{Node, ipc};

use crate::client_error::TransportError;
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};

/// A way to reach a plant server: it sends one request and waits for the response to
/// it. Everything else, building the requests, checking the responses and keeping
/// the plants' outputs, is the [`Client`](super::Client)'s, written once for every
/// transport.
///
/// The client sets `seq` before it hands a request over and checks the response's
/// `seq` after; a transport may set fields that are its own (the `wake` of a
/// request-response client) and must give up after its deadline with
/// [`TransportError::Deadline`] rather than wait forever. Implementations: the local
/// iceoryx2 request-response services ([`LocalTransport`](super::LocalTransport))
/// and, with the `zenoh` feature, a Zenoh session to a server on another host
/// (`attitude_ipc::zenoh::ZenohTransport`).
pub trait Transport {
    /// Sends `request` on the step service and waits for its response into `response`.
    fn step(&mut self, request: &mut StepRequest, response: &mut StepResponse) -> Result<(), TransportError>;

    /// Sends `request` on the control service and waits for its response into `response`.
    fn control(&mut self, request: &mut ControlRequest, response: &mut ControlResponse) -> Result<(), TransportError>;

    /// The longest wait for one response (> 0; a shorter one is raised to 1 us).
    fn deadline(&self) -> Duration;

    /// Changes the longest wait for one response (a zero deadline becomes 1 us).
    fn set_deadline(&mut self, deadline: Duration);
}

/// The end of a wait that reached its deadline: the server is busy, stuck or dead. A
/// crashed iceoryx2 server is only noticed through its dead node, so the dead nodes'
/// resources are removed, and a restarted server is found by the next request.
pub(crate) fn deadline_passed(node: &Node<ipc::Service>, waited: Duration) -> TransportError {
    let cleanup = node.try_cleanup_dead_nodes();
    TransportError::Deadline {
        waited,
        dead_nodes_removed: cleanup.cleanups,
    }
}
