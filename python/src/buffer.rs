//! Result buffers sized by the caller (`Plant.steps`' `n`, `simulate_batch`'s runs):
//! allocated so that a size too large raises in Python instead of aborting the
//! interpreter, as Rust's infallible allocation does.

use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;

/// A buffer of `dims`' product values, each `value`: a ValueError if the product does
/// not fit in an address, a MemoryError if the memory cannot be had.
pub fn filled(dims: &[usize], value: f64, what: &str) -> PyResult<Vec<f64>> {
    let len = dims
        .iter()
        .try_fold(1usize, |len, &d| len.checked_mul(d))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "{what} of shape {dims:?} has more values than an array can index"
            ))
        })?;
    let mut buffer = Vec::new();
    buffer.try_reserve_exact(len).map_err(|_| {
        PyMemoryError::new_err(format!(
            "{what} of shape {dims:?} needs {len} values ({} bytes), more than the memory available",
            len as u128 * size_of::<f64>() as u128
        ))
    })?;
    buffer.resize(len, value);
    Ok(buffer)
}
