//! The plant table: every plant a server holds, and the meaning of each request.
//!
//! This is the whole protocol without the transport: the iceoryx2 server, the
//! publish-subscribe bridge, the Unix-socket benchmark and the unit tests all answer
//! requests through [`PlantTable::handle_step`] and [`PlantTable::handle_control`].
//! It never names a model: models come from `attitude::models` by the request's name.
//!
//! Every rejected request gets a [`Status`] and one sentence, and leaves every plant
//! exactly as it was. A step allocates nothing.
//!
//! A plant belongs to the client that created it (an opaque owner key: the iceoryx2
//! client id in the server). Its handle is an unguessable 64-bit number, and a request
//! naming a handle of another owner is answered exactly as one naming no plant, so
//! handles can neither be guessed nor probed. A plant is destroyed with
//! [`PlantTable::release_orphans`] once its owner is gone.

use std::collections::HashMap;
use std::hash::BuildHasher;

use attitude::integrator::Method;
use attitude::model::{ModelDescription, VariableType};
use attitude::models;
use attitude::simulator::{Plant, PlantError, PlantSnapshot};

use crate::key_hash::KeyHash;
use crate::message::{Count, Relay, Short, write_line, write_sentence};
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, MAX_INPUTS, MAX_OUTPUTS, MAX_OVERRIDES,
    MAX_VARIABLES, PROTOCOL_VERSION, Status, StepKind, StepRequest, StepResponse, decode_name,
};
use crate::snapshot;

/// How much one server and one client may ask of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most plants alive at once.
    pub max_plants: usize,
    /// Most plants of one client alive at once.
    pub max_plants_per_client: usize,
    /// Longest step one request may ask for [s]: it bounds the work of a request.
    pub max_step_s: f64,
    /// Tightest relative tolerance a plant may be created or restored with.
    pub min_rtol: f64,
    /// Most internal steps a fixed-step (RK4) plant may take in one step request.
    pub max_rk4_steps: f64,
    /// Most internal integrator steps the plants of one batch may take together: once
    /// they have, the rest of the batch is refused unstepped. One plant's step is
    /// bounded by the integrator itself (a million internal steps, a fraction of a
    /// second); without this a batch of 64 would take 64 times that.
    pub max_batch_steps: u64,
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
}

/// A plant, whom it belongs to, and what Reset returns it to.
struct Entry {
    owner: u128,
    /// A public serial number (telemetry names plants by it, never by handle).
    number: u64,
    plant: Box<dyn Plant>,
    created: PlantSnapshot,
}

