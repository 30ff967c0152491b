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
    ///
    /// It is [`Rk4::begin`] and then [`Rk4::resume`] without a budget.
    #[inline]
    pub fn advance<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_end: f64,
    ) -> Result<(), IntegrationError> {
        let mut cursor = self.begin(t, t_end)?;
        self.resume(f, &mut cursor, y, u64::MAX)?;
        Ok(())
    }

    /// Plans an advance from `t` to exactly `t_end` (> `t`) in equal steps no longer
    /// than `max_step`, which [`Rk4::resume`] takes; refuses one of more steps than
    /// an advance may take.
    pub fn begin(&self, t: f64, t_end: f64) -> Result<Rk4Cursor, IntegrationError> {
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
        Ok(Rk4Cursor {
            t_start: t,
            span,
            planned: steps as u64,
            next: 0,
        })
    }

    /// Takes at most `budget` of the steps `cursor` plans, `y` at the state the last
    /// call left; returns whether `y` reached the end. The steps are the same however
    /// the advance is cut into calls.
    pub fn resume<F: RightHandSide>(
        &mut self,
        f: &mut F,
        cursor: &mut Rk4Cursor,
        y: &mut [f64],
        budget: u64,
    ) -> Result<bool, IntegrationError> {
        let Rk4Cursor {
            t_start: t,
            span,
            planned: steps,
            next,
        } = *cursor;
        let h = span / steps as f64;
        let stop = steps.min(next.saturating_add(budget));
        for i in next..stop {
            let ti = t + span * (i as f64 / steps as f64);
            rk4_step(f, ti, y, h, &mut self.k, &mut self.tmp, &mut self.y_next);
            self.stats.evaluations += 4;
            if !all_finite(&self.y_next) {
                return Err(IntegrationError::NonFiniteDerivative { time: ti });
            }
            y.copy_from_slice(&self.y_next);
            self.stats.accepted += 1;
        }
        cursor.next = stop;
        Ok(stop == steps)
    }
}

/// Where a fixed-step advance stands (plain data): its plan and the next step to take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Cursor {
    /// The time the advance started from \[s\].
    t_start: f64,
    /// Its span \[s\].
    span: f64,
    /// Its number of equal steps.
    planned: u64,
    /// The next step to take (0-based).
    next: u64,
}

impl Rk4Cursor {
    /// The time the advance has reached \[s\].
    pub fn time(&self) -> f64 {
        self.t_start + self.span * (self.next as f64 / self.planned as f64)
    }

    /// Internal steps taken so far.
    pub fn steps(&self) -> u64 {
        self.next
    }
}
