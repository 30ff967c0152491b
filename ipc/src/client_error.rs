//! The client's errors, all `Copy` (no heap), each variant one sentence. A server's
//! refusal carries its status and its own sentence in a fixed buffer ([`Rejection`]).

use std::fmt;
use std::time::Duration;

use iceoryx2::port::ReceiveError;
use iceoryx2::port::client::RequestSendError;

use crate::payload::{MESSAGE_LEN, Status, message_str};

/// A request the server answered with an error status.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Rejection {
    /// The status code as sent (see [`Status`]).
    pub code: u32,
    message: [u8; MESSAGE_LEN],
}

impl Rejection {
    /// The rejection of a response's status and message.
    pub fn new(code: u32, message: &[u8; MESSAGE_LEN]) -> Self {
        Rejection {
            code,
            message: *message,
        }
    }
    /// The status, if it is one this client knows.
    pub fn status(&self) -> Option<Status> {
        Status::from_code(self.code)
    }
    /// The server's sentence.
    pub fn message(&self) -> &str {
        message_str(&self.message)
    }
}

impl fmt::Debug for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rejection")
            .field("status", &self.status())
            .field("code", &self.code)
            .field("message", &self.message())
            .finish()
    }
}

impl fmt::Display for Rejection {
    /// The server's sentence without its period, so it can end a longer sentence.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = self
            .status()
            .map_or_else(|| format!("status {}", self.code), |s| format!("{s:?}"));
        write!(
            f,
            "the server refused the request ({status}): {}",
            self.message().trim_end_matches('.')
        )
    }
}

/// Why a client could not connect. Each is one sentence (without its period) ending
/// with what to do.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConnectError {
    /// The deadline of a request is zero.
    #[error("the deadline must be longer than zero")]
    ZeroDeadline,
    /// The user's session (root directory and prefix) cannot be used, or the client's
    /// iceoryx2 node cannot be created in it.
    #[error("{0}")]
    Session(String),
    /// A service name built from the service is not one iceoryx2 accepts.
    #[error("{name:?} is not a valid iceoryx2 service name")]
    InvalidServiceName {
        /// The name.
        name: String,
    },
    /// No server appeared within the connect timeout.
    #[error(
        "no plant server appeared on the service {service:?} within {waited_ms} ms; start attitude-plant-server with the same --service and --iox2-prefix"
    )]
    NoServer {
        /// The service waited on.
        service: String,
        /// How long the client waited \[ms\].
        waited_ms: u128,
    },
    /// No server appeared in the fresh session this client moved to, having found
    /// the old one damaged (its server moves there within a second, unless it stopped).
    #[error(
        "no plant server appeared on the service {service:?} within {waited_ms} ms in the fresh session this client moved to, as {why}; start attitude-plant-server again if it does not follow"
    )]
    NoServerAfterMove {
        /// The service waited on.
        service: String,
        /// How long the client waited \[ms\].
        waited_ms: u128,
        /// Why the session moved, naming the damaged file.
        why: String,
    },
    /// The service exists but stays in a state no client can open it in.
    #[error(
        "the service {name:?} exists but cannot be opened ({cause}); a process of another iceoryx2 version may share the prefix, so stop it or choose another --iox2-prefix"
    )]
    Unusable {
        /// The iceoryx2 service.
        name: String,
        /// iceoryx2's reason.
        cause: String,
    },
    /// The service is of another protocol version or another iceoryx2 version.
    #[error(
        "the service {name:?} cannot be opened ({cause}); the server speaks another protocol version or another iceoryx2 version"
    )]
    Incompatible {
        /// The iceoryx2 service.
        name: String,
        /// iceoryx2's reason.
        cause: String,
    },
    /// As many nodes as the service was created for have opened it already.
    #[error(
        "the service {name:?} already has as many nodes (clients, monitors, tools) as its server was started for (ExceedsMaxNumberOfNodes); stop some or restart the server with a larger --max-clients"
    )]
    TooManyNodes {
        /// The iceoryx2 service.
        name: String,
    },
    /// The server has no room for another client.
    #[error("the client port could not be created ({cause}); the server may be at its --max-clients")]
    NoClientPort {
        /// iceoryx2's reason.
        cause: String,
    },
    /// The event the server wakes a blocking client with could not be created.
    #[error("the client's wake event could not be created; use --wait busy-poll or check the session directory")]
    NoWakeEvent,
    /// The Zenoh configuration could not be built from the options.
    #[error("the Zenoh client could not be configured ({cause}); check the locator and the TLS file paths")]
    ZenohConfig {
        /// Zenoh's reason.
        cause: String,
    },
    /// Nothing accepted a connection at the locator within the connect timeout.
    #[error(
        "nothing accepted a connection at {locator} within {waited_ms} ms; start attitude-plant-server with --zenoh-listen there, or check the address and the firewall"
    )]
    ZenohUnreachable {
        /// The locator, e.g. `tcp/192.0.2.7:7447`.
        locator: String,
        /// How long the client tried \[ms\].
        waited_ms: u128,
    },
    /// The listener at the locator took the connection but refused the Zenoh session:
    /// a wrong user or password, or a TLS certificate it or this client does not trust.
    #[error(
        "the Zenoh listener at {locator} refused the session ({cause}); check the user and password against the server's --zenoh-credentials and, for tls/, the root certificate"
    )]
    ZenohRefused {
        /// The locator.
        locator: String,
        /// Zenoh's reason.
        cause: String,
    },
    /// The Zenoh session opened but no plant server answered on the service.
    #[error(
        "no plant server answered on the service \"{service}\" at {locator} within {waited_ms} ms; start attitude-plant-server there with the same --service"
    )]
    ZenohNoServer {
        /// The service asked for.
        service: String,
        /// The locator.
        locator: String,
        /// How long the client waited \[ms\].
        waited_ms: u128,
    },
    /// The plant server refused to open a session for this client.
    #[error("the plant server refused to open a session ({refusal:?}): {sentence}")]
    SessionRefused {
        /// Why, as a code.
        refusal: RemoteRefusal,
        /// The server's sentence (without its period).
        sentence: String,
    },
}

