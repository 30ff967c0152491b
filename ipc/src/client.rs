//! The Rust client of the plant service.
//!
//! ```no_run
//! use attitude_ipc::{ClientOptions, PlantClient, PlantSpec};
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
//! Every request has a deadline ([`ClientOptions::deadline`]): iceoryx2 has no
//! request timeout and does not notice a crashed server by itself (the pending
//! response stays "connected"), so on expiry the client removes dead nodes'
//! resources (`try_cleanup_dead_nodes`) and returns [`TransportError::Deadline`];
//! a restarted server is then found by the next request (the plants are gone with
//! the old server: create them again, and restore a saved snapshot to continue).
//! Every response must echo the request's `seq` (iceoryx2 #1905).
//!
//! How the client waits is [`ClientOptions::wait`]: busy polling for the lowest
//! latency (it rings the server's doorbell if no answer comes within
//! [`ClientOptions::nudge_after`], in case the server sleeps); blocking, which rings
//! the doorbell and sleeps on its own wake event; or the hybrid, which spins for
//! [`ClientOptions::spin`] and then blocks. A step allocates nothing in this crate
//! (iceoryx2 0.10 itself allocates one small `Rc` per loan; `tests/no_allocation.rs`
//! pins that).

// The errors carry the server's sentence inline (256 B) so they stay `Copy` and a
// failed step allocates nothing; returning them by value is the price.
#![allow(clippy::result_large_err)]
use std::fmt::Debug;
use std::hash::BuildHasher;
use std::time::{Duration, Instant};

use iceoryx2::port::client::Client;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use crate::client_error::{ConnectError, Rejection, RequestError, TransportError};
use crate::payload::{
    ControlKind, ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, MAX_INPUTS, MAX_OUTPUTS, MAX_OVERRIDES,
    NamedValue, Status, StepKind, StepRequest, StepResponse, Wake, decode_name, encode_name,
};
use crate::service::{
    ControlClientPort, StepClientPort, WaitMode, control_service_name, create_node, resolve_session, server_wake_name,
    step_service_name, wake_service_name,
};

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
    /// Busy poll: spin this long before yielding the CPU between polls (so a client
    /// waiting on a descheduled server does not starve it on a small machine).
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
            yield_after: Duration::from_micros(200),
            nudge_after: Duration::from_micros(50),
            iox2_prefix: None,
        }
    }
}

/// The variables of a plant's model by name, in the one group order of the catalog
/// (parameters, inputs, states, outputs), as the create reply carried them.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantLayout {
    names: Vec<String>,
    types: Vec<u8>,
    counts: [usize; 4],
}

impl PlantLayout {
    /// Every variable name: parameters, inputs, states, outputs.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Every variable's type code in layout order ([`crate::payload::VARIABLE_REAL`],
    /// `VARIABLE_INTEGER`, `VARIABLE_BOOLEAN`): every value travels as f64, an
    /// Integer holding an integral value and a Boolean 0 or 1.
    pub fn types(&self) -> &[u8] {
        &self.types
    }
    /// Number of parameters.
    pub fn n_parameters(&self) -> usize {
        self.counts[0]
    }
    /// Number of inputs (a step takes this many).
    pub fn n_inputs(&self) -> usize {
        self.counts[1]
    }
    /// Number of states (the first outputs of a step).
    pub fn n_states(&self) -> usize {
        self.counts[2]
    }
    /// Number of calculated outputs (after the states).
    pub fn n_calculated_outputs(&self) -> usize {
        self.counts[3]
    }
    /// Number of values a step returns: states, then calculated outputs.
    pub fn n_outputs(&self) -> usize {
        self.counts[2] + self.counts[3]
    }
    fn group(&self, g: usize) -> &[String] {
        let start: usize = self.counts[..g].iter().sum();
        &self.names[start..start + self.counts[g]]
    }
    /// The index of parameter `name` among the parameters.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.group(0).iter().position(|n| n == name)
    }
    /// The index of input `name` in a step's inputs.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.group(1).iter().position(|n| n == name)
    }
    /// The index of state or output `name` in a step's outputs.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.group(2)
            .iter()
            .position(|n| n == name)
            .or_else(|| self.group(3).iter().position(|n| n == name).map(|i| self.counts[2] + i))
    }
    /// The names of a step's outputs: states, then calculated outputs.
    pub fn output_names(&self) -> &[String] {
        let start = self.counts[0] + self.counts[1];
        &self.names[start..start + self.n_outputs()]
    }
    /// The names of a step's inputs.
    pub fn input_names(&self) -> &[String] {
        self.group(1)
    }
}

