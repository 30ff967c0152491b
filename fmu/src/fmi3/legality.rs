//! Which call is legal in which state: the state machines of FMI 3.0.2 (sections
//! 2.3 common states, 3.2 Model Exchange, 4.2 Co-Simulation), held as data.
//!
//! FMI 3.0 gives no table but, state by state, the "allowed function calls"; each
//! row of [`TABLE`] gathers them for one function, per interface (0 where the
//! function belongs to neither this interface nor this FMU). The per-variable rules
//! of `fmi3Set{VariableType}` are [`may_set`].
//!
//! This FMU's Co-Simulation has no event mode (`hasEventMode="false"`, so
//! `eventModeUsed` must be false): the functions that need event mode in
//! Co-Simulation are never legal there. Clocks, structural parameters and Scheduled
//! Execution do not exist here; their functions are legal where the standard says
//! and refuse with a sentence. Kept from the text: an fmi3Error puts the instance in
//! Terminated (section 2.3.1), a Get directly after a Set without fmi3DoStep is
//! illegal in Step Mode (section 4.2.1); a panic leaves the instance in a state
//! where nothing is accepted (fmi3Fatal).

#![allow(non_upper_case_globals)]

use std::fmt;

use crate::interface::Interface;
use crate::variables::Slot;

/// A state of the FMI 3.0 state machines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// No instance.
    StartAndEnd = 1 << 0,
    /// After instantiation or fmi3Reset.
    Instantiated = 1 << 1,
    /// Structural parameters may be set (never entered: there are none).
    ConfigurationMode = 1 << 2,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode = 1 << 3,
    /// Model Exchange: after initialization and fmi3EnterEventMode.
    EventMode = 1 << 4,
    /// Model Exchange: the importer integrates.
    ContinuousTimeMode = 1 << 5,
    /// Co-Simulation: ready for fmi3DoStep.
    StepMode = 1 << 6,
    /// Scheduled Execution (never entered).
    ClockActivationMode = 1 << 7,
    /// Co-Simulation: inside the intermediate-update callback (never entered).
    IntermediateUpdateMode = 1 << 8,
    /// Tunable structural parameters may be set (never entered).
    ReconfigurationMode = 1 << 9,
    /// After fmi3Terminate or a call that returned fmi3Error.
    Terminated = 1 << 10,
    /// After a panic (fmi3Fatal): the instance has left every state of the standard.
    Fatal = 1 << 11,
}

/// Every state, in bit order.
pub const ALL_STATES: [State; 12] = [
    State::StartAndEnd,
    State::Instantiated,
    State::ConfigurationMode,
    State::InitializationMode,
    State::EventMode,
    State::ContinuousTimeMode,
    State::StepMode,
    State::ClockActivationMode,
    State::IntermediateUpdateMode,
    State::ReconfigurationMode,
    State::Terminated,
    State::Fatal,
];

/// A set of states.
pub type Mask = u32;

const S: Mask = State::StartAndEnd as Mask;
const I: Mask = State::Instantiated as Mask;
const G: Mask = State::ConfigurationMode as Mask;
const N: Mask = State::InitializationMode as Mask;
const E: Mask = State::EventMode as Mask;
const C: Mask = State::ContinuousTimeMode as Mask;
const P: Mask = State::StepMode as Mask;
const U: Mask = State::IntermediateUpdateMode as Mask;
const R: Mask = State::ReconfigurationMode as Mask;
const T: Mask = State::Terminated as Mask;
/// Super state FMU State Settable, as far as Model Exchange and Co-Simulation reach it.
const SETTABLE_ME: Mask = I | G | N | E | C | R | T;
const SETTABLE_CS: Mask = I | G | N | P | U | R | T;

macro_rules! functions {
    ($($f:ident => $me:expr, $cs:expr;)*) => {
        /// The functions of FMI 3.0, in the order of [`TABLE`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(clippy::enum_variant_names)]
        pub enum Function { $($f),* }

        /// One row per function: the states it is legal in, per interface.
        #[rustfmt::skip]
        pub const TABLE: [Row; 75] = [$(Row { function: Function::$f, name: concat!("fmi3", stringify!($f)), me: $me, cs: $cs }),*];
    };
}

/// One row of the table.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// The function.
    pub function: Function,
    /// Its C name.
    pub name: &'static str,
    /// States in Model Exchange.
    pub me: Mask,
    /// States in Co-Simulation.
    pub cs: Mask,
}