/// Fills a response with an error status and one sentence, and returns.
macro_rules! reject {
    ($response:expr, $status:expr, $($fmt:tt)+) => {{
        let r = &mut *$response;
        r.status = $status as u32;
        write_sentence(&mut r.message, format_args!($($fmt)+));
        return;
    }};
}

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

    fn owned(&mut self, owner: u128, handle: u64) -> Option<&mut Entry> {
        self.plants.get_mut(&handle).filter(|e| e.owner == owner)
    }

    /// Answers one step-service request from client `owner`. `response` must come
    /// from [`StepResponse::answering`].
    pub fn handle_step(&mut self, owner: u128, request: &StepRequest, response: &mut StepResponse) {
        if request.version != PROTOCOL_VERSION {
            reject!(
                response,
                Status::WrongVersion,
                "The request has protocol version {} but this server speaks version {PROTOCOL_VERSION}",
                request.version
            );
        }
        let Some(kind) = StepKind::from_code(request.kind) else {
            reject!(
                response,
                Status::UnknownKind,
                "The step request kind {} is not one this server knows",
                request.kind
            );
        };
        let limits = self.limits;
        let handle = request.handle;
        let Some(entry) = self.owned(owner, handle) else {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with handle {handle:#x}: {NO_SUCH_PLANT}"
            );
        };
        let plant = entry.plant.as_mut();
        let d = plant.description();
        if kind != StepKind::GetOutputs {
            let n = request.n_inputs as usize;
            if n != 0 && n != d.inputs.len() {
                reject!(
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
                reject!(
                    response,
                    Status::InvalidArgument,
                    "The input {} is {}, which is not finite",
                    d.inputs[i].name,
                    Short(inputs[i])
                );
            }
            if kind == StepKind::Step && step_refused(&limits, plant, request.h_s, response) {
                return;
            }
            // A failed step restores the plant's state but not its inputs: put them back.
            let mut previous = [0.0; MAX_INPUTS];
            previous[..d.inputs.len()].copy_from_slice(plant.inputs());
            if n != 0
                && let Err(e) = plant.set_inputs(inputs)
            {
                reject!(response, status_of(&e), "The inputs were refused: {}", Explain(&e));
            }
            if kind == StepKind::Step
                && let Err(e) = plant.step(request.h_s)
            {
                let _ = plant.set_inputs(&previous[..d.inputs.len()]);
                reject!(
                    response,
                    status_of(&e),
                    "The step from t = {} s was undone: {}",
                    Short(plant.time()),
                    Explain(&e)
                );
            }
        }
        let n_outputs = d.states.len() + d.outputs.len();
        plant.all_outputs(&mut response.outputs[..n_outputs]);
        response.n_outputs = n_outputs as u32;
        response.t_s = plant.time();
    }

    /// Answers one control-service request from client `owner`. `response` must come
    /// from [`ControlResponse::answering`].
    pub fn handle_control(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        if request.version != PROTOCOL_VERSION {
            reject!(
                response,
                Status::WrongVersion,
                "The request has protocol version {} but this server speaks version {PROTOCOL_VERSION}",
                request.version
            );
        }
        match ControlKind::from_code(request.kind) {
            Some(ControlKind::Create) => self.create(owner, request, response),
            Some(ControlKind::Destroy) => self.destroy(owner, request, response),
            Some(ControlKind::Reset) => self.reset(owner, request, response),
            Some(ControlKind::Describe) => describe(request, response),
            Some(ControlKind::Save) => self.save(owner, request, response),
            Some(ControlKind::Restore) => self.restore(owner, request, response),
            Some(ControlKind::BatchStep) => self.batch_step(owner, request, response),
            None => reject!(
                response,
                Status::UnknownKind,
                "The control request kind {} is not one this server knows",
                request.kind
            ),
        }
    }

    fn create(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        if self.plants.len() >= self.limits.max_plants {
            reject!(
                response,
                Status::TooManyPlants,
                "The server already holds its maximum of {}; destroy one first",
                Count(self.limits.max_plants, "plant")
            );
        }
        let mine = self.count_of(owner);
        if mine >= self.limits.max_plants_per_client {
            reject!(
                response,
                Status::TooManyPlants,
                "This client already holds its share of {}; destroy one first",
                Count(self.limits.max_plants_per_client, "plant")
            );
        }
        let name = match decode_name(&request.model) {
            Ok(n) => n,
            Err(e) => reject!(response, Status::InvalidArgument, "The model name {e}"),
        };
        let Some(entry) = models::find(name) else {
            reject!(
                response,
                Status::UnknownModel,
                "There is no model named \"{name}\" in the catalog"
            );
        };
        let d = entry.description;
        if let Err(why) = fits_the_wire(d) {
            reject!(
                response,
                Status::ModelTooLarge,
                "The model {} is too large for protocol version {PROTOCOL_VERSION}: {why}",
                d.name
            );
        }
        let n_overrides = request.n_overrides as usize;
        if n_overrides > MAX_OVERRIDES {
            reject!(
                response,
                Status::InvalidArgument,
                "The request claims {n_overrides} named values but carries at most {MAX_OVERRIDES}"
            );
        }
        let n_state = request.n_values as usize;
        if n_state != 0 && n_state != d.states.len() {
            reject!(
                response,
                Status::InvalidArgument,
                "A full initial state of {} has {} but the request carries {n_state}",
                d.name,
                Count(d.states.len(), "value")
            );
        }
        let rtol = request.rtol;
        if rtol != 0.0 && !(rtol.is_finite() && rtol > 0.0) {
            reject!(
                response,
                Status::InvalidArgument,
                "The tolerance must be 0 (the model's default) or a positive finite number but is {}",
                Short(rtol)
            );
        }
        if rtol != 0.0 && rtol < self.limits.min_rtol {
            reject!(
                response,
                Status::TooMuchWork,
                "The tolerance {} is tighter than this server's limit of {}",
                Short(rtol),
                Short(self.limits.min_rtol)
            );
        }
        let mut plant = match (entry.create)() {
            Ok(p) => p,
            Err(e) => reject!(
                response,
                status_of(&e),
                "The model {} cannot be created at its defaults: {}",
                d.name,
                Explain(&e)
            ),
        };
        // The new plant is dropped on any error below, so nothing needs undoing.
        for o in &request.overrides[..n_overrides] {
            let var = match decode_name(&o.name) {
                Ok(v) => v,
                Err(e) => reject!(response, Status::InvalidArgument, "A variable name {e}"),
            };
            if let Err(e) = plant.set_by_name(var, o.value) {
                reject!(
                    response,
                    status_of(&e),
                    "The value for {var} was refused: {}",
                    Explain(&e)
                );
            }
        }
        if n_state != 0
            && let Err(e) = plant.set_state(&request.values[..n_state])
        {
            reject!(
                response,
                status_of(&e),
                "The initial state was refused: {}",
                Explain(&e)
            );
        }
        if rtol != 0.0
            && let Err(e) = plant.set_method(Method::Dopri5 { rtol })
        {
            reject!(response, status_of(&e), "The tolerance was refused: {}", Explain(&e));
        }
        if let Err(e) = plant.apply_parameters() {
            reject!(response, status_of(&e), "The parameters were refused: {}", Explain(&e));
        }
        // States set one by one (a quaternion) are only checked when stepping; check
        // the whole state now so a bad initial condition fails here, not at step 1.
        if let Err(e) = plant.check_state() {
            reject!(
                response,
                status_of(&e),
                "The initial state was refused: {}",
                Explain(&e)
            );
        }
        let handle = self.new_handle();
        write_layout(plant.as_mut(), response);
        response.handle = handle;
        let created = plant.snapshot();
        let number = self.next_number;
        self.next_number += 1;
        self.plants.insert(
            handle,
            Entry {
                owner,
                number,
                plant,
                created,
            },
        );
    }

    fn destroy(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        let handle = request.handle;
        if self.owned(owner, handle).is_none() {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with handle {handle:#x} to destroy: {NO_SUCH_PLANT}"
            );
        }
        self.plants.remove(&handle);
    }

    fn reset(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        let handle = request.handle;
        let Some(entry) = self.owned(owner, handle) else {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with handle {handle:#x} to reset: {NO_SUCH_PLANT}"
            );
        };
        if let Err(e) = entry.plant.restore(&entry.created) {
            reject!(
                response,
                Status::Internal,
                "The plant could not be reset: {}",
                Explain(&e)
            );
        }
        write_layout(entry.plant.as_mut(), response);
    }

    fn save(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        let handle = request.handle;
        let Some(entry) = self.owned(owner, handle) else {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with handle {handle:#x} to save: {NO_SUCH_PLANT}"
            );
        };
        let d = entry.plant.description();
        let n = snapshot::encode(d, &entry.plant.snapshot(), &mut response.values);
        response.n_values = n as u32;
        response.t_s = entry.plant.time();
        write_counts(d, response);
    }

    fn restore(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        let handle = request.handle;
        let limits = self.limits;
        let Some(entry) = self.owned(owner, handle) else {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with handle {handle:#x} to restore: {NO_SUCH_PLANT}"
            );
        };
        let d = entry.plant.description();
        let n = (request.n_values as usize).min(MAX_BULK_VALUES);
        let s = match snapshot::decode(d, &request.values[..n]) {
            Ok(s) => s,
            Err(why) => reject!(response, Status::InvalidSnapshot, "The snapshot was refused: {why}"),
        };
        match s.method {
            Method::Dopri5 { rtol } if rtol < limits.min_rtol => reject!(
                response,
                Status::TooMuchWork,
                "The snapshot's tolerance {} is tighter than this server's limit of {}",
                Short(rtol),
                Short(limits.min_rtol)
            ),
            _ => {}
        }
        // Restore checks everything before it changes anything.
        if let Err(e) = entry.plant.restore(&s) {
            reject!(
                response,
                Status::InvalidSnapshot,
                "The snapshot was refused: {}",
                Explain(&e)
            );
        }
        let n_outputs = d.states.len() + d.outputs.len();
        entry.plant.all_outputs(&mut response.values[..n_outputs]);
        response.n_values = n_outputs as u32;
        response.t_s = entry.plant.time();
        write_counts(d, response);
    }

    fn batch_step(&mut self, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        let n = request.n_handles as usize;
        if n == 0 || n > MAX_BATCH {
            reject!(
                response,
                Status::InvalidArgument,
                "A batch holds 1 to {MAX_BATCH} plants but the request names {n}"
            );
        }
        let handles = &request.handles[..n];
        // Check everything first: a batch that cannot be stepped as a whole changes nothing.
        let (mut n_inputs, mut n_outputs) = (0usize, 0usize);
        for (k, handle) in handles.iter().enumerate() {
            if handles[..k].contains(handle) {
                reject!(
                    response,
                    Status::InvalidArgument,
                    "Plant {k} of the batch repeats handle {handle:#x}"
                );
            }
            let Some(entry) = self.plants.get(handle).filter(|e| e.owner == owner) else {
                reject!(
                    response,
                    Status::UnknownPlant,
                    "Plant {k} of the batch has handle {handle:#x}, which names no plant: {NO_SUCH_PLANT}"
                );
            };
            let d = entry.plant.description();
            n_inputs += d.inputs.len();
            n_outputs += d.states.len() + d.outputs.len();
        }
        let given = request.n_values as usize;
        if given != 0 && given != n_inputs {
            reject!(
                response,
                Status::InvalidArgument,
                "The batch's plants take {} together but the request carries {given}",
                Count(n_inputs, "input")
            );
        }
        if n_outputs > MAX_BULK_VALUES {
            reject!(
                response,
                Status::InvalidArgument,
                "The batch's plants have {} together but one reply carries at most {MAX_BULK_VALUES}",
                Count(n_outputs, "output")
            );
        }
        if let Some(i) = request.values[..given].iter().position(|v| !v.is_finite()) {
            reject!(
                response,
                Status::InvalidArgument,
                "Input value {i} of the batch is {}, which is not finite",
                Short(request.values[i])
            );
        }
        let limits = self.limits;
        let (mut at_in, mut at_out) = (0usize, 0usize);
        let mut first_failure: Option<usize> = None;
        // Internal integrator steps the batch's plants have taken so far.
        let mut work: u64 = 0;
        for (k, handle) in handles.iter().enumerate() {
            let entry = self.plants.get_mut(handle).expect("checked above");
            let plant = entry.plant.as_mut();
            let d = plant.description();
            let (ni, no) = (d.inputs.len(), d.states.len() + d.outputs.len());
            let mut one = StepRequest::new(StepKind::Step);
            one.h_s = request.h_s;
            if given != 0 {
                one.n_inputs = ni as u32;
                one.inputs[..ni].copy_from_slice(&request.values[at_in..at_in + ni]);
            }
            let mut out = StepResponse::answering(&one);
            if work >= limits.max_batch_steps {
                out.status = Status::TooMuchWork as u32;
                write_sentence(
                    &mut out.message,
                    format_args!(
                        "it was not stepped, as the plants before it took {work} internal steps, which reaches this server's limit of {} per batch; step it in another request",
                        limits.max_batch_steps
                    ),
                );
            } else {
                let before = internal_steps(plant);
                step_one(&limits, plant, &one, &mut out);
                work += internal_steps(plant).saturating_sub(before);
            }
            response.statuses[k] = out.status;
            response.times_s[k] = plant.time();
            if out.status == Status::Ok as u32 {
                response.values[at_out..at_out + no].copy_from_slice(&out.outputs[..no]);
            } else {
                let all = d.states.len() + d.outputs.len();
                plant.all_outputs(&mut response.values[at_out..at_out + all]);
                if first_failure.is_none() {
                    first_failure = Some(k);
                    response.status = out.status;
                    write_sentence(
                        &mut response.message,
                        format_args!("Plant {k} of the batch: {}", Uncapitalised(out.message())),
                    );
                }
            }
            at_in += if given != 0 { ni } else { 0 };
            at_out += no;
        }
        response.n_handles = n as u32;
        response.n_values = at_out as u32;
    }
}

