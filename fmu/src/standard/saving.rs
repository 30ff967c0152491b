//! The six FMU-state functions, for any standard: get, set and free a saved state,
//! and its serialized size, serialization and deserialization. A saved state holds
//! the state-machine state too, and is checked completely before anything is
//! restored, so a foreign, corrupted or mismatched one is refused and changes nothing.

use std::ffi::c_void;
use std::ptr;

use super::legality::{MachineState, describe};
use super::{Component, Standard};
use crate::ffi::{input, non_null, output};
use crate::fmu_state::{FmuState, Saved};
use crate::snapshot;
use crate::status::{OK, Outcome};

/// An FMU state pointer as the importer passes it.
pub type StatePointer = *mut c_void;

fn save<S: Standard>(comp: &Component<S>) -> Saved {
    comp.instance.save(S::VERSION, comp.state.bit())
}

/// Checks every field of a saved state against this instance; returns its state.
fn check<S: Standard>(comp: &Component<S>, saved: &Saved) -> Result<S::State, String> {
    let state = S::State::from_bits(saved.machine_state)
        .filter(|s| s.bit() & S::RESTORABLE != 0)
        .ok_or_else(|| {
            format!(
                "expected an FMU state saved in {} but its state bits were {:#x}",
                describe::<S::State>(S::RESTORABLE),
                saved.machine_state
            )
        })?;
    comp.instance.check_saved(saved, S::VERSION)?;
    Ok(state)
}

/// The state behind an FMU state pointer of this FMU.
///
/// # Safety
/// `state` is NULL or ours.
unsafe fn ours<'a, S: Standard>(state: StatePointer) -> Result<&'a mut FmuState, String> {
    unsafe { FmuState::from_raw(state) }.ok_or_else(|| {
        format!(
            "expected an {} of this FMU but it was NULL or foreign",
            S::NAMES.fmu_state
        )
    })
}

/// The FMU state pointer argument, which must not be NULL.
///
/// # Safety
/// `state` is NULL or valid.
unsafe fn slot<'a, S: Standard>(state: *mut StatePointer) -> Result<&'a mut StatePointer, String> {
    unsafe { non_null(state, &format!("{} pointer", S::NAMES.fmu_state)) }
}

/// Saves the instance into `*state` (a new state if it is NULL, else overwriting it).
///
/// # Safety
/// `state` is NULL or valid, `*state` NULL or ours.
pub unsafe fn get<S: Standard>(comp: &mut Component<S>, state: *mut StatePointer) -> Outcome {
    let slot = unsafe { slot::<S>(state) }?;
    unsafe { FmuState::store(slot, comp.instance.guid(), save(comp)) }?;
    OK
}

/// Restores a state saved by [`get`] or [`deserialize`].
///
/// # Safety
/// `state` is NULL or ours.
pub unsafe fn set<S: Standard>(comp: &mut Component<S>, state: StatePointer) -> Outcome {
    let state = unsafe { ours::<S>(state) }?;
    if state.guid != comp.instance.guid() {
        return Err(format!(
            "expected an {} of the model with {} {} but it is of {}",
            S::NAMES.fmu_state,
            S::NAMES.token,
            comp.instance.guid(),
            state.guid
        )
        .into());
    }
    let machine = check(comp, &state.saved)?;
    comp.instance.restore(&state.saved, S::VERSION)?;
    comp.state = machine;
    OK
}

/// Frees `*state` and sets it to NULL (a NULL `*state` is ignored).
///
/// # Safety
/// `state` is NULL or valid, `*state` NULL or ours.
pub unsafe fn free<S: Standard>(_: &mut Component<S>, state: *mut StatePointer) -> Outcome {
    let slot = unsafe { slot::<S>(state) }?;
    if slot.is_null() {
        return OK;
    }
    unsafe { FmuState::from_raw(*slot) }.ok_or_else(|| {
        format!(
            "expected *{} to be NULL or a state of this FMU but it was neither",
            S::NAMES.fmu_state
        )
    })?;
    unsafe { FmuState::free(*slot) };
    *slot = ptr::null_mut();
    OK
}

/// The size \[bytes\] of the serialized form of `state`, into `*size`.
///
/// # Safety
/// `state` is NULL or ours; `size` NULL or writable.
pub unsafe fn serialized_size<S: Standard>(_: &mut Component<S>, state: StatePointer, size: *mut usize) -> Outcome {
    let state = unsafe { ours::<S>(state) }?;
    let size = unsafe { non_null(size, "size pointer") }?;
    *size = snapshot::serialize(&state.guid, &state.saved)?.len();
    OK
}

