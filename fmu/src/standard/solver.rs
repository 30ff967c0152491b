//! What an importer's solver calls, for any standard: Model Exchange's event and
//! continuous-time modes, states, derivatives and nominals, and the partial
//! derivatives both interfaces offer. The models have no events, so event mode only
//! passes through.

use super::legality::MachineState;
use super::{Component, Standard};
use crate::ffi::{Array, input, non_null, output};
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

/// The independent variable \[s\].
pub fn set_time<S: Standard>(comp: &mut Component<S>, time: f64) -> Outcome {
    comp.instance.set_time(time)?;
    OK
}

/// The continuous states, in the order of the state derivatives; values the model
/// cannot use are a Discard, so the solver can retry with others.
///
/// # Safety
/// A non-NULL `x` holds `n` elements.
pub unsafe fn set_continuous_states<S: Standard>(comp: &mut Component<S>, (x, n, name): Array<*const f64>) -> Outcome {
    comp.instance.set_continuous_states(unsafe { input(x, n, name) }?)?;
    OK
}

/// The continuous states now.
///
/// # Safety
/// A non-NULL `x` holds `n` elements.
pub unsafe fn get_continuous_states<S: Standard>(comp: &mut Component<S>, (x, n, name): Array<*mut f64>) -> Outcome {
    comp.instance.get_continuous_states(unsafe { output(x, n, name) }?)?;
    OK
}

/// dx/dt at the current time, states and inputs; a derivative that is not finite is
/// a Discard.
///
/// # Safety
/// A non-NULL `dx` holds `n` elements.
pub unsafe fn get_derivatives<S: Standard>(comp: &mut Component<S>, (dx, n, name): Array<*mut f64>) -> Outcome {
    comp.instance.get_derivatives(unsafe { output(dx, n, name) }?)?;
    OK
}

/// The nominal magnitude of each state (the `nominal` of the XML).
///
/// # Safety
/// A non-NULL `nominals` holds `n` elements.
pub unsafe fn get_nominals<S: Standard>(comp: &mut Component<S>, (nominals, n, name): Array<*mut f64>) -> Outcome {
    comp.instance.nominals(unsafe { output(nominals, n, name) }?)?;
    OK
}

/// Directional (`adjoint` false: sensitivity = J seed) or adjoint (true: sensitivity
/// = J^T seed) derivative, with J the exact Jacobian (dual numbers) of the unknowns
/// (state derivatives, outputs, states) with respect to the knowns (states, inputs).
/// Each array is a pointer, its number of elements and its name in the header.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn partial_derivatives<S: Standard>(
    comp: &mut Component<S>,
    (unknowns, n_unknowns, unknowns_name): Array<*const u32>,
    (knowns, n_knowns, knowns_name): Array<*const u32>,
    (seed, n_seed, seed_name): Array<*const f64>,
    (sensitivity, n_sensitivity, sensitivity_name): Array<*mut f64>,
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
    unsafe {
        let unknowns = input(unknowns, n_unknowns, unknowns_name)?;
        let knowns = input(knowns, n_knowns, knowns_name)?;
        let seed = input(seed, n_seed, seed_name)?;
        let out = output(sensitivity, n_sensitivity, sensitivity_name)?;
        comp.instance
            .partial_derivatives(unknowns, knowns, seed, out, adjoint)?;
    }
    OK
}
