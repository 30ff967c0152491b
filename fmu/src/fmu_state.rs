//! A saved FMU state (`fmi2FMUstate`, `fmi3FMUState`): everything that determines an
//! instance's future, as plain data, so it can be copied, serialized and restored
//! into any instance of the same model and standard, including a fresh one.

use std::ffi::c_void;

use attitude::PlantSnapshot;

use crate::interface::Interface;

/// What an instance saves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saved {
    /// 2 or 3: the standard whose state machine `machine_state` belongs to.
    pub standard: u32,
    /// The interface the instance was created for.
    pub interface: Interface,
    /// The state-machine state (one bit of the standard's `State`).
    pub machine_state: u32,
    /// `startTime` of the experiment \[s\].
    pub start_time: f64,
    /// `stopTime` of the experiment \[s\], if defined.
    pub stop_time: Option<f64>,
    /// The calculated outputs as last read: saved rather than recomputed, so unwrapped
    /// angles continue bit-identically.
    pub outputs: Vec<f64>,
    /// Whether `outputs` matches the plant.
    pub outputs_valid: bool,
    /// The plant.
    pub plant: PlantSnapshot,
}

/// Marks a pointer as one of ours, to refuse an obviously foreign FMU state.
const TAG: u64 = 0x4154_5449_5455_4445; // "ATTITUDE"

/// The object behind an FMU state pointer.
pub struct FmuState {
    tag: u64,
    /// GUID of the model it was taken from.
    pub guid: String,
    /// The saved values.
    pub saved: Saved,
}

impl FmuState {
    /// A new state, handed to the importer as an opaque pointer.
    pub fn into_raw(guid: String, saved: Saved) -> *mut c_void {
        Box::into_raw(Box::new(FmuState { tag: TAG, guid, saved })).cast()
    }

    /// The state behind a pointer this crate returned, or None for a NULL or
    /// obviously foreign pointer.
    ///
    /// # Safety
    /// `ptr` must be NULL or point to readable memory of at least this struct's size.
    pub unsafe fn from_raw<'a>(ptr: *mut c_void) -> Option<&'a mut FmuState> {
        let state = unsafe { ptr.cast::<FmuState>().as_mut() }?;
        (state.tag == TAG).then_some(state)
    }

    /// Stores `saved` in `*slot`: a new state if it is NULL, else overwriting ours.
    ///
    /// # Safety
    /// `*slot` must be NULL or a pointer from [`FmuState::into_raw`] not yet freed.
    pub unsafe fn store(slot: &mut *mut c_void, guid: &str, saved: Saved) -> Result<(), String> {
        if slot.is_null() {
            *slot = FmuState::into_raw(guid.to_string(), saved);
            return Ok(());
        }
        let state = unsafe { FmuState::from_raw(*slot) }
            .ok_or("expected *FMUstate to be NULL or a state of this FMU but it was neither")?;
        state.guid = guid.to_string();
        state.saved = saved;
        Ok(())
    }

    /// Frees a state this crate returned.
    ///
    /// # Safety
    /// `ptr` must come from [`FmuState::into_raw`] and not have been freed.
    pub unsafe fn free(ptr: *mut c_void) {
        let mut state = unsafe { Box::from_raw(ptr.cast::<FmuState>()) };
        state.tag = 0;
        drop(state);
    }
}
