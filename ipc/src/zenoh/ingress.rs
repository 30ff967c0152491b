//! The server's Zenoh ingress: a Zenoh session listening where it was told, with a
//! queryable on each of the service's three keys and a subscriber of the clients'
//! liveliness tokens.
//!
//! The callbacks run on Zenoh's threads and never touch the plant table. The
//! handshake is answered there (it only opens a [`Sessions`] entry); a step or
//! control query is checked there (its token names an open session, which has fewer
//! than [`crate::service::limits::ACTIVE_REQUESTS_PER_CLIENT`] requests in flight,
//! and its payload is one message of the protocol), then queued with its reply
//! handle as a [`Pending`] request for the server loop, which answers it with the
//! same plant table and exchange code as a local request ([`Pending::serve`]). A
//! refusal at this stage is a Zenoh error reply with a [`RemoteRefusal`] code.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use zenoh::Wait;
use zenoh::pubsub::Subscriber;
use zenoh::query::{Query, Queryable};
use zenoh::sample::SampleKind;

use crate::client_error::RemoteRefusal;
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, PROTOCOL_VERSION, StepKind, StepRequest, StepResponse,
};
use crate::plants::Job;
use crate::server::{RemoteAnswers, ServeError, ZenohServerOptions};
use crate::session::Session as Iox2Session;
use crate::zenoh::config::server_config;
use crate::zenoh::protocol::{Keys, Message, OpenReply, OpenRequest, TOKEN_LEN, encode_refusal};
use crate::zenoh::sessions::{REMOTE_OWNER_BIT, Sessions, Token, draw_from_urandom};
use crate::zenoh::waker::{Doorbell, Waker};

/// What the callbacks and the server loop share.
struct Shared {
    sessions: Mutex<Sessions>,
    doorbell: Arc<Doorbell>,
}

