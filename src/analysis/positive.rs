//! The check the closed forms make of a moment of inertia, a rate, a torque or a time
//! they are given: positive and finite, else one sentence naming it.

use crate::format::Short;

/// `value` if it is positive and finite, else a sentence naming it as `name`.
pub(super) fn check_positive(name: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!(
            "{name} must be a positive finite number but is {}",
            Short(value)
        ))
    }
}
