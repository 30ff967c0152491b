//! The requests about a plant's saved states: destroy, reset to the created state,
//! save a snapshot and restore one, each checked in full before it changes anything.

use attitude::format::Short;
use attitude::integrator::Method;
use attitude::simulator::PlantSnapshot;

use super::{Explain, Limits, PlantTable, Refused, reject, write_counts, write_layout};
use crate::payload::{ControlRequest, ControlResponse, MAX_BULK_VALUES, Status};
use crate::snapshot;

impl PlantTable {
    pub(super) fn destroy(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<(), Refused> {
        self.available(owner, request.handle, " to destroy", now_ns, response)?;
        self.plants.remove(&request.handle);
        Ok(())
    }

    pub(super) fn reset(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<(), Refused> {
        let entry = self.available(owner, request.handle, " to reset", now_ns, response)?;
        if let Err(e) = entry.plant.restore(&entry.created) {
            return reject!(
                response,
                Status::Internal,
                "the plant could not be reset: {}",
                Explain(&e)
            );
        }
        write_layout(entry.plant.as_mut(), response);
        Ok(())
    }

    pub(super) fn save(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<(), Refused> {
        let entry = self.available(owner, request.handle, " to save", now_ns, response)?;
        let d = entry.plant.description();
        let n = snapshot::encode(d, &entry.plant.snapshot(), &mut response.values);
        response.n_values = n as u32;
        response.t_s = entry.plant.time();
        write_counts(d, response);
        Ok(())
    }

    pub(super) fn restore(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<(), Refused> {
        let limits = self.limits;
        let n = request.n_values as usize;
        if n > MAX_BULK_VALUES {
            return reject!(
                response,
                Status::InvalidArgument,
                "the request claims {n} snapshot words but a message carries at most {MAX_BULK_VALUES}"
            );
        }
        let entry = self.available(owner, request.handle, " to restore", now_ns, response)?;
        let d = entry.plant.description();
        let s = match snapshot::decode(d, &request.values[..n]) {
            Ok(s) => s,
            Err(why) => return reject!(response, Status::InvalidSnapshot, "the snapshot was refused: {why}"),
        };
        check_restorable(&limits, &s, response)?;
        // Restore checks everything before it changes anything.
        if let Err(e) = entry.plant.restore(&s) {
            return reject!(
                response,
                Status::InvalidSnapshot,
                "the snapshot was refused: {}",
                Explain(&e)
            );
        }
        let n_outputs = d.states.len() + d.outputs.len();
        entry.plant.all_outputs(&mut response.values[..n_outputs]);
        response.n_values = n_outputs as u32;
        response.t_s = entry.plant.time();
        write_counts(d, response);
        Ok(())
    }
}

/// What a snapshot that decodes must also be here: an integrator setting that is one
/// (else it is no snapshot a plant left: InvalidSnapshot) within this server's
/// tolerance limit (else TooMuchWork), and a time at which the server's longest step
/// is not below the integrator's time resolution, so that a step can move the plant.
fn check_restorable(limits: &Limits, s: &PlantSnapshot, response: &mut ControlResponse) -> Result<(), Refused> {
    let (setting, what) = match s.method {
        Method::Dopri5 { rtol } => (rtol, "tolerance"),
        Method::Rk4 { max_step } => (max_step, "longest step"),
    };
    if !(setting.is_finite() && setting > 0.0) {
        return reject!(
            response,
            Status::InvalidSnapshot,
            "the snapshot's integrator {what} {} is not a positive finite number, so no plant saved it",
            Short(setting)
        );
    }
    if let Method::Dopri5 { rtol } = s.method
        && rtol < limits.min_rtol
    {
        return reject!(
            response,
            Status::TooMuchWork,
            "the snapshot's tolerance {} is tighter than this server's limit of {}",
            Short(rtol),
            Short(limits.min_rtol)
        );
    }
    // The integrator's own notion: a step within 16 rounding errors of the time.
    let resolution_s = 16.0 * f64::EPSILON * s.time.abs();
    if resolution_s >= limits.max_step_s {
        return reject!(
            response,
            Status::InvalidSnapshot,
            "the snapshot's time {} s is so far from 0 that even this server's longest step of {} s is below the time resolution there ({} s), so no step could move the plant",
            Short(s.time),
            Short(limits.max_step_s),
            Short(resolution_s)
        );
    }
    Ok(())
}
