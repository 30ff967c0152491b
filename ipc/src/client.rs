//! The Rust client of the plant service: connect, create plants, step them.
//!
//! Each request is sent and its response busy-polled, which is what gives iceoryx2
//! its ≈3 µs round trip. iceoryx2 has no request timeout and does not notice a
//! crashed server by itself (the pending response stays "connected"), so every request
//! has a deadline: on expiry the client removes dead nodes' resources
//! (`try_cleanup_dead_nodes`) and returns [`TransportError::Deadline`]. Every response
//! must echo the request's `seq` (iceoryx2 #1905).
//!
//! A step writes into a request kept in the client and copies the outputs into the
//! [`PlantHandle`]; this crate allocates nothing per step (iceoryx2 0.10 itself
//! allocates one small `Rc` per loaned request; `tests/no_allocation.rs` pins that).

// The errors carry the server's sentence inline (160 B) so they stay `Copy` and a
// failed step allocates nothing; returning them by value is the price.
#![allow(clippy::result_large_err)]

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::client_error::{
    ConnectError, CreateError, DescribeError, DestroyError, Rejection, StepError, TransportError,
};
use crate::payload::{
    MAX_OVERRIDES, MAX_VALUES, NamedValue, PlantRequest, PlantResponse, RequestKind, Status, encode_name, fixed_str,
};
use crate::service::{IOX2_PREFIX, PlantClientPort, iceoryx2_config_with_prefix};

/// How a client connects and waits.
#[derive(Debug, Clone, PartialEq)]
pub struct ClientOptions {
    /// Longest wait for one response before giving up.
    pub deadline: Duration,
    /// Longest wait for the service and its server to appear at connect.
    pub connect_timeout: Duration,
    /// Spin this long on a response before yielding the CPU between polls, so that a
    /// client waiting on a descheduled server does not starve it on a small machine.
    pub spin_before_yield: Duration,
    /// iceoryx2 file prefix; must be the server's.
    pub iox2_prefix: String,
}

impl Default for ClientOptions {
    fn default() -> Self {
        ClientOptions {
            deadline: Duration::from_secs(1),
            connect_timeout: Duration::from_secs(10),
            spin_before_yield: Duration::from_micros(200),
            iox2_prefix: IOX2_PREFIX.to_string(),
        }
    }
}

/// One plant on the server, with its latest outputs.
#[derive(Debug, Clone)]
pub struct PlantHandle {
    id: u64,
    n_inputs: usize,
    n_states: usize,
    n_outputs: usize,
    time_s: f64,
    outputs: [f64; MAX_VALUES],
}

impl PlantHandle {
    /// The server's id of this plant.
    pub fn id(&self) -> u64 {
        self.id
    }
    /// Number of inputs a step takes.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    /// Number of states (the first outputs).
    pub fn n_states(&self) -> usize {
        self.n_states
    }
    /// Number of calculated outputs (after the states).
    pub fn n_calculated_outputs(&self) -> usize {
        self.n_outputs
    }
    /// Plant time of the latest outputs [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// The latest outputs: states, then calculated outputs, in their units.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs[..self.n_states + self.n_outputs]
    }
}

/// What a plant is created with.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlantSpec<'a> {
    /// Catalog name of the model.
    pub model: &'a str,
    /// Parameters, initial states and initial inputs by name, applied in order.
    pub overrides: &'a [(&'a str, f64)],
    /// A full initial state in description order, applied after the overrides.
    pub initial_state: Option<&'a [f64]>,
    /// Relative integration tolerance; `None` keeps the model's default.
    pub rtol: Option<f64>,
}

/// A connection to a plant server.
pub struct PlantClient {
    // Field order is drop order: the port goes before the node that owns it.
    port: PlantClientPort,
    node: Node<ipc::Service>,
    options: ClientOptions,
    seq: u64,
    request: PlantRequest,
    response: PlantResponse,
}

impl PlantClient {
    /// Connects to the server on `service` with default options.
    pub fn connect(service: &str) -> Result<Self, ConnectError> {
        Self::connect_with(service, ClientOptions::default())
    }

