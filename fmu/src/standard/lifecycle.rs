//! The lifecycle of an instance, for any standard: the experiment, leaving
//! initialization, reset, and the Co-Simulation step.

use super::legality::MachineState;
use super::{Component, Standard};
use crate::interface::Interface;
use crate::log::Category;
use crate::status::{Failure, OK, Outcome};

/// The experiment: the tolerance (relative, for our integrator) and the stop time \[s\]
/// where defined, and the start time \[s\].
pub fn setup_experiment<S: Standard>(
    comp: &mut Component<S>,
    (tolerance_defined, tolerance): (bool, f64),
    start: f64,
    (stop_defined, stop): (bool, f64),
) -> Outcome {
    let tolerance = tolerance_defined.then_some(tolerance);
    let stop = stop_defined.then_some(stop);
    comp.instance.setup_experiment(tolerance, start, stop)?;
    comp.instance.log.debug(Category::Events, || {
        format!(
            "{}: tolerance {tolerance:?}, start {start:?} s, stop {stop:?} s",
            comp.function
        )
    });
    OK
}

/// Checks and applies the parameters and the initial state; Co-Simulation goes on to
/// the step state, Model Exchange to Event Mode.
pub fn exit_initialization_mode<S: Standard>(comp: &mut Component<S>) -> Outcome {
    comp.instance.exit_initialization_mode()?;
    comp.state = match comp.instance.interface {
        Interface::CoSimulation => S::State::STEP,
        Interface::ModelExchange => S::State::EVENT_MODE,
    };
    OK
}

/// Back to the state right after instantiation, every variable at its default.
pub fn reset<S: Standard>(comp: &mut Component<S>) -> Outcome {
    comp.instance.reset()?;
    comp.state = S::State::INSTANTIATED;
    OK
}

/// Integrates from `t` (the instance time, to a few ulps) exactly to `t + h` \[s\]. A
/// step that cannot be taken is a Discard with the instance at `t`, its last
/// successful time.
pub fn do_step<S: Standard>(comp: &mut Component<S>, t: f64, h: f64) -> Result<(), Failure> {
    comp.instance.do_step(t, h)?;
    comp.instance.log.debug(Category::Steps, || {
        format!("{}: advanced to t = {:?} s", comp.function, comp.instance.time())
    });
    Ok(())
}