functions! {
    GetVersion => S | SETTABLE_ME, S | SETTABLE_CS;
    SetDebugLogging => SETTABLE_ME, SETTABLE_CS;
    InstantiateModelExchange => S, 0;
    InstantiateCoSimulation => 0, S;
    InstantiateScheduledExecution => 0, 0;
    FreeInstance => SETTABLE_ME, SETTABLE_CS;
    EnterInitializationMode => I, I;
    ExitInitializationMode => N, N;
    EnterEventMode => C, 0;
    Terminate => E | C | R, P | U | R;
    Reset => SETTABLE_ME, SETTABLE_CS;
    GetFloat32 => I | N | E | C | T, I | N | P | U | T;
    GetFloat64 => I | N | E | C | T, I | N | P | U | T;
    GetInt8 => I | N | E | C | T, I | N | P | U | T;
    GetUInt8 => I | N | E | C | T, I | N | P | U | T;
    GetInt16 => I | N | E | C | T, I | N | P | U | T;
    GetUInt16 => I | N | E | C | T, I | N | P | U | T;
    GetInt32 => I | N | E | C | T, I | N | P | U | T;
    GetUInt32 => I | N | E | C | T, I | N | P | U | T;
    GetInt64 => I | N | E | C | T, I | N | P | U | T;
    GetUInt64 => I | N | E | C | T, I | N | P | U | T;
    GetBoolean => I | N | E | C | T, I | N | P | U | T;
    GetString => I | N | E | C | T, I | N | P | U | T;
    GetBinary => I | N | E | C | T, I | N | P | U | T;
    GetClock => E, 0;
    SetFloat32 => I | G | N | E | C | R, I | G | N | P | U | R;
    SetFloat64 => I | G | N | E | C | R, I | G | N | P | U | R;
    SetInt8 => I | G | N | E | R, I | G | N | P | R;
    SetUInt8 => I | G | N | E | R, I | G | N | P | R;
    SetInt16 => I | G | N | E | R, I | G | N | P | R;
    SetUInt16 => I | G | N | E | R, I | G | N | P | R;
    SetInt32 => I | G | N | E | R, I | G | N | P | R;
    SetUInt32 => I | G | N | E | R, I | G | N | P | R;
    SetInt64 => I | G | N | E | R, I | G | N | P | R;
    SetUInt64 => I | G | N | E | R, I | G | N | P | R;
    SetBoolean => I | G | N | E | R, I | G | N | P | R;
    SetString => I | G | N | E | R, I | G | N | P | R;
    SetBinary => I | G | N | E | R, I | G | N | P | R;
    SetClock => E, 0;
    GetNumberOfVariableDependencies => SETTABLE_ME, SETTABLE_CS;
    GetVariableDependencies => SETTABLE_ME, SETTABLE_CS;
    GetFMUState => SETTABLE_ME, SETTABLE_CS;
    SetFMUState => SETTABLE_ME, SETTABLE_CS;
    FreeFMUState => SETTABLE_ME, SETTABLE_CS;
    SerializedFMUStateSize => SETTABLE_ME, SETTABLE_CS;
    SerializeFMUState => SETTABLE_ME, SETTABLE_CS;
    DeserializeFMUState => SETTABLE_ME, SETTABLE_CS;
    GetDirectionalDerivative => N | E | C | T, N | P | T;
    GetAdjointDerivative => N | E | C | T, N | P | T;
    EnterConfigurationMode => I | E, I | P;
    ExitConfigurationMode => G | R, G | R;
    GetIntervalDecimal => N | E, N;
    GetIntervalFraction => N | E, N;
    GetShiftDecimal => N, N;
    GetShiftFraction => N, N;
    SetIntervalDecimal => N, N;
    SetIntervalFraction => N, N;
    SetShiftDecimal => N, N;
    SetShiftFraction => N, N;
    EvaluateDiscreteStates => E, 0;
    UpdateDiscreteStates => E, 0;
    EnterContinuousTimeMode => E, 0;
    CompletedIntegratorStep => C, 0;
    SetTime => C, 0;
    SetContinuousStates => C, 0;
    GetContinuousStateDerivatives => N | E | C | T, 0;
    GetEventIndicators => N | E | C | T, 0;
    GetContinuousStates => N | E | C | T, 0;
    GetNominalsOfContinuousStates => N | E | C | R | T, 0;
    GetNumberOfEventIndicators => I | E, 0;
    GetNumberOfContinuousStates => I | E, 0;
    EnterStepMode => 0, 0;
    GetOutputDerivatives => 0, P | T;
    DoStep => 0, P;
    ActivateModelPartition => 0, 0;
}