/// Checks a step length against the arguments and the work limits; on refusal fills
/// `response` and returns true.
fn step_refused(limits: &Limits, plant: &dyn Plant, h: f64, response: &mut StepResponse) -> bool {
    let refuse = |response: &mut StepResponse, status: Status, args: core::fmt::Arguments<'_>| {
        response.status = status as u32;
        write_sentence(&mut response.message, args);
        true
    };
    if !(h.is_finite() && h > 0.0) {
        return refuse(
            response,
            Status::InvalidArgument,
            format_args!(
                "The step length must be a positive finite number of seconds but is {}",
                Short(h)
            ),
        );
    }
    if h > limits.max_step_s {
        return refuse(
            response,
            Status::TooMuchWork,
            format_args!(
                "The step of {} s is longer than this server's limit of {} s per request; split it into shorter steps",
                Short(h),
                Short(limits.max_step_s)
            ),
        );
    }
    if let Method::Rk4 { max_step } = plant.method()
        && h / max_step > limits.max_rk4_steps
    {
        return refuse(
            response,
            Status::TooMuchWork,
            format_args!(
                "The step of {} s takes more than {} internal steps of {} s, this server's limit per request",
                Short(h),
                Short(limits.max_rk4_steps),
                Short(max_step)
            ),
        );
    }
    false
}

