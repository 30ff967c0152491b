//! Scenarios as data: a model, parameter values, an initial state, a piecewise-constant
//! input schedule, a stop time and an output interval, written in TOML.
//!
//! ```toml
//! name = "ex13_4"
//! model = "RigidSpacecraft"
//! stop_time = 10.0          # s
//! output_interval = 0.01    # s
//! tolerance = 1e-10         # optional relative tolerance (DP5(4))
//! mode_states = ["u", "alpha"]  # optional: the states `attitude modes` linearises (default all)
//! # integrator = { method = "rk4", max_step = 0.001 }   # optional
//! [parameters]             # Real, Integer (n_wheels = 2) or Boolean (true/false)
//! J_xx = 400.0
//! [initial]                 # the equilibrium (trim): states by name; attitude also as Euler angles:
//! omega_x = 0.0             # euler_313 / euler_321 = [psi, theta, phi] in rad,
//! euler_313 = [0.0, 1.5707963267948966, 0.0]   # or euler_313_deg / euler_321_deg
//! [disturbance]             # optional: added to the [initial] states at t = 0
//! omega_z = 1e-5
//! [[inputs]]                # from `at` (s) on, the named inputs take these values
//! at = 0.0
//! M_x = 1000.0
//! [[plot]]                  # panels of `attitude run --plot`
//! variables = ["omega_x", "omega_y", "omega_z"]
//! unit = "deg/s"            # optional display unit: deg or deg/s for angles and rates, km for lengths
//! label = "Body rate"       # optional text of the vertical axis
//! time_range = [0.0, 2.0]   # optional: only this part of the run (s)
//! # x = "h"                 # optional: against this variable instead of time (x_unit, x_label)
//! [[plot]]
//! variables = ["T_rot", "H_norm"]
//! relative = true           # optional: (v - v(0)) / |v(0)| instead of v
//! ```
//!
//! An input keeps its value until a later entry names it; each `at` is an exact
//! breakpoint the integrator stops on, so a step in the input lands on its edge.
//!
//! Refused when read, each with one sentence: TOML errors (as "line L, column C:
//! ..."), unknown names, values a variable cannot take, the attitude given twice
//! (Euler angles and q1..q4, or two sets of angles), a `tolerance` with `rk4` or a
//! `max_step` with `dopri5`, more than [`MAX_ROWS`] output rows, more than
//! [`crate::plot::MAX_PANELS`] plot panels, an empty panel, a plotted parameter (a
//! run does not record them) and a display unit the variable cannot be shown in.
//!
//! The equilibrium and the disturbance are kept apart, so `attitude modes`
//! linearises at the equilibrium while `attitude run` starts from the disturbed
//! state: the equilibrium is the `[initial]` state with the inputs at their defaults
//! (or held by `--set`); the `[disturbance]` and the `[[inputs]]` schedule are what
//! a run adds to it.

mod builtin;
mod run;

pub use builtin::{BUILTIN, builtin};
pub use run::{Column, MAX_ROWS, Trajectory, equilibrium_plant, initial_plant, output_times, run};

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::format::Short;
use crate::integrator::Method;
use crate::kinematics::{quaternion_from_euler313, quaternion_from_euler321};
use crate::model::VariableGroup;
use crate::models::{self, CatalogEntry};

