//! The plant server's client (`attitude_ipc::PlantClient`) for Python: plants on a
//! server on this host, stepped in lockstep; its telemetry. The wire layout lives in
//! the Rust client alone; everything here goes through its public API.
//!
//! The iceoryx2 ports are tied to the thread that opened them, so these objects are
//! used from the thread that created them (another thread gets a RuntimeError).

// The Rust client's errors carry the server's sentence inline (256 B) so that they
// stay `Copy` and a failed step allocates nothing; they pass through here by value.
#![allow(clippy::result_large_err)]

use std::cell::RefCell;
use std::time::Duration;

use attitude_ipc::telemetry::TelemetryFeed as CoreFeed;
use attitude_ipc::{
    ClientOptions, ConnectError, PlantClient as CoreClient, PlantHandle, PlantSpec, RequestError,
    Snapshot as CoreSnapshot, WaitMode,
};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyConnectionError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::PlantServerError;
use crate::snapshot::Snapshot;

/// The exception for a request that failed: a `ValueError` for what the client
/// refuses before sending, else a `PlantServerError` whose `status` is the server's
/// status name (None when no usable response came).
fn request_error(py: Python<'_>, e: RequestError) -> PyErr {
    match e {
        RequestError::Count { .. } | RequestError::NameTooLong { .. } | RequestError::OtherModel { .. } => {
            PyValueError::new_err(e.to_string())
        }
        RequestError::Transport(_) | RequestError::Rejected(_) => {
            let err = PlantServerError::new_err(e.to_string());
            let status = e.status().map(|s| format!("{s:?}"));
            if let Err(set) = err.value(py).setattr("status", status) {
                return set;
            }
            err
        }
    }
}

fn connect_error(e: ConnectError) -> PyErr {
    PyConnectionError::new_err(e.to_string())
}

/// A positive finite duration in seconds.
fn seconds(what: &str, s: f64) -> PyResult<Duration> {
    if s.is_finite() && s > 0.0 {
        Ok(Duration::from_secs_f64(s))
    } else {
        Err(PyValueError::new_err(format!(
            "the {what} must be a positive number of seconds, not {s}"
        )))
    }
}

fn wait_mode(wait: &str) -> PyResult<WaitMode> {
    match wait {
        "busy-poll" => Ok(WaitMode::BusyPoll),
        "blocking" => Ok(WaitMode::Blocking),
        "hybrid" => Ok(WaitMode::Hybrid),
        other => Err(PyValueError::new_err(format!(
            "wait must be \"busy-poll\", \"blocking\" or \"hybrid\", not {other:?}"
        ))),
    }
}

/// A connection to a plant server on this host (`attitude-plant-server`), over
/// iceoryx2 shared memory. `create()` makes plants on it; each request waits at most
/// `deadline` seconds for its answer.
#[pyclass(module = "attitude", unsendable, frozen)]
pub struct PlantClient {
    client: RefCell<CoreClient>,
    service: String,
}

#[pymethods]
impl PlantClient {
    /// Connects to the server on `service`, waiting up to `connect_timeout` seconds
    /// for it; `prefix` is the iceoryx2 prefix (None: the user's own session) and
    /// `wait` how to wait for answers (`"busy-poll"`, `"blocking"`, `"hybrid"`).
    #[new]
    #[pyo3(signature = (service="attitude/plant", *, prefix=None, deadline=1.0, connect_timeout=10.0, wait="busy-poll"))]
    fn new(service: &str, prefix: Option<String>, deadline: f64, connect_timeout: f64, wait: &str) -> PyResult<Self> {
        attitude_ipc::session::quiet_iceoryx2_warnings();
        let options = ClientOptions {
            deadline: seconds("deadline", deadline)?,
            connect_timeout: seconds("connect timeout", connect_timeout)?,
            wait: wait_mode(wait)?,
            iox2_prefix: prefix,
            ..ClientOptions::default()
        };
        let client = CoreClient::connect_with(service, options).map_err(connect_error)?;
        Ok(PlantClient {
            client: RefCell::new(client),
            service: service.to_string(),
        })
    }

