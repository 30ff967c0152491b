//! `attitude.Plant`: a catalog plant stepped from Python, its state and outputs as
//! numpy views of one buffer the plant writes after every step.

use std::sync::{Mutex, MutexGuard};

use attitude::integrator::Method;
use attitude::simulator::PlantSnapshot;
use attitude::{Linearize, ModelDescription};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice, PyTuple};

use crate::catalog::{ModelInfo, find_entry, model as model_info};
use crate::errors::plant_error;
use crate::linear::{Linearization, ModalAnalysis, analyse_plant};
use crate::snapshot::Snapshot;

/// What the lock guards: the plant and what it restores from.
struct Inner {
    plant: Box<dyn Linearize>,
    /// The plant as created, for `reset()`.
    created: PlantSnapshot,
    /// The inputs before a step set new ones, put back if the step fails.
    previous_inputs: Vec<f64>,
}

/// A plant of a catalog model (or a controller), stepped from Python.
///
/// `Plant("RigidSpacecraft", J_xx=5000, omega_x=0.3)` sets parameters, initial
/// states and inputs by name over the model's defaults. `step(inputs, h)` holds the
/// inputs over exactly `h` seconds; after it, `state`, `outputs` and `all_outputs`
/// (states then calculated outputs) are read-only numpy views of the plant's
/// buffer, which every step rewrites: copy them to keep a value. A call that fails
/// raises and leaves the plant exactly as it was.
#[pyclass(module = "attitude", frozen)]
pub struct Plant {
    inner: Mutex<Inner>,
    description: &'static ModelDescription,
    all_outputs: Py<PyArray1<f64>>,
    state_view: Py<PyArray1<f64>>,
    outputs_view: Py<PyArray1<f64>>,
}

impl Plant {
    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A panic while locked (the core catches the model's own) leaves a plant the
        // core has already put back; go on with it.
        self.inner.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Writes the plant's states and outputs into the buffer the views show.
    fn refresh(&self, py: Python<'_>, inner: &mut Inner) {
        let buffer = self.all_outputs.bind(py);
        // SAFETY: the buffer is this plant's own contiguous array, read-only to
        // Python; the GIL is held, so nothing reads it while it is written.
        let slice = unsafe { buffer.as_slice_mut() }.expect("the plant's buffer is contiguous");
        inner.plant.all_outputs(slice);
    }

    /// Sets `values` by name (parameters, states, inputs) and makes them take effect,
    /// or puts the plant back and raises.
    fn set_values(&self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<()> {
        let mut inner = self.lock();
        let before = inner.plant.snapshot();
        let result = apply_values(inner.plant.as_mut(), values);
        if let Err(e) = result {
            inner.plant.restore(&before).map_err(plant_error)?;
            return Err(e);
        }
        self.refresh(py, &mut inner);
        Ok(())
    }
}

/// Sets every `name=value` of `values`, then applies the parameters and checks the
/// state as a whole.
fn apply_values(plant: &mut dyn Linearize, values: &Bound<'_, PyDict>) -> PyResult<()> {
    for (name, value) in values.iter() {
        let name: String = name.extract()?;
        plant.set_by_name(&name, value.extract()?).map_err(plant_error)?;
    }
    plant.apply_parameters().map_err(plant_error)?;
    plant.check_state().map_err(plant_error)
}

/// The inputs given to a step: a float64 array read in place, else any sequence.
fn with_inputs<R>(inputs: &Bound<'_, PyAny>, f: impl FnOnce(&[f64]) -> R) -> PyResult<R> {
    if let Ok(array) = inputs.cast::<PyArray1<f64>>() {
        // SAFETY: read while the GIL is held; nothing writes it meanwhile.
        if let Ok(slice) = unsafe { array.as_slice() } {
            return Ok(f(slice));
        }
    }
    let values: Vec<f64> = inputs.extract()?;
    Ok(f(&values))
}

/// A read-only view of `buffer[start..stop]`.
fn view<'py>(buffer: &Bound<'py, PyArray1<f64>>, start: usize, stop: usize) -> PyResult<Py<PyArray1<f64>>> {
    let slice = PySlice::new(buffer.py(), start as isize, stop as isize, 1);
    Ok(buffer.get_item(slice)?.cast_into::<PyArray1<f64>>()?.unbind())
}

#[pymethods]
impl Plant {
    /// A plant of `model` at its defaults with `values` set by name, integrated by
    /// DP5(4) at `tolerance` (the model's default tolerance when None).
    #[new]
    #[pyo3(signature = (model, *, tolerance=None, **values))]
    fn new(py: Python<'_>, model: &str, tolerance: Option<f64>, values: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let (entry, _) = find_entry(model)?;
        let mut plant = (entry.create)().map_err(plant_error)?;
        if let Some(rtol) = tolerance {
            plant.set_method(Method::Dopri5 { rtol }).map_err(plant_error)?;
        }
        let empty = PyDict::new(py);
        apply_values(plant.as_mut(), values.unwrap_or(&empty))?;
        // The run starts here: a non-unit quaternion is normalised before any output.
        plant.start_from_state().map_err(plant_error)?;
        let d = entry.description;
        let (n_states, n_all) = (d.states.len(), d.states.len() + d.outputs.len());
        let buffer = PyArray1::<f64>::zeros(py, n_all, false);
        plant.all_outputs(&mut unsafe { buffer.as_slice_mut() }.expect("a new array is contiguous")[..]);
        buffer.getattr("flags")?.setattr("writeable", false)?;
        let created = plant.snapshot();
        Ok(Plant {
            state_view: view(&buffer, 0, n_states)?,
            outputs_view: view(&buffer, n_states, n_all)?,
            all_outputs: buffer.unbind(),
            description: d,
            inner: Mutex::new(Inner {
                previous_inputs: plant.inputs().to_vec(),
                plant,
                created,
            }),
        })
    }

