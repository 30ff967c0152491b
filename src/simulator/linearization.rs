//! The exact linearisation of a simulator about its current point, from dual
//! numbers: the Jacobians of the derivatives and outputs, one directional derivative
//! without allocating, and the model's names for the modes.

use std::panic::{AssertUnwindSafe, catch_unwind};

use num_dual::Dual64;

use super::checks::{check_finite, check_length};
use super::engine::Simulator;
use super::guarded::guarded;
use super::{Linearize, Plant, PlantError};
use crate::integrator::IntegrationError;
use crate::jacobian::{Linearization, linearize};
use crate::model::{ModeShape, Model, ModelDescription};

/// Dual-number copies of the state, inputs, derivatives and outputs, allocated once
/// so that a directional derivative allocates nothing.
pub(super) struct DualScratch {
    x: Vec<Dual64>,
    u: Vec<Dual64>,
    dx: Vec<Dual64>,
    y: Vec<Dual64>,
}

impl DualScratch {
    pub(super) fn new(d: &ModelDescription) -> Self {
        let zeros = |n: usize| vec![Dual64::from_re(0.0); n];
        DualScratch {
            x: zeros(d.states.len()),
            u: zeros(d.inputs.len()),
            dx: zeros(d.states.len()),
            y: zeros(d.outputs.len()),
        }
    }

    /// Loads the point (`x`, `u`) moving in the direction (`seed_x`, `seed_u`).
    fn seed(&mut self, x: &[f64], seed_x: &[f64], u: &[f64], seed_u: &[f64]) {
        for (xd, (x, s)) in self.x.iter_mut().zip(x.iter().zip(seed_x)) {
            *xd = Dual64::new(*x, *s);
        }
        for (ud, (u, s)) in self.u.iter_mut().zip(u.iter().zip(seed_u)) {
            *ud = Dual64::new(*u, *s);
        }
    }

    /// The model's derivatives and outputs at the seeded point at `time` [s].
    fn evaluate<M: Model>(&mut self, model: &M, data: &M::Data, time: f64) -> Result<(), PlantError> {
        let t = Dual64::from_re(time);
        guarded(time, || {
            model.derivatives(data, t, &self.x, &self.u, &mut self.dx);
            model.outputs(data, t, &self.x, &self.u, &mut self.y);
        })
    }

    /// Writes the rates along the seed of the derivatives and the outputs.
    fn write_rates(&self, d_derivatives: &mut [f64], d_outputs: &mut [f64]) {
        for (out, v) in d_derivatives.iter_mut().zip(&self.dx) {
            *out = v.eps;
        }
        for (out, v) in d_outputs.iter_mut().zip(&self.y) {
            *out = v.eps;
        }
    }
}

/// The refusal naming state `i` of `d`, whose derivative's sensitivity is not
/// finite at `time` [s].
fn sensitivity_not_finite(d: &ModelDescription, i: usize, time: f64) -> PlantError {
    IntegrationError::NonFiniteSensitivity {
        name: d.states[i].name,
        time,
    }
    .into()
}

impl<M: Model> Linearize for Simulator<M> {
    fn linearize(&mut self) -> Result<Linearization, PlantError> {
        self.apply_parameters()?;
        let d = self.model.description();
        let lin = guarded(self.time, || {
            linearize(&self.model, &self.data, self.time, self.state.as_ref(), &self.inputs)
        })?;
        // A row of A or B that is not finite would reach an eigenvalue solver as NaN
        // (which need not return); name the first one instead. C and D keep theirs:
        // an output can lack a derivative where the dynamics have one.
        let bad_row = |m: &nalgebra::DMatrix<f64>| (0..m.nrows()).find(|&i| m.row(i).iter().any(|v| !v.is_finite()));
        match bad_row(&lin.a).or_else(|| bad_row(&lin.b)) {
            Some(i) => Err(sensitivity_not_finite(d, i, self.time)),
            None => Ok(lin),
        }
    }

    fn directional_derivative(
        &mut self,
        seed_state: &[f64],
        seed_inputs: &[f64],
        d_derivatives: &mut [f64],
        d_outputs: &mut [f64],
    ) -> Result<(), PlantError> {
        let d = self.model.description();
        check_length("state seeds", d.states.len(), seed_state.len())?;
        check_length("input seeds", d.inputs.len(), seed_inputs.len())?;
        check_length("derivative sensitivities", d.states.len(), d_derivatives.len())?;
        check_length("output sensitivities", d.outputs.len(), d_outputs.len())?;
        for seed in seed_state.iter().chain(seed_inputs) {
            check_finite("seed", *seed)?;
        }
        self.apply_parameters()?;
        self.dual
            .seed(self.state.as_ref(), seed_state, &self.inputs, seed_inputs);
        self.dual.evaluate(&self.model, &self.data, self.time)?;
        self.dual.write_rates(d_derivatives, d_outputs);
        match d_derivatives.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(sensitivity_not_finite(d, i, self.time)),
            None => Ok(()),
        }
    }

    fn mode_name(&self, mode: &ModeShape) -> Option<&'static str> {
        // A name is a courtesy: a model that panics naming a mode gets none.
        catch_unwind(AssertUnwindSafe(|| self.model.mode_name(&self.data, mode))).unwrap_or(None)
    }
}
