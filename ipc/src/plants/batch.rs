//! A batch step: several plants of one client stepped by one request, each as a
//! single step would step it, in slices like any long request ([`super::work`]). The
//! whole request is checked before any plant moves and its plants are marked as
//! its own; then a plant that fails is undone alone, and the reply names the first.

use super::step::{self, Sliced, StepArgs, Unstepped};
use super::work::{Job, Mark, SliceClock, Task, expired, unmark};
use super::{Entry, NO_SUCH_PLANT, PlantTable, Refused, reject, work_field};
use attitude::format::Short;

use crate::message::{Count, write_sentence};
use crate::payload::{ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, Status};

/// What the checks found out about a batch: how many values its plants take and give.
struct Sizes {
    inputs: usize,
    outputs: usize,
}

/// How far a batch is between two slices of its work.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct BatchCursor {
    /// The plant being stepped (or next to be).
    next: usize,
    /// Where its inputs start in the request's values, its outputs in the reply's.
    at_in: usize,
    at_out: usize,
    /// Internal steps of the whole batch so far, and of its current plant.
    work: u64,
    plant_work: u64,
    /// The current plant's step has begun and is paused, toward `t_end` \[s\].
    advancing: bool,
    t_end: f64,
    /// A plant was refused already (its sentence is the reply's).
    failed: bool,
}

