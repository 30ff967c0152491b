//! A controller of the catalog (`attitude::controllers`) closing the loop around a
//! plant on a plant server, as the example controllers do.
//!
//! A catalog controller is a model without states: its inputs are the plant signals
//! it measures and its outputs the plant inputs it commands, each named as the
//! plant's variable (the catalog tests that the names close the loop). So a
//! [`CatalogController`] wires itself to a plant by name alone: every controller
//! input reads the plant output of the same name, every controller output drives the
//! plant input of the same name, and every controller parameter the plant also has
//! (the inertia tensor `J_xx` ... of the PD law) starts at the plant's value. The
//! law is the core's; nothing here repeats it.

use attitude::controllers;
use attitude::kinematics::{principal_angle, quaternion_conjugate, quaternion_multiply};
use attitude::model::Variable;
use attitude::simulator::{Plant, PlantError};

use crate::client::PlantHandle;

/// Why a catalog controller cannot drive a plant.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// The catalog has no controller of that name.
    #[error("there is no controller named \"{name}\" in the catalog")]
    UnknownController {
        /// The name asked for.
        name: String,
    },
    /// A controller input has no plant output of its name to read.
    #[error("the controller {controller} reads {input}, which the plant {plant} has no output of")]
    NoSignal {
        /// The controller.
        controller: &'static str,
        /// The plant's model.
        plant: String,
        /// The controller input.
        input: &'static str,
    },
    /// A controller output has no plant input of its name to drive.
    #[error("the controller {controller} commands {output}, which the plant {plant} has no input of")]
    NoInput {
        /// The controller.
        controller: &'static str,
        /// The plant's model.
        plant: String,
        /// The controller output.
        output: &'static str,
    },
    /// The controller refused a setting, a parameter or its inputs.
    #[error("the controller {controller} refused {what}: {error}")]
    Refused {
        /// The controller.
        controller: &'static str,
        /// What it refused ("the value for zeta", "the plant's outputs").
        what: String,
        /// Why.
        error: PlantError,
    },
}

/// A catalog controller wired to one plant by name.
pub struct CatalogController {
    law: Box<dyn Plant>,
    /// For each controller input, the index of the plant output it reads.
    reads: Vec<usize>,
    /// For each controller output, the index of the plant input it drives.
    drives: Vec<usize>,
    inputs: Vec<f64>,
    outputs: Vec<f64>,
}

impl CatalogController {
    /// The catalog controller `name` for `plant`: every parameter the plant also has
    /// set to the plant's value when it was created, then `settings` by name (gains,
    /// reference).
    pub fn for_plant(name: &str, plant: &PlantHandle, settings: &[(&str, f64)]) -> Result<Self, ControllerError> {
        let entry = controllers::find(name).ok_or_else(|| ControllerError::UnknownController { name: name.into() })?;
        let d = entry.description;
        let refused = |what: String| {
            move |error| ControllerError::Refused {
                controller: d.name,
                what,
                error,
            }
        };
        let mut law = (entry.create)().map_err(refused("its defaults".into()))?;
        let layout = plant.layout();
        for p in d.parameters {
            if let Some(i) = layout.parameter_index(p.name) {
                law.set_by_name(p.name, plant.start_values()[i])
                    .map_err(refused(format!("the plant's value for {}", p.name)))?;
            }
        }
        for (setting, value) in settings {
            law.set_by_name(setting, *value)
                .map_err(refused(format!("the value for {setting}")))?;
        }
        law.apply_parameters().map_err(refused("its parameters".into()))?;
        let missing = |group: &str, name: &'static str| match group {
            "input" => ControllerError::NoSignal {
                controller: d.name,
                plant: plant.model().into(),
                input: name,
            },
            _ => ControllerError::NoInput {
                controller: d.name,
                plant: plant.model().into(),
                output: name,
            },
        };
        let find = |vars: &'static [Variable], group: &str, index: &dyn Fn(&str) -> Option<usize>| {
            vars.iter()
                .map(|v| index(v.name).ok_or_else(|| missing(group, v.name)))
                .collect::<Result<Vec<usize>, _>>()
        };
        let reads = find(d.inputs, "input", &|n| layout.output_index(n))?;
        let drives = find(d.outputs, "output", &|n| layout.input_index(n))?;
        Ok(CatalogController {
            law,
            inputs: vec![0.0; reads.len()],
            outputs: vec![0.0; drives.len()],
            reads,
            drives,
        })
    }

    /// Writes the controller's commands for the plant's `outputs` (states, then
    /// calculated outputs) into the plant `inputs` it drives; the others are left as
    /// they are. Allocates nothing.
    pub fn command(&mut self, outputs: &[f64], inputs: &mut [f64]) -> Result<(), ControllerError> {
        for (u, i) in self.inputs.iter_mut().zip(&self.reads) {
            *u = outputs[*i];
        }
        if let Err(error) = self.law.set_inputs(&self.inputs) {
            return Err(ControllerError::Refused {
                controller: self.law.description().name,
                what: "the plant's outputs".into(),
                error,
            });
        }
        self.law.outputs(&mut self.outputs);
        for (y, i) in self.outputs.iter().zip(&self.drives) {
            inputs[*i] = *y;
        }
        Ok(())
    }
}