/// Why a scenario cannot be read or run.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not valid TOML of the scenario format.
    #[error("the scenario is not valid: {0}")]
    Format(String),
    /// A value is out of its range or names something that does not exist.
    #[error("{0}")]
    Invalid(String),
    /// The plant refused a setting or a step.
    #[error("{0}")]
    Plant(#[from] crate::simulator::PlantError),
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorSpec {
    method: String,
    max_step: Option<f64>,
}

// No deny_unknown_fields here: serde cannot combine it with `flatten`; unknown
// names are caught when each is looked up among the model's inputs.
#[derive(Debug, Clone, Deserialize)]
struct InputEntry {
    at: f64,
    #[serde(flatten)]
    values: BTreeMap<String, f64>,
}

/// One panel of a scenario's figure.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlotPanel {
    /// Variables drawn against time (or against `x`).
    pub variables: Vec<String>,
    /// Display unit: `deg` or `deg/s` converts from radians, `km` from metres; absent keeps SI.
    pub unit: Option<String>,
    /// Draw each variable's change relative to its start, (v - v(0)) / |v(0)|, so that
    /// quantities of different units share a panel (an energy that falls beside an
    /// angular momentum that stays).
    #[serde(default)]
    pub relative: bool,
    /// Text of the vertical axis, before the unit (the variable names when absent).
    pub label: Option<String>,
    /// The variable of the horizontal axis, when it is not time (a speed against altitude).
    pub x: Option<String>,
    /// Display unit of `x`, as `unit`.
    pub x_unit: Option<String>,
    /// Text of the horizontal axis, before its unit (the name of `x` when absent).
    pub x_label: Option<String>,
    /// Draws only the rows with time in [start, end] [s] (a short transient of a long run).
    pub time_range: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    title: Option<String>,
    description: Option<String>,
    model: String,
    stop_time: f64,
    output_interval: f64,
    tolerance: Option<f64>,
    integrator: Option<IntegratorSpec>,
    #[serde(default)]
    parameters: BTreeMap<String, toml::Value>,
    #[serde(default)]
    initial: BTreeMap<String, toml::Value>,
    #[serde(default)]
    disturbance: BTreeMap<String, f64>,
    #[serde(default)]
    inputs: Vec<InputEntry>,
    #[serde(default)]
    plot: Vec<PlotPanel>,
    #[serde(default)]
    mode_states: Vec<String>,
}

/// A breakpoint of the input schedule: from `time` on, input `index` is `value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputChange {
    /// Time of the edge [s].
    pub time: f64,
    /// Input index in the model's description.
    pub index: usize,
    /// New value, in the input's unit.
    pub value: f64,
}

/// A scenario checked against its model, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Short name (`ex13_2`).
    pub name: String,
    /// One-line title.
    pub title: String,
    /// Longer description.
    pub description: String,
    /// The model.
    pub model: CatalogEntry,
    /// Parameter values by index, over the model defaults.
    pub parameters: Vec<f64>,
    /// The equilibrium (trim) state of `[initial]`, complete: where `attitude modes`
    /// linearises.
    pub equilibrium_state: Vec<f64>,
    /// The disturbance added to the equilibrium at t = 0, one entry per state.
    pub disturbance: Vec<f64>,
    /// Input schedule, sorted by time (stable for equal times): the forcing of a
    /// run, not part of the equilibrium.
    pub schedule: Vec<InputChange>,
    /// Inputs held at a value for the whole run and at the equilibrium (`set`).
    pub held_inputs: Vec<(usize, f64)>,
    /// Stop time [s]; the run starts at 0.
    pub stop_time: f64,
    /// Output interval [s].
    pub output_interval: f64,
    /// Integrator.
    pub method: Method,
    /// Figure panels.
    pub plot: Vec<PlotPanel>,
    /// The states `attitude modes` linearises when it is given none (all when empty):
    /// the others, such as a position that moves in steady flight, are held.
    pub mode_states: Vec<String>,
}

/// Says why the figure's panels cannot be drawn from a run of model `d`: too many,
/// an empty one, a variable a run does not record (a parameter, an unknown name),
/// or a display unit its variable cannot be shown in. Checked before the run.
fn check_plot(d: &crate::model::ModelDescription, panels: &[PlotPanel]) -> Result<(), ScenarioError> {
    if panels.len() > crate::plot::MAX_PANELS {
        return Err(ScenarioError::Invalid(format!(
            "a figure holds at most {} panels but the scenario has {}",
            crate::plot::MAX_PANELS,
            panels.len()
        )));
    }
    for (k, panel) in panels.iter().enumerate() {
        if panel.variables.is_empty() {
            return Err(ScenarioError::Invalid(format!(
                "plot panel {} names no variables",
                k + 1
            )));
        }
        let axes = panel
            .variables
            .iter()
            .map(|v| (v, &panel.unit))
            .chain(panel.x.iter().map(|x| (x, &panel.x_unit)));
        for (name, unit) in axes {
            let si_unit = match d.find(name) {
                _ if name == "time" => "s",
                Some((VariableGroup::Parameter, _)) => {
                    return Err(ScenarioError::Invalid(format!(
                        "plot variable {name} is a parameter of {}, which a run does not record",
                        d.name
                    )));
                }
                Some((group, i)) => d.group(group)[i].unit,
                None => {
                    return Err(ScenarioError::Invalid(format!(
                        "plot variable {name} is not a variable of {}",
                        d.name
                    )));
                }
            };
            crate::plot::display_scale(si_unit, unit.as_deref()).map_err(ScenarioError::Invalid)?;
        }
        if let Some([start, end]) = panel.time_range
            && !(start.is_finite() && end.is_finite() && start < end)
        {
            return Err(ScenarioError::Invalid(format!(
                "a plot's time_range [{}, {}] is not an interval",
                Short(start),
                Short(end)
            )));
        }
    }
    Ok(())
}

