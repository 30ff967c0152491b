//! One plant's step, as the step service and a batch both take it: the step length
//! checked against the arguments and the work limits, the inputs set, the plant
//! advanced, and on any refusal the plant exactly as it was, inputs included.

use core::fmt;

use attitude::integrator::Method;
use attitude::simulator::{Advance, Plant, PlantError};

use super::work::{CLOCK_CHECK_STEPS, Mark, SliceClock};
use super::{Explain, Limits, status_of};
use crate::payload::Status;
use attitude::format::Short;

/// Why a plant was not stepped; it is as it was. Displayed as a phrase (lowercase, no
/// period) that the server's edge makes a sentence.
#[derive(Debug)]
pub(super) enum Unstepped {
    /// The step length is zero, negative or not finite.
    NotPositive {
        /// The step length asked for [s].
        h_s: f64,
    },
    /// The step is longer than the server's limit per request.
    TooLong {
        /// The step length asked for [s].
        h_s: f64,
        /// The server's limit [s].
        limit_s: f64,
    },
    /// A fixed-step plant would take more internal steps than the server's limit.
    TooManyFixedSteps {
        /// The step length asked for [s].
        h_s: f64,
        /// The server's limit of internal steps per request.
        limit: f64,
        /// The plant's internal step [s].
        max_step_s: f64,
    },
    /// The plant refused the inputs.
    InputsRefused(PlantError),
    /// The integration failed and was undone.
    Undone {
        /// The plant time the step started from, and is at again [s].
        t_s: f64,
        /// Why it failed.
        error: PlantError,
    },
    /// The step starts from a time the plant is not at.
    WrongStart {
        /// The time the request starts from [s].
        asked_s: f64,
        /// The plant's time [s].
        at_s: f64,
    },
    /// The step needed more internal steps than one request may take, and was undone.
    OverBudget {
        /// Internal steps it had taken.
        work: u64,
        /// The server's budget per request.
        limit: u64,
    },
    /// The batch's deadline passed before this plant was stepped.
    Expired,
    /// The plants before this one in its batch used up the batch's work.
    BatchWorkSpent {
        /// Internal steps the batch's earlier plants took.
        work: u64,
        /// The server's limit per batch.
        limit: u64,
    },
}

impl Unstepped {
    /// The wire status of this refusal.
    pub(super) fn status(&self) -> Status {
        match self {
            Unstepped::NotPositive { .. } => Status::InvalidArgument,
            Unstepped::TooLong { .. }
            | Unstepped::TooManyFixedSteps { .. }
            | Unstepped::OverBudget { .. }
            | Unstepped::BatchWorkSpent { .. } => Status::TooMuchWork,
            Unstepped::WrongStart { .. } => Status::WrongStartTime,
            Unstepped::Expired => Status::Expired,
            Unstepped::InputsRefused(e) | Unstepped::Undone { error: e, .. } => status_of(e),
        }
    }
}

impl fmt::Display for Unstepped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unstepped::NotPositive { h_s } => write!(
                f,
                "the step length must be a positive finite number of seconds but is {}",
                Short(*h_s)
            ),
            Unstepped::TooLong { h_s, limit_s } => write!(
                f,
                "the step of {} s is longer than this server's limit of {} s per request; split it into shorter steps",
                Short(*h_s),
                Short(*limit_s)
            ),
            Unstepped::TooManyFixedSteps { h_s, limit, max_step_s } => write!(
                f,
                "the step of {} s takes more than {} internal steps of {} s, this server's limit per request",
                Short(*h_s),
                Short(*limit),
                Short(*max_step_s)
            ),
            Unstepped::InputsRefused(e) => write!(f, "the inputs were refused: {}", Explain(e)),
            Unstepped::Undone { t_s, error } => {
                write!(f, "the step from t = {} s was undone: {}", Short(*t_s), Explain(error))
            }
            // Full precision: two times a short form would print alike may differ.
            Unstepped::WrongStart { asked_s, at_s } => write!(
                f,
                "the step starts from t = {asked_s} s but the plant is at t = {at_s} s (a request from that time was carried out already); the reply holds the plant's outputs there"
            ),
            Unstepped::OverBudget { work, limit } => write!(
                f,
                "the step took {work} internal steps without reaching its end, which is this server's budget of {limit} per request, so it was undone; split it into shorter steps"
            ),
            Unstepped::Expired => write!(
                f,
                "the batch's deadline passed before this plant was stepped, so it was not"
            ),
            Unstepped::BatchWorkSpent { work, limit } => write!(
                f,
                "it was not stepped, as the plants before it took {work} internal steps, which reaches this server's limit of {limit} per batch; step it in another request"
            ),
        }
    }
}

