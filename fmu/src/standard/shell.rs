//! The frame around every exported function, as Reference-FMUs'
//! `BEGIN_FUNCTION`/`END_FUNCTION`: the NULL check, `catch_unwind`, the legality
//! guard, the call, the logged phrase, the state an Error or a panic moves to and the
//! C status; and the same for instantiation and freeing, so each exported function is
//! one call into here.

use std::any::Any;
use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use attitude::models::CatalogEntry;

use super::legality::{Function, MachineState, StateOf, guard};
use super::{Standard, layout};
use crate::catalog;
use crate::instance::Instance;
use crate::interface::Interface;
use crate::log::{Category, Logger};
use crate::status::{OK, Outcome, Status};

/// An instance of standard `S`: the shared instance and the state machine around it.
/// The importer holds it as an opaque pointer.
pub struct Component<S: Standard> {
    /// State-machine state.
    pub state: S::State,
    /// The C name of the function being called, for its messages.
    pub function: &'static str,
    /// The model, the experiment and the logger.
    pub instance: Instance,
}

impl<S: Standard> Component<S> {
    /// Moves the state machine to `state`.
    pub fn enter(&mut self, state: S::State) -> Outcome {
        self.state = state;
        OK
    }
}

/// The C status of a status in standard `S`.
pub fn c_status<S: Standard>(status: Status) -> S::Status {
    status.into()
}

/// A panic's message as a phrase that fits in parentheses (no full stop inside).
fn panic_phrase(payload: &(dyn Any + Send)) -> String {
    attitude::simulator::panic_message(payload).replace(". ", "; ")
}

/// Runs `body` on the instance behind `c` if `f` is legal in its state.
///
/// A NULL instance returns Error (there is no logger to tell). A failure is logged as
/// one sentence prefixed with the function name; an Error moves the instance to the
/// standard's error state ([`MachineState::ERROR`]) and a panic to the fatal one (Fatal
/// instead of unwinding into the importer, which would abort it). A refused call
/// changes nothing else: the model, its values and its experiment stay as they were.
///
/// # Safety
/// `c` must be NULL or an instance of `F`'s standard returned by its instantiation
/// and not yet freed.
pub unsafe fn call<F: Function>(
    c: *mut c_void,
    f: F,
    body: impl FnOnce(&mut Component<F::Standard>) -> Outcome,
) -> <F::Standard as Standard>::Status {
    // SAFETY: the caller passes NULL or a live instance.
    let Some(comp) = (unsafe { c.cast::<Component<F::Standard>>().as_mut() }) else {
        return c_status::<F::Standard>(Status::Error);
    };
    let status = catch_unwind(AssertUnwindSafe(|| guarded(comp, f, body))).unwrap_or_else(|payload| {
        comp.state = StateOf::<F>::FATAL;
        let phrase = format!(
            "{} panicked ({}) and the instance cannot be used any more",
            f.row().name,
            panic_phrase(payload.as_ref())
        );
        comp.instance.log.status(Status::Fatal, &phrase);
        Status::Fatal
    });
    c_status::<F::Standard>(status)
}

/// [`call`] inside `catch_unwind`: the guard, then the body, each failure logged and
/// the state moved as the standard says.
fn guarded<F: Function>(
    comp: &mut Component<F::Standard>,
    f: F,
    body: impl FnOnce(&mut Component<F::Standard>) -> Outcome,
) -> Status {
    if let Err(phrase) = guard(f, comp.instance.interface, comp.state) {
        comp.instance.log.status(Status::Error, &phrase);
        if comp.state != StateOf::<F>::FATAL {
            comp.state = StateOf::<F>::ERROR;
        }
        return Status::Error;
    }
    comp.function = f.row().name;
    body(comp).unwrap_or_else(|failure| {
        let phrase = format!("{}: {}", comp.function, failure.phrase);
        comp.instance.log.status(failure.status, &phrase);
        if failure.status == Status::Error {
            comp.state = StateOf::<F>::ERROR;
        }
        failure.status
    })
}

/// Runs an instantiation function: `make` checks the arguments and makes the
/// instance; the result is the importer's pointer to it, or NULL after logging the
/// reason through `logger` (a failure as an Error, a panic as Fatal).
pub fn instantiate<S: Standard>(
    function: &'static str,
    logger: impl Fn() -> Logger,
    make: impl FnOnce() -> Result<Instance, String>,
) -> *mut c_void {
    match catch_unwind(AssertUnwindSafe(make)) {
        Ok(Ok(instance)) => {
            instance.log.debug(Category::Events, || S::created(function, &instance));
            let comp = Component::<S> {
                state: S::State::INSTANTIATED,
                function,
                instance,
            };
            Box::into_raw(Box::new(comp)).cast()
        }
        Ok(Err(phrase)) => {
            logger().status(Status::Error, &format!("{function}: {phrase}"));
            ptr::null_mut()
        }
        Err(payload) => {
            let phrase = format!("{function} panicked ({})", panic_phrase(payload.as_ref()));
            logger().status(Status::Fatal, &phrase);
            ptr::null_mut()
        }
    }
}

/// The instance name, which must not be blank.
pub fn instance_name(name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err("expected a non-empty instanceName but it was NULL or blank".to_string());
    }
    Ok(())
}

/// The model whose GUID or token is `token`, given as the argument `argument`.
pub fn model_of(argument: &str, token: Option<String>) -> Result<(&'static CatalogEntry, String), String> {
    let token = token.ok_or_else(|| format!("expected an {argument} but it was NULL"))?;
    let entry = catalog::find_by_token(&token).ok_or_else(|| {
        format!(
            "expected {argument} to be {} but it was {token}",
            catalog::known_tokens()
        )
    })?;
    Ok((entry, token))
}

/// A just-instantiated instance of `entry` in standard `S`.
pub fn new_instance<S: Standard>(
    (entry, token): (&'static CatalogEntry, String),
    interface: Interface,
    log: Logger,
    resources: Option<std::path::PathBuf>,
) -> Result<Instance, String> {
    Instance::new(entry, layout::<S>(entry.description), token, interface, log, resources)
}

/// Frees an instance (NULL is ignored); `f` is the standard's FreeInstance, which the
/// state machine may refuse (nothing is legal in the fatal state, not even freeing).
///
/// # Safety
/// `c` is NULL or a live instance of `F`'s standard, and dangling afterwards.
pub unsafe fn free<F: Function>(c: *mut c_void, f: F) {
    let mut free = false;
    unsafe {
        call(c, f, |_| {
            free = true;
            OK
        })
    };
    if free {
        // SAFETY: c is a live instance (call ran the body) and nothing borrows it.
        let comp = unsafe { Box::from_raw(c.cast::<Component<F::Standard>>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(comp)));
    }
}
