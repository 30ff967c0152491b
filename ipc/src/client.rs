//! The Rust client of the plant service: one [`Client`] over any [`Transport`].
//!
//! ```no_run
//! use attitude_ipc::{PlantClient, PlantSpec};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut client = PlantClient::connect("attitude/plant")?;
//! let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft").with("J_xx", 5000.0))?;
//! // Look variables up by name in the layout the server sent back.
//! let omega_x = plant.layout().output_index("omega_x").expect("an output");
//! let m_x = plant.layout().input_index("M_x").expect("an input");
//! let mut torque = vec![0.0; plant.layout().n_inputs()];
//! for _ in 0..1000 {
//!     torque[m_x] = -2000.0 * plant.outputs()[omega_x];
//!     client.step(&mut plant, &torque, 0.01)?; // 10 ms with the torque held
//! }
//! let snapshot = client.save(&plant)?;      // everything that determines its future
//! client.step(&mut plant, &torque, 0.01)?;
//! client.restore(&mut plant, &snapshot)?;  // back, bit for bit
//! client.destroy(plant)?;
//! # Ok(()) }
//! ```
//!
//! The [`Client`] builds every request, checks every response (its `seq` echoes the
//! request's, iceoryx2 #1905; its counts and handle are the plant's) and keeps each
//! [`PlantHandle`]'s latest outputs; a [`Transport`] only carries a request and
//! waits for its response. [`PlantClient`] is the client over [`LocalTransport`], the
//! server's request-response services on this host; with the `zenoh` feature,
//! `attitude_ipc::zenoh::ZenohClient` is the one over Zenoh, for a server on another
//! host.
//!
//! Every request has a deadline ([`ClientOptions::deadline`]); after it the
//! transport says so ([`TransportError::Deadline`]) and a restarted server is found
//! by the next request (the plants are gone with the old server: create them again,
//! and restore a saved snapshot to continue). The deadline travels with the request:
//! a server that takes it up later (it was stopped, say) drops it unstepped.
//!
//! Steps are idempotent: each names the plant time it starts from (the time of the
//! plant's last reply, [`PlantHandle::time_s`]). After a failed request a client may
//! simply step again: if the first request was carried out after all, the second is
//! refused with [`Status::WrongStartTime`] and the handle takes the plant's time and
//! outputs from that reply (it is resynced), so no step is ever taken twice. A step
//! allocates nothing in this crate.

// The errors carry the server's sentence inline (256 B) so they stay `Copy` and a
// failed step allocates nothing; returning them by value is the price.
#![allow(clippy::result_large_err)]
use std::time::Duration;

use crate::client_error::{ConnectError, Rejection, RequestError, TransportError};
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, MAX_INPUTS, MAX_OVERRIDES, NamedValue,
    Status, StepKind, StepRequest, StepResponse, encode_name,
};
use crate::service::WaitMode;

mod local;
mod plant;
mod transport;

pub use local::LocalTransport;
pub use plant::{PlantHandle, PlantLayout, PlantSpec, Snapshot, VariableInfo};
pub use transport::Transport;

/// How a client connects and waits.
#[derive(Debug, Clone, PartialEq)]
pub struct ClientOptions {
    /// Longest wait for one response before giving up (> 0).
    pub deadline: Duration,
    /// Longest wait for the services and their server to appear at connect.
    pub connect_timeout: Duration,
    /// How to wait for a response.
    pub wait: WaitMode,
    /// Hybrid: spin this long before blocking (long enough for a round trip with a
    /// spinning server, short enough not to crowd a small machine).
    pub spin: Duration,
    /// Busy poll: spin this long, then sleep between polls (a sixteenth of the wait so
    /// far, 10 us to 1 ms), so that a client waiting for a long request, or for a
    /// descheduled server, does not take the cores the server needs.
    pub yield_after: Duration,
    /// Busy poll: ring the server's doorbell if no response came within this long
    /// (a blocking or hybrid server may be asleep).
    pub nudge_after: Duration,
    /// iceoryx2 prefix; `None` for the user's own session prefix. Must be the server's.
    pub iox2_prefix: Option<String>,
}

