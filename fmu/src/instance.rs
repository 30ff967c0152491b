//! One FMU instance, shared by both standards and both interfaces: a plant of a
//! catalog model, the experiment, the calculated values read by importers and the
//! importer's logger. The state machine is the standard's (`fmi2/`, `fmi3/`), which
//! wraps this and decides which calls reach it.
//!
//! Every method either succeeds or returns the phrase to log and leaves the
//! instance exactly as it was: arguments are checked completely before anything is
//! changed, and the plant's own operations are atomic.
//!
//! Co-Simulation reads calculated outputs through `Plant::outputs`, which moves the
//! unwrapped-angle reference at each read after a step (the engine's rule). Model
//! Exchange reads them through `Plant::peek_outputs`, a pure function of (t, x, u, p)
//! and a reference that moves only at `CompletedIntegratorStep`.

use std::path::PathBuf;

use attitude::format::Short;
use attitude::integrator::Method;
use attitude::model::VariableType;
use attitude::models::CatalogEntry;
use attitude::{Linearize, ModelDescription, PlantError};

use crate::fmu_state::Saved;
use crate::interface::Interface;
use crate::log::Logger;
use crate::status::Failure;
use crate::variables::{Layout, Slot};

/// How many ulps of the larger time two times may differ by and still be the same
/// communication point: the importer's `t + h` and its `(n + 1) h` differ by one or
/// two, never more, so at t = 1e9 s a 1e-4 s mismatch is refused.
pub const TIME_ULPS: f64 = 8.0;

/// `a` and `b` are the same time up to [`TIME_ULPS`] ulps.
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_ULPS * f64::EPSILON * a.abs().max(b.abs())
}

/// A saved state's experiment is consistent with its time: start time \[s\] at or
/// before it, stop time \[s\] (if any) at or after it.
fn check_saved_times(saved: &Saved) -> Result<(), String> {
    let time = saved.plant.time;
    if !(saved.start_time.is_finite() && saved.start_time <= time) {
        return Err(format!(
            "expected a finite start time <= the saved time {time:?} s but it was {:?}",
            saved.start_time
        ));
    }
    if let Some(stop) = saved.stop_time
        && !(stop.is_finite() && (stop >= time || same_time(stop, time)))
    {
        return Err(format!(
            "expected a stop time >= the saved time {time:?} s but it was {stop:?}"
        ));
    }
    Ok(())
}

/// One instance of one model.
pub struct Instance {
    /// The interface it was created for.
    pub interface: Interface,
    /// The importer's logger.
    pub log: Logger,
    entry: &'static CatalogEntry,
    layout: Layout,
    guid: String,
    plant: Box<dyn Linearize>,
    /// Calculated outputs as last computed; allocated once so reads do not allocate.
    outputs: Vec<f64>,
    outputs_valid: bool,
    /// dx/dt as last computed.
    derivatives: Vec<f64>,
    derivatives_valid: bool,
    start_time: f64,
    stop_time: Option<f64>,
    resources: Option<PathBuf>,
}

fn plant_of(entry: &CatalogEntry) -> Result<Box<dyn Linearize>, String> {
    (entry.create)().map_err(|e| {
        format!(
            "the model {} cannot be created at its defaults: {e}",
            entry.description.name
        )
    })
}

/// A plant error as the phrase to log.
fn phrase(e: PlantError) -> String {
    e.to_string()
}

/// "a Real", "an Integer", "a Boolean": for messages.
fn article(ty: VariableType) -> &'static str {
    match ty {
        VariableType::Real => "a Real",
        VariableType::Integer => "an Integer",
        VariableType::Boolean => "a Boolean",
    }
}