    /// Creates a plant of `model` on the server with `values` set by name
    /// (parameters, initial states, initial inputs), then `initial_state` (every
    /// state, in order) if given, integrated at `tolerance` (the model's default
    /// when None).
    #[pyo3(signature = (model, *, initial_state=None, tolerance=None, **values))]
    fn create(
        slf: &Bound<'_, Self>,
        model: &str,
        initial_state: Option<Vec<f64>>,
        tolerance: Option<f64>,
        values: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<RemotePlant> {
        let py = slf.py();
        let mut names: Vec<(String, f64)> = Vec::new();
        if let Some(values) = values {
            for (name, value) in values.iter() {
                names.push((name.extract()?, value.extract()?));
            }
        }
        let spec = PlantSpec {
            model,
            overrides: names.iter().map(|(n, v)| (n.as_str(), *v)).collect(),
            initial_state: initial_state.as_deref(),
            rtol: tolerance,
        };
        let handle = slf
            .borrow()
            .client
            .borrow_mut()
            .create_plant(&spec)
            .map_err(|e| request_error(py, e))?;
        RemotePlant::new(py, slf.clone().unbind(), handle)
    }

    /// Drives a plant another client created, from its `handle` and `model` name: an
    /// `attitude campaign` hands its external controller process both (`{plant}` and
    /// `{model}` in its command, `ATTITUDE_PLANT` and `ATTITUDE_MODEL` in its
    /// environment). The layout comes from the server (one Describe per variable),
    /// the time and outputs from a GetOutputs request; `start_values` are the model's,
    /// not the values the plant was created with. A server answers a handle of another
    /// client's plant as one of no plant (`UnknownPlant`).
    fn attach(slf: &Bound<'_, Self>, handle: u64, model: &str) -> PyResult<RemotePlant> {
        let py = slf.py();
        let plant = slf
            .borrow()
            .client
            .borrow_mut()
            .attach(handle, model)
            .map_err(|e| request_error(py, e))?;
        RemotePlant::new(py, slf.clone().unbind(), plant)
    }

    /// Steps every plant of `plants` by `h` seconds in one request, each with its
    /// own inputs (`inputs[k]`; None keeps every plant's current inputs). On a
    /// refusal of one plant the others are still stepped and the error names the first.
    #[pyo3(signature = (plants, inputs, h))]
    fn batch(
        &self,
        py: Python<'_>,
        plants: Vec<PyRef<'_, RemotePlant>>,
        inputs: Option<Vec<Vec<f64>>>,
        h: f64,
    ) -> PyResult<()> {
        let mut guards = plants
            .iter()
            .map(|p| {
                p.handle
                    .try_borrow_mut()
                    .map_err(|_| PyRuntimeError::new_err("a plant appears twice in the batch, or is in use"))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let mut handles = Vec::with_capacity(guards.len());
        for g in guards.iter_mut() {
            handles.push(g.as_mut().ok_or_else(destroyed)?);
        }
        let inputs: Vec<&[f64]> = inputs.iter().flatten().map(Vec::as_slice).collect();
        let result = self.client.borrow_mut().batch_step(&mut handles, &inputs, h);
        drop(handles);
        for (plant, guard) in plants.iter().zip(&guards) {
            if let Some(handle) = guard.as_ref() {
                plant.copy_outputs(py, handle);
            }
        }
        result.map_err(|e| request_error(py, e))
    }

    /// What the server says of variable `index` of `model` (parameters, inputs,
    /// states, outputs in that order): name, unit, group, type, min, max,
    /// description, start.
    fn describe<'py>(&self, py: Python<'py>, model: &str, index: u32) -> PyResult<Bound<'py, PyDict>> {
        let v = self
            .client
            .borrow_mut()
            .describe(model, index)
            .map_err(|e| request_error(py, e))?;
        let d = PyDict::new(py);
        d.set_item("name", v.name)?;
        d.set_item("unit", v.unit)?;
        d.set_item("group", v.group)?;
        d.set_item("type", v.ty)?;
        d.set_item("min", v.min)?;
        d.set_item("max", v.max)?;
        d.set_item("description", v.description)?;
        d.set_item("start", v.start)?;
        Ok(d)
    }

    /// Internal integrator steps (accepted and rejected) the last step or batch took
    /// on the server, also when it was refused.
    #[getter]
    fn last_work_steps(&self) -> u32 {
        self.client.borrow().last_work_steps()
    }

    /// The service connected to.
    #[getter]
    fn service(&self) -> &str {
        &self.service
    }

    fn __repr__(&self) -> String {
        format!("PlantClient({:?})", self.service)
    }
}

fn destroyed() -> PyErr {
    PyValueError::new_err("the plant was destroyed")
}

/// A plant on a plant server, made by `PlantClient.create`: the same stepping face as
/// `attitude.Plant` (`step`, `state`, `outputs`, `all_outputs`, `save`, `restore`,
/// `reset`), each call one round trip. `state`, `outputs` and `all_outputs` are
/// read-only views that every step rewrites.
#[pyclass(module = "attitude", unsendable, frozen)]
pub struct RemotePlant {
    client: Py<PlantClient>,
    handle: RefCell<Option<PlantHandle>>,
    model: String,
    names: [Vec<String>; 4],
    all_outputs: Py<PyArray1<f64>>,
    state_view: Py<PyArray1<f64>>,
    outputs_view: Py<PyArray1<f64>>,
}

impl RemotePlant {
    fn new(py: Python<'_>, client: Py<PlantClient>, handle: PlantHandle) -> PyResult<Self> {
        let layout = handle.layout();
        let counts = [
            layout.n_parameters(),
            layout.n_inputs(),
            layout.n_states(),
            layout.n_calculated_outputs(),
        ];
        let mut at = 0;
        let names = counts.map(|n| {
            let group = layout.names()[at..at + n].to_vec();
            at += n;
            group
        });
        let buffer = PyArray1::from_slice(py, handle.outputs());
        buffer.getattr("flags")?.setattr("writeable", false)?;
        let slice = |a: usize, b: usize| -> PyResult<Py<PyArray1<f64>>> {
            let s = pyo3::types::PySlice::new(py, a as isize, b as isize, 1);
            Ok(buffer.get_item(s)?.cast_into::<PyArray1<f64>>()?.unbind())
        };
        let n_states = counts[2];
        let n_all = n_states + counts[3];
        Ok(RemotePlant {
            client,
            model: handle.model().to_string(),
            names,
            state_view: slice(0, n_states)?,
            outputs_view: slice(n_states, n_all)?,
            all_outputs: buffer.unbind(),
            handle: RefCell::new(Some(handle)),
        })
    }

