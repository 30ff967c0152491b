//! Linearisation and linear modes: the exact Jacobian as arrays, and the mode table
//! of `attitude modes` as objects.

use attitude::analysis::modes::{ModalAnalysis as CoreAnalysis, Mode as CoreMode, analyse, state_indices};
use attitude::jacobian::Linearization as CoreLinearization;
use attitude::scenario::equilibrium_plant;
use attitude::{Linearize, ModelDescription};
use nalgebra::DMatrix;
use num_complex::Complex64;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::{modes_error, scenario_error};
use crate::run::scenario_with;

/// A plant's exact linearisation about a point: dx/dt = A x + B u, y = C x + D u
/// (y the calculated outputs). Unpacks as `A, B, C, D = plant.linearize()`.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct Linearization {
    /// d(dx/dt)/dx, `[n_states, n_states]`.
    #[pyo3(name = "A")]
    pub a: Py<PyArray2<f64>>,
    /// d(dx/dt)/du, `[n_states, n_inputs]`.
    #[pyo3(name = "B")]
    pub b: Py<PyArray2<f64>>,
    /// dy/dx, `[n_outputs, n_states]` (a row is not finite where its output has no
    /// derivative at the point).
    #[pyo3(name = "C")]
    pub c: Py<PyArray2<f64>>,
    /// dy/du, `[n_outputs, n_inputs]`.
    #[pyo3(name = "D")]
    pub d: Py<PyArray2<f64>>,
    /// The rows and columns of A: the state names.
    pub state_names: Vec<&'static str>,
    /// The columns of B and D: the input names.
    pub input_names: Vec<&'static str>,
    /// The rows of C and D: the calculated output names.
    pub output_names: Vec<&'static str>,
}

/// A row-major float64 array of a matrix.
fn array<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (rows, cols) = m.shape();
    let values: Vec<f64> = (0..rows).flat_map(|i| (0..cols).map(move |j| m[(i, j)])).collect();
    PyArray1::from_vec(py, values).reshape([rows, cols])
}

impl Linearization {
    /// The Python object of a linearisation of a plant of `d`.
    pub fn of(py: Python<'_>, d: &'static ModelDescription, lin: &CoreLinearization) -> PyResult<Self> {
        Ok(Linearization {
            a: array(py, &lin.a)?.unbind(),
            b: array(py, &lin.b)?.unbind(),
            c: array(py, &lin.c)?.unbind(),
            d: array(py, &lin.d)?.unbind(),
            state_names: d.states.iter().map(|v| v.name).collect(),
            input_names: d.inputs.iter().map(|v| v.name).collect(),
            output_names: d.outputs.iter().map(|v| v.name).collect(),
        })
    }
}

#[pymethods]
impl Linearization {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = PyTuple::new(py, [&self.a, &self.b, &self.c, &self.d])?;
        t.try_iter().map(Bound::into_any)
    }

    fn __len__(&self) -> usize {
        4
    }

    fn __repr__(&self) -> String {
        format!(
            "Linearization({} states, {} inputs, {} outputs)",
            self.state_names.len(),
            self.input_names.len(),
            self.output_names.len()
        )
    }
}

/// One linear mode: a real eigenvalue, or a complex pair (the member with im > 0).
#[pyclass(module = "attitude", frozen, get_all)]
pub struct Mode {
    /// The model's name for it ("nutation", "phugoid" ...), or None.
    pub name: Option<&'static str>,
    /// Real part sigma of the eigenvalue [1/s].
    pub re: f64,
    /// Imaginary part omega_d >= 0 of the eigenvalue [rad/s].
    pub im: f64,
    /// Natural frequency |lambda| [rad/s].
    pub omega_n: f64,
    /// Damping ratio -sigma/|lambda| (negative for a growing mode); None for lambda = 0.
    pub zeta: Option<f64>,
    /// Period 2 pi / omega_d [s]; None for a real eigenvalue.
    pub period: Option<f64>,
    /// Time constant 1/|sigma| [s]; None where sigma = 0.
    pub time_constant: Option<f64>,
    /// Settling time 4/(zeta omega_n) [s]; None unless the mode decays.
    pub settling_time: Option<f64>,
}

#[pymethods]
impl Mode {
    /// The eigenvalue re + im j.
    #[getter]
    fn eigenvalue(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }

    /// The mode as the CLI's `--json` writes it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("name", self.name)?;
        d.set_item("omega_n", self.omega_n)?;
        d.set_item("zeta", self.zeta)?;
        d.set_item("period", self.period)?;
        d.set_item("time_constant", self.time_constant)?;
        d.set_item("settling_time", self.settling_time)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Mode({}, {:?}{:+?}j)",
            self.name.map_or("-".to_string(), |n| format!("{n:?}")),
            self.re,
            self.im
        )
    }
}

