//! The plant server: the step and control services answered from one
//! [`PlantTable`], round robin, with signals and housekeeping in bounded time under
//! any load.
//!
//! Each turn of the loop first *sweeps*: it takes every request that is waiting on
//! both services (at most [`limits::ACTIVE_REQUESTS_PER_CLIENT`] per client, so a
//! sweep is bounded), then answers them starting from a position that moves by one
//! every turn, so no client is always first; iceoryx2 itself hands requests out by
//! connection index, which alone would let low-index clients starve the others. One
//! request's work in a turn is bounded by the table's [`Limits`]: a request that
//! needs more than a slice ([`Limits::slice_time`], ~100 µs) is kept in the works and
//! given one slice per turn, and before each slice the server sweeps again and takes
//! up what came meanwhile, so a light request waits for at most one slice of a long
//! one. So a turn takes a bounded time,
//! and after each turn the server looks at the clock: every millisecond it checks for
//! SIGINT/SIGTERM, every [`ServerOptions::cleanup_interval`] it removes dead nodes'
//! resources and destroys the plants of clients that are gone.
//!
//! Waiting ([`WaitMode`]): busy polling spins for the lowest latency (it yields the
//! CPU after [`ServerOptions::spin`] without a request so an idle server does not
//! starve a small machine); blocking sleeps on the `wake-server` event, which clients
//! notify; the hybrid spins for [`ServerOptions::spin`] after the last request and
//! then blocks. A blocked server also wakes every [`SERVER_BLOCK_TIMEOUT`] for signals
//! and housekeeping.
//!
//! After answering a client that asked to be woken ([`crate::payload::Wake`]) the
//! server notifies that client's wake event; after each step it publishes the plant's
//! outputs on the telemetry topic while anyone subscribes.
//!
//! With [`ServerOptions::zenoh`] (cargo feature `zenoh`) the server also answers
//! clients on other hosts: its Zenoh ingress queues their requests, and every turn
//! the loop answers those waiting, as many as a sweep takes, from the same table with
//! the same code; a blocked server is woken for them (`remote.rs` is the seam).
//! A remote request is worked in slices as a local one is (a remote light request
//! waits for the remote jobs' slices of one turn, a local one for at most one slice);
//! the Zenoh client sets no deadline on its requests, as the two hosts' clocks differ.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use iceoryx2::node::NodeWaitFailure;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use crate::clock::monotonic_ns;
use crate::exchange::{Controls, Exchange, Steps, begin_guarded, resume_guarded};
use crate::key_hash::KeyHash;
use crate::payload::{ControlKind, ControlRequest, ControlResponse, Status, StepKind, StepRequest, StepResponse, Wake};
use crate::plants::{Job, Limits, PlantTable, Progress};
use crate::service::{SERVER_BLOCK_TIMEOUT, WaitMode, limits, wake_service_name};
use crate::session::{self, Session};
use crate::telemetry::TelemetrySample;

mod ports;
mod remote;

pub use ports::ServeError;
use ports::{Ports, open_ports};
pub(crate) use remote::RemoteAnswers;
pub use remote::ZenohServerOptions;
use remote::{Ingress, RemoteJob, open_ingress};

/// How a server runs.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    /// iceoryx2 service name.
    pub service: String,
    /// iceoryx2 prefix; `None` for the user's own session prefix.
    pub iox2_prefix: Option<String>,
    /// Most clients (controllers) connected at once, per service.
    pub max_clients: usize,
    /// What one server and one client may ask for.
    pub limits: Limits,
    /// How to wait for requests.
    pub wait: WaitMode,
    /// Busy poll: spin this long without a request before yielding the CPU between
    /// polls. Hybrid: spin this long before blocking.
    pub spin: Duration,
    /// Remove dead nodes' resources and orphaned plants this often.
    pub cleanup_interval: Duration,
    /// Exit (cleanly) after this long without a request; `None` runs until a signal.
    pub exit_after_idle: Option<Duration>,
    /// Publish telemetry after every step.
    pub telemetry: bool,
    /// Also serve clients on other hosts over Zenoh (needs the `zenoh` feature).
    pub zenoh: Option<ZenohServerOptions>,
}