impl Default for ClientOptions {
    fn default() -> Self {
        ClientOptions {
            deadline: Duration::from_secs(1),
            connect_timeout: Duration::from_secs(10),
            wait: WaitMode::BusyPoll,
            spin: Duration::from_micros(20),
            yield_after: Duration::from_micros(50),
            nudge_after: Duration::from_micros(50),
            iox2_prefix: None,
        }
    }
}

/// A connection to a plant server over the transport `T`: the lockstep protocol,
/// written once for every transport.
pub struct Client<T: Transport> {
    transport: T,
    seq: u64,
    step_request: StepRequest,
    step_response: StepResponse,
    control_request: Box<ControlRequest>,
    control_response: Box<ControlResponse>,
    /// Internal integrator steps the last reply says its request took.
    last_work_steps: u32,
}

/// A connection to the plant server on this host (iceoryx2 request-response).
pub type PlantClient = Client<LocalTransport>;

impl Client<LocalTransport> {
    /// Connects to the server on `service` with default options.
    pub fn connect(service: &str) -> Result<Self, ConnectError> {
        Self::connect_with(service, ClientOptions::default())
    }

    /// Connects to the server on `service`, waiting up to `options.connect_timeout` for
    /// its services and the server to appear (a server started at the same time as the
    /// client may not be up yet).
    pub fn connect_with(service: &str, options: ClientOptions) -> Result<Self, ConnectError> {
        LocalTransport::connect(service, options).map(Client::new)
    }

    /// Connects again to the same service with the same options (after the server was
    /// restarted: the plants of the old server are gone).
    pub fn reconnect(&mut self) -> Result<(), ConnectError> {
        let t = &self.transport;
        *self = Self::connect_with(t.service(), t.options().clone())?;
        Ok(())
    }

    /// The options in force.
    pub fn options(&self) -> &ClientOptions {
        self.transport.options()
    }
}

impl<T: Transport> Client<T> {
    /// A client over `transport`.
    pub fn new(transport: T) -> Self {
        Client {
            transport,
            seq: 0,
            step_request: StepRequest::new(StepKind::Step),
            step_response: StepResponse::answering(&StepRequest::new(StepKind::Step)),
            control_request: Box::new(ControlRequest::new(ControlKind::Create)),
            control_response: Box::new(ControlResponse::answering(&ControlRequest::new(ControlKind::Create))),
            last_work_steps: 0,
        }
    }

    /// The transport.
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// Internal integrator steps (accepted and rejected) the last answered request
    /// took on the server; its budget is [`PlantHandle::work_budget_steps`].
    pub fn last_work_steps(&self) -> u32 {
        self.last_work_steps
    }

    /// Changes the per-request deadline (> 0).
    pub fn set_deadline(&mut self, deadline: Duration) {
        self.transport.set_deadline(deadline);
    }