/// The internal integrator steps (accepted and rejected) `plant` has taken.
fn internal_steps(plant: &dyn Plant) -> u64 {
    let s = plant.stats();
    s.accepted + s.rejected
}

/// A sentence continued after a colon: its first letter in lower case (unless the
/// first word is a name such as `J_xx` or an acronym).
struct Uncapitalised<'a>(&'a str);

impl core::fmt::Display for Uncapitalised<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let text = self.0;
        let first_word = text.split(' ').next().unwrap_or("");
        let plain_word = first_word.chars().skip(1).all(|c| c.is_ascii_lowercase());
        match text.chars().next() {
            Some(c) if c.is_ascii_uppercase() && plain_word => {
                write!(f, "{}{}", c.to_ascii_lowercase(), &text[1..])
            }
            _ => f.write_str(text),
        }
    }
}

/// One step of one plant, as the step service does it (used by batches).
fn step_one(limits: &Limits, plant: &mut dyn Plant, request: &StepRequest, response: &mut StepResponse) {
    let d = plant.description();
    if step_refused(limits, plant, request.h_s, response) {
        return;
    }
    let n = request.n_inputs as usize;
    let mut previous = [0.0; MAX_INPUTS];
    previous[..d.inputs.len()].copy_from_slice(plant.inputs());
    if n != 0
        && let Err(e) = plant.set_inputs(&request.inputs[..n])
    {
        reject!(response, status_of(&e), "The inputs were refused: {}", Explain(&e));
    }
    if let Err(e) = plant.step(request.h_s) {
        let _ = plant.set_inputs(&previous[..d.inputs.len()]);
        reject!(
            response,
            status_of(&e),
            "The step from t = {} s was undone: {}",
            Short(plant.time()),
            Explain(&e)
        );
    }
    let n_outputs = d.states.len() + d.outputs.len();
    plant.all_outputs(&mut response.outputs[..n_outputs]);
    response.n_outputs = n_outputs as u32;
    response.t_s = plant.time();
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
fn describe(request: &ControlRequest, response: &mut ControlResponse) {
    let name = match decode_name(&request.model) {
        Ok(n) => n,
        Err(e) => reject!(response, Status::InvalidArgument, "The model name {e}"),
    };
    let Some(entry) = models::find(name) else {
        reject!(
            response,
            Status::UnknownModel,
            "There is no model named \"{name}\" in the catalog"
        );
    };
    let d = entry.description;
    write_counts(d, response);
    let total = d.variable_count();
    let Some(placed) = d.locate(request.index as usize) else {
        reject!(
            response,
            Status::InvalidArgument,
            "The model {} has {}, so there is no variable {}",
            d.name,
            Count(total, "variable"),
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