/// Writes the serialized form of `state` into `bytes`; `size` must be what
/// [`serialized_size`] gave.
///
/// # Safety
/// `state` is NULL or ours; a non-NULL `bytes` holds `size` bytes.
pub unsafe fn serialize<S: Standard>(
    _: &mut Component<S>,
    state: StatePointer,
    bytes: *mut u8,
    size: usize,
) -> Outcome {
    let state = unsafe { ours::<S>(state) }?;
    let serialized = snapshot::serialize(&state.guid, &state.saved)?;
    if size != serialized.len() {
        return Err(format!(
            "expected size = {} bytes (fmi{}Serialized{}Size) but it was {size}",
            serialized.len(),
            S::VERSION,
            S::NAMES.fmu_state
        )
        .into());
    }
    unsafe { output(bytes, size, "serializedState") }?.copy_from_slice(&serialized);
    OK
}

/// Reads a serialized state into a new FMU state returned in `*state`, after checking
/// every field of it; [`set`] can then restore it, also into a freshly instantiated
/// instance. `*state` is output only in both standards ("returns FMUstate, the pointer
/// to this copy"), so its value on entry is never read: an importer may pass the
/// address of an uninitialised variable, and a live state there is not overwritten.
///
/// # Safety
/// A non-NULL `bytes` holds `size` bytes; `state` is NULL or valid.
pub unsafe fn deserialize<S: Standard>(
    comp: &mut Component<S>,
    bytes: *const u8,
    size: usize,
    state: *mut StatePointer,
) -> Outcome {
    let bytes = unsafe { input(bytes, size, "serializedState") }?;
    let slot = unsafe { slot::<S>(state) }?;
    let saved = snapshot::deserialize(comp.instance.guid(), bytes)?;
    check(comp, &saved)?;
    *slot = FmuState::into_raw(comp.instance.guid().to_string(), saved);
    OK
}

/// Declares a standard's six FMU-state functions, each one call into this module:
/// `instance type => status type, byte type;` then each C name with its row, in the
/// order get, set, free, serialized size, serialize, deserialize.
#[macro_export]
macro_rules! fmu_state_functions {
    (
        $instance:ty => $status:ty, $byte:ty;
        $get:ident = $f_get:path, $set:ident = $f_set:path, $free:ident = $f_free:path,
        $size:ident = $f_size:path, $serialize:ident = $f_serialize:path,
        $deserialize:ident = $f_deserialize:path $(,)?
    ) => {
        /// Saves the instance into `*state` (a new state if it is NULL, else overwriting it).
        ///
        /// # Safety
        /// `instance` is NULL or live; `state` is NULL or valid, `*state` NULL or ours.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: $instance,
            state: *mut $crate::standard::saving::StatePointer,
        ) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_get, |comp| {
                    $crate::standard::saving::get(comp, state)
                })
            }
        }

        #[doc = concat!("Restores a state saved by ", stringify!($get), " or ", stringify!($deserialize), ".")]
        ///
        /// # Safety
        /// `instance` is NULL or live; `state` is NULL or ours.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(instance: $instance, state: $crate::standard::saving::StatePointer) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_set, |comp| {
                    $crate::standard::saving::set(comp, state)
                })
            }
        }

        /// Frees `*state` and sets it to NULL (a NULL `*state` is ignored).
        ///
        /// # Safety
        /// `instance` is NULL or live; `state` is NULL or valid, `*state` NULL or ours.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $free(
            instance: $instance,
            state: *mut $crate::standard::saving::StatePointer,
        ) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_free, |comp| {
                    $crate::standard::saving::free(comp, state)
                })
            }
        }

        /// The size \[bytes\] of the serialized form of `state`, into `*size`.
        ///
        /// # Safety
        /// `instance` is NULL or live; `state` NULL or ours; `size` NULL or writable.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $size(
            instance: $instance,
            state: $crate::standard::saving::StatePointer,
            size: *mut usize,
        ) -> $status {
            unsafe {
                $crate::standard::shell::call(instance, $f_size, |comp| {
                    $crate::standard::saving::serialized_size(comp, state, size)
                })
            }
        }

        #[doc = concat!("Writes the serialized form of `state`; `size` must be what ", stringify!($size), " gave.")]
        ///
        /// # Safety
        /// `instance` is NULL or live; `state` NULL or ours; `serialized` holds `size` bytes.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $serialize(
            instance: $instance,
            state: $crate::standard::saving::StatePointer,
            serialized: *mut $byte,
            size: usize,
        ) -> $status {
            let bytes = serialized.cast::<u8>();
            unsafe {
                $crate::standard::shell::call(instance, $f_serialize, |comp| {
                    $crate::standard::saving::serialize(comp, state, bytes, size)
                })
            }
        }

        /// Reads a serialized state into a new state returned in `*state` (its value on
        /// entry is never read) after checking every field of it; it can then be
        /// restored, also into a freshly instantiated instance.
        ///
        /// # Safety
        /// `instance` is NULL or live; `serialized` holds `size` bytes; `state` is NULL
        /// or valid.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $deserialize(
            instance: $instance,
            serialized: *const $byte,
            size: usize,
            state: *mut $crate::standard::saving::StatePointer,
        ) -> $status {
            let bytes = serialized.cast::<u8>();
            unsafe {
                $crate::standard::shell::call(instance, $f_deserialize, |comp| {
                    $crate::standard::saving::deserialize(comp, bytes, size, state)
                })
            }
        }
    };
}
