//! The stepping engine: [`Simulator`], a model with its parameters, state, inputs and
//! integrator, advanced exactly to t + h with the inputs held, and its [`Plant`]
//! implementation.

use super::checks::{check_finite, check_index, check_length, check_method, check_value};
use super::freshness::Freshness;
use super::guarded::{check_point, guarded, model_check_state, model_data};
use super::linearization::DualScratch;
use super::sliced::Paused;
use super::{Advance, Plant, PlantError, PlantSnapshot};
use crate::integrator::{Dopri5, Dopri5Memory, IntegrationError, Method, RightHandSide, Rk4, StateArray, Stats};
use crate::model::{Model, ModelDescription, VariableGroup};

/// The integrator a simulator advances with, with its workspace and memory.
pub(super) enum Integrator<V: StateArray> {
    /// Adaptive DP5(4).
    Dopri5(Dopri5<V>),
    /// Fixed-step RK4.
    Rk4(Rk4),
}

/// A model with its parameters, state, inputs and integrator.
pub struct Simulator<M: Model> {
    pub(super) model: M,
    pub(super) parameters: Vec<f64>,
    pub(super) data: M::Data,
    /// Time [s].
    pub(super) time: f64,
    pub(super) state: M::State,
    pub(super) inputs: Vec<f64>,
    pub(super) method: Method,
    pub(super) integrator: Integrator<M::State>,
    /// What the caches below and the integrator's first stage still hold.
    pub(super) fresh: Freshness,
    /// The state a failed step puts back.
    pub(super) backup_state: M::State,
    /// The calculated outputs before unwrapping, at the current time, state, inputs
    /// and parameters when `fresh` says so.
    pub(super) raw_outputs: Vec<f64>,
    /// The outputs last read, which the next read's angles unwrap from.
    pub(super) angle_reference: Vec<f64>,
    pub(super) dual: DualScratch,
    /// An advance taken in slices ([`Plant::advance_within`]) that has not reached its end.
    pub(super) paused: Option<Paused<M::State>>,
}

