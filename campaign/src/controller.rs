//! The controller that closes a campaign's loop: a law of the catalog, a
//! co-simulation FMU, or an external process ([`crate::process`]).
//!
//! Whichever it is, every controller parameter the plant also has (the inertia
//! tensor that scales the PD law's gains) starts at the plant's *nominal* value,
//! what its designer knew, not at a run's dispersed one; then `[controller]
//! parameters` are set, then the run's own dispersions of the controller.

use std::path::Path;
use std::sync::Arc;

use attitude::closed_loop::{CatalogLaw, SampledController};
use attitude::model::ModelDescription;
use attitude::scenario::Scenario;

use crate::fmi::{FmuController, FmuUnit};
use crate::process::command::CommandSpec;
use crate::spec::{ControllerFile, SpecError};

/// Which controller closes the loop.
#[derive(Debug, Clone)]
pub enum ControllerKind {
    /// A law of the controller catalog, by name.
    Catalog(&'static str),
    /// A co-simulation FMU, extracted and loaded once for the campaign.
    Fmu(Arc<FmuUnit>),
    /// An external process started per run, stepping the run's plant through its
    /// plant service ([`crate::process`]).
    Command(Arc<CommandSpec>),
}

/// The campaign's controller, checked.
#[derive(Debug, Clone)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// `[controller] parameters`, by name.
    pub settings: Vec<(String, f64)>,
    /// Every parameter's nominal value: the controller's default, the plant's nominal
    /// where the plant has the parameter too, then the settings.
    pub nominal: Vec<(String, f64)>,
    /// The plant's nominal parameters (what the controller starts from).
    plant_parameters: Vec<f64>,
    plant: &'static ModelDescription,
}

impl ControllerSpec {
    pub(crate) fn from_file(file: ControllerFile, scenario: &Scenario, base_dir: &Path) -> Result<Self, SpecError> {
        let settings: Vec<(String, f64)> = file.parameters.into_iter().collect();
        if file.timeout.is_some() && file.command.is_none() {
            return Err(SpecError::Invalid(
                "controller.timeout is the time limit of an external controller process, which needs command".into(),
            ));
        }
        let plant = scenario.model.description;
        let plant_parameters = scenario.parameters.clone();
        match (file.catalog, file.fmu, file.command) {
            (Some(name), None, None) => {
                let law = CatalogLaw::for_plant(&name, plant, &plant_parameters, &settings)
                    .map_err(|e| SpecError::Invalid(format!("controller: {e}")))?;
                let d = law.law().description();
                let nominal = d
                    .parameters
                    .iter()
                    .zip(law.law().parameters())
                    .map(|(v, x)| (v.name.to_string(), *x))
                    .collect();
                Ok(ControllerSpec {
                    kind: ControllerKind::Catalog(d.name),
                    settings,
                    nominal,
                    plant_parameters,
                    plant,
                })
            }
            (None, Some(path), None) => {
                let unit = FmuUnit::open(&base_dir.join(&path))
                    .map_err(|e| SpecError::Invalid(format!("controller {path}: {e}")))?;
                let mut nominal: Vec<(String, f64)> = unit
                    .description
                    .variables
                    .iter()
                    .filter(|v| v.causality == "parameter")
                    .map(|v| (v.name.clone(), v.start.unwrap_or(0.0)))
                    .collect();
                for (name, value) in &mut nominal {
                    if let Some(i) = plant.parameters.iter().position(|p| p.name == name) {
                        *value = plant_parameters[i];
                    }
                }
                for (name, value) in &settings {
                    let slot = nominal.iter_mut().find(|(n, _)| n == name).ok_or_else(|| {
                        SpecError::Invalid(format!(
                            "controller {path}: {} has no parameter named {name}",
                            unit.description.model_name
                        ))
                    })?;
                    slot.1 = *value;
                }
                let spec = ControllerSpec {
                    kind: ControllerKind::Fmu(Arc::new(unit)),
                    settings,
                    nominal,
                    plant_parameters,
                    plant,
                };
                // One instance now, so that an FMU that cannot run is refused before
                // the campaign starts, and its names are checked against the plant's.
                let c = spec
                    .instantiate(&[], 0.0, scenario.stop_time, scenario.stop_time)
                    .map_err(|e| SpecError::Invalid(format!("controller {path}: {e}")))?;
                attitude::closed_loop::Wiring::by_name(plant, c.name(), &c.input_names(), &c.output_names())
                    .map_err(|e| SpecError::Invalid(format!("controller {path}: {e}")))?;
                Ok(spec)
            }
            (None, None, Some(text)) => {
                let command = CommandSpec::new(&text, file.timeout, scenario, base_dir)?;
                check_command_campaign(&settings, scenario)?;
                Ok(ControllerSpec {
                    kind: ControllerKind::Command(Arc::new(command)),
                    settings,
                    nominal: Vec::new(),
                    plant_parameters,
                    plant,
                })
            }
            _ => Err(SpecError::Invalid(
                "[controller] needs exactly one of catalog, fmu and command".into(),
            )),
        }
    }

