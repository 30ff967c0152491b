//! The frame around every FMI 2.0 entry point that takes an instance: NULL check,
//! `catch_unwind`, legality guard, call, status and state transition. Like
//! Reference-FMUs' `BEGIN_FUNCTION`/`END_FUNCTION`, so each exported function is a
//! few lines.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::legality::{Function, State, guard, row_of};
use super::types::{fmi2Component, fmi2Status};
pub use crate::ffi::{input, non_null, output};
use crate::instance::Instance;
use crate::status::{Outcome, Status};

pub use attitude::simulator::panic_message;

/// An FMI 2.0 instance: the shared instance and the state machine around it.
pub struct Component {
    /// State-machine state.
    pub state: State,
    /// Variables were set in stepComplete since the last fmi2DoStep (a Get would be illegal).
    pub set_since_step: bool,
    /// The model, the experiment and the logger.
    pub instance: Instance,
}

/// The fmi2Status of a status.
pub fn fmi2(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

/// Runs `body` on the instance behind `c` if `f` is legal in its state.
///
/// A NULL instance returns fmi2Error (there is no logger to tell). A failure is
/// logged as one sentence prefixed with the function name; fmi2Error moves the
/// instance to the error state and a panic to the fatal state (fmi2Fatal instead of
/// unwinding into the importer, which would abort it). A refused call changes
/// nothing else: the model, its values and its experiment stay as they were.
///
/// # Safety
/// `c` must be NULL or an instance returned by fmi2Instantiate and not yet freed.
pub unsafe fn call(c: fmi2Component, f: Function, body: impl FnOnce(&mut Component) -> Outcome) -> fmi2Status {
    // SAFETY: the caller passes NULL or a live instance.
    let Some(comp) = (unsafe { c.cast::<Component>().as_mut() }) else {
        return fmi2Status::fmi2Error;
    };
    let name = row_of(f).name;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if let Err(sentence) = guard(f, comp.instance.interface, comp.state) {
            comp.instance.log.status(Status::Error, &sentence);
            if comp.state != State::Fatal {
                comp.state = State::Error;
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
                    comp.state = State::Error;
                }
                failure.status
            }
        }
    }));
    fmi2(outcome.unwrap_or_else(|payload| {
        comp.state = State::Fatal;
        let message = panic_message(payload.as_ref()).replace(". ", "; ");
        comp.instance.log.status(
            Status::Fatal,
            &format!("{name} panicked ({message}) and the instance cannot be used any more."),
        );
        Status::Fatal
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::co_simulation::fmi2DoStep;
    use crate::fmi2::common::{fmi2FreeInstance, fmi2GetReal};
    use crate::interface::Interface;
    use crate::log::Logger;
    use crate::variables::Layout;

    fn component() -> fmi2Component {
        let entry = &attitude::models::CATALOG[0];
        let layout = Layout {
            description: entry.description,
            with_time: false,
        };
        let inst = Instance::new(
            entry,
            layout,
            crate::guid::guid(entry.description),
            Interface::CoSimulation,
            Logger::silent(),
            None,
        )
        .unwrap();
        Box::into_raw(Box::new(Component {
            state: State::StepComplete,
            set_since_step: false,
            instance: inst,
        }))
        .cast()
    }

    #[test]
    fn a_panic_becomes_fatal_and_nothing_is_accepted_after_it() {
        let c = component();
        let status = unsafe { call(c, Function::DoStep, |_| panic!("boom")) };
        assert_eq!(status, fmi2Status::fmi2Fatal);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Fatal);
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 0) }, fmi2Status::fmi2Error);
        let vr = [0u32];
        let mut v = [0.0];
        assert_eq!(
            unsafe { fmi2GetReal(c, vr.as_ptr(), 1, v.as_mut_ptr()) },
            fmi2Status::fmi2Error
        );
        // The standard's table allows nothing in the fatal state, not even freeing:
        // the instance is left as it is (and reclaimed here by the test itself).
        unsafe { fmi2FreeInstance(c) };
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Fatal);
        drop(unsafe { Box::from_raw(c.cast::<Component>()) });
    }

    #[test]
    fn a_null_instance_is_an_error_not_a_crash() {
        let status = unsafe { call(std::ptr::null_mut(), Function::DoStep, |_| Ok(Status::Ok)) };
        assert_eq!(status, fmi2Status::fmi2Error);
    }

    #[test]
    fn an_error_moves_to_the_error_state_and_a_discard_does_not() {
        let c = component();
        let s = unsafe {
            call(c, Function::DoStep, |_| {
                Err(crate::status::Failure::discard("not taken."))
            })
        };
        assert_eq!(s, fmi2Status::fmi2Discard);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::StepComplete);
        let s = unsafe { call(c, Function::DoStep, |_| Err("bad argument.".into())) };
        assert_eq!(s, fmi2Status::fmi2Error);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Error);
        unsafe { fmi2FreeInstance(c) };
    }
}
