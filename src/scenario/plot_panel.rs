//! The `[[plot]]` panels of a scenario: which variables its figure draws, against
//! what, in which display unit. This is the specification, checked against the model
//! when the scenario is read; drawing it is the command line's (`attitude-cli`).

use serde::Deserialize;

use super::error::ScenarioError;
use crate::format::Short;
use crate::model::{ModelDescription, VariableGroup};

/// The most panels a figure holds: each is drawn a few hundred pixels high, so more
/// would make a bitmap too tall to read.
pub const MAX_PANELS: usize = 16;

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
    /// Draws only the rows with time in [start, end] \[s\] (a short transient of a long run).
    pub time_range: Option<[f64; 2]>,
}

/// Display units a panel may ask for: (SI unit, display unit, factor from SI).
const DISPLAY_UNITS: [(&str, &str, f64); 3] = [
    ("rad", "deg", 180.0 / std::f64::consts::PI),
    ("rad/s", "deg/s", 180.0 / std::f64::consts::PI),
    ("m", "km", 1e-3),
];

/// The factor from a variable's SI unit `si_unit` to the display unit `display` (SI
/// when `None`), and the unit to show; a sentence when the variable cannot be shown so.
pub fn display_scale(si_unit: &str, display: Option<&str>) -> Result<(f64, String), String> {
    match display {
        None => Ok((1.0, si_unit.to_string())),
        Some(d) if d == si_unit => Ok((1.0, si_unit.to_string())),
        Some(d) => DISPLAY_UNITS
            .iter()
            .find(|(si, shown, _)| *si == si_unit && *shown == d)
            .map(|(_, shown, factor)| (*factor, shown.to_string()))
            .ok_or_else(|| format!("cannot show a variable in {si_unit} as {d}")),
    }
}

/// Says why the figure's panels cannot be drawn from a run of model `d`: too many,
/// an empty one, a variable a run does not record (a parameter, an unknown name),
/// or a display unit its variable cannot be shown in. Checked before the run.
pub(super) fn check_panels(d: &ModelDescription, panels: &[PlotPanel]) -> Result<(), ScenarioError> {
    if panels.len() > MAX_PANELS {
        return Err(ScenarioError::Invalid(format!(
            "a figure holds at most {MAX_PANELS} panels but the scenario has {}",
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
            display_scale(recorded_unit(d, name)?, unit.as_deref()).map_err(ScenarioError::Invalid)?;
        }
        check_time_range(panel.time_range)?;
    }
    Ok(())
}

/// The SI unit of `name` as a run records it: `time`, an input, a state or an
/// output of `d`; a sentence for a parameter (not recorded) or an unknown name.
fn recorded_unit<'a>(d: &'a ModelDescription, name: &str) -> Result<&'a str, ScenarioError> {
    match d.find(name) {
        _ if name == "time" => Ok("s"),
        Some((VariableGroup::Parameter, _)) => Err(ScenarioError::Invalid(format!(
            "plot variable {name} is a parameter of {}, which a run does not record",
            d.name
        ))),
        Some((group, i)) => Ok(d.group(group)[i].unit),
        None => Err(ScenarioError::Invalid(format!(
            "plot variable {name} is not a variable of {}",
            d.name
        ))),
    }
}

/// Refuses a `time_range` that is not a finite interval [start, end] with start < end.
fn check_time_range(range: Option<[f64; 2]>) -> Result<(), ScenarioError> {
    match range {
        Some([start, end]) if !(start.is_finite() && end.is_finite() && start < end) => {
            Err(ScenarioError::Invalid(format!(
                "a plot's time_range [{}, {}] is not an interval",
                Short(start),
                Short(end)
            )))
        }
        _ => Ok(()),
    }
}