impl ServerOptions {
    /// Defaults for `service`.
    pub fn new(service: &str) -> Self {
        ServerOptions {
            service: service.to_string(),
            iox2_prefix: None,
            max_clients: limits::DEFAULT_CLIENTS,
            limits: Limits::default(),
            wait: WaitMode::Hybrid,
            spin: Duration::from_micros(200),
            cleanup_interval: Duration::from_secs(1),
            exit_after_idle: None,
            telemetry: true,
            zenoh: None,
        }
    }
}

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
    /// Requests answered (including refused ones).
    pub requests: u64,
    /// Responses that could not be sent (the client was gone).
    pub send_failures: u64,
    /// Receive calls that failed (a connection could not be set up).
    pub receive_failures: u64,
    /// Dead nodes whose resources were removed.
    pub cleanups: u64,
    /// Plants destroyed because the client that created them was gone.
    pub orphans_released: u64,
    /// Telemetry samples published.
    pub telemetry_samples: u64,
    /// Requests dropped unanswered because their client had stopped waiting.
    pub dropped: u64,
}

/// A request of kind `E` as the request-response service hands it over.
type Active<E> =
    iceoryx2::active_request::ActiveRequest<ipc::Service, <E as Exchange>::Request, (), <E as Exchange>::Response, ()>;
type StepActive = Active<Steps>;
type ControlActive = Active<Controls>;

/// A request of kind `E` with its reply, written in place; between turns also the
/// job the table works on in slices.
struct InFlight<E: Exchange, J = Job> {
    active: Active<E>,
    reply: iceoryx2::response_mut::ResponseMut<ipc::Service, E::Response, ()>,
    owner: u128,
    job: J,
}

/// How a slice of a job ended.
enum Slice {
    /// More to do.
    Working,
    /// The reply is complete.
    Answered,
    /// The client stopped waiting: the job was abandoned, nothing is sent.
    Dropped,
}

/// One slice of work on `job`, unless its client stopped waiting.
fn slice<E: Exchange>(table: &mut PlantTable, job: &mut InFlight<E>, stats: &mut ServerStats) -> Slice {
    if !job.active.is_connected() {
        table.abandon(&job.job);
        stats.dropped += 1;
        return Slice::Dropped;
    }
    let request: &E::Request = job.active.payload();
    match resume_guarded::<E>(table, &mut job.job, request, job.reply.payload_mut(), monotonic_ns()) {
        true => Slice::Answered,
        false => Slice::Working,
    }
}

/// What the loop does with each kind of request beside what [`Exchange`] says: where
/// its swept requests and its jobs wait, and how a complete reply is sent.
trait Served: Exchange + Sized {
    /// The requests of this kind taken from the service and not yet taken up.
    fn swept(server: &mut Running) -> &mut Vec<Active<Self>>;
    /// The table, the jobs of this kind in the works and the counters, borrowed apart.
    fn jobs(server: &mut Running) -> (&mut PlantTable, &mut Vec<InFlight<Self>>, &mut ServerStats);
    /// Sends the reply, wakes the client, publishes telemetry.
    fn finish<J>(server: &mut Running, done: InFlight<Self, J>);
}

impl Served for Steps {
    fn swept(server: &mut Running) -> &mut Vec<Active<Self>> {
        &mut server.swept_steps
    }
    fn jobs(server: &mut Running) -> (&mut PlantTable, &mut Vec<InFlight<Self>>, &mut ServerStats) {
        (&mut server.table, &mut server.step_jobs, &mut server.stats)
    }
    fn finish<J>(server: &mut Running, done: InFlight<Self, J>) {
        server.finish_step(done);
    }
}

impl Served for Controls {
    fn swept(server: &mut Running) -> &mut Vec<Active<Self>> {
        &mut server.swept_controls
    }
    fn jobs(server: &mut Running) -> (&mut PlantTable, &mut Vec<InFlight<Self>>, &mut ServerStats) {
        (&mut server.table, &mut server.control_jobs, &mut server.stats)
    }
    fn finish<J>(server: &mut Running, done: InFlight<Self, J>) {
        server.finish_control(done);
    }
}

/// The requests of one turn, and the clock looked at between them.
struct Turn<'a> {
    first: bool,
    clock: &'a mut Clock,
    options: &'a ServerOptions,
}

