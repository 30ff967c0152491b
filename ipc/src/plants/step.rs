//! One plant's step, as the step service and a batch both take it: the step length
//! checked against the arguments and the work limits, the inputs set, the plant
//! advanced, and on any refusal the plant exactly as it was, inputs included.

use core::fmt;

use attitude::integrator::Method;
use attitude::simulator::{Plant, PlantError};

use super::{Explain, Limits, status_of};
use crate::payload::{MAX_INPUTS, Status};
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
            Unstepped::TooLong { .. } | Unstepped::TooManyFixedSteps { .. } | Unstepped::BatchWorkSpent { .. } => {
                Status::TooMuchWork
            }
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
            Unstepped::BatchWorkSpent { work, limit } => write!(
                f,
                "it was not stepped, as the plants before it took {work} internal steps, which reaches this server's limit of {limit} per batch; step it in another request"
            ),
        }
    }
}

/// Sets `inputs` (none: keep the current ones) and, given a step length `h_s`,
/// advances `plant` by it. On a refusal the plant is exactly as it was. Allocates
/// nothing unless the plant refuses.
pub(super) fn advance(
    limits: &Limits,
    plant: &mut dyn Plant,
    inputs: &[f64],
    h_s: Option<f64>,
) -> Result<(), Unstepped> {
    if let Some(h) = h_s {
        check_step_length(limits, plant, h)?;
    }
    let n = plant.description().inputs.len();
    // A failed step restores the plant's state but not its inputs: put them back.
    let mut previous = [0.0; MAX_INPUTS];
    previous[..n].copy_from_slice(plant.inputs());
    if !inputs.is_empty() {
        plant.set_inputs(inputs).map_err(Unstepped::InputsRefused)?;
    }
    if let Some(h) = h_s
        && let Err(error) = plant.step(h)
    {
        let _ = plant.set_inputs(&previous[..n]);
        return Err(Unstepped::Undone {
            t_s: plant.time(),
            error,
        });
    }
    Ok(())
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