impl<M: Model> Simulator<M> {
    /// A simulator at the model's defaults, at t = 0, with DP5(4) at the default tolerance.
    pub fn new(model: M) -> Result<Self, PlantError> {
        let d = model.description();
        let parameters = d.default_parameters();
        for (v, p) in d.parameters.iter().zip(&parameters) {
            check_value(v, *p)?;
        }
        let data = model_data(&model, &parameters, d.default_experiment.start_time)?;
        debug_assert_eq!(
            M::State::LEN,
            d.states.len(),
            "declare_model! makes the State type one entry per state"
        );
        let mut state = M::State::zeros();
        state.as_mut().copy_from_slice(&d.default_state());
        model_check_state(&model, state.as_ref(), d.default_experiment.start_time)?;
        let method = Method::Dopri5 {
            rtol: d.default_experiment.tolerance,
        };
        check_method(method)?;
        Ok(Simulator {
            integrator: Self::build_integrator(d, method),
            model,
            parameters,
            data,
            time: d.default_experiment.start_time,
            inputs: d.default_inputs(),
            method,
            fresh: Freshness::NEW,
            backup_state: state,
            raw_outputs: vec![0.0; d.outputs.len()],
            angle_reference: vec![0.0; d.outputs.len()],
            dual: DualScratch::new(d),
            paused: None,
            state,
        })
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The data derived from the current parameters.
    pub fn data(&self) -> &M::Data {
        &self.data
    }

    fn build_integrator(d: &ModelDescription, method: Method) -> Integrator<M::State> {
        match method {
            Method::Dopri5 { rtol } => {
                let mut atol = M::State::zeros();
                for (a, v) in atol.as_mut().iter_mut().zip(d.states) {
                    *a = rtol * v.nominal;
                }
                Integrator::Dopri5(Dopri5::new(rtol, atol))
            }
            Method::Rk4 { max_step } => Integrator::Rk4(Rk4::new(d.states.len(), max_step)),
        }
    }

    /// Checks a state set from outside and projects it once onto its manifold (a
    /// quaternion set one component at a time), on a copy so that a panic in the
    /// projection changes nothing.
    fn admit_state(&mut self) -> Result<(), PlantError> {
        model_check_state(&self.model, self.state.as_ref(), self.time)?;
        let mut projected = self.state;
        let changed = guarded(self.time, || self.model.project(projected.as_mut()))?;
        if changed {
            self.state = projected;
        }
        self.fresh.state_admitted(changed);
        Ok(())
    }

    /// [`Plant::advance_to`]: the step, and on any failure the point it started from.
    fn advance(&mut self, t_end: f64) -> Result<(), PlantError> {
        // Keep what a failed step must restore; copies, not allocations.
        self.backup_state = self.state;
        let backup_memory = self.memory();
        let start = self.time;
        let advanced = guarded(start, || {
            self.try_advance(t_end)?;
            self.arrive(t_end)
        });
        self.settle(start, backup_memory, advanced.and_then(|projected| projected))
    }

    /// Puts the time at the end of a step whose state is in place, and projects the
    /// state onto its manifold; returns whether the projection changed it. Model code:
    /// the caller guards it.
    pub(super) fn arrive(&mut self, t_end: f64) -> Result<bool, PlantError> {
        self.time = t_end;
        Ok(self.model.project(self.state.as_mut()))
    }

    /// Ends a step that started at `start` [s] with `backup_memory` and whose state and
    /// time are in place (`advanced`: whether the projection changed the state, or why
    /// it failed): the first step from a point set from outside has its outputs
    /// vetted, and a step that failed leaves the point it started from
    /// (`backup_state`) as it was.
    pub(super) fn settle(
        &mut self,
        start: f64,
        backup_memory: Dopri5Memory,
        advanced: Result<bool, PlantError>,
    ) -> Result<(), PlantError> {
        let mut result = advanced.map(|projected| self.fresh.stepped(projected));
        // The first step from a point set from outside is accepted only where every
        // output is finite (a parameter of 1e300 can make one infinite while the
        // states stay finite); the outputs it evaluates are the ones read next.
        if result.is_ok() && self.fresh.outputs_need_vetting() {
            result = self.evaluate_outputs();
            if result.is_ok() {
                self.fresh.outputs_found_finite();
            }
        }
        if result.is_err() {
            self.state = self.backup_state;
            self.set_memory(backup_memory);
            self.time = start;
            self.fresh.step_refused();
        }
        result
    }

    /// What the step-size controller remembers (the default for RK4, which has none).
    pub(super) fn memory(&self) -> Dopri5Memory {
        match &self.integrator {
            Integrator::Dopri5(ig) => ig.memory,
            Integrator::Rk4(_) => Dopri5Memory::default(),
        }
    }

    /// Puts back what the step-size controller remembered.
    pub(super) fn set_memory(&mut self, memory: Dopri5Memory) {
        if let Integrator::Dopri5(ig) = &mut self.integrator {
            ig.memory = memory;
        }
    }

    /// The checks every advance to `t_end` [s] passes before it starts: forward in
    /// time, pending parameters applied, a state set from outside admitted.
    fn prepare_advance(&mut self, t_end: f64) -> Result<(), PlantError> {
        if !(t_end.is_finite() && t_end > self.time) {
            return Err(PlantError::StepNotForward {
                time: self.time,
                end: t_end,
            });
        }
        self.apply_parameters()?;
        if self.fresh.state_needs_check() {
            self.admit_state()?;
        }
        Ok(())
    }

    fn try_advance(&mut self, t_end: f64) -> Result<(), PlantError> {
        if M::State::LEN == 0 {
            // Nothing to integrate (a controller's pure output map): time only moves.
            return Ok(());
        }
        let k1_valid = self.fresh.derivative_current();
        let Simulator {
            model,
            data,
            inputs,
            state,
            integrator,
            time,
            ..
        } = self;
        let inputs: &[f64] = inputs;
        let mut rhs = ModelStages {
            model: &*model,
            data: &*data,
            inputs,
        };
        match integrator {
            Integrator::Dopri5(ig) => ig.advance(&mut rhs, *time, state, t_end, k1_valid)?,
            Integrator::Rk4(ig) => ig.advance(&mut rhs, *time, state.as_mut(), t_end)?,
        }
        Ok(())
    }

    /// Checks `state` as [`Plant::set_state`] does and makes it the current state;
    /// the caller says what that makes stale.
    fn replace_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("states", d.states.len(), state.len())?;
        for (v, x) in d.states.iter().zip(state) {
            check_finite(v.name, *x)?;
        }
        model_check_state(&self.model, state, self.time)?;
        self.state.as_mut().copy_from_slice(state);
        Ok(())
    }
}

/// A model's derivatives with its data and held inputs, as the integrator's stages
/// call them: inlined into every stage, whatever the model's size.
pub(super) struct ModelStages<'a, M: Model> {
    pub(super) model: &'a M,
    pub(super) data: &'a M::Data,
    pub(super) inputs: &'a [f64],
}

impl<M: Model> RightHandSide for ModelStages<'_, M> {
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.derivatives(self.data, t, x, self.inputs, dx);
    }
}

impl<M: Model> Plant for Simulator<M> {
    fn description(&self) -> &'static ModelDescription {
        self.model.description()
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn set_time(&mut self, time: f64) -> Result<(), PlantError> {
        check_finite("time", time)?;
        self.cancel_paused();
        self.time = time;
        self.fresh.time_set();
        Ok(())
    }

    fn state(&self) -> &[f64] {
        self.state.as_ref()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        self.replace_state(state)?;
        self.cancel_paused();
        self.fresh.state_set();
        Ok(())
    }

    fn set_state_continuous(&mut self, state: &[f64]) -> Result<(), PlantError> {
        self.replace_state(state)?;
        self.cancel_paused();
        self.fresh.state_set_continuously();
        Ok(())
    }

    fn set_state_value(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("state", index, d.states.len())?;
        check_finite(d.states[index].name, value)?;
        // A single component may leave the state inadmissible until the others are set
        // (a quaternion set one element at a time), so it is checked when stepping.
        self.cancel_paused();
        self.state.as_mut()[index] = value;
        self.fresh.state_set();
        Ok(())
    }

