//! Clocks, intervals, shifts, discrete-state evaluation and model partitions: the
//! models have no clocks, so each function is legal where the standard says and
//! refuses a non-empty request with a sentence.

#![allow(non_snake_case)]

use super::legality::Function;
use super::types::*;
use crate::ffi::{input, output};
use crate::standard::shell::call;
use crate::status::OK;

const NO_CLOCKS: &str = "the model has no clocks, so vr[0] names none";

macro_rules! clock_fn {
    ($name:ident, $f:ident, ($($arg:ident: $t:ty),*), |$n:ident| $check:block) => {
        /// The model has no clocks: only an empty request succeeds.
        ///
        /// # Safety
        /// `instance` is NULL or live; the arrays hold `nValueReferences` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, $($arg: $t),*) -> fmi3Status {
            unsafe {
                call(instance, Function::$f, |_| {
                    let $n = nValueReferences;
                    input(valueReferences, $n, "valueReferences")?;
                    $check
                    if $n == 0 { OK } else { Err(NO_CLOCKS.into()) }
                })
            }
        }
    };
}

clock_fn!(fmi3GetClock, GetClock, (values: *mut fmi3Clock), |n| { output(values, n, "values")?; });
clock_fn!(fmi3SetClock, SetClock, (values: *const fmi3Clock), |n| { input(values, n, "values")?; });
clock_fn!(fmi3GetIntervalDecimal, GetIntervalDecimal, (intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier), |n| {
    output(intervals, n, "intervals")?; output(qualifiers, n, "qualifiers")?;
});
clock_fn!(fmi3GetIntervalFraction, GetIntervalFraction, (counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier), |n| {
    output(counters, n, "counters")?; output(resolutions, n, "resolutions")?; output(qualifiers, n, "qualifiers")?;
});
clock_fn!(fmi3GetShiftDecimal, GetShiftDecimal, (shifts: *mut fmi3Float64), |n| { output(shifts, n, "shifts")?; });
clock_fn!(fmi3GetShiftFraction, GetShiftFraction, (counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64), |n| {
    output(counters, n, "counters")?; output(resolutions, n, "resolutions")?;
});
clock_fn!(fmi3SetIntervalDecimal, SetIntervalDecimal, (intervals: *const fmi3Float64), |n| { input(intervals, n, "intervals")?; });
clock_fn!(fmi3SetIntervalFraction, SetIntervalFraction, (counters: *const fmi3UInt64, resolutions: *const fmi3UInt64), |n| {
    input(counters, n, "counters")?; input(resolutions, n, "resolutions")?;
});
clock_fn!(fmi3SetShiftDecimal, SetShiftDecimal, (shifts: *const fmi3Float64), |n| { input(shifts, n, "shifts")?; });
clock_fn!(fmi3SetShiftFraction, SetShiftFraction, (counters: *const fmi3UInt64, resolutions: *const fmi3UInt64), |n| {
    input(counters, n, "counters")?; input(resolutions, n, "resolutions")?;
});

/// There are no discrete states (`providesEvaluateDiscreteStates="false"`): nothing to do.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    unsafe { call(instance, Function::EvaluateDiscreteStates, |_| OK) }
}

/// Scheduled Execution only, which is not offered.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(instance, Function::ActivateModelPartition, |_| {
            Err("model partitions exist only in Scheduled Execution, which is not offered".into())
        })
    }
}