    /// The controller's name (an external process's: its program's file name).
    pub fn name(&self) -> &str {
        match &self.kind {
            ControllerKind::Catalog(name) => name,
            ControllerKind::Fmu(unit) => &unit.description.model_name,
            ControllerKind::Command(command) => command.program(),
        }
    }

    /// The external process's command, if the controller is one.
    pub fn command(&self) -> Option<&CommandSpec> {
        match &self.kind {
            ControllerKind::Command(command) => Some(command),
            _ => None,
        }
    }

    /// The nominal value of the controller parameter called `name`.
    pub fn nominal_parameter(&self, name: &str) -> Option<f64> {
        self.nominal.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// A fresh controller for one run from `start` to `stop` \[s\] sampled every
    /// `step` \[s\], with `overrides` (the run's dispersions of the controller) set
    /// over the nominal values.
    pub fn instantiate(
        &self,
        overrides: &[(String, f64)],
        start: f64,
        stop: f64,
        step: f64,
    ) -> Result<Box<dyn SampledController>, String> {
        match &self.kind {
            ControllerKind::Catalog(name) => {
                let settings: Vec<(String, f64)> = self.settings.iter().chain(overrides).cloned().collect();
                let law = CatalogLaw::for_plant(name, self.plant, &self.plant_parameters, &settings)
                    .map_err(|e| e.to_string())?;
                Ok(Box::new(law))
            }
            ControllerKind::Fmu(unit) => {
                let mut parameters = self.nominal.clone();
                for (name, value) in overrides {
                    match parameters.iter_mut().find(|(n, _)| n == name) {
                        Some(slot) => slot.1 = *value,
                        None => parameters.push((name.clone(), *value)),
                    }
                }
                let c =
                    FmuController::new(unit.clone(), &parameters, (start, stop), step).map_err(|e| e.to_string())?;
                Ok(Box::new(c))
            }
            ControllerKind::Command(command) => Err(format!(
                "the controller process {} runs in its own process, not in the campaign's",
                command.program()
            )),
        }
    }
}

/// What an external controller process cannot be combined with: parameters (they
/// go into its command) and an input schedule (it sends every plant input each step).
fn check_command_campaign(settings: &[(String, f64)], scenario: &Scenario) -> Result<(), SpecError> {
    if !settings.is_empty() {
        return Err(SpecError::Invalid(
            "controller.parameters: an external controller process takes its parameters in its command, not from the campaign"
                .into(),
        ));
    }
    if scenario.schedule.iter().any(|e| e.time > 0.0) {
        return Err(SpecError::Invalid(
            "the scenario's input schedule cannot be flown with an external controller process, which sends every plant input at each step"
                .into(),
        ));
    }
    Ok(())
}