/// A TOML error as one line, "line L, column C: message" (the parser's own text
/// quotes the offending line under it, which a one-line message cannot hold).
fn one_line(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let mut start = span.start.min(text.len());
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {column}: {message}")
        }
        None => message,
    }
}

/// A conversion from Euler angles (psi, theta, phi) [rad] to a quaternion.
type EulerToQuaternion = fn(f64, f64, f64) -> [f64; 4];

/// A TOML number or Boolean as the f64 the core carries (true = 1, false = 0).
fn toml_number(value: &toml::Value) -> Option<f64> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
        .or_else(|| value.as_bool().map(|b| if b { 1.0 } else { 0.0 }))
}

/// `value` checked against variable `name` of `d`: a sentence if it cannot take it.
fn checked(
    d: &crate::model::ModelDescription,
    group: VariableGroup,
    index: usize,
    value: f64,
) -> Result<f64, ScenarioError> {
    let v = &d.group(group)[index];
    v.check_value(value)
        .map(|()| value)
        .map_err(|e| ScenarioError::Invalid(format!("the value {} for {} is {e}", Short(value), v.name)))
}

fn positive(name: &str, value: f64) -> Result<f64, ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ScenarioError::Invalid(format!(
            "{name} must be a positive finite number but is {}",
            Short(value)
        )))
    }
}

fn euler_angles(key: &str, value: &toml::Value) -> Result<[f64; 3], ScenarioError> {
    let bad = || {
        ScenarioError::Invalid(format!(
            "initial.{key} must be an array of three numbers [psi, theta, phi]"
        ))
    };
    let array = value.as_array().ok_or_else(bad)?;
    if array.len() != 3 {
        return Err(bad());
    }
    let mut out = [0.0; 3];
    for (o, v) in out.iter_mut().zip(array) {
        *o = v
            .as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(bad)?;
    }
    if out.iter().any(|a| !a.is_finite()) {
        return Err(ScenarioError::Invalid(format!(
            "initial.{key} has an angle that is not finite"
        )));
    }
    if key.ends_with("_deg") {
        out.iter_mut().for_each(|a| *a = a.to_radians());
    }
    Ok(out)
}

/// The keys of `[initial]` that set the attitude quaternion q1..q4.
const ATTITUDE_KEYS: [&str; 8] = [
    "euler_313",
    "euler_313_deg",
    "euler_321",
    "euler_321_deg",
    "q1",
    "q2",
    "q3",
    "q4",
];

/// Refuses an `[initial]` table that gives the attitude two ways (Euler angles and
/// quaternion components, or two sets of angles): one would silently overwrite the
/// other, in the alphabetical order of their names.
fn check_one_attitude(initial: &BTreeMap<String, toml::Value>) -> Result<(), ScenarioError> {
    let given: Vec<&str> = ATTITUDE_KEYS
        .iter()
        .copied()
        .filter(|k| initial.contains_key(*k))
        .collect();
    let angles = given.iter().filter(|k| k.starts_with("euler")).count();
    if angles > 1 || (angles == 1 && given.len() > 1) {
        return Err(ScenarioError::Invalid(format!(
            "initial gives the attitude more than once ({}); give one of them",
            given.join(", ")
        )));
    }
    Ok(())
}

