//! What each run records, derived from the campaign: the columns of its dispersed
//! values, the envelopes' signals, and whether samples need the plant's outputs.

use attitude::scenario::Scenario;

use crate::controller::ControllerSpec;
use crate::dispersion::{Dispersion, Target};
use crate::metric::Metric;
use crate::signal::Signal;
use crate::spec::{OutputSpec, SpecError};

/// The columns runs.parquet has besides the dispersed values and the metrics.
pub const FIXED_COLUMNS: [&str; 4] = ["run", "pass", "failed", "reason"];

/// What each run records.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The dispersed values' columns, in the order a record holds them: for each
    /// dispersion what it drew, then the values it set, read back.
    pub columns: Vec<String>,
    /// For each column, whether it is a factor the metrics are ranked against.
    pub factors: Vec<bool>,
    /// For each value the dispersions set (in their order), its column.
    pub assigned_positions: Vec<usize>,
    /// The envelopes' signals, as `[output] envelopes` names them.
    pub envelopes: Vec<Signal>,
    /// Whether a sample evaluates the plant's calculated outputs (a metric or an
    /// envelope reads one).
    pub evaluate_outputs: bool,
}

/// The column of an assigned value: its name, `controller_` before a controller's.
pub fn column_name(target: Target, name: &str) -> String {
    match target {
        Target::Plant => name.to_string(),
        Target::Controller => format!("controller_{name}"),
    }
}

impl Plan {
    pub(crate) fn new(
        scenario: &Scenario,
        dispersions: &[Dispersion],
        metrics: &[Metric],
        output: &OutputSpec,
        controller: Option<&ControllerSpec>,
    ) -> Result<Plan, SpecError> {
        let mut columns = Vec::new();
        let mut factors = Vec::new();
        let mut assigned_positions = Vec::new();
        for d in dispersions {
            columns.extend(d.drawn_names());
            for (target, name) in d.assigned_names() {
                assigned_positions.push(columns.len());
                columns.push(column_name(target, &name));
            }
            factors.extend(d.factors());
        }
        let envelopes = output
            .envelopes
            .iter()
            .map(|name| Signal::resolve(&format!("envelope {name}"), name, scenario, controller))
            .collect::<Result<Vec<_>, _>>()?;
        let states = scenario.model.description.states.len();
        let evaluate_outputs = metrics
            .iter()
            .map(|m| &m.signal)
            .chain(&envelopes)
            .any(|s| s.needs_outputs(states));
        let mut all: Vec<&str> = FIXED_COLUMNS.to_vec();
        all.extend(columns.iter().map(String::as_str));
        all.extend(metrics.iter().map(|m| m.name.as_str()));
        for (k, name) in all.iter().enumerate() {
            if all[..k].contains(name) {
                return Err(SpecError::Invalid(format!(
                    "two columns of runs.parquet would be called {name}; rename the metric"
                )));
            }
        }
        Ok(Plan {
            columns,
            factors,
            assigned_positions,
            envelopes,
            evaluate_outputs,
        })
    }
}