/// One plant on the server, with its latest outputs.
#[derive(Debug, Clone)]
pub struct PlantHandle {
    handle: u64,
    model: String,
    layout: PlantLayout,
    start_values: Vec<f64>,
    time_s: f64,
    outputs: [f64; MAX_OUTPUTS],
}

impl PlantHandle {
    /// The server's handle of this plant (unguessable; it is the capability to drive it).
    pub fn handle(&self) -> u64 {
        self.handle
    }
    /// The model name.
    pub fn model(&self) -> &str {
        &self.model
    }
    /// The variables by name.
    pub fn layout(&self) -> &PlantLayout {
        &self.layout
    }
    /// Every variable's value when the plant was created (or last reset), in layout order.
    pub fn start_values(&self) -> &[f64] {
        &self.start_values
    }
    /// Plant time of the latest outputs [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// The latest outputs: states, then calculated outputs, in their units.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs[..self.layout.n_outputs()]
    }
    /// The latest value of state or output `name`.
    pub fn output(&self, name: &str) -> Option<f64> {
        self.layout.output_index(name).map(|i| self.outputs[i])
    }

    /// Takes a step's outputs (for transports other than [`PlantClient`]); refuses a
    /// count that is not the layout's.
    pub(crate) fn set_outputs(&mut self, time_s: f64, outputs: &[f64]) -> Result<(), ()> {
        let n = self.layout.n_outputs();
        if outputs.len() != n {
            return Err(());
        }
        self.outputs[..n].copy_from_slice(outputs);
        self.time_s = time_s;
        Ok(())
    }
}

/// What a plant is created with.
#[derive(Debug, Clone, Default)]
pub struct PlantSpec<'a> {
    /// Catalog name of the model.
    pub model: &'a str,
    /// Parameters, initial states and initial inputs by name, applied in order.
    pub overrides: Vec<(&'a str, f64)>,
    /// A full initial state in description order, applied after the overrides.
    pub initial_state: Option<&'a [f64]>,
    /// Relative integration tolerance; `None` keeps the model's default.
    pub rtol: Option<f64>,
}

impl<'a> PlantSpec<'a> {
    /// A plant of `model` at its defaults.
    pub fn model(model: &'a str) -> Self {
        PlantSpec {
            model,
            ..PlantSpec::default()
        }
    }
    /// The same with `name` set to `value`.
    pub fn with(mut self, name: &'a str, value: f64) -> Self {
        self.overrides.push((name, value));
        self
    }
}

/// A saved plant state: opaque words to keep and send back ([`crate::snapshot`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The model it was saved from.
    pub model: String,
    /// Plant time when saved [s].
    pub time_s: f64,
    /// The words.
    pub words: Vec<f64>,
}

/// What a Describe request told about one variable.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// `parameter`, `input`, `state` or `output`.
    pub group: String,
    /// `Real`, `Integer` or `Boolean`.
    pub ty: String,
    /// Smallest admissible value (-inf when unbounded).
    pub min: f64,
    /// Largest admissible value (+inf when unbounded).
    pub max: f64,
    /// One sentence (cut if `truncated`).
    pub description: String,
    /// Start value.
    pub start: f64,
    /// The description was cut to fit the message.
    pub truncated: bool,
}

