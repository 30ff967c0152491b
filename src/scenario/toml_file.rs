//! Reading a scenario from its TOML text: the file's shape ([`ScenarioFile`]) and one
//! reader per section, each refusing what its model cannot take with one sentence.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::builtin::builtin;
use super::definition::{InputChange, Scenario, catalog_model, check_input_time, checked, input_change, positive};
use super::error::ScenarioError;
use super::output_times::check_row_count;
use super::plot_panel::{PlotPanel, check_panels};
use crate::integrator::Method;
use crate::kinematics::{quaternion_from_euler313, quaternion_from_euler321};
use crate::model::{ModelDescription, VariableGroup};

/// `integrator = { method = "rk4", max_step = 0.001 }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorSpec {
    method: String,
    max_step: Option<f64>,
}

/// One `[[inputs]]` entry: from `at` [s] on, the named inputs take these values.
// No deny_unknown_fields here: serde cannot combine it with `flatten`; unknown
// names are caught when each is looked up among the model's inputs.
#[derive(Debug, Clone, Deserialize)]
struct InputEntry {
    at: f64,
    #[serde(flatten)]
    values: BTreeMap<String, f64>,
}

/// A scenario file as written, before it is checked against its model.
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

impl Scenario {
    /// Reads a scenario from TOML text, each section checked against the model in
    /// the order a reader meets them.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Format(one_line(text, &e)))?;
        let model = catalog_model(&file.model)?;
        let d = model.description;
        let parameters = read_parameters(d, &file.parameters)?;
        let equilibrium_state = read_initial(d, &file.initial)?;
        let disturbance = read_disturbance(d, &file.disturbance)?;
        let stop_time = positive("stop_time", file.stop_time)?;
        let output_interval = positive("output_interval", file.output_interval)?;
        check_row_count(stop_time, output_interval)?;
        let schedule = read_schedule(d, &file.inputs)?;
        let method = read_method(d, file.tolerance, file.integrator.as_ref(), output_interval)?;
        check_panels(d, &file.plot)?;
        check_mode_states(d, &file.mode_states)?;
        Ok(Scenario {
            name: file.name,
            title: file.title.unwrap_or_default(),
            description: file.description.unwrap_or_default().trim().to_string(),
            model,
            parameters,
            equilibrium_state,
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
            source: not_a_builtin(name_or_path, source),
        })?;
        Scenario::from_toml(&text)
    }
}

/// A missing file named like a built-in scenario (no directory, no extension) is
/// most likely a mistyped built-in name: the error says so and names them, keeping
/// its kind (NotFound), so callers that act on the cause still can.
fn not_a_builtin(name: &str, source: std::io::Error) -> std::io::Error {
    let bare = !name.contains(['/', '\\', '.']);
    if source.kind() != std::io::ErrorKind::NotFound || !bare {
        return source;
    }
    let names: Vec<&str> = super::builtin::BUILTIN.iter().map(|(n, _)| *n).collect();
    let shared = |n: &str| n.bytes().zip(name.bytes()).take_while(|(a, b)| a == b).count();
    let longest = names.iter().map(|n| shared(n)).max().unwrap_or(0);
    let nearest: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| longest >= 2 && shared(n) == longest)
        .collect();
    let hint = if nearest.is_empty() || nearest.len() > 8 {
        format!("none of the {} built-in scenarios is called that", names.len())
    } else {
        format!("the nearest built-in ones: {}", nearest.join(", "))
    };
    std::io::Error::new(
        source.kind(),
        format!("no such file, and no built-in scenario of that name ({hint})"),
    )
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

/// A TOML number or Boolean as the f64 the core carries (true = 1, false = 0).
fn toml_number(value: &toml::Value) -> Option<f64> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
        .or_else(|| value.as_bool().map(|b| if b { 1.0 } else { 0.0 }))
}

