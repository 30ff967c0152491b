//! The checks of a call's arguments, each refusing with the [`PlantError`] that names
//! what is wrong, before anything in the plant changes.

use super::{MethodError, PlantError};
use crate::integrator::{MAX_RELATIVE_TOLERANCE, MIN_RELATIVE_TOLERANCE, Method};
use crate::model::{ValueError, Variable};

/// `value` of `name` is finite.
pub(super) fn check_finite(name: &str, value: f64) -> Result<(), PlantError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlantError::NonFiniteValue {
            name: name.to_string(),
            value,
        })
    }
}

/// A slice for `what` has the `expected` length.
pub(super) fn check_length(what: &'static str, expected: usize, got: usize) -> Result<(), PlantError> {
    if expected == got {
        Ok(())
    } else {
        Err(PlantError::WrongLength { what, expected, got })
    }
}

/// A value checked against its variable: finite, of its type, in its range.
pub(super) fn check_value(v: &Variable, value: f64) -> Result<(), PlantError> {
    match v.check_value(value) {
        Ok(()) => Ok(()),
        Err(ValueError::NotFinite) => Err(PlantError::NonFiniteValue {
            name: v.name.to_string(),
            value,
        }),
        Err(reason) => Err(PlantError::InvalidValue {
            name: v.name.to_string(),
            value,
            reason,
        }),
    }
}

/// `index` is one of the `len` variables of `what`.
pub(super) fn check_index(what: &'static str, index: usize, len: usize) -> Result<(), PlantError> {
    if index < len {
        Ok(())
    } else {
        Err(PlantError::IndexOutOfRange { what, index, len })
    }
}

/// The integrator settings are ones it can run with.
pub(super) fn check_method(method: Method) -> Result<(), PlantError> {
    let setting = match method {
        Method::Dopri5 { rtol } => rtol,
        Method::Rk4 { max_step } => max_step,
    };
    if !(setting.is_finite() && setting > 0.0) {
        return Err(PlantError::InvalidMethod(MethodError::NotPositive(setting)));
    }
    if let Method::Dopri5 { rtol } = method
        && rtol < MIN_RELATIVE_TOLERANCE
    {
        return Err(PlantError::InvalidMethod(MethodError::ToleranceTooSmall {
            rtol,
            min: MIN_RELATIVE_TOLERANCE,
        }));
    }
    if let Method::Dopri5 { rtol } = method
        && rtol > MAX_RELATIVE_TOLERANCE
    {
        return Err(PlantError::InvalidMethod(MethodError::ToleranceTooLarge {
            rtol,
            max: MAX_RELATIVE_TOLERANCE,
        }));
    }
    Ok(())
}
