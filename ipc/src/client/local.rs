//! The local transport: the server's two iceoryx2 request-response services on this
//! host, with a deadline on every request and the waiting [`ClientOptions::wait`]
//! chooses.
//!
//! iceoryx2 has no request timeout and does not notice a crashed server by itself
//! (the pending response stays "connected"), so on expiry of the deadline the
//! transport removes dead nodes' resources (`try_cleanup_dead_nodes`) and returns
//! [`TransportError::Deadline`]; a restarted server is then found by the next request.
//!
//! Busy polling rings the server's doorbell if no answer comes within
//! [`ClientOptions::nudge_after`], in case the server sleeps, and once it has waited
//! [`ClientOptions::yield_after`] it sleeps between polls (a sixteenth of the wait so
//! far, 10 us to 1 ms): a long request is then answered at most that much, plus the
//! timer's slack, late, and the cores go to the server that works on it and to the
//! other clients. Blocking rings it and
//! sleeps on the client's own wake event, which the server notifies after answering;
//! the hybrid spins for [`ClientOptions::spin`] and then blocks. A request allocates
//! nothing here (iceoryx2 0.10 itself allocates one small `Rc` per loan;
//! `tests/no_allocation.rs` pins that).

use std::fmt::Debug;
use std::hash::BuildHasher;
use std::time::{Duration, Instant};

use iceoryx2::port::client::Client as Iceoryx2Client;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use super::ClientOptions;
use super::transport::{Transport, deadline_passed};
use crate::client_error::{ConnectError, TransportError};
use crate::clock::deadline_after;
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse, Wake};
use crate::service::{
    ControlClientPort, StepClientPort, WaitMode, control_service_name, create_node, resolve_session, server_wake_name,
    step_service_name, wake_service_name,
};

/// A connection to the plant server on this host, over its request-response services.
pub struct LocalTransport {
    // Field order is drop order: the ports go before the node that owns them.
    step_port: StepClientPort,
    control_port: ControlClientPort,
    doorbell: Option<Notifier<ipc::Service>>,
    wake: Option<(Listener<ipc::Service>, u64)>,
    node: Node<ipc::Service>,
    service: String,
    options: ClientOptions,
}

impl LocalTransport {
    /// Connects to the server on `service`, waiting up to `options.connect_timeout` for
    /// its services and the server to appear (a server started at the same time as the
    /// client may not be up yet).
    pub fn connect(service: &str, options: ClientOptions) -> Result<Self, ConnectError> {
        if options.deadline.is_zero() {
            return Err(ConnectError::ZeroDeadline);
        }
        let session = resolve_session(options.iox2_prefix.as_deref()).map_err(ConnectError::Session)?;
        let node = create_node(&session, "attitude-plant-client").map_err(ConnectError::Session)?;
        Self::open(node, service, options).map_err(|e| match (e, session.moved) {
            (ConnectError::NoServer { service, waited_ms }, Some(why)) => ConnectError::NoServerAfterMove {
                service,
                waited_ms,
                why,
            },
            (e, _) => e,
        })
    }

