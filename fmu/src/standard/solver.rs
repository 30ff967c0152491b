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

/// Enters Continuous-Time Mode.
pub fn enter_continuous_time_mode<S: Standard>(comp: &mut Component<S>) -> Outcome {
    comp.enter(S::State::CONTINUOUS_TIME_MODE)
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

/// Declares a standard's Model Exchange functions that have the same C signature in
/// both standards, each one call into this module: `instance type => status type,
/// Real type, Boolean type;` then each C name with its row (and, where the standard
/// names it, the state array's argument name), in the order enter Event Mode, enter
/// Continuous-Time Mode, completed integrator step, set time, set states, get states,
/// derivatives, nominals.
#[macro_export]
macro_rules! model_exchange_functions {
    (
        $instance:ty => $status:ty, $real:ty, $boolean:ty;
        $event:ident = $f_event:path, $continuous:ident = $f_continuous:path,
        $completed:ident = $f_completed:path, $set_time:ident = $f_set_time:path,
        $set_states:ident($set_name:literal) = $f_set_states:path,
        $get_states:ident($get_name:literal) = $f_get_states:path,
        $derivatives:ident = $f_derivatives:path, $nominals:ident($nominals_name:literal) = $f_nominals:path $(,)?
    ) => {
        /// Enters Event Mode (no event ever needs handling: the models have none).
        ///
        /// # Safety
        /// `instance` is NULL or live.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $event(instance: $instance) -> $status {
            unsafe { $crate::standard::shell::call(instance, $f_event, $crate::standard::solver::enter_event_mode) }
        }

        /// Enters Continuous-Time Mode.
        ///
        /// # Safety
        /// `instance` is NULL or live.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $continuous(instance: $instance) -> $status {
            let enter = $crate::standard::solver::enter_continuous_time_mode;
            unsafe { $crate::standard::shell::call(instance, $f_continuous, enter) }
        }

        /// An accepted integrator step: the unwrapped angles continue from here. Never
        /// asks for Event Mode or termination.
        ///
        /// # Safety
        /// `instance` is NULL or live; the two flags NULL or writable.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $completed(
            instance: $instance,
            _no_set_fmu_state_prior_to_current_point: $boolean,
            enter: *mut $boolean,
            terminate: *mut $boolean,
        ) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_completed, |comp| {
                    $crate::standard::solver::completed_integrator_step(comp, enter, terminate)
                })
            }
        }

        /// The independent variable \[s\].
        ///
        /// # Safety
        /// `instance` is NULL or live.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set_time(instance: $instance, time: $real) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_set_time, |comp| {
                    $crate::standard::solver::set_time(comp, time)
                })
            }
        }

        /// The continuous states, in the order of the state derivatives; values the
        /// model cannot use are a Discard, so the solver can retry with others.
        ///
        /// # Safety
        /// `instance` is NULL or live; `x` holds `nx` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set_states(instance: $instance, x: *const $real, nx: usize) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_set_states, |comp| {
                    $crate::standard::solver::set_continuous_states(comp, (x, nx, $set_name))
                })
            }
        }

        /// The continuous states now.
        ///
        /// # Safety
        /// `instance` is NULL or live; `x` holds `nx` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get_states(instance: $instance, x: *mut $real, nx: usize) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_get_states, |comp| {
                    $crate::standard::solver::get_continuous_states(comp, (x, nx, $get_name))
                })
            }
        }

        /// dx/dt at the current time, states and inputs; a derivative that is not
        /// finite is a Discard.
        ///
        /// # Safety
        /// `instance` is NULL or live; `derivatives` holds `nx` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $derivatives(instance: $instance, derivatives: *mut $real, nx: usize) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_derivatives, |comp| {
                    $crate::standard::solver::get_derivatives(comp, (derivatives, nx, "derivatives"))
                })
            }
        }

        /// The nominal magnitude of each state (the `nominal` of the XML).
        ///
        /// # Safety
        /// `instance` is NULL or live; `nominals` holds `nx` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $nominals(instance: $instance, nominals: *mut $real, nx: usize) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_nominals, |comp| {
                    $crate::standard::solver::get_nominals(comp, (nominals, nx, $nominals_name))
                })
            }
        }
    };
}