impl Shared {
    fn sessions(&self) -> MutexGuard<'_, Sessions> {
        // A callback that panicked holding the lock left the table consistent (every
        // change is one map operation), so a poisoned lock is used as it is.
        self.sessions.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// A remote request waiting for the server loop: its owner, the request, and the
/// query to reply to. Dropping it without a reply lets the client's query end
/// without an answer (its deadline tells it).
pub(crate) struct Pending {
    owner: u128,
    request: Request,
    query: Query,
    token: Token,
    shared: Arc<Shared>,
}

/// A request of either kind.
enum Request {
    Step(Box<StepRequest>),
    Control(Box<ControlRequest>),
}

/// A remote request the server loop works on over several turns, in slices like a
/// local one: the request with its query, the reply written so far, and the job.
pub(crate) struct RemoteJob {
    pending: Pending,
    reply: Reply,
    job: Job,
}

/// The reply of a remote request in the works.
enum Reply {
    Step(Box<StepResponse>),
    Control(Box<ControlResponse>),
}

impl Pending {
    /// Has `answers` take the request up for its owner: answered, with the response
    /// sent to this request's client only (`Ok`, false if Zenoh could not send it),
    /// or a job to give a slice every turn.
    pub(crate) fn serve(self, answers: &mut impl RemoteAnswers) -> Result<bool, Box<RemoteJob>> {
        let (reply, job) = match &self.request {
            Request::Step(request) => match answers.begin_step(self.owner, request) {
                (response, None) => return Ok(self.reply(&response)),
                (response, Some(job)) => (Reply::Step(Box::new(response)), job),
            },
            Request::Control(request) => match answers.begin_control(self.owner, request) {
                (response, None) => return Ok(self.reply(&*response)),
                (response, Some(job)) => (Reply::Control(response), job),
            },
        };
        Err(Box::new(RemoteJob {
            pending: self,
            reply,
            job,
        }))
    }
    fn reply<M: Message>(&self, response: &M) -> bool {
        self.query
            .reply(self.query.key_expr().clone(), response.as_bytes())
            // Sent at once rather than held for a batch: the client waits for it.
            .express(true)
            .wait()
            .is_ok()
    }
}

impl RemoteJob {
    /// Has `answers` work one more slice; once the reply is complete, sends it and
    /// says whether Zenoh could.
    pub(crate) fn resume(&mut self, answers: &mut impl RemoteAnswers) -> Option<bool> {
        let RemoteJob { pending, reply, job } = self;
        match (&pending.request, reply) {
            (Request::Step(request), Reply::Step(response)) => answers
                .resume_step(job, request, response)
                .then(|| pending.reply(&**response)),
            (Request::Control(request), Reply::Control(response)) => answers
                .resume_control(job, request, response)
                .then(|| pending.reply(&**response)),
            _ => unreachable!("a job's reply is of its request's kind"),
        }
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        self.shared.sessions().finished(&self.token);
    }
}

/// The kinds of request a queryable takes.
trait Queued: Message {
    /// A request to copy the payload into.
    fn blank() -> Box<Self>;
    /// The request as the queue carries it.
    fn wrap(request: Box<Self>) -> Request;
}

impl Queued for StepRequest {
    fn blank() -> Box<Self> {
        Box::new(StepRequest::new(StepKind::Step))
    }
    fn wrap(request: Box<Self>) -> Request {
        Request::Step(request)
    }
}

impl Queued for ControlRequest {
    fn blank() -> Box<Self> {
        Box::new(ControlRequest::new(ControlKind::Create))
    }
    fn wrap(request: Box<Self>) -> Request {
        Request::Control(request)
    }
}

/// The ingress: the Zenoh session and what it declared, the queue the callbacks
/// fill, and the thread that wakes a blocked server. Dropping it undeclares
/// everything and closes the session.
pub(crate) struct ZenohIngress {
    // Declared before the session so that they are undeclared before it closes.
    _queryables: [Queryable<()>; 3],
    _liveliness: Subscriber<()>,
    session: zenoh::Session,
    queue: Receiver<Pending>,
    peeked: Option<Pending>,
    shared: Arc<Shared>,
    _waker: Waker,
}

impl ZenohIngress {
    /// Listens as `options` say and serves `service` for at most `capacity` remote
    /// clients at once; `iox2` is the server's session, in which the waker opens the
    /// server's wake event.
    pub(crate) fn open(
        options: &ZenohServerOptions,
        service: &str,
        capacity: usize,
        iox2: Iox2Session,
    ) -> Result<Self, ServeError> {
        let config = server_config(options, service).map_err(ServeError::ZenohOptions)?;
        let waker = Waker::start(iox2, service).map_err(ServeError::ZenohStart)?;
        let session = zenoh::open(config).wait().map_err(|e| {
            ServeError::ZenohStart(format!(
                "the Zenoh session could not listen on {} ({e}); is the address this host's and the port free, and are the credentials and TLS files readable?",
                options.listen.join(", ")
            ))
        })?;
        let shared = Arc::new(Shared {
            sessions: Mutex::new(Sessions::new(capacity)),
            doorbell: Arc::clone(waker.doorbell()),
        });
        let (sender, queue) = channel();
        let keys = Keys::of(service);
        let declared =
            |e: zenoh::Error| ServeError::ZenohStart(format!("the Zenoh ingress could not declare its keys ({e})"));
        let open = {
            let shared = Arc::clone(&shared);
            session
                .declare_queryable(&keys.open)
                .complete(true)
                .callback(move |query| answer_open(&shared, &query))
                .wait()
                .map_err(declared)?
        };
        let step = queue_on::<StepRequest>(&session, &keys.step, &shared, &sender).map_err(declared)?;
        let control = queue_on::<ControlRequest>(&session, &keys.control, &shared, &sender).map_err(declared)?;
        let liveliness = {
            let shared = Arc::clone(&shared);
            session
                .liveliness()
                .declare_subscriber(&keys.clients)
                .history(true)
                .callback(move |sample| {
                    if let Some(id) = Keys::client_id(sample.key_expr().as_str()) {
                        shared.sessions().liveliness(id, sample.kind() == SampleKind::Put);
                    }
                })
                .wait()
                .map_err(declared)?
        };
        Ok(ZenohIngress {
            _queryables: [open, step, control],
            _liveliness: liveliness,
            session,
            queue,
            peeked: None,
            shared,
            _waker: waker,
        })
    }

    /// The next request waiting, if any.
    pub(crate) fn next(&mut self) -> Option<Pending> {
        self.peeked.take().or_else(|| self.queue.try_recv().ok())
    }