    /// Copies the handle's latest outputs into the buffer the views show.
    fn copy_outputs(&self, py: Python<'_>, handle: &PlantHandle) {
        let buffer = self.all_outputs.bind(py);
        // SAFETY: this plant's own contiguous buffer, read-only to Python, written
        // with the GIL held.
        if let Ok(slice) = unsafe { buffer.as_slice_mut() } {
            slice.copy_from_slice(handle.outputs());
        }
    }

    /// Runs `f` with the client and this plant's handle, then refreshes the views.
    fn with_handle<R>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut CoreClient, &mut PlantHandle) -> Result<R, RequestError>,
    ) -> PyResult<R> {
        let mut guard = self.handle.borrow_mut();
        let handle = guard.as_mut().ok_or_else(destroyed)?;
        let client = self.client.bind(py).borrow();
        let result = f(&mut client.client.borrow_mut(), handle);
        self.copy_outputs(py, handle);
        result.map_err(|e| request_error(py, e))
    }
}

#[pymethods]
impl RemotePlant {
    /// Holds `inputs` (one per model input; None keeps the current ones) over
    /// exactly `h` seconds and advances, in one round trip.
    #[pyo3(signature = (inputs, h))]
    fn step(&self, py: Python<'_>, inputs: Option<Vec<f64>>, h: f64) -> PyResult<()> {
        // No inputs on the wire: the server keeps the current ones.
        let inputs = inputs.unwrap_or_default();
        self.with_handle(py, |client, handle| client.step(handle, &inputs, h).map(|_| ()))
    }

    /// Sets `inputs` without stepping (the outputs may depend on them).
    fn set_inputs(&self, py: Python<'_>, inputs: Vec<f64>) -> PyResult<()> {
        self.with_handle(py, |client, handle| client.set_inputs(handle, &inputs).map(|_| ()))
    }

    /// Fetches the outputs at the current time, changing nothing.
    fn refresh(&self, py: Python<'_>) -> PyResult<()> {
        self.with_handle(py, |client, handle| client.get_outputs(handle).map(|_| ()))
    }

    /// Everything that determines the plant's future (restorable here, in another
    /// plant of the model on any server, or in an `attitude.Plant`).
    fn save(&self, py: Python<'_>) -> PyResult<Snapshot> {
        let s: CoreSnapshot = self.with_handle(py, |client, handle| client.save(handle))?;
        Ok(Snapshot {
            model: s.model,
            time: s.time_s,
            words: s.words,
        })
    }

    /// Restores a snapshot of a plant of the same model; the plant then continues
    /// bit for bit as the saved one would.
    fn restore(&self, py: Python<'_>, snapshot: &Snapshot) -> PyResult<()> {
        snapshot.checked()?;
        let s = CoreSnapshot {
            model: snapshot.model.clone(),
            time_s: snapshot.time,
            words: snapshot.words.clone(),
        };
        self.with_handle(py, |client, handle| client.restore(handle, &s))
    }

