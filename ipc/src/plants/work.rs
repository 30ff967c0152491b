//! Requests worked on in slices, so that service is fair in time, not only in order:
//! a request whose work does not fit one slice (at most [`Limits::slice_time`] of
//! work, looked at every [`CLOCK_CHECK_STEPS`] internal integrator steps, and at most
//! [`Limits::slice_steps`] of them) becomes a [`Job`], which the transport keeps with
//! the request and its reply and hands back for one more slice on each turn, after
//! answering the other clients' requests of that turn. A slice bounded in time, not
//! in steps, keeps the other clients' wait the same whatever a model's step costs.
//!
//! While a job works on a plant the plant is marked with it: any other request
//! naming the plant is refused ([`Status::PlantBusy`]) unless the job's deadline has
//! passed, in which case the plant is taken back from it (its paused advance dropped,
//! its inputs as before) and the job, when next handed in, is answered
//! [`Status::Expired`]. A job whose client is gone is [`PlantTable::abandon`]ed: every
//! plant as before its unfinished part.
//!
//! Every request may carry a deadline (`CLOCK_MONOTONIC` nanoseconds, 0 for none);
//! one taken up after it, or whose next slice would start after it, is dropped
//! unstepped with [`Status::Expired`].

use attitude::format::Short;

use super::{Entry, Limits, PlantTable, Refused, Reply, reject};
use crate::clock::monotonic_ns;
use crate::payload::{MAX_INPUTS, Status};

/// A request the table is still working on, between two slices of its work: the
/// transport keeps it beside the request and the reply being written, and hands all
/// three back ([`PlantTable::resume_step`], [`PlantTable::resume_control`]) until it
/// is answered.
#[derive(Debug, Clone, Copy)]
pub struct Job {
    pub(super) id: u64,
    pub(super) owner: u128,
    pub(super) deadline_ns: u64,
    pub(super) task: Task,
}

impl Job {
    /// The client the job works for (the owner key it was begun with).
    pub fn owner(&self) -> u128 {
        self.owner
    }

    /// Its id (what [`PlantTable::release_job`] takes).
    pub fn id(&self) -> u64 {
        self.id
    }
}

/// What a job does.
#[derive(Debug, Clone, Copy)]
pub(super) enum Task {
    /// One plant's step to `t_end` \[s\], `work` internal steps taken so far.
    Step { handle: u64, t_end: f64, work: u64 },
    /// A batch step, as far as [`super::batch::BatchCursor`] says.
    Batch(super::batch::BatchCursor),
}

/// How far a request came in one call.
#[derive(Debug, Clone, Copy)]
#[must_use = "a Working request must be handed back until it is answered"]
pub enum Progress {
    /// The reply is complete (done or refused): send it.
    Answered,
    /// More slices are needed: keep the job with its request and reply.
    Working(Job),
}

/// A plant's mark while a job works on it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Mark {
    /// The job.
    pub(super) job: u64,
    /// Its deadline (`CLOCK_MONOTONIC` \[ns\], 0 for none).
    pub(super) deadline_ns: u64,
    /// Whether the plant's inputs were set and its advance paused (else it is only
    /// reserved by a batch that has not reached it).
    pub(super) advancing: bool,
    /// The inputs before the job set them, put back if it does not finish.
    pub(super) undo_inputs: [f64; MAX_INPUTS],
}

impl Mark {
    pub(super) fn new(job: u64, deadline_ns: u64) -> Self {
        Mark {
            job,
            deadline_ns,
            advancing: false,
            undo_inputs: [0.0; MAX_INPUTS],
        }
    }
}

/// Whether a deadline (0: none) has passed at `now_ns`.
pub(super) fn expired(deadline_ns: u64, now_ns: u64) -> bool {
    deadline_ns != 0 && now_ns > deadline_ns
}

/// Refuses a request taken up after its deadline.
pub(super) fn check_deadline(deadline_ns: u64, now_ns: u64, response: &mut impl Reply) -> Result<(), Refused> {
    if !expired(deadline_ns, now_ns) {
        return Ok(());
    }
    reject!(
        response,
        Status::Expired,
        "the request's deadline passed {} ms before the server took it up, so it was dropped and changed nothing",
        Short((now_ns - deadline_ns) as f64 * 1e-6)
    )
}