    /// Holds `inputs` (one per model input; None keeps the current ones) over
    /// exactly `h` seconds and advances. On a failure (a bad `h` or input, a step the
    /// integrator cannot take) the plant, inputs included, is as it was.
    #[pyo3(signature = (inputs, h))]
    fn step(&self, py: Python<'_>, inputs: Option<&Bound<'_, PyAny>>, h: f64) -> PyResult<()> {
        let mut inner = self.lock();
        let t = inner.plant.time();
        self.advance(py, &mut inner, inputs, t + h, h)
    }

    /// As `step`, to the absolute time `t_end` [s] (after the current time):
    /// stepping to exact multiples of an interval (`k * dt`) as `attitude.run` does.
    #[pyo3(signature = (inputs, t_end))]
    fn advance_to(&self, py: Python<'_>, inputs: Option<&Bound<'_, PyAny>>, t_end: f64) -> PyResult<()> {
        let mut inner = self.lock();
        let h = t_end - inner.plant.time();
        self.advance(py, &mut inner, inputs, t_end, h)
    }

    /// `n` steps of `h` with `inputs` held, in Rust with the GIL released; returns
    /// the states and outputs after each step as an `[n, n_states + n_outputs]`
    /// array. A failure raises: at the first step (a bad `h`, a step the integrator
    /// cannot take) the plant, inputs included, is as it was; later, the plant is
    /// left after the last step taken (with `inputs` held).
    #[pyo3(signature = (inputs, h, n))]
    fn steps<'py>(
        &self,
        py: Python<'py>,
        inputs: Option<&Bound<'py, PyAny>>,
        h: f64,
        n: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let width = self.description.states.len() + self.description.outputs.len();
        let mut rows = crate::buffer::filled(&[n, width], 0.0, "the rows of steps")?;
        let mut inner = self.lock();
        let Inner {
            plant, previous_inputs, ..
        } = &mut *inner;
        if let Some(u) = inputs {
            previous_inputs.copy_from_slice(plant.inputs());
            with_inputs(u, |u| plant.set_inputs(u))?.map_err(plant_error)?;
        }
        let (rows, result) = py.detach(|| {
            for (k, row) in rows.chunks_exact_mut(width.max(1)).take(n).enumerate() {
                if let Err(e) = plant.step(h) {
                    return (rows, Err((k, e)));
                }
                plant.all_outputs(&mut row[..width]);
            }
            (rows, Ok(()))
        });
        if let Err((0, _)) = result
            && inputs.is_some()
        {
            // No step taken: the plant as it was, its inputs too, as step() leaves it.
            plant.set_inputs(previous_inputs).map_err(plant_error)?;
        }
        self.refresh(py, &mut inner);
        result.map_err(|(_, e)| plant_error(e))?;
        PyArray1::from_vec(py, rows).reshape([n, width])
    }

