//! Runs of scenarios: the command line's `attitude run`, with the rows as one array.

use attitude::scenario::{Column, Scenario, ScenarioError, columns, run_rows};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::scenario_error;

/// What a run returns to the Python `RunResult`.
#[pyclass(module = "attitude._native", frozen, get_all)]
pub struct RunData {
    /// The scenario's name.
    pub scenario: String,
    /// The model it ran.
    pub model: &'static str,
    /// Column names: `time`, the inputs, the states, the calculated outputs.
    pub columns: Vec<String>,
    /// The columns' units.
    pub units: Vec<String>,
    /// Rows by columns, float64.
    pub data: Py<PyArray2<f64>>,
    /// The parameter values the run used, by name (the model's defaults with the
    /// scenario's and `set`'s values over them).
    pub parameters: Py<PyDict>,
}

/// The scenario called `name_or_path` (a built-in name or a TOML file) with the
/// overrides of `attitude run`, applied in its order: `set`, then the stop time, the
/// output interval and the tolerance.
pub fn scenario_with(
    name_or_path: &str,
    set: Option<&Bound<'_, PyDict>>,
    stop_time: Option<f64>,
    output_interval: Option<f64>,
    tolerance: Option<f64>,
) -> PyResult<Scenario> {
    let mut s = Scenario::load(name_or_path).map_err(scenario_error)?;
    if let Some(set) = set {
        for (name, value) in set.iter() {
            let name: String = name.extract()?;
            let known = s.model.description.find(&name).is_some();
            s.set(&name, value.extract()?).map_err(|e| match e {
                // The scenario's sentence, as the KeyError an unknown name is.
                ScenarioError::Invalid(sentence) if !known => PyKeyError::new_err(sentence),
                e => scenario_error(e),
            })?;
        }
    }
    if let Some(t) = stop_time {
        s.set_stop_time(t).map_err(scenario_error)?;
    }
    if let Some(dt) = output_interval {
        s.set_output_interval(dt).map_err(scenario_error)?;
    }
    if let Some(tol) = tolerance {
        s.set_tolerance(tol).map_err(scenario_error)?;
    }
    Ok(s)
}

/// Runs a scenario (the GIL released while it runs); see `attitude.run`.
#[pyfunction]
#[pyo3(signature = (scenario, set=None, stop_time=None, output_interval=None, tolerance=None))]
pub fn run(
    py: Python<'_>,
    scenario: &str,
    set: Option<&Bound<'_, PyDict>>,
    stop_time: Option<f64>,
    output_interval: Option<f64>,
    tolerance: Option<f64>,
) -> PyResult<RunData> {
    let s = scenario_with(scenario, set, stop_time, output_interval, tolerance)?;
    let cols = columns(s.model.description);
    let flat = py
        .detach(|| {
            let mut flat = Vec::new();
            run_rows(&s, |time, inputs, values| {
                flat.push(time);
                flat.extend_from_slice(inputs);
                flat.extend_from_slice(values);
            })
            .map(|()| flat)
        })
        .map_err(scenario_error)?;
    run_data(py, &s, &cols, flat, &s.parameters)
}

/// The `RunData` of a run of scenario `s` (its name and model) with the parameter
/// values `parameters` (the model's order): `flat` holds its rows one after the
/// other, each as wide as `cols`. Both `attitude.run` and a campaign's run flown
/// again (`campaign_rerun`) return this.
pub fn run_data(
    py: Python<'_>,
    s: &Scenario,
    cols: &[Column],
    flat: Vec<f64>,
    parameters: &[f64],
) -> PyResult<RunData> {
    let rows = flat.len() / cols.len();
    let data = PyArray1::from_vec(py, flat).reshape([rows, cols.len()])?;
    let by_name = PyDict::new(py);
    for (v, value) in s.model.description.parameters.iter().zip(parameters) {
        by_name.set_item(v.name, value)?;
    }
    Ok(RunData {
        scenario: s.name.clone(),
        model: s.model.description.name,
        columns: cols.iter().map(|c| c.name.clone()).collect(),
        units: cols.iter().map(|c| c.unit.clone()).collect(),
        data: data.unbind(),
        parameters: by_name.unbind(),
    })
}