impl Turn<'_> {
    /// Before each request but the first: what runs by the clock, and why to stop.
    fn next(&mut self, server: &mut Running) -> Option<StopReason> {
        if std::mem::take(&mut self.first) {
            return None;
        }
        server.on_the_clock(Instant::now(), self.clock, self.options)
    }
}

/// Moves the first `by % len` items to the end, so that each turn starts elsewhere.
fn rotate<T>(items: &mut [T], by: usize) {
    if !items.is_empty() {
        let n = items.len();
        items.rotate_left(by % n);
    }
}

/// Notifiers of clients that block, by their wake tag, with the owner that uses it.
struct Wakers {
    service: String,
    by_tag: HashMap<u64, (u128, Option<Notifier<ipc::Service>>)>,
    capacity: usize,
}

/// Wake tags one owner may register. A client uses one for both of its ports; the
/// limit keeps a client that makes tags up from taking the table from the others
/// (their blocking requests would then wait for their own timeouts, milliseconds).
const WAKE_TAGS_PER_OWNER: usize = 2;

impl Wakers {
    /// Notifies the client behind `wake`, opening its wake event on first use. When
    /// the table is full, `live_owners` names the owners still connected, and the
    /// tags of the others make room.
    fn wake(&mut self, node: &Node<ipc::Service>, owner: u128, wake: &Wake, live_owners: impl FnOnce() -> Vec<u128>) {
        if wake.wake == 0 || wake.client_tag == 0 {
            return;
        }
        if !self.by_tag.contains_key(&wake.client_tag) {
            if self.by_tag.values().filter(|(o, _)| *o == owner).count() >= WAKE_TAGS_PER_OWNER {
                return;
            }
            if self.by_tag.len() >= self.capacity {
                let live = live_owners();
                self.by_tag.retain(|_, (o, _)| live.contains(o));
                if self.by_tag.len() >= self.capacity {
                    return;
                }
            }
            let notifier = ServiceName::new(&wake_service_name(&self.service, wake.client_tag))
                .ok()
                .and_then(|name| node.service_builder(&name).event().open().ok())
                .and_then(|event| event.notifier_builder().create().ok());
            self.by_tag.insert(wake.client_tag, (owner, notifier));
        }
        if let Some((tag_owner, Some(notifier))) = self.by_tag.get(&wake.client_tag)
            && *tag_owner == owner
        {
            let _ = notifier.notify();
        }
    }
}

/// Serves until a signal or idleness stops it. `on_ready` runs once the services
/// exist, with the session (its prefix, and why it moved if it just left a damaged
/// one), so a caller can tell clients to start.
///
/// A server on the user's default session looks every cleanup interval whether the
/// session is still the one its user's processes find (`session::why_left`):
/// when another process left it for a fresh one (its management segment was found
/// damaged), the server moves there too, saying so on standard error, so that later
/// clients find it; the plants of the clients of the old session are released.
pub fn serve(
    options: &ServerOptions,
    on_ready: impl FnOnce(&Session),
) -> Result<(StopReason, ServerStats), ServeError> {
    let ports = open_ports(options)?;
    let ingress = open_ingress(options, &ports.session.prefix)?;
    // At most this many requests can be waiting for answers at once.
    let jobs = limits::ACTIVE_REQUESTS_PER_CLIENT * options.max_clients.max(1);
    let mut server = Running {
        table: PlantTable::new(options.limits),
        owners: HashMap::with_capacity_and_hasher(4 * options.max_clients.max(1), KeyHash::default()),
        ingress,
        wakers: Wakers {
            service: options.service.clone(),
            by_tag: HashMap::new(),
            capacity: 4 * options.max_clients.max(1),
        },
        stats: ServerStats::default(),
        subscribers: 0,
        telemetry: options.telemetry,
        rotation: 0,
        swept_steps: Vec::with_capacity(jobs),
        swept_controls: Vec::with_capacity(jobs),
        step_jobs: Vec::with_capacity(jobs),
        control_jobs: Vec::with_capacity(jobs),
        remote_jobs: Vec::new(),
        ports,
    };
    // Installs iceoryx2's SIGINT/SIGTERM handler before the first request.
    if server.ports.node.wait(Duration::ZERO).is_err() {
        return Ok((StopReason::Signal, server.stats));
    }
    server.refresh_subscribers();
    on_ready(&server.ports.session);
    let reason = server.run(options);
    Ok((reason, server.stats))
}

