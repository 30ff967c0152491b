//! The plant table: every plant a server holds, and the meaning of each request.
//!
//! This is the whole protocol without the transport. The iceoryx2 server takes every
//! request up with [`PlantTable::begin_step`] or [`PlantTable::begin_control`] and
//! hands a request that needs more than one slice of work back on later turns
//! ([`PlantTable::resume_step`], [`PlantTable::resume_control`]; see [`Job`]), so
//! that one long request cannot keep the other clients waiting. A transport that
//! answers one request at a time (the publish-subscribe bridge, the Unix-socket
//! benchmark, the unit tests) uses [`PlantTable::handle_step`] and
//! [`PlantTable::handle_control`], which work a request to its end. It never names a
//! model: models come from `attitude::models` by the request's name.
//!
//! Every rejected request gets a [`Status`] and one sentence, and leaves every plant
//! exactly as it was. A step allocates nothing.
//!
//! A plant belongs to the client that created it (an opaque owner key: the iceoryx2
//! client id in the server). Its handle is an unguessable 64-bit number, and a request
//! naming a handle of another owner is answered exactly as one naming no plant, so
//! handles can neither be guessed nor probed. A plant is destroyed with
//! [`PlantTable::release_orphans`] once its owner is gone.

mod batch;
mod create;
mod saved;
mod step;
mod work;

use core::fmt;
use std::collections::HashMap;
use std::hash::BuildHasher;
use std::time::Duration;

use attitude::model::{ModelDescription, VariableType};
use attitude::simulator::{Plant, PlantError, PlantSnapshot};

use crate::key_hash::KeyHash;
use attitude::format::Short;

use crate::clock::monotonic_ns;
use crate::message::{Count, Quoted, Relay, write_line, write_sentence};
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, MAX_BULK_VALUES, MAX_INPUTS, MAX_OUTPUTS, MAX_VARIABLES,
    PROTOCOL_VERSION, Status, StepKind, StepRequest, StepResponse,
};
use crate::snapshot;
use step::{Sliced, StepArgs};
pub use work::{Job, Progress};
use work::{Mark, SliceClock, Task, check_deadline, refuse_late, slice_budget};

/// How much one server and one client may ask of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most plants alive at once.
    pub max_plants: usize,
    /// Most plants of one client alive at once.
    pub max_plants_per_client: usize,
    /// Longest step one request may ask for \[s\]: it bounds the work of a request.
    pub max_step_s: f64,
    /// Tightest relative tolerance a plant may be created or restored with.
    pub min_rtol: f64,
    /// Most internal steps a fixed-step (RK4) plant may take in one step request.
    pub max_rk4_steps: f64,
    /// Most internal integrator steps the plants of one batch may take together: once
    /// they have, the rest of the batch is refused unstepped. One plant's step is
    /// bounded by `max_request_steps`; without this a batch of 64 would take 64 times that.
    pub max_batch_steps: u64,
    /// Most internal integrator steps one step request (and one plant of a batch) may
    /// take: a step that needs more is undone and refused ([`Status::TooMuchWork`]).
    /// Every reply states it (`work_budget_steps`). At most the integrator's own
    /// bound of a million ([`attitude::integrator::MAX_STEPS_PER_ADVANCE`]).
    pub max_request_steps: u64,
    /// Longest work on one request in one turn: a request that needs more is worked
    /// on a slice per turn, the other clients answered in between. Looked at every
    /// 16 internal integrator steps, so a slice may run over by that many.
    pub slice_time: Duration,
    /// Most internal integrator steps of one slice, whatever its time.
    pub slice_steps: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_plants: 1024,
            max_plants_per_client: 256,
            max_step_s: 10.0,
            min_rtol: 1e-14,
            max_rk4_steps: 1e5,
            max_batch_steps: 1_000_000,
            max_request_steps: attitude::integrator::MAX_STEPS_PER_ADVANCE,
            slice_time: Duration::from_micros(100),
            slice_steps: 65_536,
        }
    }
}

