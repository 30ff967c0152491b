//! A variable a run observes: a plant input, state or output, or the attitude error.

use attitude::kinematics::quaternion_conjugate;
use attitude::model::VariableGroup;
use attitude::scenario::Scenario;

use crate::controller::ControllerSpec;
use crate::spec::SpecError;

/// The name of the derived signal: the short-way angle of the plant's attitude from
/// the controller's reference \[rad\].
pub const ATTITUDE_ERROR: &str = "attitude_error";

/// Where a run reads a variable at each sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Signal {
    /// A plant input, by index.
    Input(usize),
    /// A plant state or calculated output, indexed over the states and then the
    /// outputs (as [`attitude::Plant::all_outputs`] writes them).
    Measured(usize),
    /// The short-way angle 2 atan2(|e|, |e4|) of the error quaternion e = conj(r) ⊗ q
    /// from the reference r to the plant's quaternion q (q1 at `q`, over the states).
    AttitudeError {
        /// Index of q1 among the states (q2..q4 follow).
        q: usize,
        /// conj(r).
        reference_conjugate: [f64; 4],
    },
}

impl Signal {
    /// The signal called `name`: a plant input, state or output of the scenario's
    /// model, or [`ATTITUDE_ERROR`] (the reference the controller's `q1_ref .. q4_ref`,
    /// else the identity). `what` names the use in sentences.
    pub fn resolve(
        what: &str,
        name: &str,
        scenario: &Scenario,
        controller: Option<&ControllerSpec>,
    ) -> Result<Signal, SpecError> {
        let d = scenario.model.description;
        if name == ATTITUDE_ERROR {
            let Some((VariableGroup::State, q)) = d.find("q1") else {
                return Err(SpecError::Invalid(format!(
                    "{what}: {} has no attitude quaternion for {ATTITUDE_ERROR}",
                    d.name
                )));
            };
            let mut r = [0.0, 0.0, 0.0, 1.0];
            if let Some(c) = controller {
                for (v, n) in r.iter_mut().zip(["q1_ref", "q2_ref", "q3_ref", "q4_ref"]) {
                    if let Some(x) = c.nominal_parameter(n) {
                        *v = x;
                    }
                }
            }
            let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            return Ok(Signal::AttitudeError {
                q,
                reference_conjugate: quaternion_conjugate(&r.map(|v| v / norm)),
            });
        }
        match d.find(name) {
            Some((VariableGroup::Input, i)) => Ok(Signal::Input(i)),
            Some((VariableGroup::State, i)) => Ok(Signal::Measured(i)),
            Some((VariableGroup::Output, i)) => Ok(Signal::Measured(d.states.len() + i)),
            Some((VariableGroup::Parameter, _)) => Err(SpecError::Invalid(format!(
                "{what}: {name} is a parameter of {}, which stays constant over a run",
                d.name
            ))),
            None => Err(SpecError::Invalid(format!(
                "{what}: {} has no variable named {name} (nor is it {ATTITUDE_ERROR})",
                d.name
            ))),
        }
    }

    /// Whether reading it needs the plant's calculated outputs evaluated.
    pub fn needs_outputs(&self, states: usize) -> bool {
        matches!(self, Signal::Measured(i) if *i >= states)
    }

    /// Its value from the plant's sampled states and outputs and its inputs.
    #[inline]
    pub fn value(&self, measured: &[f64], inputs: &[f64]) -> f64 {
        match *self {
            Signal::Input(i) => inputs[i],
            Signal::Measured(i) => measured[i],
            Signal::AttitudeError {
                q,
                reference_conjugate: r,
            } => {
                let b = [measured[q], measured[q + 1], measured[q + 2], measured[q + 3]];
                // conj(r) ⊗ b in the kinematics' product convention, written out so that
                // a sample allocates and copies nothing.
                let e = attitude::kinematics::quaternion_multiply(&r, &b);
                let vector = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                2.0 * vector.atan2(e[3].abs())
            }
        }
    }
}
