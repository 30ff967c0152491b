//! A batch step: several plants of one client stepped by one request, each as a
//! single step would step it. The whole request is checked before any plant moves;
//! then a plant that fails is undone alone, and the reply names the first.

use super::step::{Unstepped, advance, internal_steps};
use super::{NO_SUCH_PLANT, PlantTable, Refused, reject};
use attitude::format::Short;

use crate::message::{Count, write_sentence};
use crate::payload::{ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, Status};

/// What the checks found out about a batch: how many values its plants take and give.
struct Sizes {
    inputs: usize,
    outputs: usize,
}

impl PlantTable {
    /// Answers a BatchStep request.
    pub(super) fn batch_step(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
    ) -> Result<(), Refused> {
        let n = request.n_handles as usize;
        if n == 0 || n > MAX_BATCH {
            return reject!(
                response,
                Status::InvalidArgument,
                "a batch holds 1 to {MAX_BATCH} plants but the request names {n}"
            );
        }
        let handles = &request.handles[..n];
        let sizes = self.batch_sizes(owner, handles, response)?;
        let given = request.n_values as usize;
        check_batch_values(request, &sizes, response)?;
        let inputs = (given != 0).then(|| &request.values[..given]);
        self.step_each(handles, inputs, request.h_s, response);
        Ok(())
    }

    /// Checks that `handles` name distinct plants of `owner`; returns their counts.
    fn batch_sizes(&self, owner: u128, handles: &[u64], response: &mut ControlResponse) -> Result<Sizes, Refused> {
        let mut sizes = Sizes { inputs: 0, outputs: 0 };
        for (k, handle) in handles.iter().enumerate() {
            if handles[..k].contains(handle) {
                return reject!(
                    response,
                    Status::InvalidArgument,
                    "plant {k} of the batch repeats handle {handle:#x}"
                );
            }
            let Some(entry) = self.plants.get(handle).filter(|e| e.owner == owner) else {
                return reject!(
                    response,
                    Status::UnknownPlant,
                    "plant {k} of the batch has handle {handle:#x}, which names no plant: {NO_SUCH_PLANT}"
                );
            };
            let d = entry.plant.description();
            sizes.inputs += d.inputs.len();
            sizes.outputs += d.states.len() + d.outputs.len();
        }
        Ok(sizes)
    }

    /// Steps every plant of a checked batch in turn, its inputs taken in turn from
    /// `inputs` (none: each keeps its own), until the batch's work limit is reached.
    fn step_each(&mut self, handles: &[u64], inputs: Option<&[f64]>, h_s: f64, response: &mut ControlResponse) {
        let limits = self.limits;
        let (mut at_in, mut at_out) = (0usize, 0usize);
        let mut first_failure = true;
        // Internal integrator steps the batch's plants have taken so far.
        let mut work: u64 = 0;
        for (k, handle) in handles.iter().enumerate() {
            let plant = self.plants.get_mut(handle).expect("checked").plant.as_mut();
            let d = plant.description();
            let (ni, no) = (d.inputs.len(), d.states.len() + d.outputs.len());
            let own_inputs = inputs.map_or(&[][..], |u| &u[at_in..at_in + ni]);
            let outcome = if work >= limits.max_batch_steps {
                Err(Unstepped::BatchWorkSpent {
                    work,
                    limit: limits.max_batch_steps,
                })
            } else {
                let before = internal_steps(plant);
                let outcome = advance(&limits, plant, own_inputs, Some(h_s));
                work += internal_steps(plant).saturating_sub(before);
                outcome
            };
            // Stepped or not, the reply holds where the plant is now.
            plant.all_outputs(&mut response.values[at_out..at_out + no]);
            response.times_s[k] = plant.time();
            response.statuses[k] = match &outcome {
                Ok(()) => Status::Ok as u32,
                Err(why) => why.status() as u32,
            };
            if let Err(why) = outcome
                && first_failure
            {
                first_failure = false;
                response.status = why.status() as u32;
                write_sentence(&mut response.message, format_args!("plant {k} of the batch: {why}"));
            }
            at_in += if inputs.is_some() { ni } else { 0 };
            at_out += no;
        }
        response.n_handles = handles.len() as u32;
        response.n_values = at_out as u32;
    }
}

/// Checks the batch's values: no inputs or exactly as many as its plants take, all
/// finite, and outputs that fit one reply.
fn check_batch_values(request: &ControlRequest, sizes: &Sizes, response: &mut ControlResponse) -> Result<(), Refused> {
    let given = request.n_values as usize;
    if given != 0 && given != sizes.inputs {
        return reject!(
            response,
            Status::InvalidArgument,
            "the batch's plants take {} together but the request carries {given}",
            Count(sizes.inputs, "input")
        );
    }
    if sizes.outputs > MAX_BULK_VALUES {
        return reject!(
            response,
            Status::InvalidArgument,
            "the batch's plants have {} together but one reply carries at most {MAX_BULK_VALUES}",
            Count(sizes.outputs, "output")
        );
    }
    if let Some(i) = request.values[..given].iter().position(|v| !v.is_finite()) {
        return reject!(
            response,
            Status::InvalidArgument,
            "input value {i} of the batch is {}, which is not finite",
            Short(request.values[i])
        );
    }
    Ok(())
}
