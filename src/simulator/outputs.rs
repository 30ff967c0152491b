//! The calculated outputs: evaluated once per point and cached, with angles
//! unwrapped continuously from the reference the last read left.

use super::PlantError;
use super::engine::Simulator;
use super::guarded::guarded;
use crate::integrator::IntegrationError;
use crate::kinematics::unwrap_angle;
use crate::model::Model;

impl<M: Model> Simulator<M> {
    /// Evaluates the calculated outputs at the current point into `raw_outputs`,
    /// refusing a panic or a value that is not finite. Allocates nothing.
    pub(super) fn evaluate_outputs(&mut self) -> Result<(), PlantError> {
        let d = self.model.description();
        guarded(self.time, || {
            self.model.outputs(
                &self.data,
                self.time,
                self.state.as_ref(),
                &self.inputs,
                &mut self.raw_outputs,
            )
        })?;
        if let Some(i) = self.raw_outputs.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteOutput {
                name: d.outputs[i].name,
                time: self.time,
            }
            .into());
        }
        self.fresh.outputs_evaluated();
        Ok(())
    }

    /// [`super::Plant::outputs`]: the outputs, unwrapped, and the reference moved to them.
    pub(super) fn read_outputs(&mut self, y: &mut [f64]) {
        let d = self.model.description();
        let n = d.outputs.len();
        assert_eq!(
            y.len(),
            n,
            "{} has {n} calculated outputs but the buffer for them holds {}",
            d.name,
            y.len()
        );
        if !self.fresh.outputs_current()
            && let Err(PlantError::ModelPanicked { .. }) = self.evaluate_outputs()
        {
            // Only at a point check_state refuses; NaN rather than a half-written set.
            self.raw_outputs.fill(f64::NAN);
        }
        let unwrap = self.fresh.has_angle_reference();
        for i in 0..n {
            let raw = self.raw_outputs[i];
            let value = if d.outputs[i].unwrapped_angle && unwrap {
                unwrap_angle(self.angle_reference[i], raw)
            } else {
                raw
            };
            self.angle_reference[i] = value;
            y[i] = value;
        }
        self.fresh.outputs_read();
    }

    /// [`super::Plant::peek_outputs`]: the outputs, unwrapped, the reference left where it is.
    pub(super) fn peek_outputs_at_point(&self, y: &mut [f64]) {
        let d = self.model.description();
        assert_eq!(
            y.len(),
            d.outputs.len(),
            "{} has {} calculated outputs but the buffer for them holds {}",
            d.name,
            d.outputs.len(),
            y.len()
        );
        if self.fresh.outputs_current() {
            y.copy_from_slice(&self.raw_outputs);
        } else if guarded(self.time, || {
            self.model
                .outputs(&self.data, self.time, self.state.as_ref(), &self.inputs, y)
        })
        .is_err()
        {
            // Only at a point check_state refuses; NaN rather than a half-written set.
            y.fill(f64::NAN);
        }
        if self.fresh.has_angle_reference() {
            for i in 0..d.outputs.len() {
                if d.outputs[i].unwrapped_angle {
                    y[i] = unwrap_angle(self.angle_reference[i], y[i]);
                }
            }
        }
    }
}