impl PlantTable {
    /// Answers a BatchStep request, or begins it as a job if it takes more than a slice.
    pub(super) fn begin_batch(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<Option<Job>, Refused> {
        let n = request.n_handles as usize;
        if n == 0 || n > MAX_BATCH {
            return reject!(
                response,
                Status::InvalidArgument,
                "a batch holds 1 to {MAX_BATCH} plants but the request names {n}"
            );
        }
        let handles = &request.handles[..n];
        let sizes = self.batch_sizes(owner, handles, now_ns, response)?;
        check_batch_values(request, &sizes, response)?;
        let mut job = self.new_job(owner, request.deadline_ns, Task::Batch(BatchCursor::default()));
        for handle in handles {
            self.plants.get_mut(handle).expect("checked").mark = Some(Mark::new(job.id, request.deadline_ns));
        }
        Ok((!self.resume_batch(&mut job, request, response, now_ns)).then_some(job))
    }

    /// Checks that `handles` name distinct plants of `owner` that no other request
    /// works on; returns their counts.
    fn batch_sizes(
        &mut self,
        owner: u128,
        handles: &[u64],
        now_ns: u64,
        response: &mut ControlResponse,
    ) -> Result<Sizes, Refused> {
        let mut sizes = Sizes { inputs: 0, outputs: 0 };
        for (k, handle) in handles.iter().enumerate() {
            if handles[..k].contains(handle) {
                return reject!(
                    response,
                    Status::InvalidArgument,
                    "plant {k} of the batch repeats handle {handle:#x}"
                );
            }
            let Some(entry) = self.plants.get_mut(handle).filter(|e| e.owner == owner) else {
                return reject!(
                    response,
                    Status::UnknownPlant,
                    "plant {k} of the batch has handle {handle:#x}, which names no plant: {NO_SUCH_PLANT}"
                );
            };
            Self::free_for_use(entry, now_ns, response)?;
            let d = entry.plant.description();
            sizes.inputs += d.inputs.len();
            sizes.outputs += d.states.len() + d.outputs.len();
        }
        Ok(sizes)
    }

    /// Works on a batch job for one slice: steps its plants in turn, each with its
    /// inputs taken in turn from the request's values (none: each keeps its own),
    /// until the slice's steps or its time are spent (the clock looked at after each
    /// plant); returns whether the reply is complete.
    pub(super) fn resume_batch(
        &mut self,
        job: &mut Job,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> bool {
        let Task::Batch(mut c) = job.task else {
            unreachable!("a batch job holds a batch cursor");
        };
        let limits = self.limits;
        let late = expired(job.deadline_ns, now_ns);
        let mut slice = limits.slice_steps;
        let mut clock = SliceClock::new(&limits);
        let n = request.n_handles as usize;
        while c.next < n {
            let handle = request.handles[c.next];
            let held = self.job_holds(job, handle);
            let Some(entry) = self.plants.get_mut(&handle) else {
                // Gone with its client: nobody reads this reply any more.
                c.next += 1;
                continue;
            };
            let plant_before = c.plant_work;
            let outcome = if !held || late {
                if held {
                    unmark(entry);
                }
                Err(Unstepped::Expired)
            } else {
                step_one(&limits, entry, request, &mut c, (slice, &mut clock))
            };
            let delta = c.plant_work - plant_before;
            c.work += delta;
            slice = slice.saturating_sub(delta);
            match outcome {
                Ok(Sliced::Paused) => c.advancing = true,
                done => {
                    if held {
                        entry.mark = None;
                    }
                    finish_plant(entry, request, response, &mut c, done.err());
                }
            }
            if c.next < n && (slice == 0 || clock.spent()) {
                job.task = Task::Batch(c);
                response.work_steps = work_field(c.work);
                return false;
            }
        }
        response.n_handles = n as u32;
        response.n_values = c.at_out as u32;
        response.work_steps = work_field(c.work);
        true
    }
}

/// Starts or carries on the step of the batch's current plant, with at most `slice`
/// internal steps (and at most what the plant's own budget per request leaves) in the
/// time `clock` leaves.
fn step_one(
    limits: &super::Limits,
    entry: &mut Entry,
    request: &ControlRequest,
    c: &mut BatchCursor,
    (slice, clock): (u64, &mut SliceClock),
) -> Result<Sliced, Unstepped> {
    let Entry { plant, mark, .. } = entry;
    let mark = mark.as_mut().expect("held by the job");
    let budget = slice.min(limits.max_request_steps.saturating_sub(c.plant_work)).max(1);
    if c.advancing {
        return step::carry_on(
            limits,
            plant.as_mut(),
            c.t_end,
            mark,
            &mut c.plant_work,
            (budget, clock),
        );
    }
    if c.work >= limits.max_batch_steps {
        return Err(Unstepped::BatchWorkSpent {
            work: c.work,
            limit: limits.max_batch_steps,
        });
    }
    let ni = plant.description().inputs.len();
    let inputs = match request.n_values {
        0 => &[][..],
        _ => &request.values[c.at_in..c.at_in + ni],
    };
    c.t_end = plant.time() + request.h_s;
    let args = StepArgs {
        inputs,
        h_s: request.h_s,
        t_start_s: request.start_times_s[c.next],
    };
    step::start(limits, plant.as_mut(), args, mark, &mut c.plant_work, (budget, clock))
}

/// Writes where plant `c.next` of the batch is now (stepped or not) and its status,
/// names the batch's first refusal, and moves the cursor to the next plant.
fn finish_plant(
    entry: &mut Entry,
    request: &ControlRequest,
    response: &mut ControlResponse,
    c: &mut BatchCursor,
    why: Option<Unstepped>,
) {
    let plant = entry.plant.as_mut();
    let d = plant.description();
    let (ni, no) = (d.inputs.len(), d.states.len() + d.outputs.len());
    let k = c.next;
    plant.all_outputs(&mut response.values[c.at_out..c.at_out + no]);
    response.times_s[k] = plant.time();
    response.statuses[k] = why.as_ref().map_or(Status::Ok, Unstepped::status) as u32;
    if let Some(why) = why
        && !c.failed
    {
        c.failed = true;
        response.status = why.status() as u32;
        write_sentence(&mut response.message, format_args!("plant {k} of the batch: {why}"));
    }
    c.at_in += if request.n_values != 0 { ni } else { 0 };
    c.at_out += no;
    c.next += 1;
    c.advancing = false;
    c.plant_work = 0;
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
