//! One run of a campaign: the nominal scenario with run k's draws set on the plant
//! and the controller, read back, and the loop stepped to the stop time with every
//! communication point handed to an observer; or, with an external controller
//! process, the plant stepped by that process ([`crate::process`]).

use std::sync::atomic::{AtomicBool, Ordering};

use attitude::closed_loop::{ClosedLoop, ControllerError, SampledController, read_back};
use attitude::format::Short;
use attitude::scenario::initial_plant;
use attitude::simulator::{Linearize, Plant};

use crate::controller::ControllerSpec;
use crate::dispersion::{Assignment, Target};
use crate::process::command::CommandSpec;
use crate::spec::Campaign;

/// How often (in communication steps) a run looks at the stop flag.
const STOP_CHECK_STEPS: u64 = 1024;

/// Why a run could not be recorded: the campaign itself is wrong, or it was stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A dispersed value is not what the plant or controller runs with: it was
    /// overwritten (an input the controller drives, say) or never reached the model.
    #[error(
        "the dispersion of {name} did not reach the {side}: run {run} drew {}, but the {side} runs with {}",
        Short(*drawn),
        Short(*runs_with)
    )]
    NotReached {
        /// The variable.
        name: String,
        /// "plant" or "controller".
        side: &'static str,
        /// The run.
        run: u64,
        /// The value drawn and set.
        drawn: f64,
        /// The value read back.
        runs_with: f64,
    },
    /// The nominal set-up cannot be built (the same for every run).
    #[error("{0}")]
    Setup(String),
    /// The stop flag was raised; the run is not recorded.
    #[error("the campaign was stopped")]
    Stopped,
}

/// What a run reports at each communication point: k, the time \[s\], the plant's
/// states then calculated outputs (the outputs only where the plan evaluates them),
/// and its inputs.
pub trait Observer {
    /// Takes communication point `k`.
    fn observe(&mut self, k: u64, time: f64, measured: &[f64], inputs: &[f64]);
}

/// What a run ends with besides what its observer saw.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// What was drawn, then the values set as read back (as drawn where the run
    /// failed before they could be read).
    pub values: Vec<f64>,
    /// Why the run failed to start or to integrate, if it did.
    pub failure: Option<String>,
}

/// A loop without a controller: the plant runs open loop.
struct NoController;

impl SampledController for NoController {
    fn name(&self) -> &str {
        "none"
    }
    fn input_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn sample(&mut self, _: f64, _: &[f64], _: &mut [f64]) -> Result<(), ControllerError> {
        Ok(())
    }
    fn advance(&mut self, _: f64, _: f64) -> Result<(), ControllerError> {
        Ok(())
    }
    fn value(&mut self, _: &str) -> Option<f64> {
        None
    }
}

/// Run `k`'s draws: the drawn values and the assignments, dispersion by dispersion.
fn draw(c: &Campaign, k: u64) -> Result<(Vec<f64>, Vec<Vec<Assignment>>), String> {
    let mut drawn = Vec::new();
    let mut assignments = Vec::new();
    for d in &c.dispersions {
        let (values, set) = d.draw(c.seed, k)?;
        drawn.extend(values);
        assignments.push(set);
    }
    Ok((drawn, assignments))
}

/// The values of `assignments` as a record holds them: drawn values first within
/// each dispersion, then the assigned ones (here as set, before read-back).
fn as_set(c: &Campaign, drawn: &[f64], assignments: &[Vec<Assignment>]) -> Vec<f64> {
    let mut values = Vec::new();
    let mut at = 0;
    for (d, set) in c.dispersions.iter().zip(assignments) {
        let n = d.drawn_names().len();
        values.extend_from_slice(&drawn[at..at + n]);
        at += n;
        values.extend(set.iter().map(|a| a.value));
    }
    values
}

/// Run `k`'s plant set up with the draws, and the controller's overrides; a
/// sentence (the run fails) where the plant refuses a value.
type Built = (Box<dyn Linearize>, Vec<(String, f64)>);

fn build_plant(c: &Campaign, assignments: &[Vec<Assignment>]) -> Result<Result<Built, String>, RunError> {
    let mut plant = initial_plant(&c.scenario).map_err(|e| RunError::Setup(e.to_string()))?;
    let mut overrides = Vec::new();
    for a in assignments.iter().flatten() {
        match a.target {
            Target::Plant => {
                if let Err(e) = plant.set_by_name(&a.name, a.value) {
                    return Ok(Err(format!("the plant refused {}: {e}", a.name)));
                }
            }
            Target::Controller => overrides.push((a.name.clone(), a.value)),
        }
    }
    if let Err(e) = plant.apply_parameters().and_then(|()| plant.check_state()) {
        return Ok(Err(format!("the plant refused its dispersed values: {e}")));
    }
    Ok(Ok((plant, overrides)))
}

/// The loop of run `k`, its plant and controller set up with the draws; a sentence
/// (the run fails) where the plant or controller refuses a value.
fn build(c: &Campaign, assignments: &[Vec<Assignment>]) -> Result<Result<ClosedLoop, String>, RunError> {
    let (plant, overrides) = match build_plant(c, assignments)? {
        Ok(built) => built,
        Err(failure) => return Ok(Err(failure)),
    };
    let controller: Box<dyn SampledController> = match &c.controller {
        Some(spec) => match spec.instantiate(&overrides, 0.0, c.scenario.stop_time, c.step) {
            Ok(controller) => controller,
            Err(e) => return Ok(Err(format!("the controller refused its values: {e}"))),
        },
        None => Box::new(NoController),
    };
    let mut lp = ClosedLoop::new(plant, controller).map_err(|e| RunError::Setup(e.to_string()))?;
    if c.plan.evaluate_outputs {
        lp.evaluate_outputs();
    }
    Ok(Ok(lp))
}

