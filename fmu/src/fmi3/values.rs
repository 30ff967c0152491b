//! fmi3Get/Set{VariableType}: Float64 for Real variables, Int32 for Integer ones and
//! Boolean for Boolean ones; no model declares any other type, so a non-empty
//! request of it is refused with the variable it names. Every scalar function has
//! the same C signature but for its value type, so one macro per direction writes
//! them, each a call into [`crate::standard::values`].

#![allow(non_snake_case)]

use super::legality::Function;
use super::types::*;
use crate::ffi::{input, output};
use crate::standard::shell::call;
use crate::standard::values::{
    check_n_values, get_boolean, get_integer, get_none, get_real, set_boolean, set_integer, set_none, set_real,
};

/// `fmi3Get{Type}` or `fmi3Set{Type}(instance, valueReferences, nValueReferences,
/// values, nValues)` with `values` of type `$values`, documented by `$doc`, whose body
/// `$body(comp, vr, values)` reads or writes the values; `none "Type" => $none` for a
/// type no variable has.
macro_rules! scalars {
    ($name:ident = $f:ident($values:ty), none $ty:literal => $none:ident) => {
        scalars!(
            $name = $f($values),
            concat!("No ", $ty, " variables: only an empty request succeeds.") => |comp, vr, values| {
                $none(comp, vr, values, $ty)
            }
        );
    };
    ($name:ident = $f:ident($values:ty), $doc:expr => $body:expr) => {
        #[doc = $doc]
        ///
        /// # Safety
        /// `instance` is NULL or live; the arrays hold `nValueReferences` and `nValues` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: $values,
            nValues: usize,
        ) -> fmi3Status {
            let vr = (valueReferences, nValueReferences, "valueReferences");
            let values = (values, nValues, "values");
            unsafe { call(instance, Function::$f, |comp| $body(comp, vr, values)) }
        }
    };
}

scalars!(
    fmi3GetFloat64 = GetFloat64(*mut fmi3Float64),
    "Reads Float64 variables (the models' Real variables)." => get_real
);
scalars!(
    fmi3GetInt32 = GetInt32(*mut fmi3Int32),
    "Reads Int32 variables (the models' Integer variables)." => get_integer
);
scalars!(
    fmi3GetBoolean = GetBoolean(*mut fmi3Boolean),
    "Reads Boolean variables (written as 0 or 1)." => get_boolean
);
scalars!(fmi3GetFloat32 = GetFloat32(*mut fmi3Float32), none "Float32" => get_none);
scalars!(fmi3GetInt8 = GetInt8(*mut fmi3Int8), none "Int8" => get_none);
scalars!(fmi3GetUInt8 = GetUInt8(*mut fmi3UInt8), none "UInt8" => get_none);
scalars!(fmi3GetInt16 = GetInt16(*mut fmi3Int16), none "Int16" => get_none);
scalars!(fmi3GetUInt16 = GetUInt16(*mut fmi3UInt16), none "UInt16" => get_none);
scalars!(fmi3GetUInt32 = GetUInt32(*mut fmi3UInt32), none "UInt32" => get_none);
scalars!(fmi3GetInt64 = GetInt64(*mut fmi3Int64), none "Int64" => get_none);
scalars!(fmi3GetUInt64 = GetUInt64(*mut fmi3UInt64), none "UInt64" => get_none);
scalars!(fmi3GetString = GetString(*mut fmi3String), none "String" => get_none);

scalars!(
    fmi3SetFloat64 = SetFloat64(*const fmi3Float64),
    "Writes Float64 variables (the models' Real variables)." => set_real
);
scalars!(
    fmi3SetInt32 = SetInt32(*const fmi3Int32),
    "Writes Int32 variables (the models' Integer variables)." => set_integer
);
scalars!(
    fmi3SetBoolean = SetBoolean(*const fmi3Boolean),
    "Writes Boolean variables (any nonzero byte is true)." => set_boolean
);
scalars!(fmi3SetFloat32 = SetFloat32(*const fmi3Float32), none "Float32" => set_none);
scalars!(fmi3SetInt8 = SetInt8(*const fmi3Int8), none "Int8" => set_none);
scalars!(fmi3SetUInt8 = SetUInt8(*const fmi3UInt8), none "UInt8" => set_none);
scalars!(fmi3SetInt16 = SetInt16(*const fmi3Int16), none "Int16" => set_none);
scalars!(fmi3SetUInt16 = SetUInt16(*const fmi3UInt16), none "UInt16" => set_none);
scalars!(fmi3SetUInt32 = SetUInt32(*const fmi3UInt32), none "UInt32" => set_none);
scalars!(fmi3SetInt64 = SetInt64(*const fmi3Int64), none "Int64" => set_none);
scalars!(fmi3SetUInt64 = SetUInt64(*const fmi3UInt64), none "UInt64" => set_none);
scalars!(fmi3SetString = SetString(*const fmi3String), none "String" => set_none);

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
