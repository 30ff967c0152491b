//! Which call is legal in which state: the two state-machine tables of FMI 2.0.5
//! (section 3.2.3 for Model Exchange, 4.2.4 for Co-Simulation), held as data.
//!
//! Every state is one bit; each row of [`TABLE`] gives a function's states in Model
//! Exchange and in Co-Simulation (0 where the function belongs to the other
//! interface); one [`guard`] checks it. The per-variable footnotes of the `fmi2Set*`
//! rows are [`settable_in`], checked by [`may_set`]. Reading a row here and a row of the standard's table side
//! by side is the review; the tests spell every row out state by state.
//!
//! A rule of the text, not of the table, is kept too: an fmi2Error puts the instance
//! in the error state, fmi2Fatal in the fatal one. Two rules on the importer are not
//! enforced, as Reference-FMUs do not: footnote 2 (which variables may be *read* in
//! initialization mode: every value is defined then, and importers such as libcosim
//! read every variable they observe), and section 4.2.4's "not allowed to call
//! fmi2GetXXX after fmi2SetXXX without an fmi2DoStep in between" (the loop solvers
//! of OMSimulator and of fmu-manipulation-toolbox's containers do it to resolve
//! feed-through, and get the outputs at the current time and state with the values
//! just set).

use crate::standard::Mask;
pub use crate::standard::legality::{guard, may_set};
use crate::variables::Slot;
use crate::{functions, masks, states};

use super::shell::Fmi2;

states! {
    Fmi2;
    /// A state of the FMI 2.0 state machines (Model Exchange and Co-Simulation together).
    pub enum State {
        /// No instance (before fmi2Instantiate, after fmi2FreeInstance).
        StartAndEnd,
        /// After fmi2Instantiate or fmi2Reset.
        Instantiated,
        /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
        InitializationMode,
        /// Model Exchange: after initialization or fmi2EnterEventMode.
        EventMode,
        /// Model Exchange: the importer integrates.
        ContinuousTimeMode,
        /// Co-Simulation: ready for the next fmi2DoStep.
        StepComplete,
        /// Co-Simulation: an asynchronous step runs (never entered: steps are synchronous).
        StepInProgress,
        /// Co-Simulation: fmi2DoStep returned fmi2Discard.
        StepFailed,
        /// Co-Simulation: an asynchronous step was cancelled (never entered).
        StepCanceled,
        /// After fmi2Terminate.
        Terminated,
        /// After a call returned fmi2Error.
        Error,
        /// After a call returned fmi2Fatal (a panic).
        Fatal,
    }
    roles: Instantiated, EventMode, ContinuousTimeMode, StepComplete, Error, Fatal;
}

// One letter per state, for rows that read like the standard's tables.
masks! { State:
    S = StartAndEnd, I = Instantiated, N = InitializationMode, E = EventMode, C = ContinuousTimeMode,
    P = StepComplete, G = StepInProgress, F = StepFailed, K = StepCanceled, T = Terminated, X = Error,
}

/// The states a saved FMU state may put an instance back in: every state where
/// fmi2GetFMUstate may be called (one saved in the error state restores into it).
pub const RESTORABLE: Mask = X | I | N | E | C | P | F | T;

