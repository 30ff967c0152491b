//! What an importer's solver calls, for any standard: Model Exchange's event and
//! continuous-time modes, states, derivatives and nominals, and the partial
//! derivatives both interfaces offer. The models have no events, so event mode only
//! passes through.

use super::legality::MachineState;
use super::{Component, Standard};
use crate::ffi::{input, non_null, output};
use crate::log::Category;
use crate::status::{OK, Outcome};

/// Enters Event Mode (no event ever needs handling: the models have none).
pub fn enter_event_mode<S: Standard>(comp: &mut Component<S>) -> Outcome {
    comp.state = S::State::EVENT_MODE;
    comp.instance.log.debug(Category::Events, || {
        format!("{} at t = {:?} s", comp.function, comp.instance.time())
    });
    OK
}

/// An accepted integrator step: the unwrapped angles continue from here. Never asks
/// for Event Mode or termination: both flags are written false.
///
/// # Safety
/// `enter_event_mode` and `terminate_simulation` are NULL or writable.
pub unsafe fn completed_integrator_step<S: Standard, B: From<bool>>(
    comp: &mut Component<S>,
    enter_event_mode: *mut B,
    terminate_simulation: *mut B,
) -> Outcome {
    let enter = unsafe { non_null(enter_event_mode, "enterEventMode pointer") }?;
    let terminate = unsafe { non_null(terminate_simulation, "terminateSimulation pointer") }?;
    comp.instance.completed_integrator_step()?;
    (*enter, *terminate) = (B::from(false), B::from(false));
    comp.instance.log.debug(Category::Steps, || {
        format!("{} at t = {:?} s", comp.function, comp.instance.time())
    });
    OK
}

/// The independent variable [s].
pub fn set_time<S: Standard>(comp: &mut Component<S>, time: f64) -> Outcome {
    comp.instance.set_time(time)?;
    OK
}

/// The continuous states, in the order of the state derivatives; values the model
/// cannot use are a Discard, so the solver can retry with others. `name` is the
/// array's argument name.
///
/// # Safety
/// A non-NULL `x` holds `n` elements.
pub unsafe fn set_continuous_states<S: Standard>(
    comp: &mut Component<S>,
    (x, n): (*const f64, usize),
    name: &str,
) -> Outcome {
    comp.instance.set_continuous_states(unsafe { input(x, n, name) }?)?;
    OK
}

/// The continuous states now.
///
/// # Safety
/// A non-NULL `x` holds `n` elements.
pub unsafe fn get_continuous_states<S: Standard>(
    comp: &mut Component<S>,
    (x, n): (*mut f64, usize),
    name: &str,
) -> Outcome {
    comp.instance.get_continuous_states(unsafe { output(x, n, name) }?)?;
    OK
}

/// dx/dt at the current time, states and inputs; a derivative that is not finite is
/// a Discard.
///
/// # Safety
/// A non-NULL `dx` holds `n` elements.
pub unsafe fn get_derivatives<S: Standard>(comp: &mut Component<S>, (dx, n): (*mut f64, usize)) -> Outcome {
    comp.instance
        .get_derivatives(unsafe { output(dx, n, "derivatives") }?)?;
    OK
}

/// The nominal magnitude of each state (the `nominal` of the XML).
///
/// # Safety
/// A non-NULL `nominals` holds `n` elements.
pub unsafe fn get_nominals<S: Standard>(
    comp: &mut Component<S>,
    (nominals, n): (*mut f64, usize),
    name: &str,
) -> Outcome {
    comp.instance.nominals(unsafe { output(nominals, n, name) }?)?;
    OK
}

/// Directional (`adjoint` false: sensitivity = J seed) or adjoint (true: sensitivity
/// = J^T seed) derivative, with J the exact Jacobian (dual numbers) of the unknowns
/// (state derivatives, outputs, states) with respect to the knowns (states, inputs).
/// Each array is a pointer and its number of elements, named as
/// [`Names::partials`](super::Names::partials) says.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn partial_derivatives<S: Standard>(
    comp: &mut Component<S>,
    (unknowns, n_unknowns): (*const u32, usize),
    (knowns, n_knowns): (*const u32, usize),
    (seed, n_seed): (*const f64, usize),
    (sensitivity, n_sensitivity): (*mut f64, usize),
    adjoint: bool,
) -> Outcome {
    let (seed_len, out_len) = if adjoint {
        (n_unknowns, n_knowns)
    } else {
        (n_knowns, n_unknowns)
    };
    if n_seed != seed_len || n_sensitivity != out_len {
        return Err(format!(
            "expected nSeed = {seed_len} and nSensitivity = {out_len} but they were {n_seed} and {n_sensitivity}"
        )
        .into());
    }
    let names = S::NAMES.partials;
    unsafe {
        let unknowns = input(unknowns, n_unknowns, names[0])?;
        let knowns = input(knowns, n_knowns, names[1])?;
        let seed = input(seed, n_seed, names[2])?;
        let out = output(sensitivity, n_sensitivity, names[3])?;
        comp.instance
            .partial_derivatives(unknowns, knowns, seed, out, adjoint)?;
    }
    OK
}