/// A connection to a plant server.
pub struct PlantClient {
    // Field order is drop order: the ports go before the node that owns them.
    step_port: StepClientPort,
    control_port: ControlClientPort,
    doorbell: Option<Notifier<ipc::Service>>,
    wake: Option<(Listener<ipc::Service>, u64)>,
    node: Node<ipc::Service>,
    service: String,
    options: ClientOptions,
    seq: u64,
    step_request: StepRequest,
    step_response: StepResponse,
    control_request: Box<ControlRequest>,
    control_response: Box<ControlResponse>,
}

impl PlantClient {
    /// Connects to the server on `service` with default options.
    pub fn connect(service: &str) -> Result<Self, ConnectError> {
        Self::connect_with(service, ClientOptions::default())
    }

    /// Connects to the server on `service`, waiting up to `options.connect_timeout` for
    /// its services and the server to appear (a server started at the same time as the
    /// client may not be up yet).
    pub fn connect_with(service: &str, options: ClientOptions) -> Result<Self, ConnectError> {
        let err = |s: String| ConnectError(s);
        if options.deadline.is_zero() {
            return Err(err("the deadline must be longer than zero".into()));
        }
        let session = resolve_session(options.iox2_prefix.as_deref()).map_err(err)?;
        let node = create_node(&session, "attitude-plant-client").map_err(err)?;
        let start = Instant::now();
        let step_service =
            open_service::<StepRequest, StepResponse>(&node, &step_service_name(service), &options, start)?;
        let control_service =
            open_service::<ControlRequest, ControlResponse>(&node, &control_service_name(service), &options, start)?;
        while step_service.dynamic_config().number_of_servers() == 0
            || control_service.dynamic_config().number_of_servers() == 0
        {
            if start.elapsed() >= options.connect_timeout {
                return Err(no_server(service, start.elapsed()));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let port_error = |e: &dyn Debug| {
            err(format!(
                "the client port could not be created ({e:?}); the server may be at its --max-clients"
            ))
        };
        let step_port = step_service.client_builder().create().map_err(|e| port_error(&e))?;
        let control_port = control_service.client_builder().create().map_err(|e| port_error(&e))?;
        let doorbell = ServiceName::new(&server_wake_name(service))
            .ok()
            .and_then(|name| node.service_builder(&name).event().open().ok())
            .and_then(|event| event.notifier_builder().create().ok());
        let wake = if options.wait == WaitMode::BusyPoll {
            None
        } else {
            Some(create_wake(&node, service)?)
        };
        Ok(PlantClient {
            step_port,
            control_port,
            doorbell,
            wake,
            node,
            service: service.to_string(),
            options,
            seq: 0,
            step_request: StepRequest::new(StepKind::Step),
            step_response: StepResponse::answering(&StepRequest::new(StepKind::Step)),
            control_request: Box::new(ControlRequest::new(ControlKind::Create)),
            control_response: Box::new(ControlResponse::answering(&ControlRequest::new(ControlKind::Create))),
        })
    }

    /// Connects again to the same service with the same options (after the server was
    /// restarted: the plants of the old server are gone).
    pub fn reconnect(&mut self) -> Result<(), ConnectError> {
        *self = Self::connect_with(&self.service, self.options.clone())?;
        Ok(())
    }

    /// The options in force.
    pub fn options(&self) -> &ClientOptions {
        &self.options
    }

    /// Changes the per-request deadline (> 0).
    pub fn set_deadline(&mut self, deadline: Duration) {
        self.options.deadline = deadline.max(Duration::from_micros(1));
    }

    /// Creates a plant as `spec` says. The handle carries the layout and the outputs
    /// at the start time.
    pub fn create_plant(&mut self, spec: &PlantSpec<'_>) -> Result<PlantHandle, RequestError> {
        if spec.overrides.len() > MAX_OVERRIDES {
            return Err(RequestError::Count {
                what: "named values",
                got: spec.overrides.len(),
                want: MAX_OVERRIDES,
            });
        }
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
            if x.len() > MAX_BULK_VALUES {
                return Err(RequestError::Count {
                    what: "initial state values",
                    got: x.len(),
                    want: MAX_BULK_VALUES,
                });
            }
            r.values[..x.len()].copy_from_slice(x);
            r.n_values = x.len() as u32;
        }
        r.rtol = spec.rtol.unwrap_or(0.0);
        self.control_exchange()?;
        self.handle_from_layout(spec.model)
    }

    fn handle_from_layout(&self, model: &str) -> Result<PlantHandle, RequestError> {
        handle_from_create(&self.control_response, model)
    }

    /// Holds `inputs` over `h_s` seconds and advances `plant`; returns all outputs at
    /// the new time (states, then calculated outputs). Allocates nothing itself.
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
        if inputs.len() > MAX_INPUTS {
            return Err(RequestError::Count {
                what: "inputs",
                got: inputs.len(),
                want: MAX_INPUTS,
            });
        }
        let r = &mut self.step_request;
        r.kind = kind as u32;
        r.handle = plant.handle;
        r.h_s = h_s;
        r.n_inputs = inputs.len() as u32;
        r.inputs[..inputs.len()].copy_from_slice(inputs);
        self.step_exchange()?;
        let resp = &self.step_response;
        if resp.status != Status::Ok as u32 {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        let n = plant.layout.n_outputs();
        if resp.n_outputs as usize != n || resp.handle != plant.handle {
            return Err(TransportError::Malformed.into());
        }
        plant.outputs[..n].copy_from_slice(&resp.outputs[..n]);
        plant.time_s = resp.t_s;
        Ok(plant.outputs())
    }

    /// Steps every plant of `plants` by `h_s` in one request, each with its own
    /// inputs (`inputs[k]`, or the current inputs if `inputs` is empty). On a refusal
    /// of one plant the others are still stepped; the error names the first.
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
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::BatchStep);
        r.h_s = h_s;
        r.n_handles = plants.len() as u32;
        let mut at = 0;
        for (k, p) in plants.iter().enumerate() {
            r.handles[k] = p.handle;
            if let Some(u) = inputs.get(k) {
                if at + u.len() > MAX_BULK_VALUES {
                    return Err(RequestError::Count {
                        what: "batch inputs",
                        got: at + u.len(),
                        want: MAX_BULK_VALUES,
                    });
                }
                r.values[at..at + u.len()].copy_from_slice(u);
                at += u.len();
            }
        }
        r.n_values = at as u32;
        self.control_exchange_any_status()?;
        let resp = &*self.control_response;
        if resp.n_handles as usize != plants.len() {
            return Err(if resp.status != Status::Ok as u32 {
                RequestError::Rejected(Rejection::new(resp.status, &resp.message))
            } else {
                TransportError::Malformed.into()
            });
        }
        let mut at = 0;
        for (k, p) in plants.iter_mut().enumerate() {
            let n = p.layout.n_outputs();
            if at + n > MAX_BULK_VALUES {
                return Err(TransportError::Malformed.into());
            }
            p.outputs[..n].copy_from_slice(&resp.values[at..at + n]);
            p.time_s = resp.times_s[k];
            at += n;
        }
        if resp.status != Status::Ok as u32 {
            return Err(RequestError::Rejected(Rejection::new(resp.status, &resp.message)));
        }
        Ok(())
    }

    /// Destroys `plant` on the server.
    pub fn destroy(&mut self, plant: PlantHandle) -> Result<(), RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Destroy);
        self.control_request.handle = plant.handle;
        self.control_exchange()
    }

    /// Puts `plant` back to the state it was created in.
    pub fn reset(&mut self, plant: &mut PlantHandle) -> Result<(), RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Reset);
        self.control_request.handle = plant.handle;
        self.control_exchange()?;
        *plant = self.handle_from_layout(&plant.model)?;
        Ok(())
    }

    /// Saves everything that determines `plant`'s future.
    pub fn save(&mut self, plant: &PlantHandle) -> Result<Snapshot, RequestError> {
        *self.control_request = ControlRequest::new(ControlKind::Save);
        self.control_request.handle = plant.handle;
        self.control_exchange()?;
        let resp = &*self.control_response;
        Ok(Snapshot {
            model: plant.model.clone(),
            time_s: resp.t_s,
            words: resp.values().to_vec(),
        })
    }

    /// Restores `plant` from `snapshot` (saved from a plant of the same model, on this
    /// server or another); the plant then continues bit for bit as the saved one would.
    pub fn restore(&mut self, plant: &mut PlantHandle, snapshot: &Snapshot) -> Result<(), RequestError> {
        if snapshot.words.len() > MAX_BULK_VALUES {
            return Err(RequestError::Count {
                what: "snapshot words",
                got: snapshot.words.len(),
                want: MAX_BULK_VALUES,
            });
        }
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::Restore);
        r.handle = plant.handle;
        r.n_values = snapshot.words.len() as u32;
        r.values[..snapshot.words.len()].copy_from_slice(&snapshot.words);
        self.control_exchange()?;
        let resp = &*self.control_response;
        let n = plant.layout.n_outputs();
        if resp.n_values as usize != n {
            return Err(TransportError::Malformed.into());
        }
        plant.outputs[..n].copy_from_slice(&resp.values[..n]);
        plant.time_s = resp.t_s;
        Ok(())
    }

    /// Describes variable `index` of `model` (parameters, inputs, states, outputs in
    /// that order).
    pub fn describe(&mut self, model: &str, index: u32) -> Result<VariableInfo, RequestError> {
        let r = &mut *self.control_request;
        *r = ControlRequest::new(ControlKind::Describe);
        r.model = encode_name(model).map_err(|e| RequestError::NameTooLong { len: e.len })?;
        r.index = index;
        self.control_exchange()?;
        let resp = &*self.control_response;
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
    /// replaced) and returns the response, whatever its status: for tools and tests
    /// that need to send malformed requests.
    pub fn raw_step(&mut self, request: &StepRequest) -> Result<StepResponse, TransportError> {
        self.step_request = *request;
        self.step_exchange()?;
        Ok(self.step_response)
    }

    /// As [`PlantClient::raw_step`], on the control service.
    pub fn raw_control(&mut self, request: &ControlRequest) -> Result<&ControlResponse, TransportError> {
        *self.control_request = *request;
        self.control_exchange_any_status()?;
        Ok(&self.control_response)
    }

    fn wake_field(&self) -> Wake {
        match &self.wake {
            Some((_, tag)) => Wake {
                wake: 1,
                reserved: 0,
                client_tag: *tag,
            },
            None => Wake::default(),
        }
    }

    fn next_seq(&mut self) -> u64 {
        self.seq = self.seq.wrapping_add(1);
        self.seq
    }

    fn step_exchange(&mut self) -> Result<(), TransportError> {
        let seq = self.next_seq();
        self.step_request.seq = seq;
        self.step_request.wake = self.wake_field();
        let mut waiter = Waiter {
            node: &self.node,
            doorbell: self.doorbell.as_ref(),
            wake: self.wake.as_ref().map(|w| &w.0),
            options: &self.options,
        };
        exchange(
            &self.step_port,
            &self.step_request,
            &mut self.step_response,
            &mut waiter,
        )?;
        check_seq(seq, self.step_response.seq)
    }

    fn control_exchange_any_status(&mut self) -> Result<(), TransportError> {
        let seq = self.next_seq();
        self.control_request.seq = seq;
        self.control_request.wake = self.wake_field();
        let mut waiter = Waiter {
            node: &self.node,
            doorbell: self.doorbell.as_ref(),
            wake: self.wake.as_ref().map(|w| &w.0),
            options: &self.options,
        };
        exchange(
            &self.control_port,
            &self.control_request,
            &mut self.control_response,
            &mut waiter,
        )?;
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

/// The handle a Create (or Reset) reply describes.
pub(crate) fn handle_from_create(resp: &ControlResponse, model: &str) -> Result<PlantHandle, RequestError> {
    let counts = [resp.n_parameters, resp.n_inputs, resp.n_states, resp.n_outputs].map(|n| n as usize);
    let n = resp.n_variables();
    if n != resp.n_values as usize
        || n > resp.names.len()
        || counts[1] > MAX_INPUTS
        || counts[2] + counts[3] > MAX_OUTPUTS
    {
        return Err(TransportError::Malformed.into());
    }
    let names = resp.names[..n]
        .iter()
        .map(|b| decode_name(b).map(str::to_string))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| TransportError::Malformed)?;
    let layout = PlantLayout {
        names,
        types: resp.types[..n].to_vec(),
        counts,
    };
    let mut outputs = [0.0; MAX_OUTPUTS];
    let first_output = counts[0] + counts[1];
    outputs[..layout.n_outputs()].copy_from_slice(&resp.values[first_output..first_output + layout.n_outputs()]);
    Ok(PlantHandle {
        handle: resp.handle,
        model: model.to_string(),
        layout,
        start_values: resp.values().to_vec(),
        time_s: resp.t_s,
        outputs,
    })
}

fn check_seq(sent: u64, received: u64) -> Result<(), TransportError> {
    if sent == received {
        Ok(())
    } else {
        Err(TransportError::SeqMismatch { sent, received })
    }
}

fn no_server(service: &str, waited: Duration) -> ConnectError {
    ConnectError(format!(
        "no plant server appeared on the service \"{service}\" within {} ms; start attitude-plant-server with the same --service and --iox2-prefix",
        waited.as_millis()
    ))
}

type RrFactory<Q, R> = iceoryx2::service::port_factory::request_response::PortFactory<ipc::Service, Q, (), R, ()>;

fn open_service<Q: Debug + ZeroCopySend, R: Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &str,
    options: &ClientOptions,
    start: Instant,
) -> Result<RrFactory<Q, R>, ConnectError> {
    use iceoryx2::service::builder::request_response::RequestResponseOpenError as E;
    let service_name =
        ServiceName::new(name).map_err(|_| ConnectError(format!("\"{name}\" is not a valid iceoryx2 service name")))?;
    loop {
        // The client only opens: the server creates the service with its limits, and no
        // limit is requested here so any server configuration is accepted.
        match node.service_builder(&service_name).request_response::<Q, R>().open() {
            Ok(s) => return Ok(s),
            // Not there yet, or being cleaned up or created concurrently (#1578): retry.
            Err(
                e @ (E::DoesNotExist | E::IsMarkedForDestruction | E::ServiceInCorruptedState | E::HangsInCreation),
            ) => {
                if start.elapsed() >= options.connect_timeout {
                    return Err(match e {
                        E::DoesNotExist => no_server(
                            name.trim_end_matches("/step").trim_end_matches("/control"),
                            start.elapsed(),
                        ),
                        other => ConnectError(format!(
                            "the service {name} exists but stays unusable ({other:?}); a process of another iceoryx2 version may share the prefix, so stop it or choose another --iox2-prefix"
                        )),
                    });
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => {
                return Err(ConnectError(format!(
                    "the service {name} cannot be opened ({e:?}); the server speaks another protocol version or another iceoryx2 version"
                )));
            }
        }
    }
}

/// This client's wake event: a random tag, and a listener the server's notifier finds.
fn create_wake(node: &Node<ipc::Service>, service: &str) -> Result<(Listener<ipc::Service>, u64), ConnectError> {
    let keys = std::collections::hash_map::RandomState::new();
    for attempt in 0u64..8 {
        let tag = keys.hash_one((std::process::id(), attempt, Instant::now())) | 1;
        let Ok(name) = ServiceName::new(&wake_service_name(service, tag)) else {
            continue;
        };
        if let Ok(event) = node
            .service_builder(&name)
            .event()
            .max_notifiers(2)
            .max_listeners(1)
            .create()
            && let Ok(listener) = event.listener_builder().create()
        {
            return Ok((listener, tag));
        }
    }
    Err(ConnectError(
        "the client's wake event could not be created; use --wait busy-poll or check the session directory".into(),
    ))
}

/// What one exchange waits with.
struct Waiter<'a> {
    node: &'a Node<ipc::Service>,
    doorbell: Option<&'a Notifier<ipc::Service>>,
    wake: Option<&'a Listener<ipc::Service>>,
    options: &'a ClientOptions,
}

impl Waiter<'_> {
    fn ring(&self) {
        if let Some(d) = self.doorbell {
            let _ = d.notify();
        }
    }

    /// Sleeps on the wake event for at most `limit` (and at most 10 ms, so the
    /// connection and the deadline are looked at regularly).
    fn block(&self, limit: Duration) {
        let slice = limit.min(Duration::from_millis(10));
        match self.wake {
            Some(l) => {
                let _ = l.timed_wait(|_| {}, slice);
            }
            None => std::thread::sleep(slice.min(Duration::from_micros(50))),
        }
    }
}