/// `[parameters]`: the model's defaults with the named parameters replaced.
fn read_parameters(d: &ModelDescription, table: &BTreeMap<String, toml::Value>) -> Result<Vec<f64>, ScenarioError> {
    let mut parameters = d.default_parameters();
    for (name, value) in table {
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
    Ok(parameters)
}

/// A conversion from Euler angles (psi, theta, phi) [rad] to a quaternion.
type EulerToQuaternion = fn(f64, f64, f64) -> [f64; 4];

/// The conversion an `[initial]` key names, if it is one of the Euler-angle keys.
fn euler_convention(key: &str) -> Option<EulerToQuaternion> {
    match key {
        "euler_313" | "euler_313_deg" => Some(quaternion_from_euler313),
        "euler_321" | "euler_321_deg" => Some(quaternion_from_euler321),
        _ => None,
    }
}

/// `[initial]`: the model's default state with the named states replaced, the
/// attitude given once, as q1..q4 or as one set of Euler angles.
fn read_initial(d: &ModelDescription, table: &BTreeMap<String, toml::Value>) -> Result<Vec<f64>, ScenarioError> {
    let mut state = d.default_state();
    check_one_attitude(table)?;
    for (key, value) in table {
        match euler_convention(key) {
            Some(to_quaternion) => set_attitude(d, &mut state, key, value, to_quaternion)?,
            None => set_initial_state(d, &mut state, key, value)?,
        }
    }
    Ok(state)
}

/// `initial.<key> = [psi, theta, phi]`: the quaternion states q1..q4 of `state` from
/// the Euler angles, through `to_quaternion`.
fn set_attitude(
    d: &ModelDescription,
    state: &mut [f64],
    key: &str,
    value: &toml::Value,
    to_quaternion: EulerToQuaternion,
) -> Result<(), ScenarioError> {
    let [psi, theta, phi] = euler_angles(key, value)?;
    let q = to_quaternion(psi, theta, phi);
    for (name, v) in ["q1", "q2", "q3", "q4"].iter().zip(q) {
        match d.find(name) {
            Some((VariableGroup::State, i)) => state[i] = v,
            _ => {
                return Err(ScenarioError::Invalid(format!(
                    "{} has no quaternion state, so initial.{key} cannot be used",
                    d.name
                )));
            }
        }
    }
    Ok(())
}

/// `initial.<key> = number`: the state named `key`.
fn set_initial_state(
    d: &ModelDescription,
    state: &mut [f64],
    key: &str,
    value: &toml::Value,
) -> Result<(), ScenarioError> {
    let number = value.as_float().or_else(|| value.as_integer().map(|i| i as f64));
    match (d.find(key), number) {
        (Some((VariableGroup::State, i)), Some(v)) => state[i] = v,
        (Some((VariableGroup::State, _)), None) => {
            return Err(ScenarioError::Invalid(format!("initial.{key} must be a number")));
        }
        _ => return Err(ScenarioError::Invalid(format!("{} has no state named {key}", d.name))),
    }
    Ok(())
}

/// The three angles [rad] of `initial.<key>`, converted from degrees for a `_deg` key.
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

/// `[disturbance]`: what a run adds to the named states at t = 0, zero elsewhere.
fn read_disturbance(d: &ModelDescription, table: &BTreeMap<String, f64>) -> Result<Vec<f64>, ScenarioError> {
    let mut disturbance = vec![0.0; d.states.len()];
    for (name, value) in table {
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
    Ok(disturbance)
}

/// `[[inputs]]`: the input schedule, sorted by time (stable for equal times).
fn read_schedule(d: &ModelDescription, entries: &[InputEntry]) -> Result<Vec<InputChange>, ScenarioError> {
    let mut schedule = Vec::new();
    for entry in entries {
        check_input_time(entry.at)?;
        for (name, value) in &entry.values {
            schedule.push(input_change(d, entry.at, name, *value)?);
        }
    }
    schedule.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(schedule)
}

/// `tolerance` and `integrator`: DP5(4) at the tolerance (the model's default when
/// absent), or RK4 at `max_step` (the output interval when absent); a tolerance
/// with RK4 or a `max_step` with DP5(4) is refused rather than ignored.
fn read_method(
    d: &ModelDescription,
    tolerance: Option<f64>,
    integrator: Option<&IntegratorSpec>,
    output_interval: f64,
) -> Result<Method, ScenarioError> {
    let rtol = match tolerance {
        Some(t) => positive("tolerance", t)?,
        None => d.default_experiment.tolerance,
    };
    let Some(spec) = integrator else {
        return Ok(Method::Dopri5 { rtol });
    };
    match spec.method.as_str() {
        "dopri5" if spec.max_step.is_some() => Err(ScenarioError::Invalid(
            "integrator.max_step is the step of rk4; dopri5 chooses its own".to_string(),
        )),
        "dopri5" => Ok(Method::Dopri5 { rtol }),
        "rk4" if tolerance.is_some() => Err(ScenarioError::Invalid(
            "tolerance is the relative tolerance of dopri5; rk4 takes a max_step".to_string(),
        )),
        "rk4" => Ok(Method::Rk4 {
            max_step: positive("integrator.max_step", spec.max_step.unwrap_or(output_interval))?,
        }),
        other => Err(ScenarioError::Invalid(format!(
            "unknown integrator {other}; use dopri5 or rk4"
        ))),
    }
}

/// `mode_states`: every name a state of the model.
fn check_mode_states(d: &ModelDescription, names: &[String]) -> Result<(), ScenarioError> {
    match names
        .iter()
        .find(|name| !matches!(d.find(name), Some((VariableGroup::State, _))))
    {
        Some(name) => Err(ScenarioError::Invalid(format!(
            "mode_states names {name}, which is not a state of {}",
            d.name
        ))),
        None => Ok(()),
    }
}
