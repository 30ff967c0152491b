//! Reading and writing variables by value reference, for any standard: the array
//! arguments (each a pointer, its number of elements and its name in the header),
//! the state machine's rule of which variables may be set in which state, and the
//! conversion between the C types and the instance's `f64` values.
//!
//! A Get right after a Set, with no step in between, is answered wherever Get is
//! legal (as Reference-FMUs do, and as the loop solvers of OMSimulator and of
//! fmu-manipulation-toolbox's containers need to resolve feed-through between FMUs):
//! a Set marks the calculated values stale and the next Get recomputes them at the
//! current time and state with the values just set. Types no model declares (String, and in FMI 3.0 every
//! type but Float64, Int32 and Boolean) have no variables: only an empty request
//! succeeds.

use attitude::model::VariableType;

use super::legality::may_set;
use super::{Component, Standard};
use crate::ffi::{Array, input, output};
use crate::status::{Failure, OK, Outcome};

/// The number of values of a scalar request must equal the number of value
/// references (FMI 2.0 passes one number for both, so it always does).
pub fn check_n_values(n_vr: usize, n_values: usize) -> Result<(), String> {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(format!(
            "expected nValues = nValueReferences = {n_vr} (every variable is a scalar) but it was {n_values}"
        ))
    }
}

/// Reads variables of type `ty` into `values`, each converted by `from`.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
unsafe fn get<S: Standard, T>(
    comp: &mut Component<S>,
    (vr, n_vr, vr_name): Array<*const u32>,
    (values, n_values, values_name): Array<*mut T>,
    ty: VariableType,
    from: impl Fn(f64) -> T,
) -> Outcome {
    check_n_values(n_vr, n_values)?;
    let vr = unsafe { input(vr, n_vr, vr_name) }?;
    let values = unsafe { output(values, n_values, values_name) }?;
    comp.instance.get(vr, ty, |k, v| values[k] = from(v))?;
    OK
}

/// Writes variables of type `ty` from `values`, each converted by `to`, all or none,
/// by the rules of the current state.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
unsafe fn set<S: Standard, T: Copy>(
    comp: &mut Component<S>,
    (vr, n_vr, vr_name): Array<*const u32>,
    (values, n_values, values_name): Array<*const T>,
    ty: VariableType,
    to: impl Fn(T) -> f64,
) -> Outcome {
    check_n_values(n_vr, n_values)?;
    let vr = unsafe { input(vr, n_vr, vr_name) }?;
    let values = unsafe { input(values, n_values, values_name) }?;
    let (state, layout) = (comp.state, *comp.instance.layout());
    let may = |slot| may_set(slot, layout.continuous(slot), state);
    comp.instance.set(vr, ty, |k| to(values[k]), may)?;
    OK
}

/// Reads Real (Float64) variables.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn get_real<S: Standard>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*mut f64>,
) -> Outcome {
    unsafe { get(comp, vr, values, VariableType::Real, |v| v) }
}

/// Reads Integer (Int32) variables: each holds an integral value within i32 (checked
/// when set).
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn get_integer<S: Standard>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*mut i32>,
) -> Outcome {
    unsafe { get(comp, vr, values, VariableType::Integer, |v| v as i32) }
}

/// Reads Boolean variables, written as the standard's true (1) or false (0).
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn get_boolean<S: Standard, B: From<bool>>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*mut B>,
) -> Outcome {
    unsafe { get(comp, vr, values, VariableType::Boolean, |v| B::from(v != 0.0)) }
}

/// Writes Real (Float64) variables, all or none.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn set_real<S: Standard>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*const f64>,
) -> Outcome {
    unsafe { set(comp, vr, values, VariableType::Real, |v| v) }
}

/// Writes Integer (Int32) variables, all or none.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn set_integer<S: Standard>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*const i32>,
) -> Outcome {
    unsafe { set(comp, vr, values, VariableType::Integer, f64::from) }
}

/// Writes Boolean variables, all or none: any value but false is true.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn set_boolean<S: Standard, B: From<bool> + PartialEq + Copy>(
    comp: &mut Component<S>,
    vr: Array<*const u32>,
    values: Array<*const B>,
) -> Outcome {
    unsafe {
        set(comp, vr, values, VariableType::Boolean, |v| {
            f64::from(u8::from(v != B::from(false)))
        })
    }
}

/// Reads variables of a type no model declares (`ty` names it): only an empty
/// request succeeds.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn get_none<S: Standard, T>(
    comp: &mut Component<S>,
    (vr, n_vr, vr_name): Array<*const u32>,
    (values, n_values, values_name): Array<*mut T>,
    ty: &str,
) -> Outcome {
    check_n_values(n_vr, n_values)?;
    unsafe { output(values, n_values, values_name) }?;
    none_of_type(comp, unsafe { input(vr, n_vr, vr_name) }?, ty)
}

/// Writes variables of a type no model declares (`ty` names it): only an empty
/// request succeeds.
///
/// # Safety
/// Each non-NULL array holds its number of elements.
pub unsafe fn set_none<S: Standard, T>(
    comp: &mut Component<S>,
    (vr, n_vr, vr_name): Array<*const u32>,
    (values, n_values, values_name): Array<*const T>,
    ty: &str,
) -> Outcome {
    check_n_values(n_vr, n_values)?;
    unsafe { input(values, n_values, values_name) }?;
    none_of_type(comp, unsafe { input(vr, n_vr, vr_name) }?, ty)
}

/// No variable is of type `ty`: a non-empty request is refused with the variable it
/// names first.
fn none_of_type<S: Standard>(comp: &Component<S>, vr: &[u32], ty: &str) -> Outcome {
    let Some(&first) = vr.first() else { return OK };
    let slot = comp.instance.slot(vr, 0)?;
    let l = comp.instance.layout();
    Err(Failure::error(format!(
        "expected a {ty} variable but {} (vr {first}) is {}",
        l.name(slot),
        S::type_phrase(l.ty(slot))
    )))
}