    /// Announces that the server is about to block; false (and awake again) if a
    /// request is already waiting, so the server must not block.
    pub(crate) fn announce_sleep(&mut self) -> bool {
        self.shared.doorbell.announce_sleep();
        if self.peeked.is_none() {
            self.peeked = self.queue.try_recv().ok();
        }
        if self.peeked.is_some() {
            self.shared.doorbell.awake();
            return false;
        }
        true
    }

    /// The server woke up.
    pub(crate) fn awake(&self) {
        self.shared.doorbell.awake();
    }

    /// Whether `owner` is the owner key of a remote session.
    pub(crate) fn is_remote(owner: u128) -> bool {
        owner & REMOTE_OWNER_BIT != 0
    }

    /// The owner keys of the sessions still open (ending those that never showed a
    /// liveliness token).
    pub(crate) fn live_owners(&self) -> Vec<u128> {
        self.shared.sessions().live_owners(Instant::now())
    }
}

impl Drop for ZenohIngress {
    fn drop(&mut self) {
        let _ = self.session.close().wait();
    }
}

/// Declares the queryable of `key`, which checks its queries (requests of type `Q`)
/// and queues them.
fn queue_on<Q: Queued>(
    session: &zenoh::Session,
    key: &str,
    shared: &Arc<Shared>,
    sender: &Sender<Pending>,
) -> zenoh::Result<Queryable<()>> {
    let shared = Arc::clone(shared);
    let sender = sender.clone();
    session
        .declare_queryable(key)
        .complete(true)
        .callback(move |query| admit::<Q>(&shared, &sender, query))
        .wait()
}

/// Checks one step or control query and queues it, or refuses it.
fn admit<Q: Queued>(shared: &Arc<Shared>, sender: &Sender<Pending>, query: Query) {
    let mut request = Q::blank();
    let token = {
        let payload = query.payload().map(|p| p.to_bytes());
        let bytes = payload.as_deref().unwrap_or(&[]);
        let read = bytes
            .split_at_checked(TOKEN_LEN)
            .and_then(|(token, message)| request.copy_from(message).ok().map(|()| token));
        match read {
            Some(token) => Token::try_from(token).expect("TOKEN_LEN bytes"),
            None => return refuse(&query, RemoteRefusal::Unreadable),
        }
    };
    let admitted = shared.sessions().admit(&token);
    let owner = match admitted {
        Ok(owner) => owner,
        Err(refusal) => return refuse(&query, refusal),
    };
    let pending = Pending {
        owner,
        request: Q::wrap(request),
        query,
        token,
        shared: Arc::clone(shared),
    };
    // The receiver goes only with the ingress, which undeclares this callback first.
    if sender.send(pending).is_ok() {
        shared.doorbell.ring_if_asleep();
    }
}

/// Answers the handshake: a new session, or a refusal.
fn answer_open(shared: &Shared, query: &Query) {
    let ours = OpenRequest::ours();
    let theirs = query.payload().and_then(|p| OpenRequest::decode(&p.to_bytes()));
    match theirs {
        None => return refuse(query, RemoteRefusal::Unreadable),
        Some(theirs) if theirs != ours => {
            let sentence = format!(
                "this server speaks protocol {} with messages of {:?} bytes but the client {} with {:?}",
                ours.protocol, ours.sizes, theirs.protocol, theirs.sizes
            );
            let _ = query
                .reply_err(encode_refusal(RemoteRefusal::Incompatible, &sentence))
                .wait();
            return;
        }
        Some(_) => {}
    }
    let opened = shared.sessions().open(Instant::now(), draw_from_urandom);
    match opened {
        Ok((token, id)) => {
            let reply = OpenReply {
                protocol: PROTOCOL_VERSION,
                token,
                id,
            };
            let _ = query.reply(query.key_expr().clone(), reply.encode()).wait();
        }
        Err(refusal) => refuse(query, refusal),
    }
}

/// A Zenoh error reply with `refusal`'s code and sentence.
fn refuse(query: &Query, refusal: RemoteRefusal) {
    let _ = query.reply_err(encode_refusal(refusal, &refusal.to_string())).wait();
}
