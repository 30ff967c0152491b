//! C symbols that say which models this binary serves and give their
//! modelDescription.xml in each standard, so a tool holding only the shared library
//! (an importer's test rig, a C program that links `libattitude_fmu.so`) can list and
//! describe the models without unpacking an FMU. The packager (`attitude fmu`) does not
//! need them: it links this crate's rlib and calls the XML writers directly. Names and
//! signatures are fixed; `fmu/tests/symbols.rs` checks that they are exported.

use std::ffi::{CString, c_char};
use std::panic::catch_unwind;
use std::ptr;
use std::sync::OnceLock;

use crate::catalog;

/// NUL-terminated model names, built once and never changed: the returned pointers
/// must live as long as the library. (Write-once, not mutable state.)
fn names() -> &'static [CString] {
    static NAMES: OnceLock<Vec<CString>> = OnceLock::new();
    NAMES.get_or_init(|| {
        catalog::entries()
            .map(|e| CString::new(e.description.name).expect("model names are C identifiers"))
            .collect()
    })
}

/// How many models this binary serves (plants, then controllers).
#[unsafe(no_mangle)]
pub extern "C" fn attitude_fmu_model_count() -> u32 {
    catalog::count() as u32
}

/// The name (`modelIdentifier`) of model `index`, NUL-terminated and valid for the
/// library's lifetime; NULL if `index` is out of range.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_fmu_model_name(index: u32) -> *const c_char {
    catch_unwind(|| names().get(index as usize).map_or(ptr::null(), |n| n.as_ptr())).unwrap_or(ptr::null())
}

/// The modelDescription.xml of model `index` for FMI `fmi_version` (2 or 3):
/// returns its full length in bytes and copies min(length, `capacity`) bytes (no
/// NUL) into `buf` when `buf` is non-NULL; returns 0 for a bad index or version.
/// Call once with NULL to size the buffer.
///
/// # Safety
/// A non-NULL `buf` must be writable for `capacity` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_fmu_model_description_xml(
    fmi_version: u32,
    index: u32,
    buf: *mut u8,
    capacity: usize,
) -> usize {
    let Some(entry) = catalog::get(index as usize) else {
        return 0;
    };
    let xml = catch_unwind(|| match fmi_version {
        2 => Some(crate::fmi2::model_description::model_description_xml(entry.description)),
        3 => Some(crate::fmi3::model_description::model_description_xml(entry.description)),
        _ => None,
    });
    let Ok(Some(xml)) = xml else { return 0 };
    if !buf.is_null() {
        let n = xml.len().min(capacity);
        // SAFETY: the caller guarantees `capacity` writable bytes at `buf`.
        unsafe { ptr::copy_nonoverlapping(xml.as_ptr(), buf, n) };
    }
    xml.len()
}

/// The FMI 2.0 modelDescription.xml of model `index`, as
/// [`attitude_fmu_model_description_xml`] with version 2 (the packager's first
/// symbol, kept for the tools that call it).
///
/// # Safety
/// A non-NULL `buf` must be writable for `capacity` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_fmu_model_description(index: u32, buf: *mut u8, capacity: usize) -> usize {
    unsafe { attitude_fmu_model_description_xml(2, index, buf, capacity) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn names_and_descriptions_cover_the_catalog_in_both_standards() {
        assert_eq!(attitude_fmu_model_count() as usize, catalog::count());
        for (i, e) in catalog::entries().enumerate() {
            let name = unsafe { CStr::from_ptr(attitude_fmu_model_name(i as u32)) };
            assert_eq!(name.to_str().unwrap(), e.description.name);
            for v in [2, 3] {
                let len = unsafe { attitude_fmu_model_description_xml(v, i as u32, ptr::null_mut(), 0) };
                let mut buf = vec![0u8; len];
                assert_eq!(
                    unsafe { attitude_fmu_model_description_xml(v, i as u32, buf.as_mut_ptr(), len) },
                    len
                );
                let xml = String::from_utf8(buf).unwrap();
                assert!(xml.contains(&format!("fmiVersion=\"{v}.0\"")));
                let mut short = [0u8; 5];
                assert_eq!(
                    unsafe { attitude_fmu_model_description_xml(v, i as u32, short.as_mut_ptr(), 5) },
                    len
                );
                assert_eq!(&short, b"<?xml");
            }
            assert_eq!(
                unsafe { attitude_fmu_model_description_xml(4, i as u32, ptr::null_mut(), 0) },
                0
            );
        }
        let n = catalog::count() as u32;
        assert!(attitude_fmu_model_name(n).is_null());
        assert_eq!(
            unsafe { attitude_fmu_model_description_xml(2, n, ptr::null_mut(), 0) },
            0
        );
    }
}