/// Sends `request` on `port` and waits for its response as `waiter` says.
fn exchange<Q: Debug + ZeroCopySend + Copy, R: Debug + ZeroCopySend + Copy>(
    port: &Client<ipc::Service, Q, (), R, ()>,
    request: &Q,
    response: &mut R,
    waiter: &mut Waiter<'_>,
) -> Result<(), TransportError> {
    let options = waiter.options;
    let pending = port.send_copy(*request).map_err(TransportError::Send)?;
    if pending.number_of_server_connections() == 0 {
        return Err(TransportError::NoServer);
    }
    // The deadline's clock starts at the first clock check, not here: a response
    // that comes within the first polls then costs no clock read (~20 ns), and the
    // deadline runs a few microseconds late at most.
    let mut started: Option<Instant> = None;
    let mut rang = false;
    if options.wait == WaitMode::Blocking {
        waiter.ring();
        rang = true;
    }
    let mut polls: u32 = 0;
    loop {
        if let Some(r) = pending.receive().map_err(TransportError::Receive)? {
            *response = *r;
            return Ok(());
        }
        polls = polls.wrapping_add(1);
        // Read the clock only now and then; a poll is ~100 ns.
        if options.wait != WaitMode::Blocking && !polls.is_multiple_of(32) {
            core::hint::spin_loop();
            continue;
        }
        if !pending.is_connected() {
            // The server answers before it lets go of the request, so a response may
            // have landed between the poll above and this check.
            if let Some(r) = pending.receive().map_err(TransportError::Receive)? {
                *response = *r;
                return Ok(());
            }
            return Err(TransportError::ServerGone);
        }
        let start = *started.get_or_insert_with(Instant::now);
        let waited = start.elapsed();
        if waited >= options.deadline {
            // A crashed server is only noticed through its dead node; removing it lets
            // a restarted server be found by the next request.
            let cleanup = waiter.node.try_cleanup_dead_nodes();
            return Err(TransportError::Deadline {
                waited,
                dead_nodes_removed: cleanup.cleanups,
            });
        }
        match options.wait {
            WaitMode::BusyPoll => {
                if !rang && waited >= options.nudge_after {
                    waiter.ring();
                    rang = true;
                }
                if waited >= options.yield_after {
                    std::thread::yield_now();
                }
            }
            WaitMode::Hybrid if waited < options.spin => {}
            WaitMode::Hybrid | WaitMode::Blocking => {
                if !rang {
                    waiter.ring();
                    rang = true;
                }
                waiter.block(options.deadline - waited);
            }
        }
    }
}