/// Every plant of one server, by handle.
pub struct PlantTable {
    plants: HashMap<u64, Entry, KeyHash>,
    limits: Limits,
    /// Keyed SipHash over a counter: unpredictable without the key, which std draws
    /// from the operating system's random source.
    handle_keys: std::collections::hash_map::RandomState,
    handle_counter: u64,
    next_number: u64,
    /// The last job id given out.
    next_job: u64,
}

/// A plant, whom it belongs to, and what Reset returns it to.
struct Entry {
    owner: u128,
    /// A public serial number (telemetry names plants by it, never by handle).
    number: u64,
    plant: Box<dyn Plant>,
    created: PlantSnapshot,
    /// The job working on the plant, if one is.
    mark: Option<Mark>,
}

/// A reply the table can refuse in: a status and a one-sentence message.
pub(crate) trait Reply {
    /// Makes this reply a refusal with `status` and `phrase` as its one sentence.
    fn refuse(&mut self, status: Status, phrase: fmt::Arguments<'_>);
}

impl Reply for StepResponse {
    fn refuse(&mut self, status: Status, phrase: fmt::Arguments<'_>) {
        self.status = status as u32;
        write_sentence(&mut self.message, phrase);
    }
}

impl Reply for ControlResponse {
    fn refuse(&mut self, status: Status, phrase: fmt::Arguments<'_>) {
        self.status = status as u32;
        write_sentence(&mut self.message, phrase);
    }
}

/// The request was answered with a refusal: its reply holds the status and sentence.
#[derive(Debug)]
pub(crate) struct Refused;

/// Refuses in a reply with a status and a phrase (lowercase, no period: the reply's
/// field makes it a sentence), as `Err(Refused)`.
macro_rules! reject {
    ($reply:expr, $status:expr, $($fmt:tt)+) => {{
        $crate::plants::Reply::refuse(&mut *$reply, $status, format_args!($($fmt)+));
        Err($crate::plants::Refused)
    }};
}
pub(crate) use reject;

/// What a request said about a plant it could not find.
const NO_SUCH_PLANT: &str = "it was never created, was destroyed, or belongs to another client";

impl PlantTable {
    /// An empty table with these limits.
    pub fn new(limits: Limits) -> Self {
        PlantTable {
            plants: HashMap::with_capacity_and_hasher(limits.max_plants.min(1024), KeyHash::default()),
            limits,
            handle_keys: std::collections::hash_map::RandomState::new(),
            handle_counter: 0,
            next_number: 1,
            next_job: 0,
        }
    }

    /// The limits in force.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The number of plants alive.
    pub fn len(&self) -> usize {
        self.plants.len()
    }

    /// Whether no plant is alive.
    pub fn is_empty(&self) -> bool {
        self.plants.is_empty()
    }

    /// The number of plants `owner` holds.
    pub fn count_of(&self, owner: u128) -> usize {
        self.plants.values().filter(|e| e.owner == owner).count()
    }

    /// The public number and model of the plant with `handle`, for telemetry.
    pub fn public_name(&self, handle: u64) -> Option<(u64, &'static str)> {
        self.plants.get(&handle).map(|e| (e.number, e.plant.description().name))
    }

    /// Destroys every plant whose owner `is_alive` says is gone; returns how many.
    pub fn release_orphans(&mut self, mut is_alive: impl FnMut(u128) -> bool) -> usize {
        let before = self.plants.len();
        self.plants.retain(|_, e| is_alive(e.owner));
        before - self.plants.len()
    }

    fn new_handle(&mut self) -> u64 {
        loop {
            self.handle_counter += 1;
            let h = self.handle_keys.hash_one(self.handle_counter);
            if h != 0 && !self.plants.contains_key(&h) {
                return h;
            }
        }
    }

    /// The entry of `owner`'s plant `handle`, free for a new request at `now_ns` (no
    /// job works on it); a refusal naming `action` ("to destroy") when there is none.
    fn available(
        &mut self,
        owner: u128,
        handle: u64,
        action: &str,
        now_ns: u64,
        response: &mut impl Reply,
    ) -> Result<&mut Entry, Refused> {
        match self.plants.get_mut(&handle).filter(|e| e.owner == owner) {
            Some(entry) => {
                Self::free_for_use(entry, now_ns, response)?;
                Ok(entry)
            }
            None => reject!(
                response,
                Status::UnknownPlant,
                "there is no plant with handle {handle:#x}{action}: {NO_SUCH_PLANT}"
            ),
        }
    }

