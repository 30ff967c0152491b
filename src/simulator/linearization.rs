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
}

impl<M: Model> Linearize for Simulator<M> {
    fn linearize(&mut self) -> Result<Linearization, PlantError> {
        self.apply_parameters()?;
        let d = self.model.description();
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            ..
        } = self;
        let lin = guarded(*time, || linearize(model, data, *time, state.as_ref(), inputs))?;
        // A row of A or B that is not finite would reach an eigenvalue solver as NaN
        // (which need not return); name the first one instead. C and D keep theirs:
        // an output can lack a derivative where the dynamics have one.
        let bad_row = |m: &nalgebra::DMatrix<f64>| (0..m.nrows()).find(|&i| m.row(i).iter().any(|v| !v.is_finite()));
        if let Some(i) = bad_row(&lin.a).or_else(|| bad_row(&lin.b)) {
            return Err(IntegrationError::NonFiniteSensitivity {
                name: d.states[i].name,
                time: *time,
            }
            .into());
        }
        Ok(lin)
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
        let Simulator {
            model,
            data,
            time,
            state,
            inputs,
            dual,
            ..
        } = self;
        for (xd, (x, s)) in dual.x.iter_mut().zip(state.as_ref().iter().zip(seed_state)) {
            *xd = Dual64::new(*x, *s);
        }
        for (ud, (u, s)) in dual.u.iter_mut().zip(inputs.iter().zip(seed_inputs)) {
            *ud = Dual64::new(*u, *s);
        }
        let t = Dual64::from_re(*time);
        guarded(*time, || {
            model.derivatives(data, t, &dual.x, &dual.u, &mut dual.dx);
            model.outputs(data, t, &dual.x, &dual.u, &mut dual.y);
        })?;
        for (out, v) in d_derivatives.iter_mut().zip(&dual.dx) {
            *out = v.eps;
        }
        for (out, v) in d_outputs.iter_mut().zip(&dual.y) {
            *out = v.eps;
        }
        if let Some(i) = d_derivatives.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteSensitivity {
                name: d.states[i].name,
                time: *time,
            }
            .into());
        }
        Ok(())
    }

    fn mode_name(&self, mode: &ModeShape) -> Option<&'static str> {
        // A name is a courtesy: a model that panics naming a mode gets none.
        catch_unwind(AssertUnwindSafe(|| self.model.mode_name(&self.data, mode))).unwrap_or(None)
    }
}