/// Why a request got no usable response.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransportError {
    /// The request could not be sent.
    Send(RequestSendError),
    /// No server was connected when the request was sent.
    NoServer,
    /// The server let go of the request without answering: it shut down, or it
    /// crashed and another process already removed its dead node.
    ServerGone,
    /// No response within the deadline: the server is busy, stuck or dead. Dead nodes
    /// were cleaned up, so a restarted server is found by the next request.
    Deadline {
        /// How long the client waited.
        waited: Duration,
        /// Dead nodes whose resources the client removed.
        dead_nodes_removed: u64,
    },
    /// The response could not be received.
    Receive(ReceiveError),
    /// The response answers another request.
    SeqMismatch {
        /// The seq sent.
        sent: u64,
        /// The seq in the response.
        received: u64,
    },
    /// The response is inconsistent with the request (counts, handle or version).
    Malformed,
    /// The server's remote ingress refused the request before the plant table saw it.
    Refused(RemoteRefusal),
    /// The Zenoh session is closed, so the request could not be sent.
    SessionClosed,
}

/// Why a plant server's remote (Zenoh) ingress refused a request or a session before
/// the plant table saw it. Each is one sentence saying what to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RemoteRefusal {
    /// The server knows no session with this client's token: it restarted, or it
    /// released the session when the client's liveliness token was lost.
    #[error("the server knows no session of this client (it restarted, or it lost the client's liveliness); reconnect")]
    UnknownSession,
    /// This client already has as many requests in flight as the server takes.
    #[error("this client already has as many requests in flight as the server takes; wait for their answers")]
    Busy,
    /// The request is not a message of the protocol (its size is wrong).
    #[error(
        "the server could not read the request (its size is not the protocol's); client and server must be built from the same version"
    )]
    Unreadable,
    /// The client speaks another protocol version or message layout.
    #[error("the server speaks another protocol version or message layout; use a client of the server's version")]
    Incompatible,
    /// The server already serves as many remote clients as it can.
    #[error("the server already serves as many remote clients as it can; try again after another disconnects")]
    Full,
    /// The server could not draw a session token.
    #[error("the server could not draw a session token from the system's random source; see the server's host")]
    NoRandomness,
    /// A code this client does not know (a newer server).
    #[error("the server refused with code {0}, which this client does not know")]
    Other(u8),
}

