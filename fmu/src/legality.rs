//! Which call is legal in which state: the state-machine table of FMI 2.0.5,
//! section 4.2.4 (co-simulation), held as data.
//!
//! Every state is one bit; every function has one mask of the states it may be
//! called in; one [`guard`] checks it. The per-variable `fmi2Set*` rules are masks
//! by kind of variable. Reading a row here and a row of the standard's table side by
//! side is the review.

#![allow(non_upper_case_globals)]

use std::fmt;

/// A state of the co-simulation state machine (one bit each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// Before `fmi2Instantiate` and after `fmi2FreeInstance` (no instance exists).
    StartAndEnd = 1 << 0,
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 1 << 1,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1 << 2,
    /// Ready for the next `fmi2DoStep`.
    StepComplete = 1 << 3,
    /// An asynchronous step runs (never entered: no async support).
    StepInProgress = 1 << 4,
    /// A step returned Discard and the slave cannot go on (never entered).
    StepFailed = 1 << 5,
    /// A step was cancelled (never entered).
    StepCanceled = 1 << 6,
    /// After `fmi2Terminate`.
    Terminated = 1 << 7,
    /// After `fmi2Error` in the standard; never entered here, because every error
    /// leaves the instance exactly as it was (so it stays in its state and usable).
    Error = 1 << 8,
    /// After a panic: nothing but `fmi2FreeInstance` is accepted any more.
    Fatal = 1 << 9,
}

/// Every state, for naming them in messages.
pub const ALL_STATES: [State; 10] = [
    State::StartAndEnd,
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepInProgress,
    State::StepFailed,
    State::StepCanceled,
    State::Terminated,
    State::Error,
    State::Fatal,
];

/// A set of states.
pub type Mask = u32;

const StartAndEnd: Mask = State::StartAndEnd as Mask;
const Instantiated: Mask = State::Instantiated as Mask;
const InitializationMode: Mask = State::InitializationMode as Mask;
const StepComplete: Mask = State::StepComplete as Mask;
const StepInProgress: Mask = State::StepInProgress as Mask;
const StepFailed: Mask = State::StepFailed as Mask;
const StepCanceled: Mask = State::StepCanceled as Mask;
const Terminated: Mask = State::Terminated as Mask;
const Error: Mask = State::Error as Mask;
const Fatal: Mask = State::Fatal as Mask;

/// Every state in which an instance exists and is not corrupted.
const Alive: Mask =
    Instantiated | InitializationMode | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated | Error;

// One row per function of the standard's table.
pub const MASK_fmi2GetTypesPlatform: Mask = StartAndEnd | Alive;
pub const MASK_fmi2GetVersion: Mask = StartAndEnd | Alive;
pub const MASK_fmi2SetDebugLogging: Mask = Alive;
pub const MASK_fmi2Instantiate: Mask = StartAndEnd;
/// The standard forbids it in Fatal too; freeing is still accepted there, because
/// it is the one thing that is safe after a panic and refusing it only leaks.
pub const MASK_fmi2FreeInstance: Mask = (Alive & !StepInProgress) | Fatal;
pub const MASK_fmi2SetupExperiment: Mask = Instantiated;
pub const MASK_fmi2EnterInitializationMode: Mask = Instantiated;
pub const MASK_fmi2ExitInitializationMode: Mask = InitializationMode;
pub const MASK_fmi2Terminate: Mask = StepComplete | StepFailed;
pub const MASK_fmi2Reset: Mask = Alive & !StepInProgress;
pub const MASK_fmi2GetReal: Mask = InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error;
pub const MASK_fmi2GetInteger: Mask = MASK_fmi2GetReal;
pub const MASK_fmi2GetBoolean: Mask = MASK_fmi2GetReal;
pub const MASK_fmi2GetString: Mask = MASK_fmi2GetReal;
/// Which variable may be set in which of these states is decided per variable by
/// [`settable_in`].
pub const MASK_fmi2SetReal: Mask = Instantiated | InitializationMode | StepComplete;
pub const MASK_fmi2SetInteger: Mask = MASK_fmi2SetReal;
pub const MASK_fmi2SetBoolean: Mask = MASK_fmi2SetReal;
pub const MASK_fmi2SetString: Mask = MASK_fmi2SetReal;
pub const MASK_fmi2GetFMUstate: Mask = Alive & !StepInProgress;
pub const MASK_fmi2SetFMUstate: Mask = Alive & !StepInProgress;
pub const MASK_fmi2FreeFMUstate: Mask = Alive & !StepInProgress;
pub const MASK_fmi2SerializedFMUstateSize: Mask = Alive & !StepInProgress;
pub const MASK_fmi2SerializeFMUstate: Mask = Alive & !StepInProgress;
pub const MASK_fmi2DeSerializeFMUstate: Mask = Alive & !StepInProgress;
pub const MASK_fmi2GetDirectionalDerivative: Mask =
    InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error;
