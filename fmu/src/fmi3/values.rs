//! fmi3Get/Set{VariableType}: Float64 for Real variables, Int32 for Integer ones and
//! Boolean for Boolean ones; no model declares any other type, so a non-empty
//! request of it is refused with the variable it names.

#![allow(non_snake_case)]

use super::legality::Function;
use super::types::*;
use crate::ffi::{input, output};
use crate::standard::shell::call;
use crate::standard::values::{
    check_n_values, get_boolean, get_integer, get_none, get_real, set_boolean, set_integer, set_none, set_real,
};

/// Reads Float64 variables.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::GetFloat64, |comp| get_real(comp, vr, values)) }
}

/// Writes Float64 variables, all or none, by the rules of the current state.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::SetFloat64, |comp| set_real(comp, vr, values)) }
}

macro_rules! typed_get {
    ($name:ident, $f:ident, $t:ty, $ty:literal) => {
        #[doc = concat!("No ", $ty, " variables: only an empty request succeeds.")]
        ///
        /// # Safety
        /// `instance` is NULL or live; the arrays hold the given numbers of elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            let vr = (valueReferences, nValueReferences, "valueReferences");
            let values = (values, nValues, "values");
            unsafe { call(instance, Function::$f, |comp| get_none(comp, vr, values, $ty)) }
        }
    };
}

macro_rules! typed_set {
    ($name:ident, $f:ident, $t:ty, $ty:literal) => {
        #[doc = concat!("No ", $ty, " variables: only an empty request succeeds.")]
        ///
        /// # Safety
        /// `instance` is NULL or live; the arrays hold the given numbers of elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            let vr = (valueReferences, nValueReferences, "valueReferences");
            let values = (values, nValues, "values");
            unsafe { call(instance, Function::$f, |comp| set_none(comp, vr, values, $ty)) }
        }
    };
}

typed_get!(fmi3GetFloat32, GetFloat32, fmi3Float32, "Float32");
typed_get!(fmi3GetInt8, GetInt8, fmi3Int8, "Int8");
typed_get!(fmi3GetUInt8, GetUInt8, fmi3UInt8, "UInt8");
typed_get!(fmi3GetInt16, GetInt16, fmi3Int16, "Int16");
typed_get!(fmi3GetUInt16, GetUInt16, fmi3UInt16, "UInt16");
typed_get!(fmi3GetUInt32, GetUInt32, fmi3UInt32, "UInt32");
typed_get!(fmi3GetInt64, GetInt64, fmi3Int64, "Int64");
typed_get!(fmi3GetUInt64, GetUInt64, fmi3UInt64, "UInt64");
typed_get!(fmi3GetString, GetString, fmi3String, "String");

typed_set!(fmi3SetFloat32, SetFloat32, fmi3Float32, "Float32");
typed_set!(fmi3SetInt8, SetInt8, fmi3Int8, "Int8");
typed_set!(fmi3SetUInt8, SetUInt8, fmi3UInt8, "UInt8");
typed_set!(fmi3SetInt16, SetInt16, fmi3Int16, "Int16");
typed_set!(fmi3SetUInt16, SetUInt16, fmi3UInt16, "UInt16");
typed_set!(fmi3SetUInt32, SetUInt32, fmi3UInt32, "UInt32");
typed_set!(fmi3SetInt64, SetInt64, fmi3Int64, "Int64");
typed_set!(fmi3SetUInt64, SetUInt64, fmi3UInt64, "UInt64");
typed_set!(fmi3SetString, SetString, fmi3String, "String");

/// No Binary variables: only an empty request succeeds.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold the given numbers of elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe {
        call(instance, Function::GetBinary, |comp| {
            check_n_values(nValueReferences, nValues)?;
            output(valueSizes, nValues, "valueSizes")?;
            get_none(comp, vr, values, "Binary")
        })
    }
}

/// No Binary variables: only an empty request succeeds.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold the given numbers of elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe {
        call(instance, Function::SetBinary, |comp| {
            check_n_values(nValueReferences, nValues)?;
            input(valueSizes, nValues, "valueSizes")?;
            set_none(comp, vr, values, "Binary")
        })
    }
}

/// Reads Int32 variables (the models' Integer variables).
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::GetInt32, |comp| get_integer(comp, vr, values)) }
}

/// Reads Boolean variables (written as 0 or 1).
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::GetBoolean, |comp| get_boolean(comp, vr, values)) }
}

/// Writes Int32 variables, all or none.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::SetInt32, |comp| set_integer(comp, vr, values)) }
}

/// Writes Boolean variables, all or none (any nonzero byte is true).
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    let vr = (valueReferences, nValueReferences, "valueReferences");
    let values = (values, nValues, "values");
    unsafe { call(instance, Function::SetBoolean, |comp| set_boolean(comp, vr, values)) }
}