impl RemoteRefusal {
    /// The code on the wire.
    pub fn code(self) -> u8 {
        match self {
            RemoteRefusal::UnknownSession => 1,
            RemoteRefusal::Busy => 2,
            RemoteRefusal::Unreadable => 3,
            RemoteRefusal::Incompatible => 4,
            RemoteRefusal::Full => 5,
            RemoteRefusal::NoRandomness => 6,
            RemoteRefusal::Other(code) => code,
        }
    }

    /// The refusal of a wire code.
    pub fn from_code(code: u8) -> Self {
        match code {
            1 => RemoteRefusal::UnknownSession,
            2 => RemoteRefusal::Busy,
            3 => RemoteRefusal::Unreadable,
            4 => RemoteRefusal::Incompatible,
            5 => RemoteRefusal::Full,
            6 => RemoteRefusal::NoRandomness,
            other => RemoteRefusal::Other(other),
        }
    }
}

impl fmt::Display for TransportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TransportError::Send(e) => write!(f, "the request could not be sent ({e:?})"),
            TransportError::NoServer => {
                write!(
                    f,
                    "no plant server is connected to the service; start attitude-plant-server"
                )
            }
            TransportError::ServerGone => {
                write!(
                    f,
                    "the plant server dropped the request without answering (it stopped); start it again and reconnect"
                )
            }
            TransportError::Deadline {
                waited,
                dead_nodes_removed,
            } => write!(
                f,
                "no response within {} ms, so the server is gone or stuck ({dead_nodes_removed} dead nodes cleaned up); restart it and reconnect, or allow a longer deadline",
                waited.as_millis()
            ),
            TransportError::Receive(e) => write!(f, "the response could not be received ({e:?})"),
            TransportError::SeqMismatch { sent, received } => {
                write!(f, "the response carries seq {received} but the request had seq {sent}")
            }
            TransportError::Malformed => write!(f, "the response is inconsistent with the request"),
            TransportError::Refused(r) => write!(f, "{r}"),
            TransportError::SessionClosed => {
                write!(
                    f,
                    "the Zenoh session is closed, so the request could not be sent; reconnect"
                )
            }
        }
    }
}

/// Why a request failed. Whatever the cause, the plant is unchanged on the server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
// The refusal carries its sentence inline so the error is Copy and allocates nothing.
#[allow(clippy::large_enum_variant)]
pub enum RequestError {
    /// More values than one message carries, or the wrong number for the plant.
    Count {
        /// What was counted.
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many are allowed or needed.
        want: usize,
    },
    /// A model or variable name is longer than the protocol's name field.
    NameTooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// The request got no usable response.
    Transport(TransportError),
    /// The server refused it.
    Rejected(Rejection),
    /// The plant attached to is not of the model named ([`crate::PlantClient::attach`]):
    /// its outputs are not as many as the model's.
    OtherModel {
        /// The plant's outputs (states, then calculated outputs).
        outputs: usize,
        /// The named model's.
        model_outputs: usize,
    },
}

impl RequestError {
    /// The server's status, if the server refused.
    pub fn status(&self) -> Option<Status> {
        match self {
            RequestError::Rejected(r) => r.status(),
            _ => None,
        }
    }
}

impl fmt::Display for RequestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RequestError::Count { what, got, want } => write!(f, "{got} {what} were given but {want} are allowed"),
            RequestError::NameTooLong { len } => write!(f, "a name of {len} bytes is longer than the protocol's 32"),
            RequestError::Transport(e) => write!(f, "{e}"),
            RequestError::Rejected(r) => write!(f, "{r}"),
            RequestError::OtherModel { outputs, model_outputs } => write!(
                f,
                "the plant of that handle has {outputs} outputs but the model named has {model_outputs}: it is a plant of another model"
            ),
        }
    }
}

impl From<TransportError> for RequestError {
    fn from(e: TransportError) -> Self {
        RequestError::Transport(e)
    }
}

impl std::error::Error for TransportError {}
impl std::error::Error for RequestError {}