    /// Answers one step-service request from client `owner`, working it to its end.
    /// `response` must come from [`StepResponse::answering`].
    pub fn handle_step(&mut self, owner: u128, request: &StepRequest, response: &mut StepResponse) {
        if let Progress::Working(mut job) = self.begin_step(owner, request, response, monotonic_ns()) {
            while !self.resume_step(&mut job, response, monotonic_ns()) {}
        }
    }

    /// Takes up a step-service request from client `owner` at `now_ns`
    /// (`CLOCK_MONOTONIC`): answers it, or does its first slice of work and returns the
    /// job to hand back with the same request and response. `response` must come from
    /// [`StepResponse::answering`].
    pub fn begin_step(
        &mut self,
        owner: u128,
        request: &StepRequest,
        response: &mut StepResponse,
        now_ns: u64,
    ) -> Progress {
        response.work_budget_steps = work_field(self.limits.max_request_steps);
        match self.step(owner, request, response, now_ns) {
            Ok(Some(job)) => Progress::Working(job),
            Ok(None) | Err(Refused) => Progress::Answered,
        }
    }

    /// One more slice of a step request's `job` at `now_ns`, with the response it was
    /// begun with; returns whether the response is complete.
    pub fn resume_step(&mut self, job: &mut Job, response: &mut StepResponse, now_ns: u64) -> bool {
        let Task::Step {
            handle,
            t_end,
            mut work,
        } = job.task
        else {
            unreachable!("a step request's job is a step");
        };
        if !self.job_holds(job, handle) {
            let _: Result<(), Refused> = reject!(
                response,
                Status::Expired,
                "the request's deadline passed while the server worked on it, and the plant was taken over by a later request or is gone"
            );
            return true;
        }
        if refuse_late(job, now_ns, response).is_err() {
            self.release_job(job.id);
            return true;
        }
        let limits = self.limits;
        let entry = self.plants.get_mut(&handle).expect("held by the job");
        let mark = entry.mark.expect("held by the job");
        let budget = slice_budget(&limits, work, limits.max_request_steps);
        let slice = (budget, &mut SliceClock::new(&limits));
        let sliced = step::carry_on(&limits, entry.plant.as_mut(), t_end, &mark, &mut work, slice);
        response.work_steps = work_field(work);
        job.task = Task::Step { handle, t_end, work };
        match sliced {
            Ok(Sliced::Paused) => false,
            Ok(Sliced::Done) => {
                entry.mark = None;
                write_step_outputs(entry.plant.as_mut(), response);
                true
            }
            Err(why) => {
                entry.mark = None;
                let _: Result<(), Refused> = reject!(response, why.status(), "{why}");
                true
            }
        }
    }

    fn step(
        &mut self,
        owner: u128,
        request: &StepRequest,
        response: &mut StepResponse,
        now_ns: u64,
    ) -> Result<Option<Job>, Refused> {
        check_version(request.version, response)?;
        let Some(kind) = StepKind::from_code(request.kind) else {
            return reject!(
                response,
                Status::UnknownKind,
                "the step request kind {} is not one this server knows",
                request.kind
            );
        };
        check_deadline(request.deadline_ns, now_ns, response)?;
        let limits = self.limits;
        let entry = self.available(owner, request.handle, "", now_ns, response)?;
        let plant = entry.plant.as_mut();
        match kind {
            StepKind::GetOutputs => {}
            StepKind::SetInputs => {
                let inputs = step_inputs(plant, request, response)?;
                if let Err(why) = step::set_inputs(plant, inputs) {
                    return reject!(response, why.status(), "{why}");
                }
            }
            StepKind::Step => {
                let inputs = step_inputs(plant, request, response)?;
                let args = StepArgs {
                    inputs,
                    h_s: request.h_s,
                    t_start_s: request.t_start_s,
                };
                let mut mark = Mark::new(0, request.deadline_ns);
                let mut work = 0;
                let budget = slice_budget(&limits, 0, limits.max_request_steps);
                let slice = (budget, &mut SliceClock::new(&limits));
                let sliced = step::start(&limits, plant, args, &mut mark, &mut work, slice);
                response.work_steps = work_field(work);
                match sliced {
                    Ok(Sliced::Done) => {}
                    Ok(Sliced::Paused) => {
                        let t_end = plant.time() + request.h_s;
                        let handle = request.handle;
                        let job = self.new_job(owner, request.deadline_ns, Task::Step { handle, t_end, work });
                        mark.job = job.id;
                        self.plants.get_mut(&handle).expect("found above").mark = Some(mark);
                        return Ok(Some(job));
                    }
                    Err(why) => {
                        if let step::Unstepped::WrongStart { .. } = why {
                            // Where the plant is, so the client resyncs.
                            write_step_outputs(plant, response);
                        }
                        return reject!(response, why.status(), "{why}");
                    }
                }
            }
        }
        write_step_outputs(plant, response);
        Ok(None)
    }

