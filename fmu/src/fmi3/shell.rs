//! The frame around every FMI 3.0 entry point that takes an instance: NULL check,
//! `catch_unwind`, legality guard, call, status and state transition.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::legality::{Function, State, guard, row_of};
use super::types::{fmi3Instance, fmi3Status};
use crate::instance::Instance;
use crate::status::{Outcome, Status};

pub use attitude::simulator::panic_message;

/// An FMI 3.0 instance: the shared instance and the state machine around it.
pub struct Component {
    /// State-machine state.
    pub state: State,
    /// Variables were set in Step Mode since the last fmi3DoStep (a Get would be illegal).
    pub set_since_step: bool,
    /// The model, the experiment and the logger.
    pub instance: Instance,
}

/// The fmi3Status of a status.
pub fn fmi3(s: Status) -> fmi3Status {
    match s {
        Status::Ok => fmi3Status::fmi3OK,
        Status::Warning => fmi3Status::fmi3Warning,
        Status::Discard => fmi3Status::fmi3Discard,
        Status::Error => fmi3Status::fmi3Error,
        Status::Fatal => fmi3Status::fmi3Fatal,
    }
}

/// Runs `body` on the instance behind `c` if `f` is legal in its state.
///
/// A NULL instance returns fmi3Error. A failure is logged as one sentence prefixed
/// with the function name; fmi3Error moves the instance to Terminated (from where
/// fmi3SetFMUState or fmi3Reset go on), fmi3Discard leaves it where it was, and a
/// panic becomes fmi3Fatal. A refused call changes nothing else.
///
/// # Safety
/// `c` must be NULL or an instance returned by an fmi3Instantiate function and not yet freed.
pub unsafe fn call(c: fmi3Instance, f: Function, body: impl FnOnce(&mut Component) -> Outcome) -> fmi3Status {
    // SAFETY: the caller passes NULL or a live instance.
    let Some(comp) = (unsafe { c.cast::<Component>().as_mut() }) else {
        return fmi3Status::fmi3Error;
    };
    let name = row_of(f).name;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if let Err(sentence) = guard(f, comp.instance.interface, comp.state) {
            comp.instance.log.status(Status::Error, &sentence);
            if comp.state != State::Fatal {
                comp.state = State::Terminated;
            }
            return Status::Error;
        }
        match body(comp) {
            Ok(status) => status,
            Err(failure) => {
                comp.instance
                    .log
                    .status(failure.status, &format!("{name}: {}", failure.sentence));
                if failure.status == Status::Error {
                    comp.state = State::Terminated;
                }
                failure.status
            }
        }
    }));
    fmi3(outcome.unwrap_or_else(|payload| {
        comp.state = State::Fatal;
        let message = panic_message(payload.as_ref()).replace(". ", "; ");
        comp.instance.log.status(
            Status::Fatal,
            &format!("{name} panicked ({message}) and the instance cannot be used any more."),
        );
        Status::Fatal
    }))
}

/// The number of values of a scalar request must equal the number of value references.
pub fn check_n_values(n_vr: usize, n_values: usize) -> Result<(), String> {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(format!(
            "expected nValues = nValueReferences = {n_vr} (every variable is a scalar) but it was {n_values}."
        ))
    }
}