pub const MASK_fmi2SetRealInputDerivatives: Mask = Instantiated | InitializationMode | StepComplete;
pub const MASK_fmi2GetRealOutputDerivatives: Mask = StepComplete | StepFailed | StepCanceled | Terminated | Error;
pub const MASK_fmi2DoStep: Mask = StepComplete;
pub const MASK_fmi2CancelStep: Mask = StepInProgress;
pub const MASK_fmi2GetStatus: Mask = StepComplete | StepInProgress | StepFailed | Terminated;
pub const MASK_fmi2GetRealStatus: Mask = MASK_fmi2GetStatus;
pub const MASK_fmi2GetIntegerStatus: Mask = MASK_fmi2GetStatus;
pub const MASK_fmi2GetBooleanStatus: Mask = MASK_fmi2GetStatus;
pub const MASK_fmi2GetStringStatus: Mask = MASK_fmi2GetStatus;

/// What kind of variable a value reference names, as far as setting it goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetKind {
    /// `causality="parameter" variability="fixed" initial="exact"`.
    Parameter,
    /// A state: `causality="output" initial="exact"`.
    ExactOutput,
    /// `causality="input"`.
    Input,
    /// `causality="output" initial="calculated"`: never settable.
    CalculatedOutput,
}

// The footnotes of the fmi2Set* row: instantiated allows variables with
// initial="exact" (parameters, states); initialization mode allows those and
// inputs; stepComplete allows inputs and tunable parameters (there are none: all
// parameters are fixed).
pub const SET_Parameter: Mask = Instantiated | InitializationMode;
pub const SET_ExactOutput: Mask = Instantiated | InitializationMode;
pub const SET_Input: Mask = InitializationMode | StepComplete;
pub const SET_CalculatedOutput: Mask = 0;