/// The rotation from the reference attitude `reference` to the body attitude `q`:
/// C(e) = C(q) C(reference)^T.
pub fn error_quaternion(reference: &[f64; 4], q: &[f64; 4]) -> [f64; 4] {
    quaternion_multiply(&quaternion_conjugate(reference), q)
}

/// The attitude error \[rad\]: the principal angle of the error quaternion taken the
/// short way, in [0, pi].
pub fn attitude_error_rad(reference: &[f64; 4], q: &[f64; 4]) -> f64 {
    let mut e = error_quaternion(reference, q);
    if e[3] < 0.0 {
        e.iter_mut().for_each(|v| *v = -*v);
    }
    // Normalise: the plant's quaternion is unit only to ~1e-13, and acos near 1 would
    // turn that into a spurious error of ~1e-6 rad.
    let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
    e.iter_mut().for_each(|v| *v /= norm);
    // 2 acos(q4) is ill-conditioned near zero; 2 atan2(|q_vec|, q4) is not.
    let vec_norm = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let angle = 2.0 * vec_norm.atan2(e[3]);
    debug_assert!((angle - principal_angle(&e)).abs() < 1e-6);
    angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::{ControlKind, ControlRequest, ControlResponse, encode_name};
    use crate::plants::{Limits, PlantTable};
    use attitude::kinematics::quaternion_from_euler313;

    /// A plant of `model` as a create reply describes it, away from its defaults.
    fn plant_handle(model: &str) -> PlantHandle {
        let mut table = PlantTable::new(Limits::default());
        let mut request = ControlRequest::new(ControlKind::Create);
        request.model = encode_name(model).unwrap();
        let mut reply = Box::new(ControlResponse::answering(&request));
        table.handle_control(1, &request, &mut reply);
        PlantHandle::from_layout_reply(&reply, model).unwrap()
    }

    #[test]
    fn each_controller_commands_its_plants_inputs_by_name_as_the_law_says() {
        for (name, plants) in controllers::DESIGNED_FOR {
            let entry = controllers::find(name).unwrap();
            for model in *plants {
                let plant = plant_handle(model);
                let layout = plant.layout();
                let mut controller = CatalogController::for_plant(name, &plant, &[]).unwrap();
                let mut inputs = vec![f64::NAN; layout.n_inputs()];
                controller.command(plant.outputs(), &mut inputs).unwrap();
                // The law by hand, every value set by name.
                let mut law = (entry.create)().unwrap();
                for p in entry.description.parameters {
                    if let Some(i) = layout.parameter_index(p.name) {
                        law.set_by_name(p.name, plant.start_values()[i]).unwrap();
                    }
                }
                for v in entry.description.inputs {
                    law.set_by_name(v.name, plant.output(v.name).unwrap()).unwrap();
                }
                let mut y = vec![0.0; entry.description.outputs.len()];
                law.outputs(&mut y);
                for (v, y) in entry.description.outputs.iter().zip(&y) {
                    let i = layout.input_index(v.name).unwrap();
                    assert_eq!(inputs[i].to_bits(), y.to_bits(), "{name} -> {model}.{}", v.name);
                }
                let untouched = (0..inputs.len()).filter(|i| inputs[*i].is_nan()).count();
                assert_eq!(
                    untouched,
                    layout.n_inputs() - entry.description.outputs.len(),
                    "{name} -> {model}"
                );
            }
        }
    }

    #[test]
    fn a_plant_without_the_controllers_signals_is_refused_by_name() {
        assert!(matches!(
            CatalogController::for_plant("NoSuchController", &plant_handle("RigidSpacecraft"), &[]),
            Err(ControllerError::UnknownController { .. })
        ));
        for entry in controllers::CATALOG {
            let d = entry.description;
            for model in attitude::models::CATALOG {
                let plant = plant_handle(model.description.name);
                let lacks = d.inputs.iter().find(|v| plant.layout().output_index(v.name).is_none());
                if let Some(v) = lacks {
                    let err = CatalogController::for_plant(d.name, &plant, &[]).err().unwrap();
                    assert!(err.to_string().contains(v.name), "{err}");
                }
            }
        }
    }

    #[test]
    fn the_attitude_error_is_the_short_way_angle() {
        let r = quaternion_from_euler313(0.3, 0.2, 0.1);
        assert!(attitude_error_rad(&r, &r) < 1e-12);
        let small = [0.01, 0.0, 0.0, (1.0f64 - 1e-4).sqrt()];
        assert!((attitude_error_rad(&[0.0, 0.0, 0.0, 1.0], &small) - 0.02).abs() < 1e-5);
        let flipped = small.map(|v| -v);
        assert!((attitude_error_rad(&[0.0, 0.0, 0.0, 1.0], &flipped) - 0.02).abs() < 1e-5);
    }
}