// The two tables of the standard, one row per function (x and numbered cells alike).
functions! {
    Fmi2, "fmi2";
    GetTypesPlatform =>              S|I|N|E|C|T|X, S|I|N|P|G|F|K|T|X;
    GetVersion =>                    S|I|N|E|C|T|X, S|I|N|P|G|F|K|T|X;
    SetDebugLogging =>               I|N|E|C|T|X,   I|N|P|G|F|K|T|X;
    Instantiate =>                   S,             S;
    FreeInstance =>                  I|N|E|C|T|X,   I|N|P|F|K|T|X;
    SetupExperiment =>               I,             I;
    EnterInitializationMode =>       I,             I;
    ExitInitializationMode =>        N,             N;
    Terminate =>                     E|C,           P|F;
    Reset =>                         I|N|E|C|T|X,   I|N|P|F|K|T|X;
    GetReal =>                       N|E|C|T|X,     N|P|F|K|T|X;
    GetInteger =>                    N|E|C|T|X,     N|P|F|K|T|X;
    GetBoolean =>                    N|E|C|T|X,     N|P|F|K|T|X;
    GetString =>                     N|E|C|T|X,     N|P|F|K|T|X;
    SetReal =>                       I|N|E|C,       I|N|P;
    SetInteger =>                    I|N|E,         I|N|P;
    SetBoolean =>                    I|N|E,         I|N|P;
    SetString =>                     I|N|E,         I|N|P;
    GetFMUstate =>                   I|N|E|C|T|X,   I|N|P|F|K|T|X;
    SetFMUstate =>                   I|N|E|C|T|X,   I|N|P|F|K|T|X;
    FreeFMUstate =>                  I|N|E|C|T|X,   I|N|P|F|K|T|X;
    SerializedFMUstateSize =>        I|N|E|C|T|X,   I|N|P|F|K|T|X;
    SerializeFMUstate =>             I|N|E|C|T|X,   I|N|P|F|K|T|X;
    DeSerializeFMUstate =>           I|N|E|C|T|X,   I|N|P|F|K|T|X;
    GetDirectionalDerivative =>      N|E|C|T|X,     N|P|F|K|T|X;
    EnterEventMode =>                E|C,           0;
    NewDiscreteStates =>             E,             0;
    EnterContinuousTimeMode =>       E,             0;
    CompletedIntegratorStep =>       C,             0;
    // Event mode only for a pure discrete-time FMU (footnote 8); these have states.
    SetTime =>                       C,             0;
    SetContinuousStates =>           C,             0;
    GetEventIndicators =>            N|E|C|T|X,     0;
    GetContinuousStates =>           N|E|C|T|X,     0;
    GetDerivatives =>                N|E|C|T|X,     0;
    GetNominalsOfContinuousStates => I|N|E|C|T|X,   0;
    SetRealInputDerivatives =>       0,             I|N|P;
    GetRealOutputDerivatives =>      0,             P|F|K|T|X;
    DoStep =>                        0,             P;
    CancelStep =>                    0,             G;
    GetStatus =>                     0,             P|G|F|T;
    GetRealStatus =>                 0,             P|G|F|T;
    GetIntegerStatus =>              0,             P|G|F|T;
    GetBooleanStatus =>              0,             P|G|F|T;
    GetStringStatus =>               0,             P|G|F|T;
}