    /// Puts the plant back to the state it was created in.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        self.with_handle(py, |client, handle| client.reset(handle))
    }

    /// Destroys the plant on the server; the object can do nothing after.
    fn destroy(&self, py: Python<'_>) -> PyResult<()> {
        let handle = self.handle.borrow().clone().ok_or_else(destroyed)?;
        let client = self.client.bind(py).borrow();
        let result = client.client.borrow_mut().destroy(handle);
        // A refused or lost destroy leaves the plant on the server, and this object
        // able to reach it.
        if result.is_ok() {
            self.handle.borrow_mut().take();
        }
        result.map_err(|e| request_error(py, e))
    }

    /// Plant time of the latest outputs [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.handle.borrow().as_ref().ok_or_else(destroyed)?.time_s())
    }
    /// The model's name.
    /// The most internal integrator steps one step of this plant may take on its
    /// server: a step that needs more is refused (status "TooMuchWork"), unstepped.
    #[getter]
    fn work_budget_steps(&self) -> PyResult<u32> {
        Ok(self.handle.borrow().as_ref().ok_or_else(destroyed)?.work_budget_steps())
    }

    #[getter]
    fn model(&self) -> &str {
        &self.model
    }
    /// The states, a read-only view (rewritten by every step).
    #[getter]
    fn state(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.state_view.clone_ref(py)
    }
    /// The calculated outputs, a read-only view (rewritten by every step).
    #[getter]
    fn outputs(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.outputs_view.clone_ref(py)
    }
    /// The states then the calculated outputs, a read-only view.
    #[getter]
    fn all_outputs(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.all_outputs.clone_ref(py)
    }
    /// Every variable's value when the plant was created (or last reset), by name.
    #[getter]
    fn start_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let guard = self.handle.borrow();
        let handle = guard.as_ref().ok_or_else(destroyed)?;
        let d = PyDict::new(py);
        for (name, value) in handle.layout().names().iter().zip(handle.start_values()) {
            d.set_item(name, value)?;
        }
        Ok(d)
    }
    /// The parameter names.
    #[getter]
    fn parameter_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.names[0])
    }
    /// The input names, in the order a step takes them.
    #[getter]
    fn input_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.names[1])
    }
    /// The state names, in the order of `state`.
    #[getter]
    fn state_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.names[2])
    }
    /// The calculated output names, in the order of `outputs`.
    #[getter]
    fn output_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.names[3])
    }

    fn __repr__(&self) -> String {
        match self.handle.borrow().as_ref() {
            Some(h) => format!("RemotePlant({:?}, t={:?} s)", self.model, h.time_s()),
            None => format!("RemotePlant({:?}, destroyed)", self.model),
        }
    }
}

/// One telemetry sample: a plant's outputs after a step.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct TelemetrySample {
    /// The plant's public serial number (1 for the server's first plant ...).
    pub plant: u64,
    /// The sample's number over the whole topic (gaps are lost samples).
    pub sample: u64,
    /// Plant time [s].
    pub time: f64,
    /// The model's name.
    pub model: String,
    /// The states then the calculated outputs.
    pub outputs: Py<PyArray1<f64>>,
}

#[pymethods]
impl TelemetrySample {
    fn __repr__(&self) -> String {
        format!(
            "TelemetrySample(plant={}, sample={}, model={:?}, time={:?})",
            self.plant, self.sample, self.model, self.time
        )
    }
}

/// A subscription to a plant server's telemetry: every plant's outputs after every
/// step. A subscriber that falls behind loses the oldest samples (count the gaps in
/// `sample`); the server never waits for it.
#[pyclass(module = "attitude", unsendable, frozen)]
pub struct TelemetryFeed {
    feed: CoreFeed,
}

#[pymethods]
impl TelemetryFeed {
    /// Subscribes to the telemetry of `service`, waiting up to `connect_timeout`
    /// seconds for the topic.
    #[new]
    #[pyo3(signature = (service="attitude/plant", *, prefix=None, connect_timeout=10.0))]
    fn new(service: &str, prefix: Option<&str>, connect_timeout: f64) -> PyResult<Self> {
        attitude_ipc::session::quiet_iceoryx2_warnings();
        let feed = CoreFeed::open(service, prefix, seconds("connect timeout", connect_timeout)?)
            .map_err(|e| PyConnectionError::new_err(e.to_string()))?;
        Ok(TelemetryFeed { feed })
    }

    /// The oldest sample not yet received, or None (it does not wait).
    fn receive(&self, py: Python<'_>) -> PyResult<Option<TelemetrySample>> {
        let sample = self
            .feed
            .receive()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(sample.map(|s| TelemetrySample {
            plant: s.plant,
            sample: s.sample,
            time: s.t_s,
            model: s.model().to_string(),
            outputs: PyArray1::from_slice(py, s.outputs()).unbind(),
        }))
    }
}
