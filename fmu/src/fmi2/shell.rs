//! The frame around every entry point that takes an instance: NULL check,
//! `catch_unwind`, legality guard, call, status. Like Reference-FMUs'
//! `BEGIN_FUNCTION`/`END_FUNCTION`, so each exported function is a few lines.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::slice;

use super::types::{fmi2Component, fmi2Status};
use crate::instance::Instance;
use crate::legality::{Mask, State, guard};

/// What a body returns: a status, or the sentence to log with fmi2Error.
pub type Outcome = Result<fmi2Status, String>;

pub use attitude::simulator::panic_message;

/// Runs `body` on the instance behind `c` if `function` is legal in its state.
///
/// A NULL instance returns fmi2Error (there is no logger to tell). An error is
/// logged as one sentence prefixed with the function name; a panic is logged,
/// puts the instance in the fatal state and returns fmi2Fatal instead of unwinding
/// into the importer (which would abort it).
///
/// # Safety
/// `c` must be NULL or an instance returned by fmi2Instantiate and not yet freed.
pub unsafe fn call(c: fmi2Component, mask: Mask, function: &str, body: impl FnOnce(&mut Instance) -> Outcome) -> fmi2Status {
    // SAFETY: the caller passes NULL or a live instance.
    let Some(instance) = (unsafe { c.cast::<Instance>().as_mut() }) else {
        return fmi2Status::fmi2Error;
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if let Err(sentence) = guard(instance.state, mask, function) {
            instance.log.error(&sentence);
            return fmi2Status::fmi2Error;
        }
        match body(instance) {
            Ok(status) => status,
            Err(sentence) => {
                instance.log.error(&format!("{function}: {sentence}"));
                fmi2Status::fmi2Error
            }
        }
    }));
    outcome.unwrap_or_else(|payload| {
        instance.state = State::Fatal;
        instance.log.fatal(&format!("{function} panicked ({}) and the instance can now only be freed.", panic_message(payload.as_ref()).replace(". ", "; ")));
        fmi2Status::fmi2Fatal
    })
}

/// An input array of `n` elements, or the sentence saying it is NULL.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` readable elements.
pub unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!("expected a non-NULL {what} array of {n} elements but it was NULL."))
    } else {
        // SAFETY: the caller guarantees n readable elements.
        Ok(unsafe { slice::from_raw_parts(ptr, n) })
    }
}

/// An output array of `n` elements, or the sentence saying it is NULL.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` writable elements.
pub unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!("expected a non-NULL {what} array of {n} elements but it was NULL."))
    } else {
        // SAFETY: the caller guarantees n writable elements.
        Ok(unsafe { slice::from_raw_parts_mut(ptr, n) })
    }
}

/// A pointer argument that must not be NULL, as a mutable reference.
///
/// # Safety
/// A non-NULL `ptr` must be valid for reads and writes.
pub unsafe fn non_null<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, String> {
    // SAFETY: the caller guarantees validity when non-NULL.
    unsafe { ptr.as_mut() }.ok_or_else(|| format!("expected a non-NULL {what} but it was NULL."))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::functions::{fmi2DoStep, fmi2FreeInstance, fmi2GetReal};
    use crate::legality::MASK_fmi2DoStep;
    use crate::log::Logger;

    fn instance() -> fmi2Component {
        let entry = attitude::models::CATALOG[0];
        let log = Logger::new(None, std::ptr::null_mut(), "panicky", false);
        let mut inst = Instance::new(entry, crate::guid::guid(entry.description), log).unwrap();
        inst.state = State::StepComplete;
        Box::into_raw(Box::new(inst)).cast()
    }

    #[test]
    fn a_panic_becomes_fatal_and_only_freeing_is_left() {
        let c = instance();
        let status = unsafe { call(c, MASK_fmi2DoStep, "fmi2DoStep", |_| panic!("boom")) };
        assert_eq!(status, fmi2Status::fmi2Fatal);
        assert_eq!(unsafe { &*c.cast::<Instance>() }.state, State::Fatal);
        // The same exported function now refuses (no longer legal), without panicking.
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 0) }, fmi2Status::fmi2Error);
        let vr = [0u32];
        let mut v = [0.0];
        assert_eq!(unsafe { fmi2GetReal(c, vr.as_ptr(), 1, v.as_mut_ptr()) }, fmi2Status::fmi2Error);
        unsafe { fmi2FreeInstance(c) };
    }

    #[test]
    fn a_null_instance_is_an_error_not_a_crash() {
        let status = unsafe { call(std::ptr::null_mut(), MASK_fmi2DoStep, "fmi2DoStep", |_| Ok(fmi2Status::fmi2OK)) };
        assert_eq!(status, fmi2Status::fmi2Error);
    }

    #[test]
    fn null_arrays_are_refused_unless_empty() {
        assert!(unsafe { input::<u32>(std::ptr::null(), 0, "vr") }.unwrap().is_empty());
        let e = unsafe { input::<u32>(std::ptr::null(), 2, "vr") }.unwrap_err();
        assert_eq!(e, "expected a non-NULL vr array of 2 elements but it was NULL.");
    }
}