/// The row of a function.
pub fn row_of(f: Function) -> &'static Row {
    &TABLE[f as usize]
}

/// The states `f` is legal in for an instance of `interface`.
pub fn states(f: Function, interface: Interface) -> Mask {
    let r = row_of(f);
    match interface {
        Interface::ModelExchange => r.me,
        Interface::CoSimulation => r.cs,
    }
}

/// The states in which a variable may be set: Instantiated: initial exact or approx
/// (parameters, inputs, states); Initialization Mode: initial exact (the same);
/// Event Mode: inputs and continuous-time states; Continuous-Time Mode: continuous
/// inputs and states; Step Mode: inputs.
pub const fn settable_in(slot: Slot) -> Mask {
    match slot {
        Slot::Parameter(_) => I | N,
        Slot::Input(_) => I | N | E | C | P,
        Slot::State(_) => I | N | E | C,
        Slot::Output(_) | Slot::Derivative(_) | Slot::Time => 0,
    }
}

/// Whether a variable may be set in `state`; the error completes the sentence
/// "X (vr n) is a ... and ". Only continuous (Real) inputs may be set in
/// Continuous-Time Mode; Integer and Boolean inputs are discrete.
pub fn may_set(slot: Slot, continuous: bool, state: State) -> Result<(), String> {
    let allowed = if continuous {
        settable_in(slot)
    } else {
        settable_in(slot) & !C
    };
    if state as Mask & allowed != 0 {
        Ok(())
    } else {
        Err(format!(
            "cannot be set in state {state}; expected {}.",
            describe(allowed)
        ))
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
    crate::state_names::describe(&ALL_STATES, |s| s as Mask, mask)
}

/// Checks that `f` may be called in `state` by an instance of `interface`.
pub fn guard(f: Function, interface: Interface, state: State) -> Result<(), String> {
    let allowed = states(f, interface);
    let name = row_of(f).name;
    if allowed == 0 {
        return Err(format!(
            "{name} is never allowed in this FMU's {interface:?} instances."
        ));
    }
    if state as Mask & allowed != 0 {
        Ok(())
    } else {
        Err(format!(
            "{name} is not allowed in state {state}; expected {}.",
            describe(allowed)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Function as F;
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    use State::{
        ConfigurationMode as Conf, ContinuousTimeMode as Cont, EventMode as Ev, InitializationMode as Init,
        Instantiated as Inst, IntermediateUpdateMode as Inter, ReconfigurationMode as Reconf, StartAndEnd as Start,
        StepMode as Step, Terminated as Term,
    };

    fn allowed(f: Function, i: Interface) -> Vec<State> {
        ALL_STATES.iter().copied().filter(|s| guard(f, i, *s).is_ok()).collect()
    }

    #[test]
    fn the_table_is_in_function_order_with_the_headers_names() {
        for (k, r) in TABLE.iter().enumerate() {
            assert_eq!(r.function as usize, k, "{}", r.name);
            assert_eq!(
                (r.me | r.cs) & State::Fatal as Mask,
                0,
                "{}: nothing after a panic",
                r.name
            );
            assert_eq!(r.me & (P | U), 0, "{}: Model Exchange never steps", r.name);
            assert_eq!(r.cs & (E | C), 0, "{}: this Co-Simulation has no event mode", r.name);
        }
        let mut names: Vec<&str> = TABLE.iter().map(|r| r.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 75);
    }

    // The "allowed function calls" of each state, function by function.
    #[test]
    fn common_rows_match_the_standard() {
        let settable_me = vec![Inst, Conf, Init, Ev, Cont, Reconf, Term];
        let settable_cs = vec![Inst, Conf, Init, Step, Inter, Reconf, Term];
        for f in [
            F::SetDebugLogging,
            F::FreeInstance,
            F::Reset,
            F::GetFMUState,
            F::SetFMUState,
            F::FreeFMUState,
            F::SerializedFMUStateSize,
            F::SerializeFMUState,
            F::DeserializeFMUState,
        ] {
            assert_eq!(allowed(f, Me), settable_me, "{f:?}");
            assert_eq!(allowed(f, Cs), settable_cs, "{f:?}");
        }
        assert_eq!(allowed(F::InstantiateModelExchange, Me), [Start]);
        assert_eq!(allowed(F::InstantiateCoSimulation, Cs), [Start]);
        assert!(allowed(F::InstantiateScheduledExecution, Me).is_empty());
        assert_eq!(allowed(F::EnterInitializationMode, Me), [Inst]);
        assert_eq!(allowed(F::ExitInitializationMode, Cs), [Init]);
        assert_eq!(allowed(F::Terminate, Me), [Ev, Cont, Reconf]);
        assert_eq!(allowed(F::Terminate, Cs), [Step, Inter, Reconf]);
        assert_eq!(allowed(F::GetFloat64, Me), [Inst, Init, Ev, Cont, Term]);
        assert_eq!(allowed(F::GetFloat64, Cs), [Inst, Init, Step, Inter, Term]);
        assert_eq!(allowed(F::SetFloat64, Me), [Inst, Conf, Init, Ev, Cont, Reconf]);
        assert_eq!(allowed(F::SetFloat64, Cs), [Inst, Conf, Init, Step, Inter, Reconf]);
        assert_eq!(allowed(F::SetInt32, Me), [Inst, Conf, Init, Ev, Reconf]);
        assert_eq!(allowed(F::SetBoolean, Cs), [Inst, Conf, Init, Step, Reconf]);
        assert_eq!(allowed(F::GetDirectionalDerivative, Me), [Init, Ev, Cont, Term]);
        assert_eq!(allowed(F::GetAdjointDerivative, Cs), [Init, Step, Term]);
        assert_eq!(allowed(F::EnterConfigurationMode, Me), [Inst, Ev]);
        assert_eq!(allowed(F::ExitConfigurationMode, Cs), [Conf, Reconf]);
    }

    #[test]
    fn model_exchange_rows_match_the_standard() {
        assert_eq!(allowed(F::EnterEventMode, Me), [Cont]);
        assert_eq!(allowed(F::EnterContinuousTimeMode, Me), [Ev]);
        assert_eq!(allowed(F::UpdateDiscreteStates, Me), [Ev]);
        assert_eq!(allowed(F::CompletedIntegratorStep, Me), [Cont]);
        assert_eq!(allowed(F::SetTime, Me), [Cont]);
        assert_eq!(allowed(F::SetContinuousStates, Me), [Cont]);
        for f in [
            F::GetContinuousStateDerivatives,
            F::GetEventIndicators,
            F::GetContinuousStates,
        ] {
            assert_eq!(allowed(f, Me), [Init, Ev, Cont, Term], "{f:?}");
            assert!(allowed(f, Cs).is_empty(), "{f:?} is not allowed in Co-Simulation");
        }
        assert_eq!(
            allowed(F::GetNominalsOfContinuousStates, Me),
            [Init, Ev, Cont, Reconf, Term]
        );
        assert_eq!(allowed(F::GetNumberOfContinuousStates, Me), [Inst, Ev]);
        assert!(allowed(F::DoStep, Me).is_empty());
    }

    #[test]
    fn co_simulation_rows_match_the_standard() {
        assert_eq!(allowed(F::DoStep, Cs), [Step]);
        assert_eq!(allowed(F::GetOutputDerivatives, Cs), [Step, Term]);
        for f in [
            F::EnterEventMode,
            F::EnterStepMode,
            F::UpdateDiscreteStates,
            F::GetClock,
            F::SetTime,
        ] {
            assert!(allowed(f, Cs).is_empty(), "{f:?}: no event mode in this Co-Simulation");
        }
        assert!(allowed(F::ActivateModelPartition, Cs).is_empty());
    }

    #[test]
    fn set_rules_by_kind_of_variable() {
        let kinds = |s: Slot| {
            ALL_STATES
                .iter()
                .copied()
                .filter(|st| may_set(s, true, *st).is_ok())
                .collect::<Vec<_>>()
        };
        let discrete = |s: Slot| {
            ALL_STATES
                .iter()
                .copied()
                .filter(|st| may_set(s, false, *st).is_ok())
                .collect::<Vec<_>>()
        };
        assert_eq!(kinds(Slot::Parameter(0)), [Inst, Init]);
        assert_eq!(kinds(Slot::Input(0)), [Inst, Init, Ev, Cont, Step]);
        assert_eq!(
            discrete(Slot::Input(0)),
            [Inst, Init, Ev, Step],
            "continuous inputs only in Continuous-Time Mode"
        );
        assert_eq!(kinds(Slot::State(0)), [Inst, Init, Ev, Cont]);
        assert!(kinds(Slot::Output(0)).is_empty() && kinds(Slot::Time).is_empty());
    }
}
