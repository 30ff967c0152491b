//! The client's side: [`ZenohTransport`], the plant protocol over a Zenoh session
//! to a server's ingress, and [`ZenohClient`], the one [`Client`] over it.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use zenoh::Wait;
use zenoh::key_expr::KeyExpr;
use zenoh::liveliness::LivelinessToken;
use zenoh::query::{ConsolidationMode, Reply};

use crate::client::{Client, Transport};
use crate::client_error::{ConnectError, TransportError};
use crate::payload::{ControlRequest, ControlResponse, StepRequest, StepResponse};
use crate::service::DEFAULT_SERVICE;
use crate::zenoh::config::{ClientLink, client_config};
use crate::zenoh::protocol::{Keys, Message, OpenReply, OpenRequest, TOKEN_LEN, decode_refusal};
use crate::zenoh::sessions::Token;

/// How a client reaches a server over Zenoh. Every field is plain data (strings,
/// a path, durations), so other languages' wrappers fill it in directly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZenohOptions {
    /// The server's locator: `tcp/HOST:PORT`, or `tls/HOST:PORT` or `quic/HOST:PORT`
    /// with the name the server's certificate carries.
    pub locator: String,
    /// The service the server serves (its `--service`).
    pub service: String,
    /// The user name the server's credentials file lists; `None` for a server that
    /// takes anonymous sessions.
    pub user: Option<String>,
    /// That user's password.
    pub password: Option<String>,
    /// For `tls/` and `quic/`: the certificate (PEM) of the authority that signed the server's;
    /// `None` trusts the usual public authorities.
    pub tls_root_ca: Option<PathBuf>,
    /// Longest wait for one response before giving up (> 0).
    pub deadline: Duration,
    /// Longest wait for the listener and the server at connect.
    pub connect_timeout: Duration,
}

impl ZenohOptions {
    /// Defaults for `locator`: the default service, no credentials, a 1 s deadline and
    /// a 10 s connect timeout.
    pub fn new(locator: &str) -> Self {
        ZenohOptions {
            locator: locator.to_string(),
            service: DEFAULT_SERVICE.to_string(),
            user: None,
            password: None,
            tls_root_ca: None,
            deadline: Duration::from_secs(1),
            connect_timeout: Duration::from_secs(10),
        }
    }

    /// With `user` and `password`.
    pub fn with_credentials(mut self, user: &str, password: &str) -> Self {
        self.user = Some(user.to_string());
        self.password = Some(password.to_string());
        self
    }

    /// With the TLS root certificate at `path`.
    pub fn with_tls_root_ca(mut self, path: impl Into<PathBuf>) -> Self {
        self.tls_root_ca = Some(path.into());
        self
    }

    /// On `service` instead of the default.
    pub fn with_service(mut self, service: &str) -> Self {
        self.service = service.to_string();
        self
    }
}

/// A connection to a plant server over Zenoh (the server's `--zenoh-listen`).
pub type ZenohClient = Client<ZenohTransport>;

impl Client<ZenohTransport> {
    /// Connects to the server at `locator` on the default service as `user` with
    /// `password`.
    pub fn connect(locator: &str, user: &str, password: &str) -> Result<Self, ConnectError> {
        Self::connect_with(ZenohOptions::new(locator).with_credentials(user, password))
    }

    /// Connects as `options` say.
    pub fn connect_with(options: ZenohOptions) -> Result<Self, ConnectError> {
        ZenohTransport::connect(options).map(Client::new)
    }

    /// Connects again with the same options (after the server restarted: the plants
    /// of the old server are gone).
    pub fn reconnect(&mut self) -> Result<(), ConnectError> {
        *self = Self::connect_with(self.transport().options().clone())?;
        Ok(())
    }
}

/// The plant protocol over a Zenoh session: each request is a query on the
/// service's step or control key carrying the session token and the message, and
/// its reply, which Zenoh routes to this querier only, is the response.
///
/// While connected the client holds a liveliness token; when it goes (the transport
/// is dropped, the process dies, the link's lease runs out) the server ends the
/// session and destroys its plants.
pub struct ZenohTransport {
    // Declared before the session so that it is undeclared before the session closes.
    _liveliness: LivelinessToken,
    session: zenoh::Session,
    step_key: KeyExpr<'static>,
    control_key: KeyExpr<'static>,
    token: Token,
    options: ZenohOptions,
}

/// How long after the client's own deadline Zenoh gives up on a query, so that the
/// client's deadline is what ends a wait.
const ZENOH_TIMEOUT_MARGIN: Duration = Duration::from_millis(100);