impl Mode {
    fn of(m: &CoreMode) -> Self {
        Mode {
            name: m.name,
            re: m.re,
            im: m.im,
            omega_n: m.omega_n,
            zeta: m.zeta,
            period: m.period,
            time_constant: m.time_constant,
            settling_time: m.settling_time,
        }
    }
}

/// The modes of a plant about a point: every eigenvalue and one `Mode` per real
/// eigenvalue or complex pair, fastest-decaying last (the rows of `attitude modes`).
/// Iterates over the modes.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct ModalAnalysis {
    /// The states linearised.
    pub states: Vec<&'static str>,
    /// Every eigenvalue, conjugates included, sorted by real then imaginary part.
    pub eigenvalues: Py<PyArray1<Complex64>>,
    /// The modes.
    pub modes: Vec<Py<Mode>>,
}

#[pymethods]
impl ModalAnalysis {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = PyTuple::new(py, self.modes.iter().map(|m| m.clone_ref(py)))?;
        t.try_iter().map(Bound::into_any)
    }

    fn __len__(&self) -> usize {
        self.modes.len()
    }

    fn __getitem__(&self, py: Python<'_>, index: isize) -> PyResult<Py<Mode>> {
        let n = self.modes.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "there is no mode number {index}; the analysis has {n}"
            )));
        }
        Ok(self.modes[i as usize].clone_ref(py))
    }

    /// The analysis as the CLI's `--json` writes it: `{"eigenvalues": [[re, im], ...],
    /// "modes": [{"name", "omega_n", "zeta", "period", "time_constant", "settling_time"}, ...]}`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let eigenvalues: Vec<[f64; 2]> = unsafe { self.eigenvalues.bind(py).as_slice() }?
            .iter()
            .map(|z| [z.re, z.im])
            .collect();
        let modes = self
            .modes
            .iter()
            .map(|m| m.get().to_dict(py))
            .collect::<PyResult<Vec<_>>>()?;
        let d = PyDict::new(py);
        d.set_item("eigenvalues", eigenvalues)?;
        d.set_item("modes", modes)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "ModalAnalysis({} modes of {})",
            self.modes.len(),
            self.states.join(", ")
        )
    }
}

impl ModalAnalysis {
    fn of(py: Python<'_>, a: &CoreAnalysis) -> PyResult<Self> {
        let eigenvalues: Vec<Complex64> = a.eigenvalues.iter().map(|&(re, im)| Complex64::new(re, im)).collect();
        Ok(ModalAnalysis {
            states: a.states.clone(),
            eigenvalues: PyArray1::from_vec(py, eigenvalues).unbind(),
            modes: a
                .modes
                .iter()
                .map(|m| Py::new(py, Mode::of(m)))
                .collect::<PyResult<_>>()?,
        })
    }
}

/// The modes of `plant` about its current point, linearising the states called
/// `states` (all when None or empty); errors after `context` where one is given.
pub fn analyse_plant(
    py: Python<'_>,
    plant: &mut dyn Linearize,
    states: Option<&[String]>,
    context: Option<&str>,
) -> PyResult<ModalAnalysis> {
    let names: Vec<&str> = states
        .unwrap_or_default()
        .iter()
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .collect();
    let selected = if names.is_empty() {
        None
    } else {
        Some(state_indices(plant, &names).map_err(|e| modes_error(e, None))?)
    };
    let analysis = analyse(plant, selected.as_deref()).map_err(|e| modes_error(e, context))?;
    ModalAnalysis::of(py, &analysis)
}

/// The linear modes of a scenario's model about its equilibrium, as `attitude modes
/// SCENARIO` reports them: `set` over the scenario (parameters, equilibrium states,
/// held inputs), `states` the states linearised (default: the scenario's
/// `mode_states`, else all).
#[pyfunction]
#[pyo3(signature = (scenario, set=None, states=None))]
pub fn modes(
    py: Python<'_>,
    scenario: &str,
    set: Option<&Bound<'_, PyDict>>,
    states: Option<Vec<String>>,
) -> PyResult<ModalAnalysis> {
    let s = scenario_with(scenario, set, None, None, None)?;
    let mut plant = equilibrium_plant(&s).map_err(scenario_error)?;
    let states = states
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| s.mode_states.clone());
    analyse_plant(py, plant.as_mut(), Some(&states), Some(&s.name))
}