    /// Answers one control-service request from client `owner`, working it to its
    /// end. `response` must come from [`ControlResponse::answering`].
    pub fn handle_control(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        if let Progress::Working(mut job) = self.begin_control(owner, request, response, monotonic_ns()) {
            while !self.resume_control(&mut job, request, response, monotonic_ns()) {}
        }
    }

    /// As [`PlantTable::begin_step`], for a control-service request (only a batch
    /// step takes more than one slice). `response` must come from
    /// [`ControlResponse::answering`].
    pub fn begin_control(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Progress {
        response.work_budget_steps = work_field(match request.kind == ControlKind::BatchStep as u32 {
            true => self.limits.max_batch_steps,
            false => self.limits.max_request_steps,
        });
        match self.control(owner, request, response, now_ns) {
            Ok(Some(job)) => Progress::Working(job),
            Ok(None) | Err(Refused) => Progress::Answered,
        }
    }

    /// As [`PlantTable::resume_step`], for a control-service request.
    pub fn resume_control(
        &mut self,
        job: &mut Job,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> bool {
        self.resume_batch(job, request, response, now_ns)
    }

    fn control(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<Option<Job>, Refused> {
        check_version(request.version, response)?;
        let Some(kind) = ControlKind::from_code(request.kind) else {
            return reject!(
                response,
                Status::UnknownKind,
                "the control request kind {} is not one this server knows",
                request.kind
            );
        };
        check_deadline(request.deadline_ns, now_ns, response)?;
        match kind {
            ControlKind::Create => self.create(owner, request, response),
            ControlKind::Destroy => self.destroy(owner, request, response, now_ns),
            ControlKind::Reset => self.reset(owner, request, response, now_ns),
            ControlKind::Describe => self.describe_checking_plant(owner, request, response, now_ns),
            ControlKind::Save => self.save(owner, request, response, now_ns),
            ControlKind::Restore => self.restore(owner, request, response, now_ns),
            ControlKind::BatchStep => return self.begin_batch(owner, request, response, now_ns),
        }
        .map(|()| None)
    }
}

impl PlantTable {
    /// Describes a variable of the model the request names; with a handle, only if
    /// that plant is the requester's and of that model (how a client attaching to a
    /// plant by handle learns it named the plant's model, not only one of as many
    /// outputs).
    fn describe_checking_plant(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Result<(), Refused> {
        if request.handle != 0 {
            let entry = self.available(owner, request.handle, " to describe", now_ns, response)?;
            let model = entry.plant.description().name;
            check_model_of_plant(request, model, response)?;
        }
        describe(request, response)
    }
}

/// Refuses, in `response`, a Describe request for a plant whose `model` is not the
/// one the request names; returns whether it did. For a service that answers
/// Describe for its own plants as this table does (a campaign run's).
pub fn refuse_other_model(request: &ControlRequest, model: &str, response: &mut ControlResponse) -> bool {
    check_model_of_plant(request, model, response).is_err()
}

/// Refuses a request naming a model other than `model`, the plant's.
fn check_model_of_plant(request: &ControlRequest, model: &str, response: &mut ControlResponse) -> Result<(), Refused> {
    // A name of no model is refused as that (UnknownModel), whatever the plant is.
    create::catalog_entry(&request.model, response)?;
    let named = crate::payload::decode_name(&request.model).unwrap_or_default();
    if named == model {
        return Ok(());
    }
    reject!(
        response,
        Status::InvalidArgument,
        "the plant {:#x} is a {model}, not a {}",
        request.handle,
        Quoted(named)
    )
}

/// A count of internal steps as the replies carry it (saturated at `u32::MAX`).
pub(crate) fn work_field(steps: u64) -> u32 {
    u32::try_from(steps).unwrap_or(u32::MAX)
}

/// The time and every output of `plant` into a step reply.
fn write_step_outputs(plant: &mut dyn Plant, response: &mut StepResponse) {
    let d = plant.description();
    let n_outputs = d.states.len() + d.outputs.len();
    plant.all_outputs(&mut response.outputs[..n_outputs]);
    response.n_outputs = n_outputs as u32;
    response.t_s = plant.time();
}

/// Refuses a request of another protocol version.
fn check_version(version: u32, response: &mut impl Reply) -> Result<(), Refused> {
    if version == PROTOCOL_VERSION {
        return Ok(());
    }
    reject!(
        response,
        Status::WrongVersion,
        "the request has protocol version {version} but this server speaks version {PROTOCOL_VERSION}"
    )
}

/// The inputs a step request carries for `plant`: none (keep the current ones) or
/// one finite value per input.
fn step_inputs<'r>(
    plant: &dyn Plant,
    request: &'r StepRequest,
    response: &mut StepResponse,
) -> Result<&'r [f64], Refused> {
    let d = plant.description();
    let n = request.n_inputs as usize;
    if n != 0 && n != d.inputs.len() {
        return reject!(
            response,
            Status::InvalidArgument,
            "{} takes {} but the request carries {}",
            d.name,
            Count(d.inputs.len(), "input"),
            request.n_inputs
        );
    }
    let inputs = &request.inputs[..n];
    if let Some(i) = inputs.iter().position(|u| !u.is_finite()) {
        return reject!(
            response,
            Status::InvalidArgument,
            "the input {} is {}, which is not finite",
            d.inputs[i].name,
            Short(inputs[i])
        );
    }
    Ok(inputs)
}

/// Says why a model does not fit protocol version 2's messages, if it does not.
pub fn fits_the_wire(d: &ModelDescription) -> Result<(), String> {
    let n_out = d.states.len() + d.outputs.len();
    let n_all = d.parameters.len() + d.inputs.len() + n_out;
    let too_long = d
        .parameters
        .iter()
        .chain(d.inputs)
        .chain(d.states)
        .chain(d.outputs)
        .find(|v| v.name.len() > crate::payload::NAME_LEN);
    if d.inputs.len() > MAX_INPUTS {
        Err(format!(
            "it has {} but a step carries at most {MAX_INPUTS}",
            Count(d.inputs.len(), "input")
        ))
    } else if n_out > MAX_OUTPUTS {
        Err(format!(
            "it has {} states and outputs but a step reply carries at most {MAX_OUTPUTS}",
            n_out
        ))
    } else if n_all > MAX_VARIABLES {
        Err(format!(
            "it has {} but a layout carries at most {MAX_VARIABLES}",
            Count(n_all, "variable")
        ))
    } else if snapshot::snapshot_len(d) > MAX_BULK_VALUES {
        Err(format!(
            "its snapshot takes {} words but a message carries at most {MAX_BULK_VALUES}",
            snapshot::snapshot_len(d)
        ))
    } else if let Some(v) = too_long {
        Err(format!(
            "the name {} is longer than {} bytes",
            v.name,
            crate::payload::NAME_LEN
        ))
    } else {
        Ok(())
    }
}

/// Answers a Describe request from the catalog alone.
fn describe(request: &ControlRequest, response: &mut ControlResponse) -> Result<(), Refused> {
    let d = create::catalog_entry(&request.model, response)?.description;
    write_counts(d, response);
    let Some(placed) = d.locate(request.index as usize) else {
        return reject!(
            response,
            Status::InvalidArgument,
            "the model {} has {}, so there is no variable {}",
            d.name,
            Count(d.variable_count(), "variable"),
            request.index
        );
    };
    let v = placed.variable;
    response.values[..3].copy_from_slice(&[v.start, v.min, v.max]);
    response.n_values = 3;
    response.names[0] = crate::payload::encode_name(v.name).unwrap_or([0; crate::payload::NAME_LEN]);
    response.types[0] = type_code(v.ty);
    let cut = write_line(
        &mut response.message,
        format_args!(
            "{}\t{}\t{}\t{}\t{}",
            v.name,
            v.unit,
            placed.group.name(),
            v.ty.name(),
            v.description
        ),
    );
    response.truncated = u32::from(cut);
    Ok(())
}

/// The wire code of a variable type ([`ControlResponse::types`]).
pub fn type_code(ty: VariableType) -> u8 {
    match ty {
        VariableType::Real => crate::payload::VARIABLE_REAL,
        VariableType::Integer => crate::payload::VARIABLE_INTEGER,
        VariableType::Boolean => crate::payload::VARIABLE_BOOLEAN,
    }
}

fn write_counts(d: &ModelDescription, response: &mut ControlResponse) {
    response.n_parameters = d.parameters.len() as u32;
    response.n_inputs = d.inputs.len() as u32;
    response.n_states = d.states.len() as u32;
    response.n_outputs = d.outputs.len() as u32;
}

/// Counts, every name and every value (parameters, inputs, states, outputs) and the
/// time into `response`: the reply to Create and Reset.
fn write_layout(plant: &mut dyn Plant, response: &mut ControlResponse) {
    let d = plant.description();
    write_counts(d, response);
    for placed in d.variables() {
        let v = placed.variable;
        response.names[placed.index] = crate::payload::encode_name(v.name).unwrap_or([0; crate::payload::NAME_LEN]);
        response.types[placed.index] = type_code(v.ty);
    }
    let (np, ni) = (d.parameters.len(), d.inputs.len());
    let n_out = d.states.len() + d.outputs.len();
    response.values[..np].copy_from_slice(plant.parameters());
    response.values[np..np + ni].copy_from_slice(plant.inputs());
    plant.all_outputs(&mut response.values[np + ni..np + ni + n_out]);
    response.n_values = (np + ni + n_out) as u32;
    response.t_s = plant.time();
}

/// A plant error as a phrase for a sentence, with numbers printed short.
struct Explain<'a>(&'a PlantError);

impl core::fmt::Display for Explain<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            PlantError::NonFiniteValue { name, value } => {
                write!(f, "the value {} for {name} is not finite", Short(*value))
            }
            // The core says which setting and why (not positive, or a tolerance no
            // step in double precision can meet), numbers already short.
            PlantError::InvalidMethod(why) => write!(f, "{why}"),
            PlantError::StepNotForward { time, end } => {
                write!(
                    f,
                    "the step must end after the current time {} s, but it ends at {} s",
                    Short(*time),
                    Short(*end)
                )
            }
            // A name a client sent, quoted and escaped (it may hold anything).
            PlantError::UnknownVariable { model, name } => {
                write!(f, "the model {model} has no variable named {}", Quoted(name))
            }
            PlantError::NotSettable { model, name } => {
                write!(f, "{} is an output of {model} and cannot be set", Quoted(name))
            }
            other => write!(f, "{}", Relay(&other.to_string())),
        }
    }
}

/// The wire status of a plant's refusal.
fn status_of(e: &PlantError) -> Status {
    match e {
        PlantError::NonFiniteValue { .. }
        | PlantError::InvalidValue { .. }
        | PlantError::WrongLength { .. }
        | PlantError::IndexOutOfRange { .. }
        | PlantError::InvalidMethod(_)
        | PlantError::StepNotForward { .. } => Status::InvalidArgument,
        PlantError::UnknownVariable { .. } | PlantError::NotSettable { .. } => Status::UnknownVariable,
        PlantError::Parameter(_) => Status::InvalidParameters,
        PlantError::InvalidState(_) => Status::InvalidState,
        PlantError::Integration(_) | PlantError::ModelPanicked { .. } => Status::StepFailed,
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod work_tests;