/// When the clock-driven work last ran.
struct Clock {
    last_signal_check: Instant,
    last_cleanup: Instant,
}

/// How often the server looks for SIGINT/SIGTERM.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(1);

struct Running {
    table: PlantTable,
    /// Client port id to node id (the owner key), for the clients seen so far.
    owners: HashMap<u128, u128, KeyHash>,
    /// The ingress of remote (Zenoh) clients, if the server has one.
    ingress: Option<Ingress>,
    wakers: Wakers,
    stats: ServerStats,
    subscribers: usize,
    telemetry: bool,
    rotation: usize,
    /// Requests taken from the services, to be taken up in this turn.
    swept_steps: Vec<StepActive>,
    swept_controls: Vec<ControlActive>,
    /// Requests in the works (more than one slice of work), kept between turns.
    step_jobs: Vec<InFlight<Steps>>,
    control_jobs: Vec<InFlight<Controls>>,
    /// Remote requests in the works.
    remote_jobs: Vec<RemoteJob>,
    ports: Ports,
}

impl Running {
    fn run(&mut self, options: &ServerOptions) -> StopReason {
        let sweep_capacity = limits::ACTIVE_REQUESTS_PER_CLIENT * options.max_clients.max(1);
        let mut last_request = Instant::now();
        let mut clock = Clock {
            last_signal_check: last_request,
            last_cleanup: last_request,
        };
        let mut idle_polls: u32 = 0;
        let mut polls: u32 = 0;
        loop {
            polls = polls.wrapping_add(1);
            // The control service is looked at on every fourth turn only, busy or idle
            // (so a stream of steps cannot starve it): each look costs as much as the
            // step service's, and a step request arriving while the server looks
            // elsewhere waits for it. Control requests (create, describe, batches)
            // wait at most three turns longer, ~0.3 us when idle.
            let look_at_control = polls.is_multiple_of(4);
            self.sweep(look_at_control);
            // Requests in the works keep the loop turning as new ones do.
            let mut answered = !self.swept_steps.is_empty()
                || !self.swept_controls.is_empty()
                || !self.step_jobs.is_empty()
                || !self.control_jobs.is_empty();
            if let Some(reason) = self.answer(&mut clock, options) {
                return reason;
            }
            let (remote_answered, stop) = self.serve_remote(sweep_capacity, &mut clock, options);
            if let Some(reason) = stop {
                return reason;
            }
            answered |= remote_answered;
            if !answered {
                idle_polls = idle_polls.wrapping_add(1);
                // An idle poll is ~100 ns; read the clock only now and then.
                if !idle_polls.is_multiple_of(64) {
                    core::hint::spin_loop();
                    continue;
                }
            }
            let now = Instant::now();
            if answered {
                last_request = now;
            }
            if let Some(reason) = self.on_the_clock(now, &mut clock, options) {
                return reason;
            }
            let idle = now - last_request;
            if let Some(limit) = options.exit_after_idle
                && idle >= limit
            {
                return StopReason::Idle;
            }
            if answered || idle < options.spin {
                continue;
            }
            match options.wait {
                WaitMode::BusyPoll => std::thread::yield_now(),
                WaitMode::Blocking | WaitMode::Hybrid => {
                    let until_cleanup = options.cleanup_interval.saturating_sub(now - clock.last_cleanup);
                    let timeout = SERVER_BLOCK_TIMEOUT.min(until_cleanup).max(Duration::from_micros(100));
                    // Remote work that came meanwhile: answer it instead of sleeping.
                    if self.ingress.as_mut().is_some_and(|i| !i.announce_sleep()) {
                        continue;
                    }
                    // Events are only a doorbell: drain them all and look at the services.
                    let _ = self.ports.wake_listener.timed_wait(|_| {}, timeout);
                    if let Some(ingress) = &self.ingress {
                        ingress.awake();
                    }
                }
            }
        }
    }