    /// Opens the services on `node` and this client's ports and events.
    fn open(node: Node<ipc::Service>, service: &str, options: ClientOptions) -> Result<Self, ConnectError> {
        let start = Instant::now();
        let step_service =
            open_service::<StepRequest, StepResponse>(&node, &step_service_name(service), &options, start)?;
        let control_service =
            open_service::<ControlRequest, ControlResponse>(&node, &control_service_name(service), &options, start)?;
        while step_service.dynamic_config().number_of_servers() == 0
            || control_service.dynamic_config().number_of_servers() == 0
        {
            if start.elapsed() >= options.connect_timeout {
                return Err(no_server(service, start.elapsed()));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let port_error = |e: &dyn Debug| ConnectError::NoClientPort {
            cause: format!("{e:?}"),
        };
        let step_port = step_service.client_builder().create().map_err(|e| port_error(&e))?;
        let control_port = control_service.client_builder().create().map_err(|e| port_error(&e))?;
        let doorbell = ServiceName::new(&server_wake_name(service))
            .ok()
            .and_then(|name| node.service_builder(&name).event().open().ok())
            .and_then(|event| event.notifier_builder().create().ok());
        let wake = match options.wait {
            WaitMode::BusyPoll => None,
            WaitMode::Blocking | WaitMode::Hybrid => Some(create_wake(&node, service)?),
        };
        Ok(LocalTransport {
            step_port,
            control_port,
            doorbell,
            wake,
            node,
            service: service.to_string(),
            options,
        })
    }

    /// The service it is connected to.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// The options in force.
    pub fn options(&self) -> &ClientOptions {
        &self.options
    }

    /// Whom the server wakes after answering: this client's wake event, if it blocks.
    fn wake_field(&self) -> Wake {
        match &self.wake {
            Some((_, tag)) => Wake {
                wake: 1,
                reserved: 0,
                client_tag: *tag,
            },
            None => Wake::default(),
        }
    }

    /// The deadline a request carries: `given`, or this transport's own if 0. The
    /// server shares this host's monotonic clock, so it drops a request it would take
    /// up after the client stopped waiting.
    fn deadline_ns(&self, given: u64) -> u64 {
        match given {
            0 => deadline_after(self.options.deadline),
            set => set,
        }
    }

    fn waiter(&self) -> Waiter<'_> {
        Waiter {
            node: &self.node,
            doorbell: self.doorbell.as_ref(),
            wake: self.wake.as_ref().map(|w| &w.0),
            options: &self.options,
        }
    }
}

impl Transport for LocalTransport {
    fn step(&mut self, request: &mut StepRequest, response: &mut StepResponse) -> Result<(), TransportError> {
        request.wake = self.wake_field();
        request.deadline_ns = self.deadline_ns(request.deadline_ns);
        exchange(&self.step_port, request, response, &mut self.waiter())
    }

    fn control(&mut self, request: &mut ControlRequest, response: &mut ControlResponse) -> Result<(), TransportError> {
        request.wake = self.wake_field();
        request.deadline_ns = self.deadline_ns(request.deadline_ns);
        exchange(&self.control_port, request, response, &mut self.waiter())
    }

    fn deadline(&self) -> Duration {
        self.options.deadline
    }

    fn set_deadline(&mut self, deadline: Duration) {
        self.options.deadline = deadline.max(Duration::from_micros(1));
    }
}

fn no_server(service: &str, waited: Duration) -> ConnectError {
    ConnectError::NoServer {
        service: service.to_string(),
        waited_ms: waited.as_millis(),
    }
}

type RrFactory<Q, R> = iceoryx2::service::port_factory::request_response::PortFactory<ipc::Service, Q, (), R, ()>;

fn open_service<Q: Debug + ZeroCopySend, R: Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &str,
    options: &ClientOptions,
    start: Instant,
) -> Result<RrFactory<Q, R>, ConnectError> {
    use iceoryx2::service::builder::request_response::RequestResponseOpenError as E;
    let service_name =
        ServiceName::new(name).map_err(|_| ConnectError::InvalidServiceName { name: name.to_string() })?;
    loop {
        // The client only opens: the server creates the service with its limits, and no
        // limit is requested here so any server configuration is accepted.
        match node.service_builder(&service_name).request_response::<Q, R>().open() {
            Ok(s) => return Ok(s),
            // Not there yet, or being cleaned up or created concurrently (#1578): retry.
            Err(
                e @ (E::DoesNotExist | E::IsMarkedForDestruction | E::ServiceInCorruptedState | E::HangsInCreation),
            ) => {
                if start.elapsed() >= options.connect_timeout {
                    return Err(match e {
                        E::DoesNotExist => no_server(
                            name.trim_end_matches("/step").trim_end_matches("/control"),
                            start.elapsed(),
                        ),
                        other => ConnectError::Unusable {
                            name: name.to_string(),
                            cause: format!("{other:?}"),
                        },
                    });
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(E::ExceedsMaxNumberOfNodes) => {
                return Err(ConnectError::TooManyNodes { name: name.to_string() });
            }
            Err(e @ (E::IncompatibleRequestOrResponseType | E::IncompatibleMessagingPattern)) => {
                return Err(ConnectError::Incompatible {
                    name: name.to_string(),
                    cause: format!("{e:?}"),
                });
            }
            Err(e) => {
                return Err(ConnectError::Unusable {
                    name: name.to_string(),
                    cause: format!("{e:?}"),
                });
            }
        }
    }
}

/// This client's wake event: a random tag, and a listener the server's notifier finds.
fn create_wake(node: &Node<ipc::Service>, service: &str) -> Result<(Listener<ipc::Service>, u64), ConnectError> {
    let keys = std::collections::hash_map::RandomState::new();
    for attempt in 0u64..8 {
        let tag = keys.hash_one((std::process::id(), attempt, Instant::now())) | 1;
        let Ok(name) = ServiceName::new(&wake_service_name(service, tag)) else {
            continue;
        };
        if let Ok(event) = node
            .service_builder(&name)
            .event()
            .max_notifiers(2)
            .max_listeners(1)
            .create()
            && let Ok(listener) = event.listener_builder().create()
        {
            return Ok((listener, tag));
        }
    }
    Err(ConnectError::NoWakeEvent)
}

/// How long a busy-polling client that has waited `waited` sleeps before its next
/// polls: a sixteenth of that, at least 10 us and at most 1 ms.
fn backoff(waited: Duration) -> Duration {
    (waited / 16).clamp(Duration::from_micros(10), Duration::from_millis(1))
}

/// What one exchange waits with.
struct Waiter<'a> {
    node: &'a Node<ipc::Service>,
    doorbell: Option<&'a Notifier<ipc::Service>>,
    wake: Option<&'a Listener<ipc::Service>>,
    options: &'a ClientOptions,
}

impl Waiter<'_> {
    fn ring(&self) {
        if let Some(d) = self.doorbell {
            let _ = d.notify();
        }
    }

    /// Sleeps on the wake event for at most `limit` (and at most 10 ms, so the
    /// connection and the deadline are looked at regularly).
    fn block(&self, limit: Duration) {
        let slice = limit.min(Duration::from_millis(10));
        match self.wake {
            Some(l) => {
                let _ = l.timed_wait(|_| {}, slice);
            }
            None => std::thread::sleep(slice.min(Duration::from_micros(50))),
        }
    }
}

