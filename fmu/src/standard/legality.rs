//! Which call is legal in which state, for any standard: each state is one bit, each
//! function has one [`Row`] with the states it is legal in per interface, and one
//! [`guard`] checks a call against its row. A standard writes its states with
//! [`states!`](crate::states) and its rows with [`functions!`](crate::functions), the
//! one idiom for both tables.

use std::fmt;

use super::Standard;
use crate::interface::Interface;
use crate::variables::Slot;

/// A set of states, one bit each.
pub type Mask = u32;

/// A state of a standard's state machine, and the states the generic layer moves an
/// instance to (each standard names them in its [`states!`](crate::states)).
pub trait MachineState: Copy + Eq + fmt::Debug + fmt::Display + 'static {
    /// The standard it belongs to.
    type Standard: Standard<State = Self>;
    /// Every state, in bit order.
    const ALL: &'static [Self];
    /// Right after instantiation and reset.
    const INSTANTIATED: Self;
    /// Model Exchange, after initialization.
    const EVENT_MODE: Self;
    /// Model Exchange, while the importer integrates.
    const CONTINUOUS_TIME_MODE: Self;
    /// Co-Simulation, between steps.
    const STEP: Self;
    /// Where a call that returns Error leaves the instance.
    const ERROR: Self;
    /// Where a panic leaves the instance: no call is legal there.
    const FATAL: Self;
    /// Its bit.
    fn bit(self) -> Mask;
    /// The state whose bit this is, if `bits` is exactly one state.
    fn from_bits(bits: u32) -> Option<Self> {
        Self::ALL.iter().copied().find(|s| s.bit() == bits)
    }
}

/// A function of a standard, with its row of the legality table.
pub trait Function: Copy + Eq + fmt::Debug + 'static {
    /// The standard it belongs to.
    type Standard: Standard;
    /// Its row.
    fn row(self) -> &'static Row<Self>;
}

/// The state type of a function's standard.
pub type StateOf<F> = <<F as Function>::Standard as Standard>::State;

/// One row of a legality table: the states a function is legal in, per interface.
#[derive(Debug, Clone, Copy)]
pub struct Row<F> {
    /// The function.
    pub function: F,
    /// Its C name.
    pub name: &'static str,
    /// States in Model Exchange (0: never legal there).
    pub me: Mask,
    /// States in Co-Simulation (0: never legal there).
    pub cs: Mask,
}

impl<F> Row<F> {
    /// The states the function is legal in for an instance of `interface`.
    pub fn states(&self, interface: Interface) -> Mask {
        match interface {
            Interface::ModelExchange => self.me,
            Interface::CoSimulation => self.cs,
        }
    }
}

/// The states of `mask`, as "A, B or C" (or "no state").
pub fn describe<S: MachineState>(mask: Mask) -> String {
    let names: Vec<String> = S::ALL
        .iter()
        .filter(|s| mask & s.bit() != 0)
        .map(|s| s.to_string())
        .collect();
    match names.len() {
        0 => "no state".to_string(),
        1 => names[0].clone(),
        n => format!("{} or {}", names[..n - 1].join(", "), names[n - 1]),
    }
}

/// Checks that `f` may be called in `state` by an instance of `interface`; the
/// error is the phrase to log.
pub fn guard<F: Function>(f: F, interface: Interface, state: StateOf<F>) -> Result<(), String> {
    let row = f.row();
    let allowed = row.states(interface);
    if allowed == 0 {
        return Err(F::Standard::never_allowed(row.name, interface));
    }
    if state.bit() & allowed != 0 {
        return Ok(());
    }
    Err(format!(
        "{} is not allowed in state {state}; expected {}",
        row.name,
        describe::<StateOf<F>>(allowed)
    ))
}

/// Whether a variable may be set in `state`, by the standard's rules for its kind
/// ([`Standard::settable_in`]); only continuous (Real) variables may be set in
/// Continuous-Time Mode, Integer and Boolean ones are discrete. The error completes
/// the phrase "X (vr n) is a ... and ".
pub fn may_set<S: MachineState>(slot: Slot, continuous: bool, state: S) -> Result<(), String> {
    let settable = S::Standard::settable_in(slot);
    let allowed = if continuous {
        settable
    } else {
        settable & !S::CONTINUOUS_TIME_MODE.bit()
    };
    if state.bit() & allowed != 0 {
        Ok(())
    } else {
        Err(format!(
            "cannot be set in state {state}; expected {}",
            describe::<S>(allowed)
        ))
    }
}