    /// What runs by the clock, between turns and between the requests of one turn (a
    /// turn of heavy requests may take long): every millisecond the signal check, every
    /// cleanup interval the housekeeping. Returns why to stop, if the server must.
    fn on_the_clock(&mut self, now: Instant, clock: &mut Clock, options: &ServerOptions) -> Option<StopReason> {
        if now - clock.last_signal_check >= SIGNAL_CHECK_INTERVAL {
            clock.last_signal_check = now;
            // A monitor that just subscribed gets the next step.
            self.refresh_subscribers();
            if let Err(NodeWaitFailure::TerminationRequest | NodeWaitFailure::Interrupt) =
                self.ports.node.wait(Duration::ZERO)
            {
                return Some(StopReason::Signal);
            }
        }
        if now - clock.last_cleanup >= options.cleanup_interval {
            clock.last_cleanup = now;
            self.follow_session(options);
            self.housekeeping();
        }
        None
    }

    /// Takes every waiting request of the step service, and of the control service if
    /// `control`, up to the capacity of the sweep (a bounded number per client).
    fn sweep(&mut self, control: bool) {
        while self.swept_steps.len() < self.swept_steps.capacity() {
            match self.ports.step.receive() {
                Ok(Some(a)) => self.swept_steps.push(a),
                Ok(None) => break,
                Err(_) => {
                    self.stats.receive_failures += 1;
                    break;
                }
            }
        }
        while control && self.swept_controls.len() < self.swept_controls.capacity() {
            match self.ports.control.receive() {
                Ok(Some(a)) => self.swept_controls.push(a),
                Ok(None) => break,
                Err(_) => {
                    self.stats.receive_failures += 1;
                    break;
                }
            }
        }
    }

    /// Answers the swept requests, starting at a position that moves every turn, then
    /// gives every request still in the works one slice of work, looking at the clock
    /// and taking up the requests that came meanwhile before each slice (so a light
    /// request waits for at most one slice of a long one, not for a slice of each).
    /// On a signal the rest are dropped unanswered (their clients see the server go)
    /// and the reason is returned.
    fn answer(&mut self, clock: &mut Clock, options: &ServerOptions) -> Option<StopReason> {
        self.rotation = self.rotation.wrapping_add(1);
        // One clock read for the deadlines of the whole turn (~20 ns).
        let now_ns = monotonic_ns();
        let mut turn = Turn {
            first: true,
            clock,
            options,
        };
        self.take_up_all::<Steps>(now_ns, &mut turn)
            .or_else(|| self.take_up_all::<Controls>(now_ns, &mut turn))
            .or_else(|| self.work_all::<Steps>(&mut turn))
            .or_else(|| self.work_all::<Controls>(&mut turn))
    }

    /// Between two slices of long requests: takes up the requests that came since the
    /// turn began, of both services.
    fn take_up_arrivals(&mut self, turn: &mut Turn<'_>) -> Option<StopReason> {
        self.sweep(true);
        if self.swept_steps.is_empty() && self.swept_controls.is_empty() {
            return None;
        }
        let now_ns = monotonic_ns();
        self.take_up_all::<Steps>(now_ns, turn)
            .or_else(|| self.take_up_all::<Controls>(now_ns, turn))
    }

    /// Takes up every swept request of kind `E`, starting at a position that moves
    /// every turn; keeps those that need more than one slice of work.
    fn take_up_all<E: Served>(&mut self, now_ns: u64, turn: &mut Turn<'_>) -> Option<StopReason> {
        // Taken out and put back, so its capacity stays (nothing allocates).
        let mut requests = std::mem::take(E::swept(self));
        rotate(&mut requests, self.rotation);
        let mut stop = None;
        for active in requests.drain(..) {
            if stop.is_none() {
                stop = turn.next(self);
            }
            if stop.is_some() {
                // Dropped unanswered: the server stops.
                continue;
            }
            if let Some(job) = self.take_up::<E>(active, now_ns) {
                E::jobs(self).1.push(job);
            }
        }
        *E::swept(self) = requests;
        stop
    }

    /// Gives every job of kind `E` in the works one slice of work, taking up the
    /// requests that came meanwhile before each; sends the replies that are complete.
    fn work_all<E: Served>(&mut self, turn: &mut Turn<'_>) -> Option<StopReason> {
        let mut i = 0;
        while i < E::jobs(self).1.len() {
            if let Some(stop) = turn.next(self).or_else(|| self.take_up_arrivals(turn)) {
                return Some(stop);
            }
            let (table, jobs, stats) = E::jobs(self);
            if i >= jobs.len() {
                break;
            }
            match slice::<E>(table, &mut jobs[i], stats) {
                Slice::Working => i += 1,
                Slice::Answered => {
                    let done = jobs.swap_remove(i);
                    E::finish(self, done);
                }
                Slice::Dropped => drop(jobs.swap_remove(i)),
            }
        }
        None
    }

