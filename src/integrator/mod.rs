//! Integrators that advance a state exactly to a given time with inputs held.
//!
//! Both are written against a right-hand side `f(t, x, dx)` and caller-owned
//! workspaces, so an advance allocates nothing. They are ours rather than a crate's
//! because the step size must survive from one communication step to the next, the
//! hot path must not allocate, and a snapshot must be plain data
//! (crates such as `ode_solvers` and `differential-equations` allocate on every call
//! and restart their step size; measured on this project's benchmark problem).

mod dopri5;
mod rk4;

pub use dopri5::{Dopri5, Dopri5Cursor, Dopri5Memory, Dopri5Workspace, MemoryError, dopri5_step};
pub use rk4::{Rk4, Rk4Cursor, rk4_step};

use crate::format::Short;

/// The right-hand side an integrator evaluates at each stage: writes dx/dt [state
/// units per s] at time `t` \[s\] and state `x`.
///
/// Any `FnMut(t, x, dx)` closure is one. The simulator passes its own type instead,
/// whose `eval` is `#[inline(always)]`: a closure's body is inlined into the seven
/// stages only when the compiler's size heuristic allows, and when it is not, each
/// stage stores the state and the model loads it straight back through a call,
/// which costed a RigidSpacecraft step about a quarter of its time.
pub trait RightHandSide {
    /// dx/dt at (t, x).
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
}

impl<F: FnMut(f64, &[f64], &mut [f64])> RightHandSide for F {
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self(t, x, dx)
    }
}

/// Which integrator a simulator uses, with its settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Method {
    /// Adaptive Dormand-Prince 5(4) with relative tolerance `rtol`; the absolute
    /// tolerance of state i is `rtol * nominal_i`.
    Dopri5 {
        /// Relative tolerance (> 0).
        rtol: f64,
    },
    /// Classical fixed-step Runge-Kutta 4 with at most `max_step` seconds per step;
    /// each communication step is split into equal steps no longer than that.
    Rk4 {
        /// Longest internal step \[s\] (> 0).
        max_step: f64,
    },
}

/// Why an advance failed. The caller's state is unchanged when this is returned.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The right-hand side returned a value that is not finite.
    #[error("the derivative is not finite at t = {} s", Short(*time))]
    NonFiniteDerivative {
        /// Time of the evaluation \[s\].
        time: f64,
    },
    /// The solution leaves the range of f64: its scaled derivative is infinite, or
    /// every attempt at the next step, down to the time resolution, gave non-finite
    /// stage values.
    #[error("the solution overflows the range of double precision at t = {} s", Short(*time))]
    Overflow {
        /// Time at which it happened \[s\].
        time: f64,
    },
    /// The step size fell below the time resolution while the error estimate stayed
    /// finite but too large: the solution changes faster than the tolerance allows
    /// steps at that resolution to follow.
    #[error("the step size fell to {} s at t = {} s, below the time resolution there, before the error met the tolerance", Short(*step), Short(*time))]
    StepSizeUnderflow {
        /// Time at which it happened \[s\].
        time: f64,
        /// The step size \[s\].
        step: f64,
    },
    /// The derivative of a named state is not finite at a point given from outside.
    #[error("the derivative of {name} is not finite at t = {} s", Short(*time))]
    NonFiniteRate {
        /// The state.
        name: &'static str,
        /// Time \[s\].
        time: f64,
    },
    /// A calculated output is not finite (so the step that led there is refused).
    #[error("the output {name} is not finite at t = {} s", Short(*time))]
    NonFiniteOutput {
        /// The output.
        name: &'static str,
        /// Time \[s\].
        time: f64,
    },
    /// A sensitivity of the derivative of a state (a row of a linearisation's A or B,
    /// or of a directional derivative) is not finite.
    #[error("the sensitivity of the derivative of {name} is not finite at t = {} s", Short(*time))]
    NonFiniteSensitivity {
        /// The state.
        name: &'static str,
        /// Time \[s\].
        time: f64,
    },
    /// More internal steps were needed than allowed in one advance.
    #[error("more than {max_steps} internal steps were needed before t = {} s", Short(*time))]
    TooManySteps {
        /// Time reached \[s\].
        time: f64,
        /// The limit.
        max_steps: u64,
    },
}

/// Counters of work done, for tests and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted internal steps.
    pub accepted: u64,
    /// Rejected internal steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
}

/// Smallest relative tolerance DP5(4) accepts: 10 ulps of 1, the limit of Hairer's
/// DOPRI5. The rounding errors of one step's seven stages are a few ulps of the
/// state, so an error estimate below this says nothing and a step-size controller
/// chasing it only shrinks the step until the time resolution runs out.
pub const MIN_RELATIVE_TOLERANCE: f64 = 10.0 * f64::EPSILON;

/// Largest relative tolerance DP5(4) accepts: a relative error of 1 is no accuracy.
pub const MAX_RELATIVE_TOLERANCE: f64 = 1.0;

/// Largest number of internal steps in one advance before it gives up.
pub const MAX_STEPS_PER_ADVANCE: u64 = 1_000_000;

/// A state vector of fixed length: `[f64; N]`. Integrators are generic over it so
/// that their loops have a constant trip count (unrolled, no bounds checks) and
/// their workspaces are plain `Copy` data that never touch the heap.
pub trait StateArray: Copy + Send + Sync + std::fmt::Debug + AsRef<[f64]> + AsMut<[f64]> + 'static {
    /// Number of states.
    const LEN: usize;
    /// The zero state.
    fn zeros() -> Self;
}

impl<const N: usize> StateArray for [f64; N] {
    const LEN: usize = N;
    fn zeros() -> Self {
        [0.0; N]
    }
}

pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}