impl ZenohTransport {
    /// Opens a Zenoh session to `options.locator`, waiting up to the connect timeout
    /// for something to accept the connection there, then opens a plant-protocol
    /// session with the server on `options.service`.
    pub fn connect(options: ZenohOptions) -> Result<Self, ConnectError> {
        if options.deadline.is_zero() {
            return Err(ConnectError::ZeroDeadline);
        }
        let start = Instant::now();
        let session = open_session(&options, start)?;
        let keys = Keys::of(&options.service);
        let declared = |e: zenoh::Error| ConnectError::ZenohConfig {
            cause: format!("the service's keys could not be declared ({e})"),
        };
        let step_key = session.declare_keyexpr(keys.step.clone()).wait().map_err(declared)?;
        let control_key = session.declare_keyexpr(keys.control.clone()).wait().map_err(declared)?;
        let opened = handshake(&session, &keys, &options, start)?;
        let liveliness = session
            .liveliness()
            .declare_token(Keys::client(&options.service, opened.id))
            .wait()
            .map_err(declared)?;
        Ok(ZenohTransport {
            _liveliness: liveliness,
            session,
            step_key,
            control_key,
            token: opened.token,
            options,
        })
    }

    /// The options in force.
    pub fn options(&self) -> &ZenohOptions {
        &self.options
    }

    /// Sends `request` with the session token on `key` and waits for its reply.
    fn exchange<Q: Message, R: Message>(
        &self,
        key: &KeyExpr<'static>,
        request: &Q,
        response: &mut R,
    ) -> Result<(), TransportError> {
        let mut payload = Vec::with_capacity(TOKEN_LEN + size_of::<Q>());
        payload.extend_from_slice(&self.token);
        payload.extend_from_slice(request.as_bytes());
        let deadline = self.options.deadline;
        let start = Instant::now();
        let replies = self
            .session
            .get(key)
            .payload(payload)
            .consolidation(ConsolidationMode::None)
            // Sent at once rather than held for a batch: one request at a time is lockstep.
            .express(true)
            .timeout(deadline + ZENOH_TIMEOUT_MARGIN)
            .wait()
            .map_err(|_| TransportError::SessionClosed)?;
        match replies.recv_timeout(deadline) {
            Ok(Some(reply)) => read_reply(&reply, response),
            Ok(None) => Err(deadline_passed(start)),
            // The query ended without a reply: no server matched it.
            Err(_) if start.elapsed() < deadline => Err(TransportError::NoServer),
            Err(_) => Err(deadline_passed(start)),
        }
    }
}

impl Drop for ZenohTransport {
    fn drop(&mut self) {
        let _ = self.session.close().wait();
    }
}

fn deadline_passed(start: Instant) -> TransportError {
    TransportError::Deadline {
        waited: start.elapsed(),
        dead_nodes_removed: 0,
    }
}

/// The response in `reply`, or the ingress's refusal.
fn read_reply<R: Message>(reply: &Reply, response: &mut R) -> Result<(), TransportError> {
    match reply.result() {
        Ok(sample) => response
            .copy_from(&sample.payload().to_bytes())
            .map_err(|_| TransportError::Malformed),
        Err(error) => Err(TransportError::Refused(decode_refusal(&error.payload().to_bytes()).0)),
    }
}

impl Transport for ZenohTransport {
    fn step(&mut self, request: &mut StepRequest, response: &mut StepResponse) -> Result<(), TransportError> {
        self.exchange(&self.step_key, request, response)
    }

    fn control(&mut self, request: &mut ControlRequest, response: &mut ControlResponse) -> Result<(), TransportError> {
        self.exchange(&self.control_key, request, response)
    }

    fn deadline(&self) -> Duration {
        self.options.deadline
    }

    fn set_deadline(&mut self, deadline: Duration) {
        self.options.deadline = deadline.max(Duration::from_micros(1));
    }
}

/// The TCP socket address of a `tcp/` or `tls/` locator (Zenoh's `#...` and `?...`
/// suffixes ignored), if it names one (a `quic/` listener is UDP: none).
fn socket_address(locator: &str) -> Option<std::net::SocketAddr> {
    let (protocol, address) = locator.split_once('/')?;
    if !matches!(protocol, "tcp" | "tls") {
        return None;
    }
    let address = address.split(['#', '?']).next()?;
    address.to_socket_addrs().ok()?.next()
}