    /// Takes a new request up: drops it if its client stopped waiting, else answers it
    /// or, if it needs more than a slice of work, returns it to keep in the works.
    fn take_up<E: Served>(&mut self, active: Active<E>, now_ns: u64) -> Option<InFlight<E>> {
        if !active.is_connected() {
            // The client gave up on it (its deadline passed): nobody waits for the reply.
            self.stats.dropped += 1;
            return None;
        }
        let owner = self.owner_of(active.origin().value());
        let Ok(mut loan) = active.loan_uninit() else {
            self.stats.send_failures += 1;
            return None;
        };
        // Written in place in the shared segment: no copy of the response.
        let response = loan.payload_mut().write(E::answering(&active, self.stats.requests));
        let progress = begin_guarded::<E>(&mut self.table, owner, &active, response, now_ns);
        // SAFETY: the payload was fully written by `write` above.
        let reply = unsafe { loan.assume_init() };
        match progress {
            Progress::Answered => {
                E::finish(
                    self,
                    InFlight {
                        active,
                        reply,
                        owner,
                        job: (),
                    },
                );
                None
            }
            Progress::Working(job) => Some(InFlight {
                active,
                reply,
                owner,
                job,
            }),
        }
    }

    /// Sends a step reply and wakes its client; publishes the plant's telemetry.
    fn finish_step<J>(&mut self, done: InFlight<Steps, J>) {
        let InFlight {
            active, reply, owner, ..
        } = done;
        let request: &StepRequest = &active;
        let r = reply.payload();
        let published =
            (r.status == Status::Ok as u32 && request.kind == StepKind::Step as u32).then_some((r.handle, r.t_s));
        if self.telemetry
            && self.subscribers > 0
            && let Some((handle, t_s)) = published
        {
            let sample = self.sample(handle, t_s, reply.payload().outputs());
            self.send_and_wake(reply, owner, &request.wake);
            self.publish(sample);
        } else {
            self.send_and_wake(reply, owner, &request.wake);
        }
    }

    /// Sends a control reply and wakes its client; publishes a batch's telemetry.
    fn finish_control<J>(&mut self, done: InFlight<Controls, J>) {
        let InFlight {
            active, reply, owner, ..
        } = done;
        let request: &ControlRequest = &active;
        let pending = self.batch_samples(request, reply.payload());
        self.send_and_wake(reply, owner, &request.wake);
        for s in pending {
            self.publish(s);
        }
    }

    /// The telemetry of a batch step's plants that stepped, if anyone subscribes.
    fn batch_samples(&mut self, request: &ControlRequest, r: &ControlResponse) -> Vec<TelemetrySample> {
        let batch = request.kind == ControlKind::BatchStep as u32 && self.telemetry && self.subscribers > 0;
        let mut pending: Vec<TelemetrySample> = Vec::new();
        if batch {
            let mut at = 0;
            for k in 0..(r.n_handles as usize) {
                let handle = request.handles[k];
                let n = self.table.public_name(handle).map_or(0, |(_, m)| {
                    let d = attitude::models::find(m).map(|e| e.description);
                    d.map_or(0, |d| d.states.len() + d.outputs.len())
                });
                if r.statuses[k] == Status::Ok as u32 {
                    pending.push(self.sample(handle, r.times_s[k], &r.values[at..at + n]));
                }
                at += n;
            }
        }
        pending
    }

    fn send_and_wake<R: std::fmt::Debug + ZeroCopySend>(
        &mut self,
        loan: iceoryx2::response_mut::ResponseMut<ipc::Service, R, ()>,
        owner: u128,
        wake: &Wake,
    ) {
        if loan.send().is_err() {
            // A client that vanished mid-request is its own problem, not the server's.
            self.stats.send_failures += 1;
        }
        self.stats.requests += 1;
        let Running { wakers, ports, .. } = self;
        wakers.wake(&ports.node, owner, wake, || live_client_nodes(ports).0);
    }

    fn sample(&mut self, handle: u64, t_s: f64, outputs: &[f64]) -> TelemetrySample {
        let (number, model) = self.table.public_name(handle).unwrap_or((0, ""));
        TelemetrySample::new(number, self.stats.telemetry_samples, model, t_s, outputs)
    }