    fn check_state(&self) -> Result<(), PlantError> {
        check_point(&self.model, &self.data, self.time, self.state.as_ref(), &self.inputs)
    }

    fn start_from_state(&mut self) -> Result<(), PlantError> {
        // A zero quaternion is refused before the projection, which leaves it zero.
        model_check_state(&self.model, self.state.as_ref(), self.time)?;
        let mut projected = self.state;
        let changed = guarded(self.time, || self.model.project(projected.as_mut()))?;
        check_point(&self.model, &self.data, self.time, projected.as_ref(), &self.inputs)?;
        if changed {
            // A new initial condition: what was read of the unprojected one is stale.
            self.state = projected;
            self.fresh.state_set();
        }
        self.fresh.state_admitted(changed);
        Ok(())
    }

    fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    fn set_inputs(&mut self, inputs: &[f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("inputs", d.inputs.len(), inputs.len())?;
        for (v, u) in d.inputs.iter().zip(inputs) {
            check_value(v, *u)?;
        }
        // Compare bits: an unchanged input keeps the first-same-as-last derivative valid.
        if self.inputs.iter().zip(inputs).any(|(a, b)| a.to_bits() != b.to_bits()) {
            self.cancel_paused();
            self.inputs.copy_from_slice(inputs);
            self.fresh.inputs_set();
        }
        Ok(())
    }

    fn set_input(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("input", index, d.inputs.len())?;
        check_value(&d.inputs[index], value)?;
        if self.inputs[index].to_bits() != value.to_bits() {
            self.cancel_paused();
            self.inputs[index] = value;
            self.fresh.inputs_set();
        }
        Ok(())
    }

    fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    fn set_parameter(&mut self, index: usize, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        check_index("parameter", index, d.parameters.len())?;
        check_value(&d.parameters[index], value)?;
        // Checked as a whole by apply_parameters (or the next step): a tensor set one
        // entry at a time may pass through inadmissible values on the way.
        if self.parameters[index].to_bits() != value.to_bits() {
            self.cancel_paused();
            self.parameters[index] = value;
            self.fresh.parameter_set();
        }
        Ok(())
    }

    fn apply_parameters(&mut self) -> Result<(), PlantError> {
        if self.fresh.parameters_pending() {
            self.data = model_data(&self.model, &self.parameters, self.time)?;
            self.fresh.parameters_applied();
        }
        Ok(())
    }

    fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), PlantError> {
        let d = self.model.description();
        match d.find(name) {
            Some((VariableGroup::Parameter, i)) => self.set_parameter(i, value),
            Some((VariableGroup::State, i)) => self.set_state_value(i, value),
            Some((VariableGroup::Input, i)) => self.set_input(i, value),
            Some((VariableGroup::Output, _)) => Err(PlantError::NotSettable {
                model: d.name,
                name: name.to_string(),
            }),
            None => Err(PlantError::UnknownVariable {
                model: d.name,
                name: name.to_string(),
            }),
        }
    }

    fn set_method(&mut self, method: Method) -> Result<(), PlantError> {
        check_method(method)?;
        self.cancel_paused();
        self.integrator = Self::build_integrator(self.model.description(), method);
        self.method = method;
        self.fresh.method_set();
        Ok(())
    }

    fn method(&self) -> Method {
        self.method
    }

    fn advance_to(&mut self, t_end: f64) -> Result<(), PlantError> {
        self.cancel_paused();
        self.prepare_advance(t_end)?;
        self.advance(t_end)
    }

    fn advance_within(&mut self, t_end: f64, budget: u64) -> Result<Advance, PlantError> {
        if !self.paused_toward(t_end) {
            self.cancel_paused();
            self.prepare_advance(t_end)?;
            self.begin_paused(t_end)?;
        }
        self.resume_paused(budget)
    }

    fn cancel_advance(&mut self) {
        self.cancel_paused();
    }

    fn outputs(&mut self, y: &mut [f64]) {
        self.read_outputs(y);
    }

    fn peek_outputs(&self, y: &mut [f64]) {
        self.peek_outputs_at_point(y);
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("derivatives", d.states.len(), dx.len())?;
        self.apply_parameters()?;
        guarded(self.time, || {
            self.model
                .derivatives(&self.data, self.time, self.state.as_ref(), &self.inputs, dx)
        })?;
        match dx.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(IntegrationError::NonFiniteRate {
                name: d.states[i].name,
                time: self.time,
            }
            .into()),
            None => Ok(()),
        }
    }

    fn stats(&self) -> Stats {
        match &self.integrator {
            Integrator::Dopri5(ig) => ig.stats,
            Integrator::Rk4(ig) => ig.stats,
        }
    }

    fn snapshot(&self) -> PlantSnapshot {
        self.take_snapshot()
    }

    fn restore(&mut self, snapshot: &PlantSnapshot) -> Result<(), PlantError> {
        // A paused advance is dropped once the snapshot passed its checks (by set_method).
        self.restore_snapshot(snapshot)
    }
}
