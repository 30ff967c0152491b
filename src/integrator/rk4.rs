//! Classical fourth-order Runge-Kutta with a fixed step.

use super::{IntegrationError, RightHandSide, Stats, all_finite};

/// One classical RK4 step of size `h` from (`t`, `y`) into `y_out`.
/// `k` holds four stage derivatives and `tmp` one stage state, each as long as `y`.
pub fn rk4_step<F: RightHandSide>(
    f: &mut F,
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>; 4],
    tmp: &mut [f64],
    y_out: &mut [f64],
) {
    let n = y.len();
    let [k1, k2, k3, k4] = k;
    f.eval(t, y, k1);
    for i in 0..n {
        tmp[i] = y[i] + 0.5 * h * k1[i];
    }
    f.eval(t + 0.5 * h, tmp, k2);
    for i in 0..n {
        tmp[i] = y[i] + 0.5 * h * k2[i];
    }
    f.eval(t + 0.5 * h, tmp, k3);
    for i in 0..n {
        tmp[i] = y[i] + h * k3[i];
    }
    f.eval(t + h, tmp, k4);
    for i in 0..n {
        y_out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// Fixed-step RK4 that splits each advance into equal steps no longer than `max_step`.
#[derive(Debug, Clone)]
pub struct Rk4 {
    /// Longest internal step \[s\].
    pub max_step: f64,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    y_next: Vec<f64>,
    /// Work done so far.
    pub stats: Stats,
}

impl Rk4 {
    /// An integrator for `n` states.
    pub fn new(n: usize, max_step: f64) -> Self {
        Rk4 {
            max_step,
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
            y_next: vec![0.0; n],
            stats: Stats::default(),
        }
    }

    /// Advances `y` from `t` to exactly `t_end` (> `t`). On error `y` is unchanged
    /// only if the caller restores it; the simulator does.
    pub fn advance<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_end: f64,
    ) -> Result<(), IntegrationError> {
        let span = t_end - t;
        // Equal substeps; the count is computed from the span, not accumulated, so the
        // same call always takes the same steps. The tiny slack avoids an extra step
        // when span is an exact multiple of max_step up to rounding.
        let steps = ((span / self.max_step) * (1.0 - 1e-12)).ceil().max(1.0);
        if steps > super::MAX_STEPS_PER_ADVANCE as f64 {
            return Err(IntegrationError::TooManySteps {
                time: t,
                max_steps: super::MAX_STEPS_PER_ADVANCE,
            });
        }
        let steps = steps as u64;
        let h = span / steps as f64;
        for i in 0..steps {
            let ti = t + span * (i as f64 / steps as f64);
            rk4_step(f, ti, y, h, &mut self.k, &mut self.tmp, &mut self.y_next);
            self.stats.evaluations += 4;
            if !all_finite(&self.y_next) {
                return Err(IntegrationError::NonFiniteDerivative { time: ti });
            }
            y.copy_from_slice(&self.y_next);
            self.stats.accepted += 1;
        }
        Ok(())
    }
}