    fn publish(&mut self, sample: TelemetrySample) {
        // Safe overflow: a full subscriber loses its oldest sample, the loop never waits.
        if self.ports.telemetry.send_copy(sample).is_ok() {
            self.stats.telemetry_samples += 1;
        }
    }

    fn refresh_subscribers(&mut self) {
        self.subscribers = self.ports.telemetry_service.dynamic_config().number_of_subscribers();
    }

    /// Takes up to `limit` remote requests up, then gives every remote request in the
    /// works one slice, looking at the clock after each and taking up the local
    /// requests that came meanwhile before each slice; returns whether there was any
    /// remote work, and why to stop if the server must.
    fn serve_remote(&mut self, limit: usize, clock: &mut Clock, options: &ServerOptions) -> (bool, Option<StopReason>) {
        let mut any = !self.remote_jobs.is_empty();
        for _ in 0..limit {
            let Some(pending) = self.ingress.as_mut().and_then(Ingress::next) else {
                break;
            };
            any = true;
            match pending.serve(self) {
                Ok(sent) => self.stats.send_failures += u64::from(!sent),
                Err(job) => self.remote_jobs.push(*job),
            }
            if let Some(reason) = self.on_the_clock(Instant::now(), clock, options) {
                return (any, Some(reason));
            }
        }
        let mut turn = Turn {
            first: true,
            clock,
            options,
        };
        // Taken out and put back: nothing below adds remote jobs.
        let mut jobs = std::mem::take(&mut self.remote_jobs);
        let mut stop = None;
        let mut i = 0;
        while i < jobs.len() {
            stop = turn.next(self).or_else(|| self.take_up_arrivals(&mut turn));
            if stop.is_some() {
                break;
            }
            match jobs[i].resume(self) {
                None => i += 1,
                Some(sent) => {
                    self.stats.send_failures += u64::from(!sent);
                    // Swapped to the end and dropped there (swap_remove would hand out
                    // a value of a type that, without the `zenoh` feature, has none).
                    let last = jobs.len() - 1;
                    jobs.swap(i, last);
                    jobs.truncate(last);
                }
            }
        }
        self.remote_jobs = jobs;
        (any, stop)
    }

    /// The owner key of a client port: the id of the node it belongs to, so that a
    /// client's step port and control port (two iceoryx2 clients) count as one owner.
    fn owner_of(&mut self, client_id: u128) -> u128 {
        if let Some(node) = self.owners.get(&client_id) {
            return *node;
        }
        let mut found = None;
        for service in [
            self.ports.step_service.dynamic_config(),
            self.ports.control_service.dynamic_config(),
        ] {
            service.list_clients(|c| {
                if c.client_id.value() == client_id {
                    found = Some(c.node_id.value());
                    CallbackProgression::Stop
                } else {
                    CallbackProgression::Continue
                }
            });
            if found.is_some() {
                break;
            }
        }
        // A client not listed (yet) owns nothing it could reach again: key it by itself.
        let node = found.unwrap_or(client_id);
        if found.is_some() && self.owners.len() < self.wakers.capacity {
            self.owners.insert(client_id, node);
        }
        node
    }

    /// Moves to the user's fresh default session if another process left this one
    /// (see [`serve`]); an explicit prefix stays where it is.
    fn follow_session(&mut self, options: &ServerOptions) {
        if options.iox2_prefix.is_some() {
            return;
        }
        let Some(left_because) = session::why_left(&self.ports.session) else {
            return;
        };
        let old = self.ports.session.prefix.clone();
        match open_ports(options) {
            Ok(ports) => {
                // Requests of the old session's clients: nobody will read their replies.
                self.swept_steps.clear();
                self.swept_controls.clear();
                for job in self.step_jobs.drain(..) {
                    self.table.abandon(&job.job);
                }
                for job in self.control_jobs.drain(..) {
                    self.table.abandon(&job.job);
                }
                self.ports = ports;
                self.owners.clear();
                self.wakers.by_tag.clear();
                eprintln!(
                    "attitude-plant-server: the session of prefix {old} was left for a fresh one ({left_because}); now serving in prefix {}.",
                    self.ports.session.prefix
                );
            }
            Err(e) => eprintln!(
                "attitude-plant-server: the session of prefix {old} was left, but the server cannot move to a fresh one yet ({e}); it tries again in a second."
            ),
        }
    }

