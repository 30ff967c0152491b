//! The seam between the server loop and its remote ingress: what the loop asks of
//! the ingress (the next pending request, announcing its sleep, the sessions still
//! open) and what the ingress asks of the loop ([`RemoteAnswers`]: answer a
//! request from the plant table). With the `zenoh` feature the ingress is
//! `crate::zenoh`'s; without it there is none, and `Ingress` and `Pending` are
//! types without values, so the loop reads the same either way.

use std::path::PathBuf;

use super::{ServeError, ServerOptions};
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};
use crate::plants::Job;

/// Where and how a server listens for clients on other hosts, over Zenoh.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ZenohServerOptions {
    /// Zenoh endpoints to listen on: `tcp/ADDRESS:PORT`, `tls/ADDRESS:PORT`.
    pub listen: Vec<String>,
    /// The file of `user:password` lines a client must match.
    pub credentials: Option<PathBuf>,
    /// The server's certificate (PEM) for `tls/` endpoints.
    pub tls_certificate: Option<PathBuf>,
    /// Its private key (PEM).
    pub tls_private_key: Option<PathBuf>,
    /// Take sessions without user and password (only on a network where everyone
    /// may drive plants).
    pub anonymous: bool,
}

/// What the ingress has the server loop do with a remote request: take it up (the
/// reply begun, and a job if it needs more than one slice), then one slice per turn
/// until the reply is complete, the same as a local request. A reply completed here
/// is counted and its telemetry published.
#[cfg_attr(
    not(feature = "zenoh"),
    allow(
        dead_code,
        reason = "only the Zenoh ingress asks; without it no remote request exists"
    )
)]
pub(crate) trait RemoteAnswers {
    /// Takes up step `request` of the client with owner key `owner`.
    fn begin_step(&mut self, owner: u128, request: &StepRequest) -> (StepResponse, Option<Job>);
    /// Takes up control `request` of the client with owner key `owner`.
    fn begin_control(&mut self, owner: u128, request: &ControlRequest) -> (Box<ControlResponse>, Option<Job>);
    /// One more slice of a step job; whether `response` is complete.
    fn resume_step(&mut self, job: &mut Job, request: &StepRequest, response: &mut StepResponse) -> bool;
    /// One more slice of a control job; whether `response` is complete.
    fn resume_control(&mut self, job: &mut Job, request: &ControlRequest, response: &mut ControlResponse) -> bool;
}

#[cfg(feature = "zenoh")]
pub(super) use crate::zenoh::ingress::{RemoteJob, ZenohIngress as Ingress};

/// The ingress `options` ask for, if any; `prefix` is the server's session prefix.
#[cfg(feature = "zenoh")]
pub(super) fn open_ingress(options: &ServerOptions, prefix: &str) -> Result<Option<Ingress>, ServeError> {
    let Some(zenoh) = &options.zenoh else {
        return Ok(None);
    };
    let session = crate::session::session_with_prefix(prefix).map_err(ServeError::Session)?;
    Ingress::open(zenoh, &options.service, options.max_clients, session).map(Some)
}

#[cfg(not(feature = "zenoh"))]
pub(super) use absent::{Ingress, RemoteJob};

/// The ingress `options` ask for: none can be had without the feature.
#[cfg(not(feature = "zenoh"))]
pub(super) fn open_ingress(options: &ServerOptions, _prefix: &str) -> Result<Option<Ingress>, ServeError> {
    match options.zenoh {
        Some(_) => Err(ServeError::ZenohUnavailable),
        None => Ok(None),
    }
}

/// Without the `zenoh` feature: an ingress and a request that cannot exist.
#[cfg(not(feature = "zenoh"))]
mod absent {
    use super::RemoteAnswers;

    /// No ingress.
    pub(crate) enum Ingress {}

    /// No remote request.
    pub(crate) enum Pending {}

    /// No remote request in the works.
    pub(crate) enum RemoteJob {}

    impl Ingress {
        pub(crate) fn next(&mut self) -> Option<Pending> {
            match *self {}
        }
        pub(crate) fn announce_sleep(&mut self) -> bool {
            match *self {}
        }
        pub(crate) fn awake(&self) {
            match *self {}
        }
        pub(crate) fn is_remote(_owner: u128) -> bool {
            false
        }
        pub(crate) fn live_owners(&self) -> Vec<u128> {
            match *self {}
        }
    }

    impl Pending {
        pub(crate) fn serve(self, _answers: &mut impl RemoteAnswers) -> Result<bool, Box<RemoteJob>> {
            match self {}
        }
    }

    impl RemoteJob {
        pub(crate) fn resume(&mut self, _answers: &mut impl RemoteAnswers) -> Option<bool> {
            match *self {}
        }
    }
}
