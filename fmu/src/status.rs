//! The status every function returns, shared by both standards (`fmi2Status` and
//! `fmi3Status` have the same five values in the same order), and how a call fails.

/// A call's outcome, ordered by severity so the worst of several is a plain `max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    Ok,
    /// Something is not right, but the computation can continue.
    Warning,
    /// The call did not complete and the instance is as before it (a step that
    /// could not be taken); the importer may try another way.
    Discard,
    /// The call failed: bad arguments, a call the state machine forbids.
    Error,
    /// A panic: the instance can only be freed.
    Fatal,
}

/// Why a call failed: Discard or Error, with the one sentence to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// [`Status::Discard`] or [`Status::Error`].
    pub status: Status,
    /// One sentence, ending with a full stop.
    pub sentence: String,
}

impl Failure {
    /// A refused call (fmi2Error / fmi3Error).
    pub fn error(sentence: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            sentence: sentence.into(),
        }
    }

    /// A call that could not complete and left the instance as it was.
    pub fn discard(sentence: impl Into<String>) -> Self {
        Failure {
            status: Status::Discard,
            sentence: sentence.into(),
        }
    }
}

impl From<String> for Failure {
    fn from(sentence: String) -> Self {
        Failure::error(sentence)
    }
}

impl From<&str> for Failure {
    fn from(sentence: &str) -> Self {
        Failure::error(sentence)
    }
}

/// What a function body returns.
pub type Outcome = Result<Status, Failure>;

/// The successful outcome.
pub const OK: Outcome = Ok(Status::Ok);