/// Sends `request` on `port` and waits for its response as `waiter` says.
fn exchange<Q: Debug + ZeroCopySend + Copy, R: Debug + ZeroCopySend + Copy>(
    port: &Iceoryx2Client<ipc::Service, Q, (), R, ()>,
    request: &Q,
    response: &mut R,
    waiter: &mut Waiter<'_>,
) -> Result<(), TransportError> {
    let options = waiter.options;
    let pending = port.send_copy(*request).map_err(TransportError::Send)?;
    if pending.number_of_server_connections() == 0 {
        return Err(TransportError::NoServer);
    }
    // The deadline's clock starts at the first clock check, not here: a response
    // that comes within the first polls then costs no clock read (~20 ns), and the
    // deadline runs a few microseconds late at most.
    let mut started: Option<Instant> = None;
    let mut rang = false;
    if options.wait == WaitMode::Blocking {
        waiter.ring();
        rang = true;
    }
    let mut polls: u32 = 0;
    loop {
        if let Some(r) = pending.receive().map_err(TransportError::Receive)? {
            *response = *r;
            return Ok(());
        }
        polls = polls.wrapping_add(1);
        // Read the clock only now and then; a poll is ~100 ns.
        if options.wait != WaitMode::Blocking && !polls.is_multiple_of(32) {
            core::hint::spin_loop();
            continue;
        }
        if !pending.is_connected() {
            // The server answers before it lets go of the request, so a response may
            // have landed between the poll above and this check.
            if let Some(r) = pending.receive().map_err(TransportError::Receive)? {
                *response = *r;
                return Ok(());
            }
            return Err(TransportError::ServerGone);
        }
        let start = *started.get_or_insert_with(Instant::now);
        let waited = start.elapsed();
        if waited >= options.deadline {
            return Err(deadline_passed(waiter.node, waited));
        }
        match options.wait {
            WaitMode::BusyPoll => {
                if !rang && waited >= options.nudge_after {
                    waiter.ring();
                    rang = true;
                }
                if waited >= options.yield_after {
                    // A request this long is a long one (worked in slices) or its server
                    // lost its core: spinning on would take a core from the server.
                    std::thread::sleep(backoff(waited));
                }
            }
            WaitMode::Hybrid if waited < options.spin => {}
            WaitMode::Hybrid | WaitMode::Blocking => {
                if !rang {
                    waiter.ring();
                    rang = true;
                }
                waiter.block(options.deadline - waited);
            }
        }
    }
}