/// Sets `inputs` (none: keep the current ones) without stepping. On a refusal the
/// plant is exactly as it was. Allocates nothing unless the plant refuses.
pub(super) fn set_inputs(plant: &mut dyn Plant, inputs: &[f64]) -> Result<(), Unstepped> {
    if !inputs.is_empty() {
        plant.set_inputs(inputs).map_err(Unstepped::InputsRefused)?;
    }
    Ok(())
}

/// Where one plant's step stands after a slice of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Sliced {
    /// The step reached its end.
    Done,
    /// The step waits for its next slice.
    Paused,
}

/// Starts a step of `plant` by `h_s` from `t_start_s` (the time the request says the
/// plant is at) with `inputs` (none: keep the current ones): checks it, sets the
/// inputs, keeping the ones before in `mark`, and takes a first slice of at most
/// `budget` internal steps (and the time `clock` leaves), counted into `work`. On a
/// refusal the plant is exactly as it was; once paused it is marked as advancing.
pub(super) fn start(
    limits: &Limits,
    plant: &mut dyn Plant,
    step: StepArgs<'_>,
    mark: &mut Mark,
    work: &mut u64,
    (budget, clock): (u64, &mut SliceClock),
) -> Result<Sliced, Unstepped> {
    if step.t_start_s != plant.time() {
        return Err(Unstepped::WrongStart {
            asked_s: step.t_start_s,
            at_s: plant.time(),
        });
    }
    check_step_length(limits, plant, step.h_s)?;
    let n = plant.description().inputs.len();
    mark.undo_inputs[..n].copy_from_slice(plant.inputs());
    set_inputs(plant, step.inputs)?;
    mark.advancing = true;
    let t_end = plant.time() + step.h_s;
    let sliced = carry_on(limits, plant, t_end, mark, work, (budget, clock));
    if !matches!(sliced, Ok(Sliced::Paused)) {
        mark.advancing = false;
    }
    sliced
}

/// What a step request asks of one plant.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepArgs<'a> {
    /// The inputs to hold (empty: keep the current ones).
    pub(super) inputs: &'a [f64],
    /// The step length \[s\].
    pub(super) h_s: f64,
    /// The time the request says the plant is at \[s\].
    pub(super) t_start_s: f64,
}

/// One more slice of a step of `plant` to `t_end` that [`start`] began (or the first),
/// of at most `budget` internal steps, counted into `work`, and at most the time
/// `clock` leaves (looked at every [`CLOCK_CHECK_STEPS`]). A step that fails or
/// outgrows the budget per request is undone: the plant as before [`start`], its
/// inputs from `mark`.
pub(super) fn carry_on(
    limits: &Limits,
    plant: &mut dyn Plant,
    t_end: f64,
    mark: &Mark,
    work: &mut u64,
    (budget, clock): (u64, &mut SliceClock),
) -> Result<Sliced, Unstepped> {
    let mut left = budget;
    let advanced = loop {
        let before = internal_steps(plant);
        let advanced = plant.advance_within(t_end, left.min(CLOCK_CHECK_STEPS));
        let took = internal_steps(plant).saturating_sub(before);
        *work += took;
        left = left.saturating_sub(took.max(1));
        if !matches!(advanced, Ok(Advance::Paused { .. })) || left == 0 || clock.spent() {
            break advanced;
        }
    };
    let undo = |plant: &mut dyn Plant| {
        let n = plant.description().inputs.len();
        let _ = plant.set_inputs(&mark.undo_inputs[..n]);
    };
    match advanced {
        Ok(Advance::Reached) => Ok(Sliced::Done),
        Ok(Advance::Paused { .. }) if *work >= limits.max_request_steps => {
            plant.cancel_advance();
            undo(plant);
            Err(Unstepped::OverBudget {
                work: *work,
                limit: limits.max_request_steps,
            })
        }
        Ok(Advance::Paused { .. }) => Ok(Sliced::Paused),
        Err(error) => {
            undo(plant);
            Err(Unstepped::Undone {
                t_s: plant.time(),
                error,
            })
        }
    }
}

/// The one check of a step length: positive and finite, and within the work limits.
fn check_step_length(limits: &Limits, plant: &dyn Plant, h_s: f64) -> Result<(), Unstepped> {
    if !(h_s.is_finite() && h_s > 0.0) {
        return Err(Unstepped::NotPositive { h_s });
    }
    if h_s > limits.max_step_s {
        return Err(Unstepped::TooLong {
            h_s,
            limit_s: limits.max_step_s,
        });
    }
    if let Method::Rk4 { max_step } = plant.method()
        && h_s / max_step > limits.max_rk4_steps
    {
        return Err(Unstepped::TooManyFixedSteps {
            h_s,
            limit: limits.max_rk4_steps,
            max_step_s: max_step,
        });
    }
    Ok(())
}

/// The internal integrator steps (accepted and rejected) `plant` has taken.
pub(super) fn internal_steps(plant: &dyn Plant) -> u64 {
    let s = plant.stats();
    s.accepted + s.rejected
}
