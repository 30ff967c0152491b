//! The client's errors: one enum per operation, all `Copy` (no heap), each variant
//! one sentence. A server's refusal carries its status and its own sentence in a
//! fixed buffer ([`Rejection`]).

use std::fmt;
use std::time::Duration;

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::ReceiveError;
use iceoryx2::port::client::RequestSendError;
use iceoryx2::service::builder::request_response::RequestResponseOpenError;
use iceoryx2::service::port_factory::client::ClientCreateError;

use crate::payload::{MESSAGE_LEN, PlantResponse, Status, fixed_str};

/// A request the server answered with an error status.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Rejection {
    /// The status code as sent (see [`Status`]).
    pub code: u32,
    message: [u8; MESSAGE_LEN],
}

impl Rejection {
    /// The rejection a response carries.
    pub fn of(response: &PlantResponse) -> Self {
        Rejection { code: response.status, message: response.message }
    }
    /// The status, if it is one this client knows.
    pub fn status(&self) -> Option<Status> {
        Status::from_code(self.code)
    }
    /// The server's sentence.
    pub fn message(&self) -> &str {
        fixed_str(&self.message)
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
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the server refused the request ({:?}): {}", self.status(), self.message())
    }
}

/// Why a client could not connect.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectError {
    /// The service name is not a valid iceoryx2 service name.
    InvalidServiceName,
    /// The iceoryx2 prefix is not a valid file name.
    InvalidPrefix,
    /// The iceoryx2 node could not be created.
    Node(NodeCreationFailure),
    /// The service exists but cannot be opened (other payload types or iceoryx2 version).
    Open(RequestResponseOpenError),
    /// No server appeared on the service within the connect timeout.
    NoServer {
        /// How long the client waited.
        waited: Duration,
    },
    /// The client port could not be created (the server's client limit is reached).
    Client(ClientCreateError),
}

impl fmt::Display for ConnectError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConnectError::InvalidServiceName => write!(f, "the service name is not a valid iceoryx2 service name"),
            ConnectError::InvalidPrefix => write!(f, "the iceoryx2 prefix is not a valid file name"),
            ConnectError::Node(e) => write!(f, "the iceoryx2 node could not be created: {e:?}"),
            ConnectError::Open(e) => write!(f, "the service exists but cannot be opened: {e:?}"),
            ConnectError::NoServer { waited } => write!(f, "no plant server appeared on the service within {waited:?}"),
            ConnectError::Client(e) => write!(f, "the client port could not be created (too many clients?): {e:?}"),
        }
    }
}

/// Why a request got no usable response. Shared by every operation's error.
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
    /// The response is inconsistent with the request (counts, plant id or version).
    Malformed,
}

impl fmt::Display for TransportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TransportError::Send(e) => write!(f, "the request could not be sent: {e:?}"),
            TransportError::NoServer => write!(f, "no plant server is connected to the service"),
            TransportError::ServerGone => write!(f, "the plant server dropped the request without answering"),
            TransportError::Deadline { waited, dead_nodes_removed } => write!(
                f,
                "no response within {waited:?}; the server may have crashed ({dead_nodes_removed} dead nodes cleaned up)"
            ),
            TransportError::Receive(e) => write!(f, "the response could not be received: {e:?}"),
            TransportError::SeqMismatch { sent, received } => {
                write!(f, "the response carries seq {received} but the request had seq {sent}")
            }
            TransportError::Malformed => write!(f, "the response is inconsistent with the request"),
        }
    }
}

/// Why a plant could not be created.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CreateError {
    /// A model or variable name is longer than the protocol's name field.
    NameTooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// More overrides than one request carries.
    TooManyOverrides {
        /// How many were given.
        got: usize,
    },
    /// A longer initial state than one request carries.
    TooManyValues {
        /// How many were given.
        got: usize,
    },
    /// The request got no usable response.
    Transport(TransportError),
    /// The server refused (unknown model, bad parameter, bad state, ...).
    Rejected(Rejection),
}

impl fmt::Display for CreateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CreateError::NameTooLong { len } => write!(f, "a name of {len} bytes is longer than the protocol allows"),
            CreateError::TooManyOverrides { got } => write!(f, "{got} overrides are more than one request carries"),
            CreateError::TooManyValues { got } => {
                write!(f, "an initial state of {got} values is more than one request carries")
            }
            CreateError::Transport(e) => write!(f, "creating the plant failed: {e}"),
            CreateError::Rejected(r) => write!(f, "creating the plant failed: {r}"),
        }
    }
}

/// Why a step failed. The plant is unchanged on the server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepError {
    /// More inputs than one request carries.
    TooManyInputs {
        /// How many were given.
        got: usize,
    },
    /// The request got no usable response.
    Transport(TransportError),
    /// The server refused (wrong input count, non-finite input, h <= 0, failed step).
    Rejected(Rejection),
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::TooManyInputs { got } => write!(f, "{got} inputs are more than one request carries"),
            StepError::Transport(e) => write!(f, "the step failed: {e}"),
            StepError::Rejected(r) => write!(f, "the step failed: {r}"),
        }
    }
}

/// Why a plant could not be destroyed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DestroyError {
    /// The request got no usable response.
    Transport(TransportError),
    /// The server refused (no such plant).
    Rejected(Rejection),
}

impl fmt::Display for DestroyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DestroyError::Transport(e) => write!(f, "destroying the plant failed: {e}"),
            DestroyError::Rejected(r) => write!(f, "destroying the plant failed: {r}"),
        }
    }
}

/// Why a variable could not be described.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DescribeError {
    /// The model name is longer than the protocol's name field.
    NameTooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// The request got no usable response.
    Transport(TransportError),
    /// The server refused (unknown model, index out of range).
    Rejected(Rejection),
}

impl fmt::Display for DescribeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DescribeError::NameTooLong { len } => {
                write!(f, "a model name of {len} bytes is longer than the protocol allows")
            }
            DescribeError::Transport(e) => write!(f, "describing the variable failed: {e}"),
            DescribeError::Rejected(r) => write!(f, "describing the variable failed: {r}"),
        }
    }
}

impl std::error::Error for ConnectError {}
impl std::error::Error for TransportError {}
impl std::error::Error for CreateError {}
impl std::error::Error for StepError {}
impl std::error::Error for DestroyError {}
impl std::error::Error for DescribeError {}