    /// Sets parameters, states and inputs by name (`plant.set(J_xx=5000, M_z=10)`),
    /// all or none: a value refused leaves the plant as it was.
    #[pyo3(signature = (**values))]
    fn set(&self, py: Python<'_>, values: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        match values {
            Some(v) => self.set_values(py, v),
            None => Ok(()),
        }
    }

    /// The current value of any variable by name: a parameter, an input, a state or
    /// an output.
    fn __getitem__(&self, name: &str) -> PyResult<f64> {
        use attitude::model::VariableGroup::*;
        let d = self.description;
        let inner = self.lock();
        let (group, i) = d.find(name).ok_or_else(|| {
            plant_error(attitude::PlantError::UnknownVariable {
                model: d.name,
                name: name.to_string(),
            })
        })?;
        Ok(match group {
            Parameter => inner.plant.parameters()[i],
            Input => inner.plant.inputs()[i],
            State => inner.plant.state()[i],
            Output => {
                let mut y = vec![0.0; d.outputs.len()];
                inner.plant.peek_outputs(&mut y);
                y[i]
            }
        })
    }

    /// Sets one parameter, state or input by name, as `set` does.
    fn __setitem__(&self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        let values = PyDict::new(py);
        values.set_item(name, value)?;
        self.set_values(py, &values)
    }

    /// The model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.description.name
    }
    /// The model's description: its variables by group.
    #[getter]
    fn description(&self) -> PyResult<ModelInfo> {
        model_info(self.description.name)
    }
    /// Plant time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.lock().plant.time()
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
    /// The states then the calculated outputs (every value FMI calls an output), a
    /// read-only view (rewritten by every step).
    #[getter]
    fn all_outputs(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.all_outputs.clone_ref(py)
    }
    /// The inputs held now (a copy).
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.lock().plant.inputs())
    }
    /// The parameters in effect (a copy).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.lock().plant.parameters())
    }
    /// The parameter names, in the order of `parameters`.
    #[getter]
    fn parameter_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.description.parameters.iter().map(|v| v.name))
    }
    /// The input names, in the order of `inputs` (and of a step's inputs).
    #[getter]
    fn input_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.description.inputs.iter().map(|v| v.name))
    }
    /// The state names, in the order of `state`.
    #[getter]
    fn state_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.description.states.iter().map(|v| v.name))
    }
    /// The calculated output names, in the order of `outputs`.
    #[getter]
    fn output_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.description.outputs.iter().map(|v| v.name))
    }
    /// dx/dt at the current time, state and inputs.
    fn derivatives<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut dx = vec![0.0; self.description.states.len()];
        self.lock().plant.derivatives(&mut dx).map_err(plant_error)?;
        Ok(PyArray1::from_vec(py, dx))
    }
    /// Work the integrator has done: `{"accepted", "rejected", "evaluations"}`.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.lock().plant.stats();
        let d = PyDict::new(py);
        d.set_item("accepted", s.accepted)?;
        d.set_item("rejected", s.rejected)?;
        d.set_item("evaluations", s.evaluations)?;
        Ok(d)
    }

    /// Everything that determines the plant's future, for `restore` (here, in
    /// another plant of the model, or on a plant server).
    fn save(&self) -> Snapshot {
        Snapshot::of(self.description, &self.lock().plant.snapshot())
    }

    /// Restores a snapshot of a plant of the same model; the plant then continues
    /// bit for bit as the saved one would. A damaged or foreign snapshot is refused.
    fn restore(&self, py: Python<'_>, snapshot: &Snapshot) -> PyResult<()> {
        let decoded = snapshot.decoded(self.description)?;
        let mut inner = self.lock();
        inner.plant.restore(&decoded).map_err(plant_error)?;
        inner.previous_inputs.copy_from_slice(&decoded.inputs);
        self.refresh(py, &mut inner);
        Ok(())
    }

    /// Puts the plant back as it was created (values, time 0, integrator memory).
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        let mut inner = self.lock();
        let created = inner.created.clone();
        inner.plant.restore(&created).map_err(plant_error)?;
        self.refresh(py, &mut inner);
        Ok(())
    }

    /// The exact linearisation (dual numbers) at the current point: A, B of the
    /// derivatives and C, D of the calculated outputs.
    fn linearize(&self, py: Python<'_>) -> PyResult<Linearization> {
        let lin = self.lock().plant.linearize().map_err(plant_error)?;
        Linearization::of(py, self.description, &lin)
    }

    /// The linear modes about the current point (which must be an equilibrium of
    /// the states linearised: all, or those named in `states`), named by the model
    /// where it can tell, as `attitude modes` reports them.
    #[pyo3(signature = (states=None))]
    fn modes(&self, py: Python<'_>, states: Option<Vec<String>>) -> PyResult<ModalAnalysis> {
        let mut inner = self.lock();
        analyse_plant(py, inner.plant.as_mut(), states.as_deref(), None)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let words = this.save().words;
        PyTuple::new(
            py,
            [
                slf.get_type().into_any(),
                (this.description.name,).into_pyobject(py)?.into_any(),
                (this.description.name, this.lock().plant.time(), words)
                    .into_pyobject(py)?
                    .into_any(),
            ],
        )
    }

    /// Restores what `__reduce__` saved (pickling).
    fn __setstate__(&self, py: Python<'_>, state: (String, f64, Vec<f64>)) -> PyResult<()> {
        let (model, time, words) = state;
        self.restore(py, &Snapshot { model, time, words })?;
        let mut inner = self.lock();
        inner.created = inner.plant.snapshot();
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Plant({:?}, t={:?} s)", self.description.name, self.lock().plant.time())
    }
}

impl Plant {
    /// Sets the inputs, advances to `t_end` (a step of `h`), refreshes the views; on
    /// a failure puts the inputs back and raises.
    fn advance(
        &self,
        py: Python<'_>,
        inner: &mut Inner,
        inputs: Option<&Bound<'_, PyAny>>,
        t_end: f64,
        h: f64,
    ) -> PyResult<()> {
        if !(h.is_finite() && h > 0.0) {
            let time = inner.plant.time();
            return Err(plant_error(attitude::PlantError::StepNotForward { time, end: t_end }));
        }
        let Inner {
            plant, previous_inputs, ..
        } = inner;
        if let Some(u) = inputs {
            previous_inputs.copy_from_slice(plant.inputs());
            with_inputs(u, |u| plant.set_inputs(u))?.map_err(plant_error)?;
        }
        if let Err(e) = plant.advance_to(t_end) {
            plant.set_inputs(previous_inputs).map_err(plant_error)?;
            return Err(plant_error(e));
        }
        self.refresh(py, inner);
        Ok(())
    }
}
