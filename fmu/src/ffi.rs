//! Reading the importer's pointers: arrays that may be NULL when empty, and pointer
//! arguments that must not be NULL, each refused with one phrase.

use std::ffi::{CStr, c_char};
use std::slice;

/// An array argument as the importer passed it: a pointer, its number of elements,
/// and its name in the standard's header (for the refusal of a NULL one).
pub type Array<P> = (P, usize, &'static str);

/// An input array of `n` elements, or the phrase saying it is NULL.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` readable elements.
pub unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!(
            "expected a non-NULL {what} array of {n} elements but it was NULL"
        ))
    } else {
        // SAFETY: the caller guarantees n readable elements.
        Ok(unsafe { slice::from_raw_parts(ptr, n) })
    }
}

/// An output array of `n` elements, or the phrase saying it is NULL.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` writable elements.
pub unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!(
            "expected a non-NULL {what} array of {n} elements but it was NULL"
        ))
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
    unsafe { ptr.as_mut() }.ok_or_else(|| format!("expected a non-NULL {what} but it was NULL"))
}

/// A C string argument as text (None for NULL).
///
/// # Safety
/// A non-NULL `s` must be NUL-terminated.
pub unsafe fn text(s: *const c_char) -> Option<String> {
    if s.is_null() {
        None
    } else {
        Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
    }
}

/// The names in a `categories` array of SetDebugLogging, each checked against the
/// declared categories; the error is the phrase to log.
///
/// # Safety
/// A non-NULL `categories` must hold `n` pointers, each NULL or NUL-terminated.
pub unsafe fn category_mask(categories: *const *const c_char, n: usize) -> Result<crate::log::Categories, String> {
    let given = unsafe { input(categories, n, "categories") }?;
    let mut mask = 0;
    for (k, s) in given.iter().enumerate() {
        let name = unsafe { text(*s) }
            .ok_or_else(|| format!("expected a category name in categories[{k}] but it was NULL"))?;
        let c = crate::log::category_named(name.as_bytes()).ok_or_else(|| {
            format!(
                "expected a category among {} but categories[{k}] was {name:?}",
                crate::log::category_names()
            )
        })?;
        mask |= c as u32;
    }
    Ok(mask)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_arrays_are_refused_unless_empty() {
        assert!(unsafe { input::<u32>(std::ptr::null(), 0, "vr") }.unwrap().is_empty());
        let e = crate::log::sentence(&unsafe { input::<u32>(std::ptr::null(), 2, "vr") }.unwrap_err());
        assert_eq!(e, "expected a non-NULL vr array of 2 elements but it was NULL.");
    }

    #[test]
    fn categories_are_checked_by_name() {
        let ok = [c"logStatusError".as_ptr(), c"logEvents".as_ptr()];
        let m = unsafe { category_mask(ok.as_ptr(), 2) }.unwrap();
        assert_eq!(
            m,
            crate::log::Category::StatusError as u32 | crate::log::Category::Events as u32
        );
        let bad = [c"logNonsense".as_ptr()];
        assert!(
            unsafe { category_mask(bad.as_ptr(), 1) }
                .unwrap_err()
                .contains("logNonsense")
        );
        let null = [std::ptr::null()];
        assert!(unsafe { category_mask(null.as_ptr(), 1) }.unwrap_err().contains("NULL"));
    }
}