/// Opens the Zenoh session. A listener that takes the TCP connection and then fails
/// the Zenoh handshake refused this client (credentials or TLS); one that takes no
/// connection may not be up yet, so it is tried again until the connect timeout. A
/// `quic/` listener (UDP) cannot be probed, so the session itself is tried again until
/// then, and a refusal is known only at the timeout.
fn open_session(options: &ZenohOptions, start: Instant) -> Result<zenoh::Session, ConnectError> {
    let link = ClientLink {
        locator: &options.locator,
        credentials: options.user.as_deref().zip(options.password.as_deref()),
        tls_root_ca: options.tls_root_ca.as_ref(),
    };
    let config = client_config(&link).map_err(|cause| ConnectError::ZenohConfig { cause })?;
    let address = socket_address(&options.locator);
    let udp = options.locator.starts_with("quic/");
    loop {
        let listening = address.is_none_or(|a| TcpStream::connect_timeout(&a, Duration::from_secs(1)).is_ok());
        if listening {
            let opened = zenoh::open(within(
                &config,
                options.connect_timeout.saturating_sub(start.elapsed()),
            )?)
            .wait();
            let retry = udp && opened.is_err() && start.elapsed() < options.connect_timeout;
            if !retry {
                return opened.map_err(|e| ConnectError::ZenohRefused {
                    locator: options.locator.clone(),
                    cause: e.to_string(),
                });
            }
        } else if start.elapsed() >= options.connect_timeout {
            return Err(ConnectError::ZenohUnreachable {
                locator: options.locator.clone(),
                waited_ms: start.elapsed().as_millis(),
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `config` with Zenoh's link-opening timeout (10 s by default) set to `left`, so that
/// an attempt ends within the connect timeout.
fn within(config: &zenoh::Config, left: Duration) -> Result<zenoh::Config, ConnectError> {
    let mut attempt = config.clone();
    let ms = left.as_millis().max(1);
    attempt
        .insert_json5("transport/unicast/open_timeout", &ms.to_string())
        .map_err(|e| ConnectError::ZenohConfig {
            cause: format!("the link-opening timeout of {ms} ms was refused ({e})"),
        })?;
    Ok(attempt)
}

/// Opens the plant-protocol session: retried until a server answers on the
/// service or the connect timeout passes.
fn handshake(
    session: &zenoh::Session,
    keys: &Keys,
    options: &ZenohOptions,
    start: Instant,
) -> Result<OpenReply, ConnectError> {
    loop {
        let left = options.connect_timeout.saturating_sub(start.elapsed());
        let replies = session
            .get(&keys.open)
            .payload(OpenRequest::ours().encode())
            .consolidation(ConsolidationMode::None)
            .timeout(left.max(Duration::from_millis(1)))
            .wait()
            .map_err(|e| ConnectError::ZenohConfig {
                cause: format!("the opening query could not be sent ({e})"),
            })?;
        if let Ok(reply) = replies.recv() {
            return match reply.result() {
                Ok(sample) => OpenReply::decode(&sample.payload().to_bytes()).ok_or_else(|| unreadable_reply(options)),
                Err(error) => {
                    let bytes = error.payload().to_bytes();
                    let (refusal, sentence) = decode_refusal(&bytes);
                    Err(ConnectError::SessionRefused {
                        refusal,
                        sentence: sentence.trim_end_matches('.').to_string(),
                    })
                }
            };
        }
        if start.elapsed() >= options.connect_timeout {
            return Err(ConnectError::ZenohNoServer {
                service: options.service.clone(),
                locator: options.locator.clone(),
                waited_ms: start.elapsed().as_millis(),
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn unreadable_reply(options: &ZenohOptions) -> ConnectError {
    ConnectError::SessionRefused {
        refusal: crate::client_error::RemoteRefusal::Incompatible,
        sentence: format!(
            "what answered on {}/open at {} is not a plant server of this protocol",
            options.service, options.locator
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wrappers in other languages (a Python class, say) move the client between threads.
    #[test]
    fn the_client_can_move_between_threads() {
        fn send<T: Send>() {}
        send::<ZenohClient>();
    }

    #[test]
    fn locators_name_socket_addresses() {
        assert_eq!(
            socket_address("tcp/127.0.0.1:7447#iface=lo"),
            Some("127.0.0.1:7447".parse().unwrap())
        );
        assert_eq!(socket_address("tls/[::1]:7448"), Some("[::1]:7448".parse().unwrap()));
        assert_eq!(socket_address("tcp/no-port"), None);
        assert_eq!(socket_address("quic/127.0.0.1:7447"), None);
    }
}
