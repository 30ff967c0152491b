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

/// Why a call failed: Discard or Error, with the phrase to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// [`Status::Discard`] or [`Status::Error`].
    pub status: Status,
    /// One lowercase phrase without the final full stop, which the logger adds
    /// ([`crate::log::sentence`]).
    pub phrase: String,
}

impl Failure {
    /// A refused call (fmi2Error / fmi3Error).
    pub fn error(phrase: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            phrase: phrase.into(),
        }
    }

    /// A call that could not complete and left the instance as it was.
    pub fn discard(phrase: impl Into<String>) -> Self {
        Failure {
            status: Status::Discard,
            phrase: phrase.into(),
        }
    }
}

impl From<String> for Failure {
    fn from(phrase: String) -> Self {
        Failure::error(phrase)
    }
}

impl From<&str> for Failure {
    fn from(phrase: &str) -> Self {
        Failure::error(phrase)
    }
}

/// What a function body returns.
pub type Outcome = Result<Status, Failure>;

/// The successful outcome.
pub const OK: Outcome = Ok(Status::Ok);
