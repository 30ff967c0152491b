//! Which call is legal in which state: the state machines of FMI 3.0.2 (sections
//! 2.3 common states, 3.2 Model Exchange, 4.2 Co-Simulation), held as data.
//!
//! FMI 3.0 gives no table but, state by state, the "allowed function calls"; each
//! row of [`TABLE`] gathers them for one function, per interface (0 where the
//! function belongs to neither this interface nor this FMU). The per-variable rules
//! of `fmi3Set{VariableType}` are [`settable_in`], checked by [`may_set`].
//!
//! This FMU's Co-Simulation has no event mode (`hasEventMode="false"`, so
//! `eventModeUsed` must be false): the functions that need event mode in
//! Co-Simulation are never legal there. Clocks, structural parameters and Scheduled
//! Execution do not exist here; their functions are legal where the standard says
//! and refuse with a sentence. Kept from the text: an fmi3Error puts the instance in
//! Terminated (section 2.3.1); a panic leaves the instance in a state where nothing
//! is accepted (fmi3Fatal). Not enforced, as Reference-FMUs do not: section 4.2.1's
//! "calling fmi3Get{VariableType} is not allowed after fmi3Set{VariableType} without
//! calling fmi3DoStep in between", a rule on the importer that the loop solvers of
//! OMSimulator and of fmu-manipulation-toolbox's containers break to resolve
//! feed-through; they get the outputs at the current time and state with the values
//! just set.

use crate::standard::Mask;
pub use crate::standard::legality::{guard, may_set};
use crate::variables::Slot;
use crate::{functions, masks, states};

use super::shell::Fmi3;

states! {
    Fmi3;
    /// A state of the FMI 3.0 state machines.
    pub enum State {
        /// No instance.
        StartAndEnd,
        /// After instantiation or fmi3Reset.
        Instantiated,
        /// Structural parameters may be set (never entered: there are none).
        ConfigurationMode,
        /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
        InitializationMode,
        /// Model Exchange: after initialization and fmi3EnterEventMode.
        EventMode,
        /// Model Exchange: the importer integrates.
        ContinuousTimeMode,
        /// Co-Simulation: ready for fmi3DoStep.
        StepMode,
        /// Scheduled Execution (never entered).
        ClockActivationMode,
        /// Co-Simulation: inside the intermediate-update callback (never entered).
        IntermediateUpdateMode,
        /// Tunable structural parameters may be set (never entered).
        ReconfigurationMode,
        /// After fmi3Terminate or a call that returned fmi3Error.
        Terminated,
        /// After a panic (fmi3Fatal): the instance has left every state of the standard.
        Fatal,
    }
    // An fmi3Error puts the instance in Terminated (section 2.3.1), from where
    // fmi3SetFMUState or fmi3Reset go on.
    roles: Instantiated, EventMode, ContinuousTimeMode, StepMode, Terminated, Fatal;
}

// One letter per state, for rows that read like the standard's text.
masks! { State:
    S = StartAndEnd, I = Instantiated, G = ConfigurationMode, N = InitializationMode, E = EventMode,
    C = ContinuousTimeMode, P = StepMode, U = IntermediateUpdateMode, R = ReconfigurationMode, T = Terminated,
}
/// Super state FMU State Settable, as far as Model Exchange and Co-Simulation reach it.
const SETTABLE_ME: Mask = I | G | N | E | C | R | T;
const SETTABLE_CS: Mask = I | G | N | P | U | R | T;

/// The states a saved FMU state may put an instance back in: those this FMU reaches
/// of the FMU State Settable super state.
pub const RESTORABLE: Mask = I | N | E | C | P | T;

functions! {
    Fmi3, "fmi3";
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Interface;
    use crate::standard::legality::{legal_states, settable_states};
    use Function as F;
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    use State::{
        ConfigurationMode as Conf, ContinuousTimeMode as Cont, EventMode as Ev, InitializationMode as Init,
        Instantiated as Inst, IntermediateUpdateMode as Inter, ReconfigurationMode as Reconf, StartAndEnd as Start,
        StepMode as Step, Terminated as Term,
    };

    fn allowed(f: Function, i: Interface) -> Vec<State> {
        legal_states(f, i)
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
        let kinds = |s: Slot| settable_states::<State>(s, true);
        let discrete = |s: Slot| settable_states::<State>(s, false);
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