    /// Connects to the server on `service`, waiting up to `options.connect_timeout` for
    /// the service and its server to appear (a server started at the same time as the
    /// client may not be up yet).
    pub fn connect_with(service: &str, options: ClientOptions) -> Result<Self, ConnectError> {
        let name: ServiceName = service.try_into().map_err(|_| ConnectError::InvalidServiceName)?;
        let node = NodeBuilder::new()
            .config(&iceoryx2_config_with_prefix(&options.iox2_prefix).ok_or(ConnectError::InvalidPrefix)?)
            .name(&"attitude-plant-client".try_into().expect("a valid node name"))
            .create::<ipc::Service>()
            .map_err(ConnectError::Node)?;
        let start = Instant::now();
        // The client only opens: the server creates the service with its limits, and
        // no limit is requested here so any server configuration is accepted.
        let service = loop {
            use iceoryx2::service::builder::request_response::RequestResponseOpenError as E;
            match node.service_builder(&name).request_response::<PlantRequest, PlantResponse>().open() {
                Ok(s) => break s,
                // Not there yet, or being cleaned up or created concurrently (#1578): retry.
                Err(
                    e @ (E::DoesNotExist | E::IsMarkedForDestruction | E::ServiceInCorruptedState | E::HangsInCreation),
                ) => {
                    if start.elapsed() >= options.connect_timeout {
                        // A lasting corruption (another iceoryx2 version on the prefix)
                        // must be reported as such, not as a missing server.
                        return Err(match e {
                            E::DoesNotExist => ConnectError::NoServer { waited: start.elapsed() },
                            other => ConnectError::Open(other),
                        });
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(e) => return Err(ConnectError::Open(e)),
            }
        };
        while service.dynamic_config().number_of_servers() == 0 {
            if start.elapsed() >= options.connect_timeout {
                return Err(ConnectError::NoServer { waited: start.elapsed() });
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let port = service.client_builder().create().map_err(ConnectError::Client)?;
        Ok(PlantClient {
            port,
            node,
            options,
            seq: 0,
            request: PlantRequest::new(RequestKind::Step),
            response: PlantResponse::answering(&PlantRequest::new(RequestKind::Step)),
        })
    }

    /// Changes the per-request deadline.
    pub fn set_deadline(&mut self, deadline: Duration) {
        self.options.deadline = deadline;
    }

    /// Creates a plant of `model` with `overrides` by name and an optional full
    /// initial state, at the model's default tolerance.
    pub fn create_plant(
        &mut self,
        model: &str,
        overrides: &[(&str, f64)],
        initial_state: Option<&[f64]>,
    ) -> Result<PlantHandle, CreateError> {
        self.create_plant_with(&PlantSpec { model, overrides, initial_state, rtol: None })
    }

    /// Creates a plant as `spec` says. The handle carries the outputs at the start time.
    pub fn create_plant_with(&mut self, spec: &PlantSpec<'_>) -> Result<PlantHandle, CreateError> {
        if spec.overrides.len() > MAX_OVERRIDES {
            return Err(CreateError::TooManyOverrides { got: spec.overrides.len() });
        }
        let model = encode_name(spec.model).map_err(|e| CreateError::NameTooLong { len: e.len })?;
        let mut r = PlantRequest::new(RequestKind::CreatePlant);
        r.model = model;
        for (slot, (name, value)) in r.overrides.iter_mut().zip(spec.overrides) {
            *slot = NamedValue {
                name: encode_name(name).map_err(|e| CreateError::NameTooLong { len: e.len })?,
                value: *value,
            };
        }
        r.n_overrides = spec.overrides.len() as u32;
        if let Some(x) = spec.initial_state {
            if x.len() > MAX_VALUES {
                return Err(CreateError::TooManyValues { got: x.len() });
            }
            r.values[..x.len()].copy_from_slice(x);
            r.n_values = x.len() as u32;
        }
        r.rtol = spec.rtol.unwrap_or(0.0);
        self.request = r;
        self.exchange().map_err(CreateError::Transport)?;
        let resp = &self.response;
        if resp.status != Status::Ok as u32 {
            return Err(CreateError::Rejected(Rejection::of(resp)));
        }
        let n_states = resp.n_states as usize;
        let n_outputs = resp.n_outputs as usize;
        if n_states + n_outputs != resp.n_values as usize || resp.n_values as usize > MAX_VALUES {
            return Err(CreateError::Transport(TransportError::Malformed));
        }
        Ok(PlantHandle {
            id: resp.plant_id,
            n_inputs: resp.n_inputs as usize,
            n_states,
            n_outputs,
            time_s: resp.t_s,
            outputs: resp.values,
        })
    }

    /// Holds `inputs` over `h_s` seconds and advances `plant`; returns all outputs at
    /// the new time (states, then calculated outputs). Allocates nothing itself.
    pub fn step<'h>(&mut self, plant: &'h mut PlantHandle, inputs: &[f64], h_s: f64) -> Result<&'h [f64], StepError> {
        if inputs.len() > MAX_VALUES {
            return Err(StepError::TooManyInputs { got: inputs.len() });
        }
        let r = &mut self.request;
        r.kind = RequestKind::Step as u32;
        r.plant_id = plant.id;
        r.h_s = h_s;
        r.n_values = inputs.len() as u32;
        r.values[..inputs.len()].copy_from_slice(inputs);
        self.exchange().map_err(StepError::Transport)?;
        let resp = &self.response;
        if resp.status != Status::Ok as u32 {
            return Err(StepError::Rejected(Rejection::of(resp)));
        }
        let n = plant.n_states + plant.n_outputs;
        if resp.n_values as usize != n || resp.plant_id != plant.id {
            return Err(StepError::Transport(TransportError::Malformed));
        }
        plant.outputs[..n].copy_from_slice(&resp.values[..n]);
        plant.time_s = resp.t_s;
        Ok(plant.outputs())
    }

    /// Destroys `plant` on the server.
    pub fn destroy_plant(&mut self, plant: PlantHandle) -> Result<(), DestroyError> {
        let mut r = PlantRequest::new(RequestKind::DestroyPlant);
        r.plant_id = plant.id;
        self.request = r;
        self.exchange().map_err(DestroyError::Transport)?;
        if self.response.status != Status::Ok as u32 {
            return Err(DestroyError::Rejected(Rejection::of(&self.response)));
        }
        Ok(())
    }

    /// Describes variable `index` of `model` (parameters, inputs, states, outputs in
    /// that order); returns the whole response (counts, start value, name and unit).
    pub fn describe(&mut self, model: &str, index: u32) -> Result<PlantResponse, DescribeError> {
        let mut r = PlantRequest::new(RequestKind::Describe);
        r.model = encode_name(model).map_err(|e| DescribeError::NameTooLong { len: e.len })?;
        r.index = index;
        self.request = r;
        self.exchange().map_err(DescribeError::Transport)?;
        if self.response.status != Status::Ok as u32 {
            return Err(DescribeError::Rejected(Rejection::of(&self.response)));
        }
        Ok(self.response)
    }

    /// Sends `request` as it is (its `seq` is replaced) and returns the response,
    /// whatever its status: for tools and tests that need to send malformed requests.
    pub fn raw_request(&mut self, request: &PlantRequest) -> Result<PlantResponse, TransportError> {
        self.request = *request;
        self.exchange()?;
        Ok(self.response)
    }

    /// Sends `self.request` with the next seq and waits for its response in
    /// `self.response`.
    fn exchange(&mut self) -> Result<(), TransportError> {
        self.seq = self.seq.wrapping_add(1);
        self.request.seq = self.seq;
        let pending = self.port.send_copy(self.request).map_err(TransportError::Send)?;
        if pending.number_of_server_connections() == 0 {
            return Err(TransportError::NoServer);
        }
        let start = Instant::now();
        let mut polls: u32 = 0;
        loop {
            if let Some(response) = pending.receive().map_err(TransportError::Receive)? {
                self.response = *response;
                break;
            }
            polls = polls.wrapping_add(1);
            // Read the clock only now and then; a poll is ~100 ns.
            if !polls.is_multiple_of(32) {
                core::hint::spin_loop();
                continue;
            }
            if !pending.is_connected() {
                // The server answers before it lets go of the request, so a response
                // may have landed between the poll above and this check.
                if let Some(response) = pending.receive().map_err(TransportError::Receive)? {
                    self.response = *response;
                    break;
                }
                return Err(TransportError::ServerGone);
            }
            let waited = start.elapsed();
            if waited >= self.options.deadline {
                // A crashed server is only noticed through its dead node; removing it
                // lets a restarted server be found by the next request.
                let cleanup = self.node.try_cleanup_dead_nodes();
                return Err(TransportError::Deadline { waited, dead_nodes_removed: cleanup.cleanups });
            }
            if waited >= self.options.spin_before_yield {
                std::thread::yield_now();
            }
        }
        if self.response.seq != self.seq {
            return Err(TransportError::SeqMismatch { sent: self.seq, received: self.response.seq });
        }
        if self.response.version != self.request.version && self.response.status == Status::Ok as u32 {
            return Err(TransportError::Malformed);
        }
        Ok(())
    }

    /// The request text of the latest rejection, for logs.
    pub fn last_message(&self) -> &str {
        fixed_str(&self.response.message)
    }
}
