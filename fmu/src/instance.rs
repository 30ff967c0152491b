//! One FMU instance: a plant of a catalog model, the state machine state, the
//! importer's logger and a preallocated output buffer.
//!
//! Every method either succeeds or returns the sentence to log and leaves the
//! instance exactly as it was: arguments are checked completely before anything is
//! changed, and the plant's own operations are atomic. The C shells in
//! [`crate::fmi2::functions`] add NULL checks, the legality guard and panics.

use attitude::format::Short;
use attitude::integrator::Method;
use attitude::model::{ModelDescription, VariableType};
use attitude::models::CatalogEntry;
use attitude::{Plant, PlantError};

use crate::fmu_state::Saved;
use crate::legality::{self, State};
use crate::log::Logger;
use crate::variables::{self, Slot};

/// Relative tolerance for comparing times [s]: a communication point computed as
/// `n * h` rather than as a running sum differs by a few ulps, never by 1e-12.
pub const TIME_REL_TOL: f64 = 1e-12;

/// `a` and `b` are the same time up to [`TIME_REL_TOL`] (relative).
pub fn is_close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= TIME_REL_TOL * a.abs().max(b.abs())
}

/// One instance of one model.
pub struct Instance {
    /// State machine state.
    pub state: State,
    /// The importer's logger.
    pub log: Logger,
    entry: CatalogEntry,
    guid: String,
    plant: Box<dyn Plant>,
    /// States then calculated outputs, filled by `Plant::all_outputs`; allocated
    /// once so that GetReal and DoStep do not allocate.
    values: Vec<f64>,
    /// `values` no longer matches the plant and must be recomputed before a read.
    values_stale: bool,
    /// `stopTime` [s] when SetupExperiment defined one.
    stop_time: Option<f64>,
}

fn plant_of(entry: &CatalogEntry) -> Result<Box<dyn Plant>, String> {
    (entry.create)().map_err(|e| format!("the model {} cannot be created at its defaults: {e}.", entry.description.name))
}

impl Instance {
    /// A just-instantiated instance of `entry`, at the XML defaults.
    pub fn new(entry: CatalogEntry, guid: String, log: Logger) -> Result<Self, String> {
        let plant = plant_of(&entry)?;
        let d = entry.description;
        Ok(Instance {
            state: State::Instantiated,
            log,
            entry,
            guid,
            plant,
            values: vec![0.0; d.states.len() + d.outputs.len()],
            values_stale: true,
            stop_time: None,
        })
    }

