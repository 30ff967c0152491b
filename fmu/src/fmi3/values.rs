//! fmi3Get/Set{VariableType}: Float64 for Real variables, Int32 for Integer ones and
//! Boolean for Boolean ones; no model declares any other type, so a non-empty
//! request of it is refused with the variable it names.

#![allow(non_snake_case)]

use super::legality::{Function, State, may_set};
use super::shell::{Component, call, check_n_values};
use attitude::model::VariableType;

use super::types::*;
use crate::ffi::{input, output};
use crate::status::{Failure, OK, Outcome};

/// In Step Mode a Get directly after a Set (without fmi3DoStep) is illegal.
fn check_get_after_set(comp: &Component, function: &str) -> Result<(), String> {
    if comp.state == State::StepMode && comp.set_since_step {
        return Err(format!(
            "{function} right after a Set is not allowed in Step Mode; expected an fmi3DoStep in between."
        ));
    }
    Ok(())
}

fn none_of_type(comp: &Component, vr: &[fmi3ValueReference], ty: &str) -> Outcome {
    let Some(k) = (0..vr.len()).next() else { return OK };
    let slot = comp.instance.slot(vr, k)?;
    let l = comp.instance.layout();
    Err(Failure::error(format!(
        "expected a {ty} variable but {} (vr {}) is of type {}.",
        l.name(slot),
        vr[k],
        fmi3_type(l.ty(slot))
    )))
}

/// The FMI 3.0 type a variable is declared with.
pub fn fmi3_type(ty: VariableType) -> &'static str {
    match ty {
        VariableType::Real => "Float64",
        VariableType::Integer => "Int32",
        VariableType::Boolean => "Boolean",
    }
}

/// Writes variables of type `ty`, all or none, by the rules of the current state.
fn set(comp: &mut Component, vr: &[fmi3ValueReference], ty: VariableType, value: impl Fn(usize) -> f64) -> Outcome {
    let (state, layout) = (comp.state, *comp.instance.layout());
    comp.instance
        .set(vr, ty, value, |slot| may_set(slot, layout.continuous(slot), state))?;
    comp.set_since_step |= state == State::StepMode && !vr.is_empty();
    OK
}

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
    unsafe {
        call(instance, Function::GetFloat64, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = output(values, nValues, "values")?;
            check_get_after_set(comp, "fmi3GetFloat64")?;
            comp.instance.get(vr, VariableType::Real, |k, v| values[k] = v)?;
            OK
        })
    }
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
    unsafe {
        call(instance, Function::SetFloat64, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = input(values, nValues, "values")?;
            set(comp, vr, VariableType::Real, |k| values[k])
        })
    }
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
            unsafe {
                call(instance, Function::$f, |comp| {
                    check_n_values(nValueReferences, nValues)?;
                    output(values, nValues, "values")?;
                    check_get_after_set(comp, stringify!($name))?;
                    none_of_type(
                        comp,
                        input(valueReferences, nValueReferences, "valueReferences")?,
                        $ty,
                    )
                })
            }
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
            unsafe {
                call(instance, Function::$f, |comp| {
                    check_n_values(nValueReferences, nValues)?;
                    input(values, nValues, "values")?;
                    none_of_type(
                        comp,
                        input(valueReferences, nValueReferences, "valueReferences")?,
                        $ty,
                    )
                })
            }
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
    unsafe {
        call(instance, Function::GetBinary, |comp| {
            check_n_values(nValueReferences, nValues)?;
            output(valueSizes, nValues, "valueSizes")?;
            output(values, nValues, "values")?;
            check_get_after_set(comp, "fmi3GetBinary")?;
            none_of_type(
                comp,
                input(valueReferences, nValueReferences, "valueReferences")?,
                "Binary",
            )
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
    unsafe {
        call(instance, Function::SetBinary, |comp| {
            check_n_values(nValueReferences, nValues)?;
            input(valueSizes, nValues, "valueSizes")?;
            input(values, nValues, "values")?;
            none_of_type(
                comp,
                input(valueReferences, nValueReferences, "valueReferences")?,
                "Binary",
            )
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
    unsafe {
        call(instance, Function::GetInt32, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = output(values, nValues, "values")?;
            check_get_after_set(comp, "fmi3GetInt32")?;
            // An Integer variable holds an integral value within i32 (checked when set).
            comp.instance
                .get(vr, VariableType::Integer, |k, v| values[k] = v as fmi3Int32)?;
            OK
        })
    }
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
    unsafe {
        call(instance, Function::GetBoolean, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = output(values, nValues, "values")?;
            check_get_after_set(comp, "fmi3GetBoolean")?;
            comp.instance.get(vr, VariableType::Boolean, |k, v| {
                values[k] = if v != 0.0 { fmi3True } else { fmi3False }
            })?;
            OK
        })
    }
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
    unsafe {
        call(instance, Function::SetInt32, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = input(values, nValues, "values")?;
            set(comp, vr, VariableType::Integer, |k| f64::from(values[k]))
        })
    }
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
    unsafe {
        call(instance, Function::SetBoolean, |comp| {
            check_n_values(nValueReferences, nValues)?;
            let vr = input(valueReferences, nValueReferences, "valueReferences")?;
            let values = input(values, nValues, "values")?;
            set(comp, vr, VariableType::Boolean, |k| {
                if values[k] != fmi3False { 1.0 } else { 0.0 }
            })
        })
    }
}
