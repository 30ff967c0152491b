//! When a run writes its rows: at exact multiples of the output interval and at the
//! stop time, at most [`MAX_ROWS`] of them.

use super::error::ScenarioError;
use crate::format::Short;

/// The most rows a run may write: a trajectory is held in memory (a few hundred
/// bytes a row), so a stop time over an output interval of a billion would exhaust
/// it before the first step rather than fail.
pub const MAX_ROWS: f64 = 1e6;

/// Output times: k * dt for k = 0, 1, ... while below the stop time, then the stop
/// time itself. Computed by multiplication so no rounding accumulates. Refused, before
/// anything is allocated, when there would be more than [`MAX_ROWS`] (or the
/// times are not positive and finite).
pub fn output_times(stop_time: f64, dt: f64) -> Result<Vec<f64>, ScenarioError> {
    check_row_count(stop_time, dt)?;
    let n = (stop_time / dt * (1.0 + 1e-12)).floor() as u64;
    let mut times: Vec<f64> = (0..=n)
        .map(|k| k as f64 * dt)
        .filter(|&t| t < stop_time * (1.0 - 1e-12))
        .collect();
    times.push(stop_time);
    Ok(times)
}

/// Says why a run to `stop_time` [s] with rows every `dt` [s] cannot be written.
pub(super) fn check_row_count(stop_time: f64, dt: f64) -> Result<(), ScenarioError> {
    let rows = stop_time / dt;
    if !(stop_time.is_finite() && stop_time > 0.0 && dt.is_finite() && dt > 0.0) {
        return Err(ScenarioError::Invalid(format!(
            "a run needs a positive stop time and output interval, not {} s and {} s",
            Short(stop_time),
            Short(dt)
        )));
    }
    if !(rows < MAX_ROWS) {
        return Err(ScenarioError::Invalid(format!(
            "a stop time of {} s at an output interval of {} s makes more rows than the {} a run may write",
            Short(stop_time),
            Short(dt),
            Short(MAX_ROWS)
        )));
    }
    Ok(())
}