impl Instance {
    /// A just-instantiated instance of `entry`, at the XML defaults.
    pub fn new(
        entry: &'static CatalogEntry,
        layout: Layout,
        guid: String,
        interface: Interface,
        log: Logger,
        resources: Option<PathBuf>,
    ) -> Result<Self, String> {
        let plant = plant_of(entry)?;
        let d = entry.description;
        Ok(Instance {
            interface,
            log,
            entry,
            layout,
            guid,
            plant,
            outputs: vec![0.0; d.outputs.len()],
            outputs_valid: false,
            derivatives: vec![0.0; d.states.len()],
            derivatives_valid: false,
            start_time: d.default_experiment.start_time,
            stop_time: None,
            resources,
        })
    }

    /// The model's description.
    pub fn description(&self) -> &'static ModelDescription {
        self.entry.description
    }

    /// The value-reference layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The model's GUID (instantiation token).
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// The resources folder the importer named, if it named one.
    pub fn resources(&self) -> Option<&PathBuf> {
        self.resources.as_ref()
    }

    /// The instance time \[s\].
    pub fn time(&self) -> f64 {
        self.plant.time()
    }

    fn invalidate(&mut self) {
        self.outputs_valid = false;
        self.derivatives_valid = false;
    }

    /// The experiment: integrator tolerance, start time \[s\] and stop time \[s\].
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), String> {
        let rtol = tolerance.unwrap_or(self.description().default_experiment.tolerance);
        if !start_time.is_finite() {
            return Err(format!("expected a finite startTime but it was {start_time:?}"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() {
                return Err(format!(
                    "expected a finite stopTime (or stopTimeDefined = false for none) but it was {stop:?}"
                ));
            }
            if stop < start_time {
                return Err(format!(
                    "expected stopTime >= startTime = {start_time:?} but it was {stop:?}"
                ));
            }
        }
        // The plant refuses a tolerance that is not positive, or that no step in
        // double precision can meet, with the reason.
        self.plant
            .set_method(Method::Dopri5 { rtol })
            .map_err(|e| format!("the tolerance cannot be used: {e}"))?;
        self.plant.set_time(start_time).map_err(phrase)?;
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.invalidate();
        Ok(())
    }

    /// Leaving initialization: the parameters and the initial state are checked as a
    /// whole and take effect; the outputs at the start time set the angle reference.
    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        self.plant
            .apply_parameters()
            .map_err(|e| format!("the parameters are not admissible: {e}"))?;
        self.plant
            .start_from_state()
            .map_err(|e| format!("the initial state is not admissible: {e}"))?;
        self.plant.outputs(&mut self.outputs);
        self.outputs_valid = true;
        self.derivatives_valid = false;
        Ok(())
    }

    /// Back to just instantiated, every variable at its XML default.
    pub fn reset(&mut self) -> Result<(), String> {
        self.plant = plant_of(self.entry)?;
        self.start_time = self.description().default_experiment.start_time;
        self.stop_time = None;
        self.invalidate();
        Ok(())
    }

    fn apply_parameters(&mut self) -> Result<(), String> {
        self.plant
            .apply_parameters()
            .map_err(|e| format!("the values cannot be computed because the parameters are not admissible: {e}"))
    }

    fn refresh_outputs(&mut self) -> Result<(), String> {
        if !self.outputs_valid {
            // Parameters set since instantiation must be in effect for the values
            // read in initialization mode to be right.
            self.apply_parameters()?;
            match self.interface {
                Interface::CoSimulation => self.plant.outputs(&mut self.outputs),
                Interface::ModelExchange => self.plant.peek_outputs(&mut self.outputs),
            }
            self.outputs_valid = true;
        }
        Ok(())
    }

    /// dx/dt at the current point. Parameters that are not admissible are an Error; a
    /// derivative the point does not have (not finite, or the model failing there) is
    /// a Discard, as an output that is not finite is: the importer may try another point.
    fn refresh_derivatives(&mut self) -> Result<(), Failure> {
        if !self.derivatives_valid {
            self.apply_parameters()?;
            self.plant
                .derivatives(&mut self.derivatives)
                .map_err(|e| Failure::discard(format!("the derivatives cannot be computed: {e}")))?;
            self.derivatives_valid = true;
        }
        Ok(())
    }

    /// The slot of `vrs[k]`, or the sentence saying there is none.
    pub fn slot(&self, vrs: &[u32], k: usize) -> Result<Slot, String> {
        self.layout.slot(vrs[k]).ok_or_else(|| {
            format!(
                "expected value references below {} but vr[{k}] was {}",
                self.layout.count(),
                vrs[k]
            )
        })
    }

    /// The slot of `vrs[k]`, which must be a variable of type `ty`.
    fn typed_slot(&self, vrs: &[u32], k: usize, ty: VariableType) -> Result<Slot, String> {
        let slot = self.slot(vrs, k)?;
        let actual = self.layout.ty(slot);
        if actual != ty {
            return Err(format!(
                "expected {} variable but {} (vr {}) is {}",
                article(ty),
                self.layout.name(slot),
                vrs[k],
                actual.name()
            ));
        }
        Ok(slot)
    }

    /// Reads variables of type `ty` (all as f64: an Integer integral, a Boolean 0 or
    /// 1): `put(k, value)` for each `vrs[k]`. A value that is not finite is a Discard
    /// (never OK with NaN).
    pub fn get(&mut self, vrs: &[u32], ty: VariableType, mut put: impl FnMut(usize, f64)) -> Result<(), Failure> {
        let (mut outputs, mut derivatives) = (false, false);
        for k in 0..vrs.len() {
            match self.typed_slot(vrs, k, ty)? {
                Slot::Output(_) => outputs = true,
                Slot::Derivative(_) => derivatives = true,
                _ => {}
            }
        }
        if outputs {
            self.refresh_outputs()?;
        }
        if derivatives {
            self.refresh_derivatives()?;
        }
        for k in 0..vrs.len() {
            let slot = self.slot(vrs, k)?;
            let value = match slot {
                Slot::Parameter(i) => self.plant.parameters()[i],
                Slot::Input(i) => self.plant.inputs()[i],
                Slot::State(i) => self.plant.state()[i],
                Slot::Output(i) => self.outputs[i],
                Slot::Derivative(i) => self.derivatives[i],
                Slot::Time => self.plant.time(),
            };
            if !value.is_finite() {
                return Err(Failure::discard(format!(
                    "{} (vr {}) is {} at t = {} s",
                    self.layout.name(slot),
                    vrs[k],
                    Short(value),
                    Short(self.time())
                )));
            }
            put(k, value);
        }
        Ok(())
    }

    /// Reads Real variables: `values[k]` is the value of `vrs[k]`.
    pub fn get_f64(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Failure> {
        self.get(vrs, VariableType::Real, |k, v| values[k] = v)
    }

    /// Writes variables of type `ty`, all or none: `value(k)` for each `vrs[k]`,
    /// checked against the variable (finite, integral, 0 or 1, in range); `may_set`
    /// is the standard's rule for which variables may be set in the current state.
    pub fn set(
        &mut self,
        vrs: &[u32],
        ty: VariableType,
        value: impl Fn(usize) -> f64,
        may_set: impl Fn(Slot) -> Result<(), String>,
    ) -> Result<(), String> {
        for k in 0..vrs.len() {
            self.check_settable(vrs, k, ty, value(k), &may_set)?;
        }
        for k in 0..vrs.len() {
            // Cannot fail: index, kind and value were checked above.
            match self.slot(vrs, k)? {
                Slot::Parameter(i) => self.plant.set_parameter(i, value(k)),
                Slot::Input(i) => self.plant.set_input(i, value(k)),
                Slot::State(i) => self.plant.set_state_value(i, value(k)),
                _ => unreachable!("checked above"),
            }
            .map_err(phrase)?;
        }
        if !vrs.is_empty() {
            self.invalidate();
        }
        Ok(())
    }

    /// Checks that `vrs[k]` names a variable of type `ty` that may be set now, to `value`.
    fn check_settable(
        &self,
        vrs: &[u32],
        k: usize,
        ty: VariableType,
        value: f64,
        may_set: impl Fn(Slot) -> Result<(), String>,
    ) -> Result<(), String> {
        let slot = self.typed_slot(vrs, k, ty)?;
        // Names are formatted only on refusal: a Set on the hot path allocates nothing.
        let name = || self.layout.name(slot);
        may_set(slot).map_err(|why| format!("{} (vr {}) is {} and {why}", name(), vrs[k], slot.kind_name()))?;
        let settable = matches!(slot, Slot::Parameter(_) | Slot::Input(_) | Slot::State(_));
        let Some(v) = self.layout.variable(slot).filter(|_| settable) else {
            return Err(format!(
                "{} (vr {}) is {} and is never set",
                name(),
                vrs[k],
                slot.kind_name()
            ));
        };
        v.check_value(value)
            .map_err(|e| format!("the value {} for {} (vr {}) is {e}", Short(value), name(), vrs[k]))
    }

    /// Writes Real variables, all or none.
    pub fn set_f64(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        may_set: impl Fn(Slot) -> Result<(), String>,
    ) -> Result<(), String> {
        self.set(vrs, VariableType::Real, |k| values[k], may_set)
    }

    /// Co-Simulation: integrates exactly to `t + h` \[s\] with the inputs held. A step
    /// that cannot be taken is a Discard and leaves the instance at `t`, which is
    /// then the last successful time.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Failure> {
        let time = self.plant.time();
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::error(format!(
                "expected communicationStepSize > 0 but it was {h:?}"
            )));
        }
        if !same_time(t, time) {
            return Err(Failure::error(format!(
                "expected currentCommunicationPoint = {time:?} (the instance time, to {TIME_ULPS} ulps) but it was {t:?}"
            )));
        }
        let end = t + h;
        if end <= time {
            return Err(Failure::error(format!(
                "expected a communicationStepSize above the time resolution at t = {time:?} s but it was {h:?}"
            )));
        }
        if let Some(stop) = self.stop_time
            && end > stop
            && !same_time(end, stop)
        {
            return Err(Failure::error(format!(
                "expected currentCommunicationPoint + communicationStepSize <= stopTime = {stop:?} but it was {end:?}"
            )));
        }
        self.plant.advance_to(end).map_err(|e| {
            Failure::discard(format!("the step from t = {time:?} s to {end:?} s was not taken because {e}; the instance stays at t = {time:?} s"))
        })?;
        self.invalidate();
        Ok(())
    }

    /// Model Exchange: the independent variable \[s\].
    pub fn set_time(&mut self, t: f64) -> Result<(), String> {
        if !t.is_finite() {
            return Err(format!("expected a finite time but it was {t:?}"));
        }
        self.plant.set_time(t).map_err(phrase)?;
        self.invalidate();
        Ok(())
    }

    fn check_state_count(&self, n: usize) -> Result<(), String> {
        let expected = self.description().states.len();
        if n == expected {
            Ok(())
        } else {
            Err(format!("expected {expected} continuous states but the array has {n}"))
        }
    }

    /// Model Exchange: the continuous states; values the model cannot use (not
    /// finite, a zero quaternion) are a Discard, so the solver can try again.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Failure> {
        self.check_state_count(x.len())?;
        self.plant
            .set_state_continuous(x)
            .map_err(|e| Failure::discard(format!("the states were not set because {e}")))?;
        self.invalidate();
        Ok(())
    }

    /// Model Exchange: the continuous states now.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<(), String> {
        self.check_state_count(x.len())?;
        x.copy_from_slice(self.plant.state());
        Ok(())
    }

    /// Model Exchange: dx/dt now; a derivative that is not finite is a Discard.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Failure> {
        self.check_state_count(dx.len())?;
        self.refresh_derivatives()?;
        if let Some(i) = self.derivatives.iter().position(|v| !v.is_finite()) {
            return Err(Failure::discard(format!(
                "der({}) is {:?} at t = {:?} s",
                self.description().states[i].name,
                self.derivatives[i],
                self.time()
            )));
        }
        dx.copy_from_slice(&self.derivatives);
        Ok(())
    }

    /// Model Exchange: the nominal magnitude of each state.
    pub fn nominals(&self, nominals: &mut [f64]) -> Result<(), String> {
        self.check_state_count(nominals.len())?;
        for (n, v) in nominals.iter_mut().zip(self.description().states) {
            *n = v.nominal;
        }
        Ok(())
    }

    /// Model Exchange: an accepted integrator step; the unwrapped angles continue
    /// from here.
    pub fn completed_integrator_step(&mut self) -> Result<(), String> {
        self.apply_parameters()?;
        self.plant.outputs(&mut self.outputs);
        self.outputs_valid = true;
        Ok(())
    }

    /// d(unknown)/d(known): unknowns are state derivatives, calculated outputs or
    /// states; knowns are states or inputs.
    fn jacobian_entry(&self, lin: &attitude::jacobian::Linearization, unknown: Slot, known: Slot) -> f64 {
        let nx = self.description().states.len();
        let column = match known {
            Slot::State(j) => j,
            Slot::Input(j) => nx + j,
            _ => unreachable!("knowns are checked"),
        };
        let pick = |a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>, i: usize| {
            if column < nx {
                a[(i, column)]
            } else {
                b[(i, column - nx)]
            }
        };
        match unknown {
            Slot::Derivative(i) => pick(&lin.a, &lin.b, i),
            Slot::Output(i) => pick(&lin.c, &lin.d, i),
            Slot::State(i) => f64::from(u8::from(column == i)),
            _ => unreachable!("unknowns are checked"),
        }
    }

    /// `vrs[k]` as a slot of one of the kinds `kinds` accepts; `expected` names them.
    fn slot_of_kind(&self, vrs: &[u32], k: usize, kinds: fn(Slot) -> bool, expected: &str) -> Result<Slot, String> {
        let s = self.slot(vrs, k)?;
        if kinds(s) {
            return Ok(s);
        }
        let (name, kind) = (self.layout.name(s), s.kind_name());
        Err(format!("expected {expected} but {name} (vr {}) is {kind}", vrs[k]))
    }

    /// The unknowns are state derivatives, outputs or states; the knowns states or
    /// inputs; the seed finite.
    fn check_partials_request(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Result<(), String> {
        let unknown = |s| matches!(s, Slot::Derivative(_) | Slot::Output(_) | Slot::State(_));
        for k in 0..unknowns.len() {
            self.slot_of_kind(
                unknowns,
                k,
                unknown,
                "a state derivative, an output or a state as unknown",
            )?;
        }
        let known = |s| matches!(s, Slot::State(_) | Slot::Input(_));
        for k in 0..knowns.len() {
            self.slot_of_kind(knowns, k, known, "a state or an input as known")?;
        }
        match seed.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(format!("expected a finite seed but seed[{k}] was {:?}", seed[k])),
            None => Ok(()),
        }
    }

    /// Directional (`adjoint` false: out = J seed) or adjoint (`adjoint` true:
    /// out = J^T seed) derivative of `unknowns` with respect to `knowns`, exact from
    /// dual numbers.
    pub fn partial_derivatives(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> Result<(), Failure> {
        self.check_partials_request(unknowns, knowns, seed)?;
        self.apply_parameters()?;
        let lin = self
            .plant
            .linearize()
            .map_err(|e| Failure::discard(format!("the Jacobian cannot be computed: {e}")))?;
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, u) in unknowns.iter().enumerate() {
            let u = self.layout.slot(*u).expect("checked");
            for (j, k) in knowns.iter().enumerate() {
                let entry = self.jacobian_entry(&lin, u, self.layout.slot(*k).expect("checked"));
                if adjoint {
                    out[j] += entry * seed[i];
                } else {
                    out[i] += entry * seed[j];
                }
            }
        }
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return Err(Failure::discard(format!(
                "the partial derivative {k} is {:?} at t = {:?} s",
                out[k],
                self.time()
            )));
        }
        Ok(())
    }

    /// Everything an FMU state saves, with the standard's state-machine state.
    pub fn save(&self, standard: u32, machine_state: u32) -> Saved {
        Saved {
            standard,
            interface: self.interface,
            machine_state,
            start_time: self.start_time,
            stop_time: self.stop_time,
            outputs: self.outputs.clone(),
            outputs_valid: self.outputs_valid,
            plant: self.plant.snapshot(),
        }
    }

    /// Checks that a saved state can be restored into this instance, every field of
    /// it, so nothing accepted here fails later. The state-machine bits are the
    /// standard's to check.
    pub fn check_saved(&self, saved: &Saved, standard: u32) -> Result<(), String> {
        self.check_saved_origin(saved, standard)?;
        self.check_saved_outputs(saved)?;
        check_saved_times(saved)?;
        // The plant checks its own snapshot completely; try it on a scratch plant.
        let mut scratch = plant_of(self.entry)?;
        scratch
            .restore(&saved.plant)
            .map_err(|e| format!("the FMU state's plant cannot be restored: {e}"))
    }

    /// A saved state was taken in this standard and interface.
    fn check_saved_origin(&self, saved: &Saved, standard: u32) -> Result<(), String> {
        if saved.standard != standard {
            return Err(format!(
                "expected an FMU state of FMI {standard} but it is of FMI {}",
                saved.standard
            ));
        }
        if saved.interface != self.interface {
            return Err(format!(
                "expected an FMU state of a {:?} instance but it is of a {:?} one",
                self.interface, saved.interface
            ));
        }
        Ok(())
    }

    /// A saved state has this model's outputs, finite where they are valid.
    fn check_saved_outputs(&self, saved: &Saved) -> Result<(), String> {
        if saved.outputs.len() != self.outputs.len() {
            return Err(format!(
                "expected an FMU state with {} outputs but it has {}",
                self.outputs.len(),
                saved.outputs.len()
            ));
        }
        if saved.outputs_valid
            && let Some(i) = saved.outputs.iter().position(|v| !v.is_finite())
        {
            return Err(format!(
                "expected finite saved outputs but {} is {:?}",
                self.description().outputs[i].name,
                saved.outputs[i]
            ));
        }
        Ok(())
    }

    /// Restores a saved state checked by [`Instance::check_saved`]; all or nothing.
    pub fn restore(&mut self, saved: &Saved, standard: u32) -> Result<(), String> {
        self.check_saved(saved, standard)?;
        self.plant
            .restore(&saved.plant)
            .map_err(|e| format!("the FMU state's plant cannot be restored: {e}"))?;
        self.start_time = saved.start_time;
        self.stop_time = saved.stop_time;
        self.outputs.copy_from_slice(&saved.outputs);
        self.outputs_valid = saved.outputs_valid;
        self.derivatives_valid = false;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_time_allows_a_few_ulps_only() {
        assert!(same_time(0.0, 0.0));
        assert!(same_time(0.1 + 0.2, 0.3));
        let t: f64 = 1e9;
        assert!(same_time(t, t + 4.0 * t * f64::EPSILON));
        assert!(!same_time(t, t + 1e-4));
        assert!(!same_time(0.01, 0.010000001));
        // A hundred steps of 0.01 summed against 100 * 0.01.
        let sum = (0..100).fold(0.0, |s, _| s + 0.01);
        assert!(!same_time(sum, 1.0) || (sum - 1.0).abs() < 1e-15);
    }
}