    /// The model's description.
    pub fn description(&self) -> &'static ModelDescription {
        self.entry.description
    }

    /// The model's GUID.
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// The instance time [s].
    pub fn time(&self) -> f64 {
        self.plant.time()
    }

    /// fmi2SetupExperiment: integrator tolerance, start time [s] and stop time [s].
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Result<(), String> {
        let rtol = tolerance.unwrap_or(self.description().default_experiment.tolerance);
        if !(rtol.is_finite() && rtol > 0.0) {
            return Err(format!("expected a tolerance > 0 but it was {rtol:?}."));
        }
        if !start_time.is_finite() {
            return Err(format!("expected a finite startTime but it was {start_time:?}."));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return Err(format!("expected stopTime >= startTime = {start_time:?} but it was {stop:?}."));
        }
        // Checked above, so neither can fail; the plant refuses nothing it accepted here.
        self.plant.set_method(Method::Dopri5 { rtol }).map_err(sentence)?;
        self.plant.set_time(start_time).map_err(sentence)?;
        self.stop_time = stop_time;
        self.values_stale = true;
        Ok(())
    }

    /// fmi2ExitInitializationMode: the parameters and the initial state are checked
    /// as a whole and take effect; the outputs at the start time are computed.
    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        self.plant.apply_parameters().map_err(|e| format!("the parameters are not admissible: {e}."))?;
        self.plant.check_state().map_err(|e| format!("the initial state is not admissible: {e}."))?;
        self.plant.all_outputs(&mut self.values);
        self.values_stale = false;
        Ok(())
    }

    /// fmi2Reset: back to just instantiated, every variable at its XML default.
    pub fn reset(&mut self) -> Result<(), String> {
        self.plant = plant_of(&self.entry)?;
        self.state = State::Instantiated;
        self.stop_time = None;
        self.values_stale = true;
        Ok(())
    }

    fn refresh_values(&mut self) -> Result<(), String> {
        if self.values_stale {
            // In initialization mode, parameters set since instantiation must be in
            // effect for the calculated outputs (InitialUnknowns) to be right.
            self.plant.apply_parameters().map_err(|e| format!("the outputs cannot be computed because the parameters are not admissible: {e}."))?;
            self.plant.all_outputs(&mut self.values);
            self.values_stale = false;
        }
        Ok(())
    }

    fn slot(&self, vrs: &[u32], k: usize) -> Result<Slot, String> {
        let d = self.description();
        variables::slot(d, vrs[k]).ok_or_else(|| {
            format!("expected value references below {} but vr[{k}] was {}.", variables::count(d), vrs[k])
        })
    }

    /// The slot of `vrs[k]`, which must be a variable of type `ty`.
    fn typed_slot(&self, vrs: &[u32], k: usize, ty: VariableType) -> Result<Slot, String> {
        let slot = self.slot(vrs, k)?;
        let v = variables::variable(self.description(), slot);
        if v.ty != ty {
            return Err(format!("expected {} variable but {} (vr {}) is {}.", article(ty), v.name, vrs[k], v.ty.name()));
        }
        Ok(slot)
    }

    /// fmi2Get{Real,Integer,Boolean}: `put(k, value)` for each `vrs[k]`, all of type `ty`.
    pub fn get(&mut self, vrs: &[u32], ty: VariableType, mut put: impl FnMut(usize, f64)) -> Result<(), String> {
        let mut needs_outputs = false;
        for k in 0..vrs.len() {
            needs_outputs |= matches!(self.typed_slot(vrs, k, ty)?, Slot::Output(_));
        }
        if needs_outputs {
            self.refresh_values()?;
        }
        let ns = self.description().states.len();
        for k in 0..vrs.len() {
            let value = match self.slot(vrs, k)? {
                Slot::State(i) => self.plant.state()[i],
                Slot::Output(i) => self.values[ns + i],
                Slot::Input(i) => self.plant.inputs()[i],
                Slot::Parameter(i) => self.plant.parameters()[i],
            };
            put(k, value);
        }
        Ok(())
    }

    /// fmi2GetReal: `values[k]` is the value of `vrs[k]`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        self.get(vrs, VariableType::Real, |k, v| values[k] = v)
    }

    /// fmi2Set{Real,Integer,Boolean}: sets each `vrs[k]` (of type `ty`) to
    /// `value(k)`, all or none.
    pub fn set(&mut self, vrs: &[u32], ty: VariableType, value: impl Fn(usize) -> f64) -> Result<(), String> {
        let d = self.description();
        for k in 0..vrs.len() {
            let slot = self.typed_slot(vrs, k, ty)?;
            let v = variables::variable(d, slot);
            let allowed = legality::settable_in(slot.set_kind());
            if self.state as u32 & allowed == 0 {
                return Err(format!(
                    "{} (vr {}) is {} and cannot be set in state {}; expected {}.",
                    v.name,
                    vrs[k],
                    slot.kind_name(),
                    self.state,
                    legality::describe(allowed)
                ));
            }
            if let Err(e) = v.check_value(value(k)) {
                return Err(format!("the value {} for {} (vr {}) is {e}.", Short(value(k)), v.name, vrs[k]));
            }
        }
        for k in 0..vrs.len() {
            // Cannot fail: index, type and value were checked above.
            match self.slot(vrs, k)? {
                Slot::State(i) => self.plant.set_state_value(i, value(k)),
                Slot::Input(i) => self.plant.set_input(i, value(k)),
                Slot::Parameter(i) => self.plant.set_parameter(i, value(k)),
                Slot::Output(_) => unreachable!("calculated outputs are never settable"),
            }
            .map_err(sentence)?;
        }
        if !vrs.is_empty() {
            self.values_stale = true;
        }
        Ok(())
    }

    /// fmi2SetReal: sets `vrs[k]` to `values[k]`, all or none.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.set(vrs, VariableType::Real, |k| values[k])
    }

    /// fmi2DoStep: integrates exactly to `t + h` [s] with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let time = self.plant.time();
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("expected communicationStepSize > 0 but it was {h:?}."));
        }
        if !is_close(t, time) {
            return Err(format!("expected currentCommunicationPoint = {time:?} (the instance time) but it was {t:?}."));
        }
        let end = t + h;
        if let Some(stop) = self.stop_time
            && end > stop
            && !is_close(end, stop)
        {
            return Err(format!("expected currentCommunicationPoint + communicationStepSize <= stopTime = {stop:?} but it was {end:?}."));
        }
        self.plant.advance_to(end).map_err(|e| format!("the step from t = {time:?} s to {end:?} s failed: {e}."))?;
        // Calculated outputs are computed when first read after the step, so an
        // importer that reads only states pays only for the step. Unwrapped angles
        // continue from the previous read (the engine's rule; read at least every
        // half turn, as every importer that samples each step does).
        self.values_stale = true;
        self.log.debug(|| format!("fmi2DoStep: advanced from t = {time:?} s to {end:?} s."));
        Ok(())
    }

    /// Everything fmi2GetFMUstate saves.
    pub fn save(&self) -> Saved {
        Saved {
            state: self.state as u32,
            stop_time: self.stop_time,
            values: self.values.clone(),
            values_stale: self.values_stale,
            plant: self.plant.snapshot(),
        }
    }

    /// Checks that a saved state can be restored into this instance.
    pub fn check_saved(&self, saved: &Saved) -> Result<State, String> {
        let restorable = State::Instantiated as u32
            | State::InitializationMode as u32
            | State::StepComplete as u32
            | State::StepFailed as u32
            | State::StepCanceled as u32
            | State::Terminated as u32;
        let state = State::from_bits(saved.state).filter(|s| *s as u32 & restorable != 0).ok_or_else(|| {
            format!("expected an FMU state saved in {} but its state bits were {:#x}.", legality::describe(restorable), saved.state)
        })?;
        if saved.values.len() != self.values.len() {
            return Err(format!("expected an FMU state with {} output values but it has {}.", self.values.len(), saved.values.len()));
        }
        if let Some(stop) = saved.stop_time
            && !stop.is_finite()
        {
            return Err(format!("expected a finite stopTime in the FMU state but it was {stop:?}."));
        }
        Ok(state)
    }

    /// fmi2SetFMUstate: all or nothing.
    pub fn restore(&mut self, saved: &Saved) -> Result<(), String> {
        let state = self.check_saved(saved)?;
        self.plant.restore(&saved.plant).map_err(|e| format!("the FMU state cannot be restored: {e}."))?;
        self.state = state;
        self.stop_time = saved.stop_time;
        self.values.copy_from_slice(&saved.values);
        self.values_stale = saved.values_stale;
        Ok(())
    }
}

/// A plant error as the sentence to log.
fn sentence(e: PlantError) -> String {
    format!("{e}.")
}

/// "a Real", "an Integer", "a Boolean": for messages.
fn article(ty: VariableType) -> &'static str {
    match ty {
        VariableType::Real => "a Real",
        VariableType::Integer => "an Integer",
        VariableType::Boolean => "a Boolean",
    }
}
