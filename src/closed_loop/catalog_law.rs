//! A controller of the catalog, in process, as a [`SampledController`].

use super::{ControllerError, SampledController};
use crate::controllers;
use crate::model::ModelDescription;
use crate::simulator::{Plant, PlantError};

/// A law of the controller catalog ([`crate::controllers`]) stepped in process.
pub struct CatalogLaw {
    law: Box<dyn Plant>,
    name: &'static str,
}

impl CatalogLaw {
    /// The catalog controller called `name` for a plant of model `plant` whose
    /// parameters are `plant_parameters`: every controller parameter the plant also
    /// has (the inertia tensor `J_xx` ... that scales the PD law's gains) starts at the
    /// plant's value, then `settings` are set by name (gains, reference), and the
    /// parameters are applied.
    pub fn for_plant(
        name: &str,
        plant: &ModelDescription,
        plant_parameters: &[f64],
        settings: &[(String, f64)],
    ) -> Result<CatalogLaw, ControllerError> {
        let entry = controllers::find(name).ok_or_else(|| {
            let known: Vec<_> = controllers::CATALOG.iter().map(|e| e.description.name).collect();
            ControllerError {
                controller: name.to_string(),
                what: format!("is not in the catalog; the controllers are {}", known.join(", ")),
            }
        })?;
        let d = entry.description;
        let refused = |what: &str| {
            let what = what.to_string();
            move |error: PlantError| ControllerError {
                controller: d.name.to_string(),
                what: format!("refused {what}: {error}"),
            }
        };
        let mut law = (entry.create)().map_err(refused("its defaults"))?;
        for (p, value) in plant.parameters.iter().zip(plant_parameters) {
            if d.parameters.iter().any(|c| c.name == p.name) {
                law.set_by_name(p.name, *value)
                    .map_err(refused(&format!("the plant's value for {}", p.name)))?;
            }
        }
        for (setting, value) in settings {
            law.set_by_name(setting, *value)
                .map_err(refused(&format!("the value for {setting}")))?;
        }
        law.apply_parameters().map_err(refused("its parameters"))?;
        Ok(CatalogLaw { law, name: d.name })
    }

    /// The law, as a plant (its parameters and inputs can be read back).
    pub fn law(&self) -> &dyn Plant {
        self.law.as_ref()
    }
}

impl SampledController for CatalogLaw {
    fn name(&self) -> &str {
        self.name
    }

    fn input_names(&self) -> Vec<String> {
        self.law
            .description()
            .inputs
            .iter()
            .map(|v| v.name.to_string())
            .collect()
    }

    fn output_names(&self) -> Vec<String> {
        self.law
            .description()
            .outputs
            .iter()
            .map(|v| v.name.to_string())
            .collect()
    }

    fn sample(&mut self, _time: f64, inputs: &[f64], outputs: &mut [f64]) -> Result<(), ControllerError> {
        if let Err(error) = self.law.set_inputs(inputs) {
            return Err(ControllerError {
                controller: self.name.to_string(),
                what: format!("refused the plant's values: {error}"),
            });
        }
        self.law.outputs(outputs);
        Ok(())
    }

    fn advance(&mut self, time: f64, h: f64) -> Result<(), ControllerError> {
        self.law.advance_to(time + h).map_err(|error| ControllerError {
            controller: self.name.to_string(),
            what: format!("could not step: {error}"),
        })
    }

    fn value(&mut self, name: &str) -> Option<f64> {
        super::read_back(self.law.as_ref(), name)
    }
}
