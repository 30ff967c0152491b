//! The catalogs as Python objects: every model and controller with its variables by
//! group (in the one group order: parameters, inputs, states, outputs), and the
//! built-in scenarios.

use attitude::model::{ModelDescription, Variable as CoreVariable, VariableGroup};
use attitude::models::CatalogEntry;
use attitude::scenario::{BUILTIN, Scenario};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{scenario_error, unknown_model};

/// One variable of a model: its name, group, type, unit, default, range and description.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct Variable {
    /// The name importers and this package use (`omega_x`).
    pub name: &'static str,
    /// `"parameter"`, `"input"`, `"state"` or `"output"`.
    pub group: &'static str,
    /// Its index within its group (the position in `Plant.inputs`, `Plant.state` ...).
    pub index: usize,
    /// `"Real"`, `"Integer"` or `"Boolean"` (every value travels as a float).
    #[pyo3(name = "type")]
    pub ty: &'static str,
    /// Unit in FMI notation (`rad/s`, `N.m`, `kg.m2`; `"1"` for dimensionless).
    pub unit: &'static str,
    /// Default value: the start value of a parameter, input or state; 0 for an output.
    pub default: f64,
    /// Smallest admissible value (`-inf` when unbounded).
    pub min: f64,
    /// Largest admissible value (`inf` when unbounded).
    pub max: f64,
    /// Typical magnitude (it scales a state's absolute integration tolerance).
    pub nominal: f64,
    /// The angle is unwrapped continuously instead of wrapped into (-pi, pi].
    pub unwrapped: bool,
    /// One sentence saying what the variable is, with its frame.
    pub description: &'static str,
}

#[pymethods]
impl Variable {
    /// `(min, max)`, the admissible range.
    #[getter]
    fn range(&self) -> (f64, f64) {
        (self.min, self.max)
    }

    fn __repr__(&self) -> String {
        format!(
            "Variable({:?}, {}, {}, unit={:?}, default={:?})",
            self.name, self.group, self.ty, self.unit, self.default
        )
    }
}

impl Variable {
    fn of(group: VariableGroup, index: usize, v: &'static CoreVariable) -> Self {
        Variable {
            name: v.name,
            group: group.name(),
            index,
            ty: v.ty.name(),
            unit: v.unit,
            default: v.start,
            min: v.min,
            max: v.max,
            nominal: v.nominal,
            unwrapped: v.unwrapped_angle,
            description: v.description,
        }
    }
}

/// The experiment a model runs with when nobody sets anything.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct DefaultExperiment {
    /// Start time [s].
    pub start_time: f64,
    /// Stop time [s].
    pub stop_time: f64,
    /// Communication step (and output interval) [s].
    pub step_size: f64,
    /// Relative tolerance of DP5(4).
    pub tolerance: f64,
}

#[pymethods]
impl DefaultExperiment {
    fn __repr__(&self) -> String {
        format!(
            "DefaultExperiment(start_time={:?}, stop_time={:?}, step_size={:?}, tolerance={:?})",
            self.start_time, self.stop_time, self.step_size, self.tolerance
        )
    }
}

/// A model of the catalog (or a controller): what it is and its variables by group.
#[pyclass(module = "attitude", frozen)]
pub struct ModelInfo {
    description: &'static ModelDescription,
    kind: &'static str,
}

