//! Running a scenario: output rows at exact multiples of the output interval, and the
//! integrator stopped on every input breakpoint.

use super::definition::Scenario;
use super::error::ScenarioError;
use super::output_times::output_times;
use crate::integrator::IntegrationError;
use crate::model::ModelDescription;
use crate::simulator::{Linearize, PlantError};

/// A column of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Variable name (`time` first).
    pub name: String,
    /// Unit.
    pub unit: String,
}

/// The result of a run: `time`, then the inputs, the states and the calculated
/// outputs (the one group order of every adapter, parameters left out), one row per
/// output time.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Column names and units.
    pub columns: Vec<Column>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        self.column_index(name)
            .map(|i| self.rows.iter().map(|r| r[i]).collect())
    }
}

/// Builds the scenario's plant at its initial condition: the equilibrium plus the
/// disturbance, with the schedule's inputs at t = 0 applied.
pub fn initial_plant(s: &Scenario) -> Result<Box<dyn Linearize>, ScenarioError> {
    let mut plant = equilibrium_plant(s)?;
    plant.set_state(&s.initial_state())?;
    for c in s.schedule.iter().filter(|c| c.time <= 0.0) {
        plant.set_input(c.index, c.value)?;
    }
    plant.start_from_state()?;
    Ok(plant)
}

/// Builds the scenario's plant at its equilibrium: the `[initial]` state, the inputs
/// at their defaults or held by `Scenario::set`, no disturbance and no schedule. The
/// point `attitude modes` linearises about.
pub fn equilibrium_plant(s: &Scenario) -> Result<Box<dyn Linearize>, ScenarioError> {
    let mut plant = (s.model.create)()?;
    for (i, v) in s.parameters.iter().enumerate() {
        plant.set_parameter(i, *v)?;
    }
    plant.apply_parameters()?;
    plant.set_method(s.method)?;
    plant.set_state(&s.equilibrium_state)?;
    plant.set_time(0.0)?;
    for &(index, value) in &s.held_inputs {
        plant.set_input(index, value)?;
    }
    Ok(plant)
}

/// The columns of a run of a model of description `d`: `time`, then the inputs, the
/// states and the calculated outputs, with their units.
pub fn columns(d: &ModelDescription) -> Vec<Column> {
    let mut columns = vec![Column {
        name: "time".into(),
        unit: "s".into(),
    }];
    for v in d.inputs.iter().chain(d.states).chain(d.outputs) {
        columns.push(Column {
            name: v.name.into(),
            unit: v.unit.into(),
        });
    }
    columns
}

/// Runs a scenario from t = 0 to its stop time.
pub fn run(s: &Scenario) -> Result<Trajectory, ScenarioError> {
    let columns = columns(s.model.description);
    let mut rows = Vec::new();
    run_rows(s, |time, inputs, values| {
        let mut row = Vec::with_capacity(columns.len());
        row.push(time);
        row.extend_from_slice(inputs);
        row.extend_from_slice(values);
        rows.push(row);
    })?;
    Ok(Trajectory { columns, rows })
}

/// Runs a scenario from t = 0 to its stop time as [`run`] does, handing each output
/// row to `row` instead of keeping it: the time \[s\], the inputs, then the states and
/// the calculated outputs (the columns of [`columns`] after `time`). For callers that
/// write rows where they need them (a batch of runs into one array); on an error the
/// rows already handed over are those before it.
pub fn run_rows(s: &Scenario, mut row: impl FnMut(f64, &[f64], &[f64])) -> Result<(), ScenarioError> {
    let d = s.model.description;
    let mut plant = initial_plant(s)?;
    let times = output_times(s.stop_time, s.output_interval)?;
    let edges: Vec<_> = s
        .schedule
        .iter()
        .filter(|c| c.time > 0.0 && c.time < s.stop_time)
        .collect();
    let n_all = d.states.len() + d.outputs.len();
    let mut values = vec![0.0; n_all];
    let mut next_edge = 0;
    for &t_out in &times {
        // Stop on every breakpoint before this output time, switching inputs there.
        while next_edge < edges.len() && edges[next_edge].time <= t_out {
            let t_edge = edges[next_edge].time;
            if t_edge > plant.time() {
                plant.advance_to(t_edge)?;
            }
            while next_edge < edges.len() && edges[next_edge].time == t_edge {
                plant.set_input(edges[next_edge].index, edges[next_edge].value)?;
                next_edge += 1;
            }
        }
        if t_out > plant.time() {
            plant.advance_to(t_out)?;
        }
        plant.all_outputs(&mut values);
        // A step after the first leaves the outputs unchecked (the engine's rule), so
        // one that overflows while the state stays finite is caught here, not written.
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            let name = d.states.iter().chain(d.outputs).nth(i).map_or("?", |v| v.name);
            return Err(PlantError::from(IntegrationError::NonFiniteOutput { name, time: t_out }).into());
        }
        row(t_out, plant.inputs(), &values);
    }
    Ok(())
}