/// The states `f` is legal in for an instance of `interface`, in bit order: a row
/// of the table spelled out, for the tables' tests.
#[cfg(test)]
pub fn legal_states<F: Function>(f: F, interface: Interface) -> Vec<StateOf<F>> {
    let all = <StateOf<F> as MachineState>::ALL;
    all.iter()
        .copied()
        .filter(|s| guard(f, interface, *s).is_ok())
        .collect()
}

/// The states in which a variable of kind `slot` may be set, in bit order, for the
/// tables' tests.
#[cfg(test)]
pub fn settable_states<S: MachineState>(slot: Slot, continuous: bool) -> Vec<S> {
    S::ALL
        .iter()
        .copied()
        .filter(|s| may_set(slot, continuous, *s).is_ok())
        .collect()
}

/// Declares a standard's states: an enum with one bit per state, in the order
/// written, that names itself as written; `ALL_STATES`, every state in bit order; and
/// [`MachineState`] for it, with the states each role of the generic layer is (the
/// `roles` line, in the order of [`MachineState`]'s constants).
#[macro_export]
macro_rules! states {
    (
        $standard:ty;
        $(#[$meta:meta])*
        pub enum $name:ident { $($(#[$variant_meta:meta])* $variant:ident,)* }
        roles: $instantiated:ident, $event:ident, $continuous:ident, $step:ident, $error:ident, $fatal:ident;
    ) => {
        /// Each state's position, so its bit is `1 << position`.
        #[allow(clippy::enum_variant_names)] // the standard's own names
        enum Position {
            $($variant),*
        }

        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[repr(u32)]
        pub enum $name {
            $($(#[$variant_meta])* $variant = 1 << Position::$variant as u32,)*
        }

        /// Every state, in bit order.
        pub const ALL_STATES: [$name; <[&str]>::len(&[$(stringify!($variant)),*])] = [$($name::$variant),*];

        impl $crate::standard::MachineState for $name {
            type Standard = $standard;
            const ALL: &'static [Self] = &ALL_STATES;
            const INSTANTIATED: Self = Self::$instantiated;
            const EVENT_MODE: Self = Self::$event;
            const CONTINUOUS_TIME_MODE: Self = Self::$continuous;
            const STEP: Self = Self::$step;
            const ERROR: Self = Self::$error;
            const FATAL: Self = Self::$fatal;
            fn bit(self) -> $crate::standard::Mask {
                self as $crate::standard::Mask
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                std::fmt::Debug::fmt(self, f)
            }
        }
    };
}

/// Names one-letter masks of single states, for table rows that read like the
/// standard's: `masks! { State: S = StartAndEnd, I = Instantiated }`.
#[macro_export]
macro_rules! masks {
    ($state:ident: $($mask:ident = $variant:ident),* $(,)?) => {
        $(const $mask: $crate::standard::Mask = $state::$variant as $crate::standard::Mask;)*
    };
}

/// Declares a standard's functions and its legality table: one line per function,
/// `Name => states in Model Exchange, states in Co-Simulation;`, which becomes a
/// variant of `Function` (C name: the prefix and `Name`) and its row of `TABLE`, in
/// the order written.
#[macro_export]
macro_rules! functions {
    ($standard:ty, $prefix:literal; $($function:ident => $me:expr, $cs:expr;)*) => {
        /// The functions of the standard, in the order of [`TABLE`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(clippy::enum_variant_names)] // the standard's own names
        pub enum Function {
            $(#[doc = concat!("`", $prefix, stringify!($function), "`.")] $function),*
        }

        /// One row per function: the states it is legal in, per interface.
        pub const TABLE: [$crate::standard::Row<Function>; <[&str]>::len(&[$(stringify!($function)),*])] = [$(
            $crate::standard::Row {
                function: Function::$function,
                name: concat!($prefix, stringify!($function)),
                me: $me,
                cs: $cs,
            }
        ),*];

        impl $crate::standard::Function for Function {
            type Standard = $standard;
            fn row(self) -> &'static $crate::standard::Row<Self> {
                &TABLE[self as usize]
            }
        }
    };
}
