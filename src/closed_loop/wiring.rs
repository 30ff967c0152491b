//! Which plant variable each controller input reads and each controller output
//! drives, found by name.

use crate::model::ModelDescription;

/// Why a controller cannot close a loop around a plant by names.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WiringError {
    /// A controller input has no plant state or output of its name to read.
    #[error("the controller {controller} reads {input}, which the plant {plant} has no state or output of")]
    NoSignal {
        /// The controller.
        controller: String,
        /// The plant's model.
        plant: &'static str,
        /// The controller input.
        input: String,
    },
    /// A controller output has no plant input of its name to drive.
    #[error("the controller {controller} commands {output}, which the plant {plant} has no input of")]
    NoInput {
        /// The controller.
        controller: String,
        /// The plant's model.
        plant: &'static str,
        /// The controller output.
        output: String,
    },
}

/// The indices that close a loop between a plant and a controller by names: every
/// controller input reads the plant state or output of its name, every controller
/// output drives the plant input of its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Wiring {
    /// For each controller input, the plant value it reads, indexed over the plant's
    /// states and then its calculated outputs (what [`crate::Plant::all_outputs`] writes).
    pub reads: Vec<usize>,
    /// For each controller output, the index of the plant input it drives.
    pub drives: Vec<usize>,
    /// Whether some controller input is a calculated output (not a state), so that
    /// sampling the plant must evaluate its outputs.
    pub reads_outputs: bool,
}

impl Wiring {
    /// The wiring of the controller called `controller`, whose inputs and outputs are
    /// called `inputs` and `outputs`, around a plant of model `plant`.
    pub fn by_name<S: AsRef<str>>(
        plant: &'static ModelDescription,
        controller: &str,
        inputs: &[S],
        outputs: &[S],
    ) -> Result<Wiring, WiringError> {
        let measured = |name: &str| plant.states.iter().chain(plant.outputs).position(|v| v.name == name);
        let reads = inputs
            .iter()
            .map(|name| {
                measured(name.as_ref()).ok_or_else(|| WiringError::NoSignal {
                    controller: controller.to_string(),
                    plant: plant.name,
                    input: name.as_ref().to_string(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let drives = outputs
            .iter()
            .map(|name| {
                plant
                    .inputs
                    .iter()
                    .position(|v| v.name == name.as_ref())
                    .ok_or_else(|| WiringError::NoInput {
                        controller: controller.to_string(),
                        plant: plant.name,
                        output: name.as_ref().to_string(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let reads_outputs = reads.iter().any(|&i| i >= plant.states.len());
        Ok(Wiring {
            reads,
            drives,
            reads_outputs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers;

    #[test]
    fn every_designed_pair_closes_and_reads_by_name() {
        for (name, plants) in controllers::DESIGNED_FOR {
            let c = controllers::find(name).unwrap().description;
            let inputs: Vec<_> = c.inputs.iter().map(|v| v.name).collect();
            let outputs: Vec<_> = c.outputs.iter().map(|v| v.name).collect();
            for model in *plants {
                let p = crate::models::find(model).unwrap().description;
                let w = Wiring::by_name(p, name, &inputs, &outputs).unwrap();
                let measured: Vec<_> = p.states.iter().chain(p.outputs).map(|v| v.name).collect();
                for (input, &i) in inputs.iter().zip(&w.reads) {
                    assert_eq!(measured[i], *input);
                }
                for (output, &i) in outputs.iter().zip(&w.drives) {
                    assert_eq!(p.inputs[i].name, *output);
                }
            }
        }
    }

    #[test]
    fn a_missing_name_is_named() {
        let p = crate::models::find("AircraftLongitudinal").unwrap().description;
        let err = Wiring::by_name(p, "C", &["omega_x"], &[]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "the controller C reads omega_x, which the plant AircraftLongitudinal has no state or output of"
        );
        let err = Wiring::by_name(p, "C", &[], &["M_x"]).unwrap_err();
        assert!(matches!(err, WiringError::NoInput { .. }), "{err}");
    }
}