/// Puts a marked plant back as it was before its job: the paused advance dropped,
/// the inputs as before.
pub(super) fn unmark(entry: &mut Entry) {
    if let Some(mark) = entry.mark.take()
        && mark.advancing
    {
        entry.plant.cancel_advance();
        let n = entry.plant.description().inputs.len();
        // The inputs were accepted before the job set them: they are accepted again.
        let _ = entry.plant.set_inputs(&mark.undo_inputs[..n]);
    }
}

impl PlantTable {
    /// A new job's id.
    pub(super) fn new_job(&mut self, owner: u128, deadline_ns: u64, task: Task) -> Job {
        self.next_job += 1;
        Job {
            id: self.next_job,
            owner,
            deadline_ns,
            task,
        }
    }

    /// The id the next job will get (so that a caller that catches a panic of
    /// [`PlantTable::begin_step`] or [`PlantTable::begin_control`] can release it).
    pub fn next_job_id(&self) -> u64 {
        self.next_job + 1
    }

    /// Drops a job whose reply will never be sent (its client is gone, the server
    /// stops): every plant it marked as before its unfinished part.
    pub fn abandon(&mut self, job: &Job) {
        self.release_job(job.id);
    }

    /// Puts back every plant marked by job `id` (also after a caught panic).
    pub fn release_job(&mut self, id: u64) {
        for entry in self.plants.values_mut() {
            if entry.mark.is_some_and(|m| m.job == id) {
                unmark(entry);
            }
        }
    }

    /// Whether `entry` may be used by a new request of its owner at `now_ns`: not
    /// marked by a job, or marked by one whose deadline has passed (which then loses
    /// it). The refusal says what to do.
    pub(super) fn free_for_use(entry: &mut Entry, now_ns: u64, response: &mut impl Reply) -> Result<(), Refused> {
        match entry.mark {
            None => Ok(()),
            Some(m) if expired(m.deadline_ns, now_ns) => {
                unmark(entry);
                Ok(())
            }
            Some(_) => reject!(
                response,
                Status::PlantBusy,
                "an earlier request of this client is still working on the plant (a long step); wait for its reply"
            ),
        }
    }

    /// The checks before a job's next slice: the deadline, and that the job still
    /// holds `handle` (a later request takes a plant from an expired job).
    pub(super) fn job_holds(&self, job: &Job, handle: u64) -> bool {
        self.plants
            .get(&handle)
            .is_some_and(|e| e.owner == job.owner && e.mark.is_some_and(|m| m.job == job.id))
    }
}

/// Refuses the next slice of a job whose deadline passed while it worked.
pub(super) fn refuse_late(job: &Job, now_ns: u64, response: &mut impl Reply) -> Result<(), Refused> {
    if !expired(job.deadline_ns, now_ns) {
        return Ok(());
    }
    reject!(
        response,
        Status::Expired,
        "the request's deadline passed {} ms ago while the server worked on it, so it was dropped and the plant is as it was before it",
        Short((now_ns - job.deadline_ns) as f64 * 1e-6)
    )
}

/// The budget of one slice of a request that has taken `work` of its `limit`.
pub(super) fn slice_budget(limits: &Limits, work: u64, limit: u64) -> u64 {
    limits.slice_steps.min(limit.saturating_sub(work)).max(1)
}

/// Internal steps a slice takes between two looks at the clock (~20 ns each): a step
/// of fewer costs no clock read, and a slice overruns its time by at most this many.
pub(super) const CLOCK_CHECK_STEPS: u64 = 16;

/// The time of the slice in progress: started at its first look at the clock (so a
/// request that takes fewer than [`CLOCK_CHECK_STEPS`] internal steps reads no clock),
/// spent once [`Limits::slice_time`] has passed since.
#[derive(Debug, Clone, Copy)]
pub(super) struct SliceClock {
    length_ns: u64,
    started_ns: Option<u64>,
}

impl SliceClock {
    /// A slice of `limits.slice_time`, its clock not started yet.
    pub(super) fn new(limits: &Limits) -> Self {
        SliceClock {
            length_ns: u64::try_from(limits.slice_time.as_nanos()).unwrap_or(u64::MAX),
            started_ns: None,
        }
    }

    /// Whether the slice has used its time; the first call starts its clock.
    pub(super) fn spent(&mut self) -> bool {
        let now = monotonic_ns();
        let started = *self.started_ns.get_or_insert(now);
        now.saturating_sub(started) >= self.length_ns
    }
}