    /// Creates a plant as `spec` says. The handle carries the layout and the outputs
    /// at the start time.
    pub fn create_plant(&mut self, spec: &PlantSpec<'_>) -> Result<PlantHandle, RequestError> {
        at_most("named values", spec.overrides.len(), MAX_OVERRIDES)?;
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::Create);
        r.model = encode_name(spec.model).map_err(|e| RequestError::NameTooLong { len: e.len })?;
        for (slot, (name, value)) in r.overrides.iter_mut().zip(&spec.overrides) {
            *slot = NamedValue {
                name: encode_name(name).map_err(|e| RequestError::NameTooLong { len: e.len })?,
                value: *value,
            };
        }
        r.n_overrides = spec.overrides.len() as u32;
        if let Some(x) = spec.initial_state {
            at_most("initial state values", x.len(), MAX_BULK_VALUES)?;
            r.values[..x.len()].copy_from_slice(x);
            r.n_values = x.len() as u32;
        }
        r.rtol = spec.rtol.unwrap_or(0.0);
        self.control_exchange()?;
        Ok(PlantHandle::from_layout_reply(&self.control_response, spec.model)?)
    }

    /// Drives a plant another client created, by its `handle` and `model` name: a
    /// controller process handed the handle of a plant (an `attitude campaign`'s
    /// external controller, say). The layout comes from one Describe request per
    /// variable, the time and outputs from a GetOutputs request. A server answers a
    /// handle of another client's plant as one of no plant, so this reaches only
    /// plants the server lets this client drive (the campaign's plant service lets
    /// its controller drive its one plant). The attached handle does not know the
    /// values the plant was created with: its [`PlantHandle::start_values`] are the
    /// model's start values as Describe gives them.
    pub fn attach(&mut self, handle: u64, model: &str) -> Result<PlantHandle, RequestError> {
        // With the handle, the server refuses it unless the plant is of this model.
        let first = self.describe_raw(model, 0, handle)?;
        let counts = [first.n_parameters, first.n_inputs, first.n_states, first.n_outputs].map(|n| n as usize);
        let n: usize = counts.iter().sum();
        let mut names = Vec::with_capacity(n);
        let mut types = Vec::with_capacity(n);
        let mut start_values = Vec::with_capacity(n);
        for index in 0..n {
            let r = self.describe_raw(model, index as u32, 0)?;
            names.push(
                crate::payload::decode_name(&r.names[0])
                    .map_err(|_| TransportError::Malformed)?
                    .to_string(),
            );
            types.push(r.types[0]);
            start_values.push(r.values[0]);
        }
        let mut plant = PlantHandle::attached(handle, model, names, types, counts, start_values)?;
        let model_outputs = plant.layout().n_outputs();
        match self.get_outputs(&mut plant) {
            // The one thing a reply tells of the plant's model: how many outputs it has.
            Err(RequestError::Transport(TransportError::Malformed))
                if self.step_response.n_outputs as usize != model_outputs =>
            {
                return Err(RequestError::OtherModel {
                    outputs: self.step_response.n_outputs as usize,
                    model_outputs,
                });
            }
            result => result?,
        };
        plant.set_work_budget_steps(self.step_response.work_budget_steps);
        Ok(plant)
    }

    /// A Describe request's reply, checked for its status only; a `handle` other than
    /// 0 asks the server to refuse unless that plant is of `model`.
    fn describe_raw(&mut self, model: &str, index: u32, handle: u64) -> Result<&ControlResponse, RequestError> {
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::Describe);
        r.handle = handle;
        r.model = encode_name(model).map_err(|e| RequestError::NameTooLong { len: e.len })?;
        r.index = index;
        self.control_exchange()?;
        Ok(&self.control_response)
    }

    /// Holds `inputs` over `h_s` seconds and advances `plant` from the time of its
    /// last reply; returns all outputs at the new time (states, then calculated
    /// outputs). If the plant has left that time (an earlier request, whose reply was
    /// lost, was carried out), the step is refused ([`Status::WrongStartTime`]) and
    /// `plant` takes the time and outputs the server has: step again from there.
    /// Allocates nothing itself.
    pub fn step<'h>(
        &mut self,
        plant: &'h mut PlantHandle,
        inputs: &[f64],
        h_s: f64,
    ) -> Result<&'h [f64], RequestError> {
        self.step_kind(plant, StepKind::Step, inputs, h_s)
    }

    /// Sets `inputs` without stepping; returns the outputs (which may depend on them).
    pub fn set_inputs<'h>(&mut self, plant: &'h mut PlantHandle, inputs: &[f64]) -> Result<&'h [f64], RequestError> {
        self.step_kind(plant, StepKind::SetInputs, inputs, 0.0)
    }

    /// Fetches the outputs at the current time without changing anything.
    pub fn get_outputs<'h>(&mut self, plant: &'h mut PlantHandle) -> Result<&'h [f64], RequestError> {
        self.step_kind(plant, StepKind::GetOutputs, &[], 0.0)
    }

    fn step_kind<'h>(
        &mut self,
        plant: &'h mut PlantHandle,
        kind: StepKind,
        inputs: &[f64],
        h_s: f64,
    ) -> Result<&'h [f64], RequestError> {
        at_most("inputs", inputs.len(), MAX_INPUTS)?;
        let r = &mut self.step_request;
        r.kind = kind as u32;
        r.handle = plant.handle();
        r.t_start_s = plant.time_s();
        r.h_s = h_s;
        // The transport sets it from its own deadline.
        r.deadline_ns = 0;
        r.n_inputs = inputs.len() as u32;
        r.inputs[..inputs.len()].copy_from_slice(inputs);
        self.step_exchange()?;
        let resp = &self.step_response;
        self.last_work_steps = resp.work_steps;
        let resync = resp.status == Status::WrongStartTime as u32;
        if resp.status != Status::Ok as u32 && !resync {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        if resp.handle != plant.handle() {
            return Err(TransportError::Malformed.into());
        }
        plant.set_outputs(resp.t_s, resp.outputs())?;
        if resync {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        Ok(plant.outputs())
    }

    /// Steps every plant of `plants` by `h_s` in one request, each from the time of its
    /// last reply and with its own inputs (`inputs[k]`, or the current inputs if
    /// `inputs` is empty). On a refusal of one plant the others are still stepped; the
    /// error names the first. Every plant takes the time and outputs the reply has
    /// for it, stepped or not (a plant refused with [`Status::WrongStartTime`] is so
    /// resynced).
    pub fn batch_step(
        &mut self,
        plants: &mut [&mut PlantHandle],
        inputs: &[&[f64]],
        h_s: f64,
    ) -> Result<(), RequestError> {
        if plants.is_empty() || plants.len() > MAX_BATCH {
            return Err(RequestError::Count {
                what: "plants in a batch",
                got: plants.len(),
                want: MAX_BATCH,
            });
        }
        if !inputs.is_empty() && inputs.len() != plants.len() {
            return Err(RequestError::Count {
                what: "input vectors",
                got: inputs.len(),
                want: plants.len(),
            });
        }
        self.fill_batch(plants, inputs, h_s)?;
        self.control_exchange_any_status()?;
        self.take_batch_reply(plants)
    }

    /// The batch request: the plants' handles and their inputs in turn.
    fn fill_batch(&mut self, plants: &[&mut PlantHandle], inputs: &[&[f64]], h_s: f64) -> Result<(), RequestError> {
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::BatchStep);
        r.h_s = h_s;
        r.n_handles = plants.len() as u32;
        let mut at = 0;
        for (k, p) in plants.iter().enumerate() {
            r.handles[k] = p.handle();
            r.start_times_s[k] = p.time_s();
            if let Some(u) = inputs.get(k) {
                at_most("batch inputs", at + u.len(), MAX_BULK_VALUES)?;
                r.values[at..at + u.len()].copy_from_slice(u);
                at += u.len();
            }
        }
        r.n_values = at as u32;
        Ok(())
    }

    /// Every plant's outputs and time from the batch reply (also those of a batch with
    /// a refused plant: the others were stepped), then the first refusal if any.
    fn take_batch_reply(&mut self, plants: &mut [&mut PlantHandle]) -> Result<(), RequestError> {
        let resp = &*self.control_response;
        self.last_work_steps = resp.work_steps;
        let rejected = resp.status != Status::Ok as u32;
        if resp.n_handles as usize != plants.len() {
            return Err(if rejected {
                RequestError::Rejected(Rejection::new(resp.status, &resp.message))
            } else {
                TransportError::Malformed.into()
            });
        }
        let mut at = 0;
        for (k, p) in plants.iter_mut().enumerate() {
            let n = p.layout().n_outputs();
            if at + n > MAX_BULK_VALUES {
                return Err(TransportError::Malformed.into());
            }
            p.set_outputs(resp.times_s[k], &resp.values[at..at + n])?;
            at += n;
        }
        if rejected {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        Ok(())
    }

    /// Destroys `plant` on the server.
    pub fn destroy(&mut self, plant: PlantHandle) -> Result<(), RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Destroy);
        self.control_request.handle = plant.handle();
        self.control_exchange()
    }

    /// Puts `plant` back to the state it was created in.
    pub fn reset(&mut self, plant: &mut PlantHandle) -> Result<(), RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Reset);
        self.control_request.handle = plant.handle();
        self.control_exchange()?;
        *plant = PlantHandle::from_layout_reply(&self.control_response, plant.model())?;
        Ok(())
    }

    /// Saves everything that determines `plant`'s future.
    pub fn save(&mut self, plant: &PlantHandle) -> Result<Snapshot, RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Save);
        self.control_request.handle = plant.handle();
        self.control_exchange()?;
        let resp = &*self.control_response;
        Ok(Snapshot {
            model: plant.model().to_string(),
            time_s: resp.t_s,
            words: resp.values().to_vec(),
        })
    }

    /// Restores `plant` from `snapshot` (saved from a plant of the same model, on this
    /// server or another); the plant then continues bit for bit as the saved one would.
    pub fn restore(&mut self, plant: &mut PlantHandle, snapshot: &Snapshot) -> Result<(), RequestError> {
        at_most("snapshot words", snapshot.words.len(), MAX_BULK_VALUES)?;
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::Restore);
        r.handle = plant.handle();
        r.n_values = snapshot.words.len() as u32;
        r.values[..snapshot.words.len()].copy_from_slice(&snapshot.words);
        self.control_exchange()?;
        let resp = &*self.control_response;
        plant.set_outputs(resp.t_s, resp.values())?;
        Ok(())
    }

    /// Describes variable `index` of `model` (parameters, inputs, states, outputs in
    /// that order).
    pub fn describe(&mut self, model: &str, index: u32) -> Result<VariableInfo, RequestError> {
        let resp = self.describe_raw(model, index, 0)?;
        let mut fields = resp.message().splitn(5, '\t');
        let mut next = || fields.next().unwrap_or("").to_string();
        let (name, unit, group, ty, description) = (next(), next(), next(), next(), next());
        let [start, min, max] = [resp.values[0], resp.values[1], resp.values[2]];
        Ok(VariableInfo {
            name,
            unit,
            group,
            ty,
            description,
            start,
            min,
            max,
            truncated: resp.truncated != 0,
        })
    }

    /// Sends `request` on the step service as it is (its `seq` and wake fields are
    /// replaced, and a `deadline_ns` of 0 becomes the transport's deadline) and
    /// returns the response, whatever its status: for tools and tests that need to
    /// send malformed requests.
    pub fn raw_step(&mut self, request: &StepRequest) -> Result<StepResponse, TransportError> {
        self.step_request = *request;
        self.step_exchange()?;
        Ok(self.step_response)
    }

    /// As [`Client::raw_step`], on the control service.
    pub fn raw_control(&mut self, request: &ControlRequest) -> Result<&ControlResponse, TransportError> {
        *self.control_request = *request;
        self.control_exchange_any_status()?;
        Ok(&self.control_response)
    }

    fn next_seq(&mut self) -> u64 {
        self.seq = self.seq.wrapping_add(1);
        self.seq
    }

    fn step_exchange(&mut self) -> Result<(), TransportError> {
        let seq = self.next_seq();
        self.step_request.seq = seq;
        self.transport.step(&mut self.step_request, &mut self.step_response)?;
        check_seq(seq, self.step_response.seq)
    }

    fn control_exchange_any_status(&mut self) -> Result<(), TransportError> {
        let seq = self.next_seq();
        self.control_request.seq = seq;
        self.transport
            .control(&mut self.control_request, &mut self.control_response)?;
        check_seq(seq, self.control_response.seq)
    }

    fn control_exchange(&mut self) -> Result<(), RequestError> {
        self.control_exchange_any_status()?;
        let resp = &*self.control_response;
        if resp.status != Status::Ok as u32 {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        Ok(())
    }
}

/// Refuses more than `want` of `what` before anything is sent.
fn at_most(what: &'static str, got: usize, want: usize) -> Result<(), RequestError> {
    if got <= want {
        Ok(())
    } else {
        Err(RequestError::Count { what, got, want })
    }
}

fn check_seq(sent: u64, received: u64) -> Result<(), TransportError> {
    if sent == received {
        Ok(())
    } else {
        Err(TransportError::SeqMismatch { sent, received })
    }
}