impl Scenario {
    /// Reads a scenario from TOML text.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Format(one_line(text, &e)))?;
        let model = models::find(&file.model).ok_or_else(|| {
            let known: Vec<_> = models::CATALOG.iter().map(|e| e.description.name).collect();
            ScenarioError::Invalid(format!(
                "unknown model {}; the models are {}",
                file.model,
                known.join(", ")
            ))
        })?;
        let d = model.description;
        let mut parameters = d.default_parameters();
        for (name, value) in &file.parameters {
            match (d.find(name), toml_number(value)) {
                (Some((VariableGroup::Parameter, i)), Some(v)) => {
                    parameters[i] = checked(d, VariableGroup::Parameter, i, v)?
                }
                (Some((VariableGroup::Parameter, _)), None) => {
                    return Err(ScenarioError::Invalid(format!(
                        "parameters.{name} must be a number or a Boolean"
                    )));
                }
                _ => {
                    return Err(ScenarioError::Invalid(format!(
                        "{} has no parameter named {name}",
                        d.name
                    )));
                }
            }
        }
        let mut initial_state = d.default_state();
        check_one_attitude(&file.initial)?;
        for (key, value) in &file.initial {
            let attitude: Option<EulerToQuaternion> = match key.as_str() {
                "euler_313" | "euler_313_deg" => Some(quaternion_from_euler313),
                "euler_321" | "euler_321_deg" => Some(quaternion_from_euler321),
                _ => None,
            };
            if let Some(to_quaternion) = attitude {
                let [psi, theta, phi] = euler_angles(key, value)?;
                let q = to_quaternion(psi, theta, phi);
                for (name, v) in ["q1", "q2", "q3", "q4"].iter().zip(q) {
                    match d.find(name) {
                        Some((VariableGroup::State, i)) => initial_state[i] = v,
                        _ => {
                            return Err(ScenarioError::Invalid(format!(
                                "{} has no quaternion state, so initial.{key} cannot be used",
                                d.name
                            )));
                        }
                    }
                }
                continue;
            }
            let number = value.as_float().or_else(|| value.as_integer().map(|i| i as f64));
            match (d.find(key), number) {
                (Some((VariableGroup::State, i)), Some(v)) => initial_state[i] = v,
                (Some((VariableGroup::State, _)), None) => {
                    return Err(ScenarioError::Invalid(format!("initial.{key} must be a number")));
                }
                _ => return Err(ScenarioError::Invalid(format!("{} has no state named {key}", d.name))),
            }
        }
        let mut disturbance = vec![0.0; d.states.len()];
        for (name, value) in &file.disturbance {
            match d.find(name) {
                Some((VariableGroup::State, i)) => disturbance[i] = checked(d, VariableGroup::State, i, *value)?,
                _ => {
                    return Err(ScenarioError::Invalid(format!(
                        "{} has no state named {name} to disturb",
                        d.name
                    )));
                }
            }
        }
        let stop_time = positive("stop_time", file.stop_time)?;
        let output_interval = positive("output_interval", file.output_interval)?;
        run::check_row_count(stop_time, output_interval)?;
        let mut schedule = Vec::new();
        for entry in &file.inputs {
            if !(entry.at.is_finite() && entry.at >= 0.0) {
                return Err(ScenarioError::Invalid(format!(
                    "an input entry has at = {}, which is not a time >= 0",
                    Short(entry.at)
                )));
            }
            for (name, value) in &entry.values {
                match d.find(name) {
                    Some((VariableGroup::Input, index)) => schedule.push(InputChange {
                        time: entry.at,
                        index,
                        value: checked(d, VariableGroup::Input, index, *value)?,
                    }),
                    _ => return Err(ScenarioError::Invalid(format!("{} has no input named {name}", d.name))),
                }
            }
        }
        schedule.sort_by(|a, b| a.time.total_cmp(&b.time));
        let rtol = match file.tolerance {
            Some(t) => positive("tolerance", t)?,
            None => d.default_experiment.tolerance,
        };
        let method = match &file.integrator {
            None => Method::Dopri5 { rtol },
            Some(spec) => match spec.method.as_str() {
                "dopri5" if spec.max_step.is_some() => {
                    return Err(ScenarioError::Invalid(
                        "integrator.max_step is the step of rk4; dopri5 chooses its own".to_string(),
                    ));
                }
                "dopri5" => Method::Dopri5 { rtol },
                "rk4" if file.tolerance.is_some() => {
                    return Err(ScenarioError::Invalid(
                        "tolerance is the relative tolerance of dopri5; rk4 takes a max_step".to_string(),
                    ));
                }
                "rk4" => Method::Rk4 {
                    max_step: positive("integrator.max_step", spec.max_step.unwrap_or(output_interval))?,
                },
                other => {
                    return Err(ScenarioError::Invalid(format!(
                        "unknown integrator {other}; use dopri5 or rk4"
                    )));
                }
            },
        };
        check_plot(d, &file.plot)?;
        for name in &file.mode_states {
            if !matches!(d.find(name), Some((VariableGroup::State, _))) {
                return Err(ScenarioError::Invalid(format!(
                    "mode_states names {name}, which is not a state of {}",
                    d.name
                )));
            }
        }
        Ok(Scenario {
            name: file.name,
            title: file.title.unwrap_or_default(),
            description: file.description.unwrap_or_default().trim().to_string(),
            model,
            parameters,
            equilibrium_state: initial_state,
            disturbance,
            schedule,
            held_inputs: Vec::new(),
            stop_time,
            output_interval,
            method,
            plot: file.plot,
            mode_states: file.mode_states,
        })
    }

    /// A built-in scenario by name, or a scenario file by path.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some(text) = builtin(name_or_path) {
            return Scenario::from_toml(text);
        }
        let text = std::fs::read_to_string(name_or_path).map_err(|source| ScenarioError::Io {
            path: name_or_path.to_string(),
            source,
        })?;
        Scenario::from_toml(&text)
    }

    /// The state at t = 0: the equilibrium plus the disturbance.
    pub fn initial_state(&self) -> Vec<f64> {
        self.equilibrium_state
            .iter()
            .zip(&self.disturbance)
            .map(|(x, dx)| x + dx)
            .collect()
    }

    /// Overrides a parameter, an equilibrium state (the disturbance is still added)
    /// or (for the whole run) an input by name; the value must be one the variable
    /// can take (an integer for an Integer, 0 or 1 for a Boolean).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ScenarioError> {
        let d = self.model.description;
        match d.find(name) {
            Some((VariableGroup::Parameter, i)) => self.parameters[i] = checked(d, VariableGroup::Parameter, i, value)?,
            Some((VariableGroup::State, i)) => self.equilibrium_state[i] = checked(d, VariableGroup::State, i, value)?,
            Some((VariableGroup::Input, index)) => {
                let value = checked(d, VariableGroup::Input, index, value)?;
                self.schedule.retain(|c| c.index != index);
                self.held_inputs.retain(|(i, _)| *i != index);
                self.held_inputs.push((index, value));
            }
            Some((VariableGroup::Output, _)) => {
                return Err(ScenarioError::Invalid(format!(
                    "{name} is an output of {} and cannot be set",
                    d.name
                )));
            }
            None => {
                return Err(ScenarioError::Invalid(format!(
                    "{} has no variable named {name}",
                    d.name
                )));
            }
        }
        Ok(())
    }

    /// Sets the relative tolerance (switching to DP5(4)).
    pub fn set_tolerance(&mut self, rtol: f64) -> Result<(), ScenarioError> {
        self.method = Method::Dopri5 {
            rtol: positive("tolerance", rtol)?,
        };
        Ok(())
    }

    /// Sets the stop time [s].
    pub fn set_stop_time(&mut self, t: f64) -> Result<(), ScenarioError> {
        self.stop_time = positive("stop time", t)?;
        Ok(())
    }

    /// Sets the output interval [s].
    pub fn set_output_interval(&mut self, dt: f64) -> Result<(), ScenarioError> {
        self.output_interval = positive("output interval", dt)?;
        Ok(())
    }
}
