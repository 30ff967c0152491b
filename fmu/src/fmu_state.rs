//! A saved FMU state (`fmi2FMUstate`): everything that determines an instance's
//! future, as plain data, so it can be copied, serialized and restored into any
//! instance of the same model, including a freshly instantiated one.

use attitude::PlantSnapshot;

use crate::fmi2::types::fmi2FMUstate;

/// What an instance saves: the plant, the state machine state and the FMU's own
/// per-instance values.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saved {
    /// The [`crate::legality::State`] bit the instance was in.
    pub state: u32,
    /// `stopTime` of fmi2SetupExperiment [s], if defined.
    pub stop_time: Option<f64>,
    /// The output buffer (states then calculated outputs): saved rather than
    /// recomputed, so the unwrapped angles continue bit-identically.
    pub values: Vec<f64>,
    /// Whether `values` must be recomputed before it is read.
    pub values_stale: bool,
    /// The plant.
    pub plant: PlantSnapshot,
}

/// Marks a pointer as one of ours, to refuse an obviously foreign `fmi2FMUstate`.
const TAG: u64 = 0x4154_5449_5455_4445; // "ATTITUDE"

/// The object behind an `fmi2FMUstate`.
pub struct FmuState {
    tag: u64,
    /// GUID of the model it was taken from.
    pub guid: String,
    /// The saved values.
    pub saved: Saved,
}

impl FmuState {
    /// A new state, handed to the importer as an opaque pointer.
    pub fn into_raw(guid: String, saved: Saved) -> fmi2FMUstate {
        Box::into_raw(Box::new(FmuState { tag: TAG, guid, saved })).cast()
    }

    /// The state behind a pointer this crate returned, or None for a NULL or
    /// obviously foreign pointer.
    ///
    /// # Safety
    /// `ptr` must be NULL or point to readable memory of at least this struct's size.
    pub unsafe fn from_raw<'a>(ptr: fmi2FMUstate) -> Option<&'a mut FmuState> {
        let state = unsafe { ptr.cast::<FmuState>().as_mut() }?;
        (state.tag == TAG).then_some(state)
    }

    /// Frees a state this crate returned.
    ///
    /// # Safety
    /// `ptr` must come from [`FmuState::into_raw`] and not have been freed.
    pub unsafe fn free(ptr: fmi2FMUstate) {
        let mut state = unsafe { Box::from_raw(ptr.cast::<FmuState>()) };
        state.tag = 0;
        drop(state);
    }
}