#[pymethods]
impl ModelInfo {
    /// The model's name (`RigidSpacecraft`).
    #[getter]
    fn name(&self) -> &'static str {
        self.description.name
    }
    /// `"model"` for a plant of the catalog, `"controller"` for a control law.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }
    /// One paragraph saying what the model is, with the chapter's equation numbers.
    #[getter]
    fn description(&self) -> &'static str {
        self.description.description
    }
    /// The model's reference text (Markdown): equations, numbers, differences from the chapter.
    #[getter]
    fn documentation(&self) -> &'static str {
        self.description.documentation
    }
    /// The parameters, fixed for a run.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.group(py, VariableGroup::Parameter)
    }
    /// The inputs, held over each step.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.group(py, VariableGroup::Input)
    }
    /// The continuous states.
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.group(py, VariableGroup::State)
    }
    /// The calculated outputs (invariants, angles, flags).
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.group(py, VariableGroup::Output)
    }
    /// Every variable: parameters, inputs, states, outputs.
    #[getter]
    fn variables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let all: Vec<Variable> = self
            .description
            .variables()
            .map(|p| Variable::of(p.group, p.index_in_group, p.variable))
            .collect();
        PyTuple::new(py, all)
    }
    /// The experiment the model runs with by default.
    #[getter]
    fn default_experiment(&self) -> DefaultExperiment {
        let e = self.description.default_experiment;
        DefaultExperiment {
            start_time: e.start_time,
            stop_time: e.stop_time,
            step_size: e.step_size,
            tolerance: e.tolerance,
        }
    }

    /// The variable called `name` (KeyError if there is none).
    fn __getitem__(&self, name: &str) -> PyResult<Variable> {
        let placed = self.description.variables().find(|p| p.variable.name == name);
        placed
            .map(|p| Variable::of(p.group, p.index_in_group, p.variable))
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "the model {} has no variable named {name}",
                    self.description.name
                ))
            })
    }

    fn __contains__(&self, name: &str) -> bool {
        self.description.find(name).is_some()
    }

    fn __repr__(&self) -> String {
        let d = self.description;
        format!(
            "ModelInfo({:?}: {} parameters, {} inputs, {} states, {} outputs)",
            d.name,
            d.parameters.len(),
            d.inputs.len(),
            d.states.len(),
            d.outputs.len()
        )
    }
}

impl ModelInfo {
    fn group<'py>(&self, py: Python<'py>, group: VariableGroup) -> PyResult<Bound<'py, PyTuple>> {
        let vars: Vec<Variable> = self
            .description
            .group(group)
            .iter()
            .enumerate()
            .map(|(i, v)| Variable::of(group, i, v))
            .collect();
        PyTuple::new(py, vars)
    }
}

/// The catalog entry of the model or controller called `name`, and which it is.
pub fn find_entry(name: &str) -> PyResult<(CatalogEntry, &'static str)> {
    attitude::models::find(name)
        .map(|e| (e, "model"))
        .or_else(|| {
            attitude::controllers::CATALOG
                .iter()
                .find(|e| e.description.name == name)
                .map(|e| (*e, "controller"))
        })
        .ok_or_else(|| unknown_model(name))
}

/// Every model of the catalog, in its fixed order.
#[pyfunction]
pub fn models() -> Vec<ModelInfo> {
    attitude::models::CATALOG
        .iter()
        .map(|e| ModelInfo {
            description: e.description,
            kind: "model",
        })
        .collect()
}

/// Every controller of the catalog (control laws declared as models, with no states).
#[pyfunction]
pub fn controllers() -> Vec<ModelInfo> {
    attitude::controllers::CATALOG
        .iter()
        .map(|e| ModelInfo {
            description: e.description,
            kind: "controller",
        })
        .collect()
}

/// The model or controller called `name` (KeyError naming the models if there is none).
#[pyfunction]
pub fn model(name: &str) -> PyResult<ModelInfo> {
    let (entry, kind) = find_entry(name)?;
    Ok(ModelInfo {
        description: entry.description,
        kind,
    })
}

/// A built-in scenario: one of the chapter's examples.
#[pyclass(module = "attitude", frozen, get_all)]
pub struct ScenarioInfo {
    /// Its name (`ex13_2`), what `attitude.run` takes.
    pub name: &'static str,
    /// The model it runs.
    pub model: &'static str,
    /// One-line title.
    pub title: String,
    /// What it shows.
    pub description: String,
    /// Stop time [s]; runs start at 0.
    pub stop_time: f64,
    /// Output interval [s].
    pub output_interval: f64,
}

#[pymethods]
impl ScenarioInfo {
    fn __repr__(&self) -> String {
        format!("ScenarioInfo({:?}, model={:?}: {})", self.name, self.model, self.title)
    }
}

/// Every built-in scenario, in the order `attitude list` prints them.
#[pyfunction]
pub fn scenarios() -> PyResult<Vec<ScenarioInfo>> {
    BUILTIN
        .iter()
        .map(|(name, _)| {
            let s = Scenario::load(name).map_err(scenario_error)?;
            Ok(ScenarioInfo {
                name,
                model: s.model.description.name,
                title: s.title,
                description: s.description,
                stop_time: s.stop_time,
                output_interval: s.output_interval,
            })
        })
        .collect()
}