/// The states in which a variable of this kind may be set.
pub const fn settable_in(kind: SetKind) -> Mask {
    match kind {
        SetKind::Parameter => SET_Parameter,
        SetKind::ExactOutput => SET_ExactOutput,
        SetKind::Input => SET_Input,
        SetKind::CalculatedOutput => SET_CalculatedOutput,
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

impl State {
    /// The state whose bit this is, if `bits` is exactly one state.
    pub fn from_bits(bits: u32) -> Option<State> {
        ALL_STATES.iter().copied().find(|s| *s as u32 == bits)
    }
}

/// The states of a mask, as "A, B or C" (or "no state").
pub fn describe(mask: Mask) -> String {
    let names: Vec<String> = ALL_STATES.iter().filter(|s| mask & (**s as Mask) != 0).map(|s| s.to_string()).collect();
    match names.len() {
        0 => "no state".to_string(),
        1 => names[0].clone(),
        n => format!("{} or {}", names[..n - 1].join(", "), names[n - 1]),
    }
}

/// Checks that `function` may be called in `state`; the error is the sentence to log.
pub fn guard(state: State, mask: Mask, function: &str) -> Result<(), String> {
    if state as Mask & mask != 0 {
        Ok(())
    } else {
        Err(format!("{function} is not allowed in state {state}; expected {}.", describe(mask)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn allowed(mask: Mask) -> Vec<State> {
        ALL_STATES.iter().copied().filter(|s| guard(*s, mask, "f").is_ok()).collect()
    }

    use State::{
        Error as E, Fatal as F, InitializationMode as Init, Instantiated as Inst, StartAndEnd as Start, StepCanceled as Canc,
        StepComplete as Comp, StepFailed as Fail, StepInProgress as Prog, Terminated as Term,
    };

    // The rows of the standard's table, written out state by state rather than
    // with the masks' shorthand, so a wrong mask fails here.
    #[test]
    fn lifecycle_rows_match_the_standard() {
        assert_eq!(allowed(MASK_fmi2Instantiate), [Start]);
        assert_eq!(allowed(MASK_fmi2SetupExperiment), [Inst]);
        assert_eq!(allowed(MASK_fmi2EnterInitializationMode), [Inst]);
        assert_eq!(allowed(MASK_fmi2ExitInitializationMode), [Init]);
        assert_eq!(allowed(MASK_fmi2Terminate), [Comp, Fail]);
        assert_eq!(allowed(MASK_fmi2Reset), [Inst, Init, Comp, Fail, Canc, Term, E]);
        assert_eq!(allowed(MASK_fmi2FreeInstance), [Inst, Init, Comp, Fail, Canc, Term, E, F]);
        assert_eq!(allowed(MASK_fmi2SetDebugLogging), [Inst, Init, Comp, Prog, Fail, Canc, Term, E]);
        assert_eq!(allowed(MASK_fmi2GetVersion), [Start, Inst, Init, Comp, Prog, Fail, Canc, Term, E]);
        assert_eq!(allowed(MASK_fmi2GetTypesPlatform), allowed(MASK_fmi2GetVersion));
    }

    #[test]
    fn stepping_rows_match_the_standard() {
        assert_eq!(allowed(MASK_fmi2DoStep), [Comp]);
        assert_eq!(allowed(MASK_fmi2CancelStep), [Prog]);
        for m in [MASK_fmi2GetStatus, MASK_fmi2GetRealStatus, MASK_fmi2GetIntegerStatus, MASK_fmi2GetBooleanStatus, MASK_fmi2GetStringStatus] {
            assert_eq!(allowed(m), [Comp, Prog, Fail, Term]);
        }
        assert_eq!(allowed(MASK_fmi2SetRealInputDerivatives), [Inst, Init, Comp]);
        assert_eq!(allowed(MASK_fmi2GetRealOutputDerivatives), [Comp, Fail, Canc, Term, E]);
        assert_eq!(allowed(MASK_fmi2GetDirectionalDerivative), [Init, Comp, Fail, Canc, Term, E]);
    }

    #[test]
    fn get_set_and_state_rows_match_the_standard() {
        for m in [MASK_fmi2GetReal, MASK_fmi2GetInteger, MASK_fmi2GetBoolean, MASK_fmi2GetString] {
            assert_eq!(allowed(m), [Init, Comp, Fail, Canc, Term, E]);
        }
        for m in [MASK_fmi2SetReal, MASK_fmi2SetInteger, MASK_fmi2SetBoolean, MASK_fmi2SetString] {
            assert_eq!(allowed(m), [Inst, Init, Comp]);
        }
        for m in [
            MASK_fmi2GetFMUstate,
            MASK_fmi2SetFMUstate,
            MASK_fmi2FreeFMUstate,
            MASK_fmi2SerializedFMUstateSize,
            MASK_fmi2SerializeFMUstate,
            MASK_fmi2DeSerializeFMUstate,
        ] {
            assert_eq!(allowed(m), [Inst, Init, Comp, Fail, Canc, Term, E]);
        }
    }

    #[test]
    fn set_rules_by_causality_match_the_footnotes() {
        assert_eq!(allowed(settable_in(SetKind::Parameter)), [Inst, Init]);
        assert_eq!(allowed(settable_in(SetKind::ExactOutput)), [Inst, Init]);
        assert_eq!(allowed(settable_in(SetKind::Input)), [Init, Comp]);
        assert!(allowed(settable_in(SetKind::CalculatedOutput)).is_empty());
        // Every per-variable rule lies inside the function's own row.
        for k in [SetKind::Parameter, SetKind::ExactOutput, SetKind::Input, SetKind::CalculatedOutput] {
            assert_eq!(settable_in(k) & !MASK_fmi2SetReal, 0);
        }
    }

    #[test]
    fn a_refusal_is_one_sentence_with_expected_and_actual() {
        let e = guard(State::Instantiated, MASK_fmi2DoStep, "fmi2DoStep").unwrap_err();
        assert_eq!(e, "fmi2DoStep is not allowed in state Instantiated; expected StepComplete.");
        let e = guard(State::Fatal, MASK_fmi2Terminate, "fmi2Terminate").unwrap_err();
        assert!(e.ends_with("expected StepComplete or StepFailed."), "{e}");
        assert_eq!(State::from_bits(State::Terminated as u32), Some(State::Terminated));
        assert_eq!(State::from_bits(3), None);
    }
}