    /// Dead nodes, departed clients' plants and wakers, telemetry subscribers.
    fn housekeeping(&mut self) {
        let state = self.ports.node.try_cleanup_dead_nodes();
        self.stats.cleanups += state.cleanups;
        // Clients that crashed are gone from the services after the cleanup above;
        // clients that disconnected are gone already. Their plants go with them.
        let (live_nodes, live_clients) = live_client_nodes(&self.ports);
        let remote_owners = self.ingress.as_ref().map(Ingress::live_owners).unwrap_or_default();
        let alive = |owner: u128| {
            if Ingress::is_remote(owner) {
                remote_owners.contains(&owner)
            } else {
                live_nodes.contains(&owner)
            }
        };
        self.stats.orphans_released += self.table.release_orphans(alive) as u64;
        self.wakers.by_tag.retain(|_, (owner, _)| live_nodes.contains(owner));
        self.owners.retain(|client, _| live_clients.contains(client));
        self.refresh_subscribers();
    }
}

/// Remote requests are answered as local ones are (the same handler, in slices, the
/// same telemetry), except that the response goes back through the ingress and no
/// local wake event is rung.
impl RemoteAnswers for Running {
    fn begin_step(&mut self, owner: u128, request: &StepRequest) -> (StepResponse, Option<Job>) {
        let mut response = Steps::answering(request, self.stats.requests);
        match begin_guarded::<Steps>(&mut self.table, owner, request, &mut response, monotonic_ns()) {
            Progress::Answered => {
                self.remote_step_answered(request, &response);
                (response, None)
            }
            Progress::Working(job) => (response, Some(job)),
        }
    }

    fn begin_control(&mut self, owner: u128, request: &ControlRequest) -> (Box<ControlResponse>, Option<Job>) {
        let mut response = Box::new(Controls::answering(request, self.stats.requests));
        match begin_guarded::<Controls>(&mut self.table, owner, request, &mut response, monotonic_ns()) {
            Progress::Answered => {
                self.remote_control_answered(request, &response);
                (response, None)
            }
            Progress::Working(job) => (response, Some(job)),
        }
    }

    fn resume_step(&mut self, job: &mut Job, request: &StepRequest, response: &mut StepResponse) -> bool {
        let done = resume_guarded::<Steps>(&mut self.table, job, request, response, monotonic_ns());
        if done {
            self.remote_step_answered(request, response);
        }
        done
    }

    fn resume_control(&mut self, job: &mut Job, request: &ControlRequest, response: &mut ControlResponse) -> bool {
        let done = resume_guarded::<Controls>(&mut self.table, job, request, response, monotonic_ns());
        if done {
            self.remote_control_answered(request, response);
        }
        done
    }
}

impl Running {
    /// Counts a complete remote step reply and publishes its telemetry.
    fn remote_step_answered(&mut self, request: &StepRequest, response: &StepResponse) {
        self.stats.requests += 1;
        let stepped = response.status == Status::Ok as u32 && request.kind == StepKind::Step as u32;
        if self.telemetry && self.subscribers > 0 && stepped {
            let sample = self.sample(response.handle, response.t_s, response.outputs());
            self.publish(sample);
        }
    }

    /// Counts a complete remote control reply and publishes a batch's telemetry.
    fn remote_control_answered(&mut self, request: &ControlRequest, response: &ControlResponse) {
        self.stats.requests += 1;
        for sample in self.batch_samples(request, response) {
            self.publish(sample);
        }
    }
}

/// The node ids and the client port ids of every client connected to either service.
fn live_client_nodes(ports: &Ports) -> (Vec<u128>, Vec<u128>) {
    let mut live_nodes: Vec<u128> = Vec::new();
    let mut live_clients: Vec<u128> = Vec::new();
    let mut collect = |c: &iceoryx2::service::dynamic_config::request_response::ClientDetails| {
        live_nodes.push(c.node_id.value());
        live_clients.push(c.client_id.value());
        CallbackProgression::Continue
    };
    ports.control_service.dynamic_config().list_clients(&mut collect);
    ports.step_service.dynamic_config().list_clients(&mut collect);
    (live_nodes, live_clients)
}