/// Reads every assigned value back (`value` of each) after the first command;
/// refuses one that is not what was set, bit for bit.
fn check_read_back(
    assignments: &[Vec<Assignment>],
    k: u64,
    mut value: impl FnMut(&Assignment) -> Option<f64>,
) -> Result<Vec<f64>, RunError> {
    let mut values = Vec::new();
    for a in assignments.iter().flatten() {
        let side = match a.target {
            Target::Plant => "plant",
            Target::Controller => "controller",
        };
        let runs_with = value(a).unwrap_or(f64::NAN);
        if runs_with.to_bits() != a.value.to_bits() {
            return Err(RunError::NotReached {
                name: a.name.clone(),
                side,
                run: k,
                drawn: a.value,
                runs_with,
            });
        }
        values.push(runs_with);
    }
    Ok(values)
}

/// Reads every assigned value back from the loop after its first command.
fn read_back_all(lp: &mut ClosedLoop, assignments: &[Vec<Assignment>], k: u64) -> Result<Vec<f64>, RunError> {
    check_read_back(assignments, k, |a| match a.target {
        Target::Plant => read_back(lp.plant(), &a.name),
        Target::Controller => lp.controller_mut().value(&a.name),
    })
}

/// Runs run `k` with its plant stepped by the external controller process `command`.
fn execute_external(
    c: &Campaign,
    k: u64,
    command: &CommandSpec,
    assignments: &[Vec<Assignment>],
    mut values: Vec<f64>,
    observer: &mut dyn Observer,
    stop: &AtomicBool,
) -> Result<Outcome, RunError> {
    let plant = match build_plant(c, assignments)? {
        Ok((plant, _)) => plant,
        Err(failure) => {
            return Ok(Outcome {
                values,
                failure: Some(failure),
            });
        }
    };
    let mut read_back_plant = |plant: &dyn Plant| -> Result<(), RunError> {
        // A controller process has no parameters to read back: the spec refuses their dispersions.
        let back = check_read_back(assignments, k, |a| read_back(plant, &a.name))?;
        for (&at, x) in c.plan.assigned_positions.iter().zip(back) {
            values[at] = x;
        }
        Ok(())
    };
    let failure = crate::process::execute(c, k, command, plant, &mut read_back_plant, observer, stop)?;
    Ok(Outcome { values, failure })
}

/// The schedule's input changes after t = 0, each at its communication point.
fn schedule_points(c: &Campaign) -> Vec<(u64, usize, f64)> {
    c.scenario
        .schedule
        .iter()
        .filter(|e| e.time > 0.0 && e.time < c.scenario.stop_time)
        .map(|e| ((e.time / c.step).round() as u64, e.index, e.value))
        .collect()
}

/// Runs run `k` of campaign `c`, handing every communication point to `observer`;
/// stops early (`RunError::Stopped`) once `stop` is raised.
pub fn execute(c: &Campaign, k: u64, observer: &mut dyn Observer, stop: &AtomicBool) -> Result<Outcome, RunError> {
    let (drawn, assignments) = match draw(c, k) {
        Ok(d) => d,
        Err(failure) => {
            return Ok(Outcome {
                values: vec![f64::NAN; c.plan.columns.len()],
                failure: Some(failure),
            });
        }
    };
    let set = as_set(c, &drawn, &assignments);
    if let Some(command) = c.controller.as_ref().and_then(ControllerSpec::command) {
        return execute_external(c, k, command, &assignments, set, observer, stop);
    }
    let mut lp = match build(c, &assignments)? {
        Ok(lp) => lp,
        Err(failure) => {
            return Ok(Outcome {
                values: set,
                failure: Some(failure),
            });
        }
    };
    let schedule = schedule_points(c);
    let mut next_change = 0;
    let mut values = set;
    let n = c.steps();
    for step in 0..=n {
        let t = c.time_of(step);
        while next_change < schedule.len() && schedule[next_change].0 == step {
            let (_, index, value) = schedule[next_change];
            if let Err(e) = lp.plant_mut().set_input(index, value) {
                return Ok(failed(values, t, &e.to_string()));
            }
            next_change += 1;
        }
        if let Err(e) = lp.command() {
            return Ok(failed(values, t, &e.to_string()));
        }
        if step == 0 {
            let back = read_back_all(&mut lp, &assignments, k)?;
            for (&at, x) in c.plan.assigned_positions.iter().zip(back) {
                values[at] = x;
            }
        }
        observer.observe(step, t, lp.measured(), lp.plant().inputs());
        if step < n {
            if let Err(e) = lp.advance_to(c.time_of(step + 1)) {
                return Ok(failed(values, t, &e.to_string()));
            }
            if step % STOP_CHECK_STEPS == STOP_CHECK_STEPS - 1 && stop.load(Ordering::Relaxed) {
                return Err(RunError::Stopped);
            }
        }
    }
    Ok(Outcome { values, failure: None })
}

/// A run that failed at time `t` \[s\].
fn failed(values: Vec<f64>, t: f64, why: &str) -> Outcome {
    Outcome {
        values,
        failure: Some(format!("at t = {} s: {why}", Short(t))),
    }
}