/// The footnotes of the fmi2Set* rows, by kind of variable: (1) instantiated: initial
/// exact or approx (parameters, states); (3) initialization: initial exact, or
/// inputs; (4) event mode: inputs (no parameter is tunable); (5) continuous-time
/// mode: continuous inputs and continuous-time states; (6) stepComplete: inputs.
/// Inputs are also accepted in Instantiated, which footnote (1) reserves for initial
/// exact or approx: importers (FMPy, the Reference FMUs' fmusim) set every start
/// value there, inputs included, and FMI 3.0 allows it.
pub const fn settable_in(slot: Slot) -> Mask {
    match slot {
        Slot::Parameter(_) => I | N,
        Slot::State(_) => I | N | C,
        Slot::Input(_) => I | N | E | C | P,
        Slot::Output(_) | Slot::Derivative(_) | Slot::Time => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Interface;
    use crate::log::sentence;
    use crate::standard::legality::{legal_states, settable_states};
    use crate::standard::{Function as _, MachineState as _};
    use Function as Fn;
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    use State::{
        ContinuousTimeMode as Cont, Error as Err, EventMode as Ev, Fatal as Fat, InitializationMode as Init,
        Instantiated as Inst, StartAndEnd as Start, StepCanceled as Canc, StepComplete as Comp, StepFailed as Fail,
        StepInProgress as Prog, Terminated as Term,
    };

    fn allowed(f: Function, i: Interface) -> Vec<State> {
        legal_states(f, i)
    }

    #[test]
    fn the_table_is_in_function_order_and_names_match() {
        for (k, r) in TABLE.iter().enumerate() {
            assert_eq!(r.function as usize, k, "{}", r.name);
            assert_eq!(r.name, format!("fmi2{:?}", r.function));
            // No row allows the fatal state; the ME and CS masks use their own states.
            assert_eq!((r.me | r.cs) & State::Fatal as Mask, 0, "{}", r.name);
            assert_eq!(r.me & (P | G | F | K), 0, "{}", r.name);
            assert_eq!(r.cs & (E | C), 0, "{}", r.name);
        }
    }

    // The columns of the standard's Model Exchange table, written out state by state.
    #[test]
    fn model_exchange_rows_match_the_standard() {
        let all_but_start = vec![Inst, Init, Ev, Cont, Term, Err];
        assert_eq!(
            allowed(Fn::GetTypesPlatform, Me),
            [Start, Inst, Init, Ev, Cont, Term, Err]
        );
        assert_eq!(allowed(Fn::SetDebugLogging, Me), all_but_start);
        assert_eq!(allowed(Fn::Instantiate, Me), [Start]);
        assert_eq!(allowed(Fn::FreeInstance, Me), all_but_start);
        assert_eq!(allowed(Fn::Reset, Me), all_but_start);
        assert_eq!(allowed(Fn::SetupExperiment, Me), [Inst]);
        assert_eq!(allowed(Fn::EnterInitializationMode, Me), [Inst]);
        assert_eq!(allowed(Fn::ExitInitializationMode, Me), [Init]);
        assert_eq!(allowed(Fn::Terminate, Me), [Ev, Cont]);
        for f in [
            Fn::GetReal,
            Fn::GetInteger,
            Fn::GetBoolean,
            Fn::GetString,
            Fn::GetDirectionalDerivative,
        ] {
            assert_eq!(allowed(f, Me), [Init, Ev, Cont, Term, Err], "{f:?}");
        }
        assert_eq!(allowed(Fn::SetReal, Me), [Inst, Init, Ev, Cont]);
        for f in [Fn::SetInteger, Fn::SetBoolean, Fn::SetString] {
            assert_eq!(allowed(f, Me), [Inst, Init, Ev], "{f:?}");
        }
        for f in [
            Fn::GetFMUstate,
            Fn::SetFMUstate,
            Fn::FreeFMUstate,
            Fn::SerializedFMUstateSize,
            Fn::SerializeFMUstate,
            Fn::DeSerializeFMUstate,
        ] {
            assert_eq!(allowed(f, Me), all_but_start, "{f:?}");
        }
        assert_eq!(allowed(Fn::EnterEventMode, Me), [Ev, Cont]);
        assert_eq!(allowed(Fn::NewDiscreteStates, Me), [Ev]);
        assert_eq!(allowed(Fn::EnterContinuousTimeMode, Me), [Ev]);
        assert_eq!(allowed(Fn::CompletedIntegratorStep, Me), [Cont]);
        assert_eq!(allowed(Fn::SetTime, Me), [Cont]);
        assert_eq!(allowed(Fn::SetContinuousStates, Me), [Cont]);
        for f in [Fn::GetEventIndicators, Fn::GetContinuousStates, Fn::GetDerivatives] {
            assert_eq!(allowed(f, Me), [Init, Ev, Cont, Term, Err], "{f:?}");
        }
        assert_eq!(allowed(Fn::GetNominalsOfContinuousStates, Me), all_but_start);
        for f in [
            Fn::DoStep,
            Fn::CancelStep,
            Fn::GetStatus,
            Fn::SetRealInputDerivatives,
            Fn::GetRealOutputDerivatives,
        ] {
            assert!(allowed(f, Me).is_empty(), "{f:?} is Co-Simulation only");
        }
    }

    // The columns of the standard's Co-Simulation table, written out state by state.
    #[test]
    fn co_simulation_rows_match_the_standard() {
        let alive = vec![Inst, Init, Comp, Fail, Canc, Term, Err];
        assert_eq!(
            allowed(Fn::GetVersion, Cs),
            [Start, Inst, Init, Comp, Prog, Fail, Canc, Term, Err]
        );
        assert_eq!(
            allowed(Fn::SetDebugLogging, Cs),
            [Inst, Init, Comp, Prog, Fail, Canc, Term, Err]
        );
        assert_eq!(allowed(Fn::Instantiate, Cs), [Start]);
        assert_eq!(allowed(Fn::FreeInstance, Cs), alive);
        assert_eq!(allowed(Fn::Reset, Cs), alive);
        assert_eq!(allowed(Fn::SetupExperiment, Cs), [Inst]);
        assert_eq!(allowed(Fn::ExitInitializationMode, Cs), [Init]);
        assert_eq!(allowed(Fn::Terminate, Cs), [Comp, Fail]);
        for f in [
            Fn::GetReal,
            Fn::GetInteger,
            Fn::GetBoolean,
            Fn::GetString,
            Fn::GetDirectionalDerivative,
        ] {
            assert_eq!(allowed(f, Cs), [Init, Comp, Fail, Canc, Term, Err], "{f:?}");
        }
        for f in [
            Fn::SetReal,
            Fn::SetInteger,
            Fn::SetBoolean,
            Fn::SetString,
            Fn::SetRealInputDerivatives,
        ] {
            assert_eq!(allowed(f, Cs), [Inst, Init, Comp], "{f:?}");
        }
        for f in [
            Fn::GetFMUstate,
            Fn::SetFMUstate,
            Fn::FreeFMUstate,
            Fn::SerializedFMUstateSize,
            Fn::SerializeFMUstate,
            Fn::DeSerializeFMUstate,
        ] {
            assert_eq!(allowed(f, Cs), alive, "{f:?}");
        }
        assert_eq!(allowed(Fn::GetRealOutputDerivatives, Cs), [Comp, Fail, Canc, Term, Err]);
        assert_eq!(allowed(Fn::DoStep, Cs), [Comp]);
        assert_eq!(allowed(Fn::CancelStep, Cs), [Prog]);
        for f in [
            Fn::GetStatus,
            Fn::GetRealStatus,
            Fn::GetIntegerStatus,
            Fn::GetBooleanStatus,
            Fn::GetStringStatus,
        ] {
            assert_eq!(allowed(f, Cs), [Comp, Prog, Fail, Term], "{f:?}");
        }
        for f in [
            Fn::EnterEventMode,
            Fn::NewDiscreteStates,
            Fn::SetTime,
            Fn::GetDerivatives,
            Fn::GetNominalsOfContinuousStates,
        ] {
            assert!(allowed(f, Cs).is_empty(), "{f:?} is Model Exchange only");
        }
        assert!(allowed(Fn::Terminate, Cs).iter().all(|s| *s != Fat));
    }

    #[test]
    fn set_footnotes_by_kind_of_variable() {
        let kinds = |s: Slot| settable_states::<State>(s, true);
        let discrete = |s: Slot| settable_states::<State>(s, false);
        assert_eq!(kinds(Slot::Parameter(0)), [Inst, Init]);
        assert_eq!(kinds(Slot::State(0)), [Inst, Init, Cont]);
        assert_eq!(kinds(Slot::Input(0)), [Inst, Init, Ev, Cont, Comp]);
        assert_eq!(
            discrete(Slot::Input(0)),
            [Inst, Init, Ev, Comp],
            "footnote 5: continuous inputs only"
        );
        assert!(kinds(Slot::Output(0)).is_empty() && kinds(Slot::Derivative(0)).is_empty());
        // Every per-variable rule lies inside the SetReal row of its interface.
        for s in [Slot::Parameter(0), Slot::State(0), Slot::Input(0)] {
            assert_eq!(settable_in(s) & !(Fn::SetReal.row().me | Fn::SetReal.row().cs), 0);
        }
    }

    #[test]
    fn a_refusal_is_one_sentence_with_expected_and_actual() {
        let e = sentence(&guard(Fn::DoStep, Cs, Inst).unwrap_err());
        assert_eq!(
            e,
            "fmi2DoStep is not allowed in state Instantiated; expected StepComplete."
        );
        let e = sentence(&guard(Fn::DoStep, Me, Ev).unwrap_err());
        assert_eq!(
            e,
            "fmi2DoStep is a Co-Simulation function and this instance is ModelExchange."
        );
        assert_eq!(State::from_bits(State::Terminated as u32), Some(State::Terminated));
        assert_eq!(State::from_bits(3), None);
    }
}
