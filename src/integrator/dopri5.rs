//! Dormand-Prince 5(4) with first-same-as-last, PI step-size control and a step size
//! carried from one advance to the next (Hairer, Norsett and Wanner, *Solving ODEs I*,
//! section II.4 and the DOPRI5 code's controller).

use super::{IntegrationError, MAX_STEPS_PER_ADVANCE, RightHandSide, StateArray, Stats, all_finite};
use crate::format::Short;

// Butcher tableau (Dormand and Prince 1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth-order weights minus embedded fourth-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Step-size controller of DOPRI5: safety factor, bounds on the change per step, and
// the PI exponent beta (the integral exponent is 1/5 - 0.75 beta).
const SAFETY: f64 = 0.9;
const MAX_GROWTH: f64 = 10.0;
const MAX_SHRINK: f64 = 0.2;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Stage derivatives and scratch state of one DP5(4) step, caller-owned.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5Workspace<V: StateArray> {
    /// Stage derivatives k1..k7; k1 is f(t, y), k7 is f(t + h, y_new).
    pub k: [V; 7],
    tmp: V,
}

impl<V: StateArray> Default for Dopri5Workspace<V> {
    fn default() -> Self {
        Dopri5Workspace {
            k: [V::zeros(); 7],
            tmp: V::zeros(),
        }
    }
}

/// One DP5(4) step of size `h` from (`t`, `y`) into `y_out`, with `ws.k[0]` already
/// holding f(t, y). Leaves f(`t_out`, `y_out`) in `ws.k[6]` and returns the scaled
/// RMS error estimate (`atol[i] + rtol * max(|y|, |y_out|)` per component).
/// `t_out` is the time the last stage is evaluated at: t + h, or the exact end time.
#[allow(clippy::too_many_arguments)]
pub fn dopri5_step<V: StateArray, F: RightHandSide>(
    f: &mut F,
    t: f64,
    y: &V,
    h: f64,
    t_out: f64,
    rtol: f64,
    atol: &V,
    ws: &mut Dopri5Workspace<V>,
    y_out: &mut V,
) -> f64 {
    // The length is a constant of the state type, so the stage loops below unroll
    // and carry no bounds checks: they dominate a step of a small model.
    let n = V::LEN;
    let [k1, k2, k3, k4, k5, k6, k7] = &mut ws.k;
    let (k1, k2, k3, k4, k5, k6, k7) = (
        k1.as_mut(),
        k2.as_mut(),
        k3.as_mut(),
        k4.as_mut(),
        k5.as_mut(),
        k6.as_mut(),
        k7.as_mut(),
    );
    let (y, tmp, y_out, atol) = (y.as_ref(), ws.tmp.as_mut(), y_out.as_mut(), atol.as_ref());
    for i in 0..n {
        tmp[i] = y[i] + h * A21 * k1[i];
    }
    f.eval(t + C2 * h, tmp, k2);
    for i in 0..n {
        tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    }
    f.eval(t + C3 * h, tmp, k3);
    for i in 0..n {
        tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    }
    f.eval(t + C4 * h, tmp, k4);
    for i in 0..n {
        tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    }
    f.eval(t + C5 * h, tmp, k5);
    for i in 0..n {
        tmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    }
    f.eval(t + h, tmp, k6);
    for i in 0..n {
        y_out[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
    }
    f.eval(t_out, y_out, k7);
    let mut sum = 0.0;
    for i in 0..n {
        let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        let scale = atol[i] + rtol * y[i].abs().max(y_out[i].abs());
        sum += (e / scale) * (e / scale);
    }
    (sum / n as f64).sqrt()
}

/// What DP5(4) remembers between advances: the next step size and the PI
/// controller's previous error. Plain data, so a snapshot is a copy.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dopri5Memory {
    /// Step size to try next \[s\]; 0 means "choose one" (Hairer's initial-step rule).
    pub next_step: f64,
    /// Natural logarithm of the previous accepted error norm (at least 1e-4), for
    /// the PI controller; kept as a logarithm so a step needs one `ln`, not two `powf`.
    pub ln_previous_error: f64,
}

impl Default for Dopri5Memory {
    fn default() -> Self {
        Dopri5Memory {
            next_step: 0.0,
            ln_previous_error: MIN_ERROR.ln(),
        }
    }
}

impl Dopri5Memory {
    /// Says why a memory (from a saved state) is not one an advance can leave: the
    /// step size must be finite and not negative, the error logarithm finite and in
    /// [ln 1e-4, 0] (the floor, and the largest error an accepted step has).
    pub fn check(&self) -> Result<(), MemoryError> {
        if !(self.next_step.is_finite() && self.next_step >= 0.0) {
            return Err(MemoryError::StepSize(self.next_step));
        }
        if !(self.ln_previous_error >= MIN_ERROR.ln() && self.ln_previous_error <= 0.0) {
            return Err(MemoryError::ErrorLogarithm {
                value: self.ln_previous_error,
                min: MIN_ERROR.ln(),
            });
        }
        Ok(())
    }
}

/// Why a saved [`Dopri5Memory`] is not one an advance can leave.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MemoryError {
    /// The step size to try next is negative or not finite \[s\].
    #[error("the saved step size {} s is not a finite number >= 0", Short(*.0))]
    StepSize(f64),
    /// The PI controller's error logarithm is outside [ln 1e-4, 0].
    #[error("the saved error logarithm {} is outside [{}, 0]", Short(*value), Short(*min))]
    ErrorLogarithm {
        /// The saved logarithm.
        value: f64,
        /// The smallest one an advance leaves, ln 1e-4.
        min: f64,
    },
}

/// Floor on the error norm remembered by the PI controller (Hairer's DOPRI5).
const MIN_ERROR: f64 = 1e-4;

/// A step `h` [s] at time `t` [s] too short for the controller to shrink any further:
/// within 16 rounding errors of the time (or of 1 s near t = 0).
fn below_resolution(h: f64, t: f64) -> bool {
    h.abs() <= 16.0 * f64::EPSILON * t.abs().max(1.0)
}

/// Adaptive DP5(4) integrator with its workspace, for states of type `V`.
#[derive(Debug, Clone)]
pub struct Dopri5<V: StateArray> {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per state.
    pub atol: V,
    /// Controller memory carried across advances.
    pub memory: Dopri5Memory,
    ws: Dopri5Workspace<V>,
    y_next: V,
    /// Work done so far.
    pub stats: Stats,
}

impl<V: StateArray> Dopri5<V> {
    /// An integrator with relative tolerance `rtol` and absolute tolerances `atol`.
    pub fn new(rtol: f64, atol: V) -> Self {
        Dopri5 {
            rtol,
            atol,
            memory: Dopri5Memory::default(),
            ws: Dopri5Workspace::default(),
            y_next: V::zeros(),
            stats: Stats::default(),
        }
    }

    fn error_norm(&self, v: &[f64], y: &[f64]) -> f64 {
        let n = V::LEN;
        let atol = self.atol.as_ref();
        let mut sum = 0.0;
        for i in 0..n {
            let s = v[i] / (atol[i] + self.rtol * y[i].abs());
            sum += s * s;
        }
        (sum / n as f64).sqrt()
    }

    /// Hairer's initial step-size guess (one extra evaluation); k1 holds f(t, y).
    /// An infinite scaled derivative (finite, but beyond f64 once divided by the
    /// tolerance) is an overflow: no step size can be derived from it.
    fn initial_step<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &V,
        h_max: f64,
    ) -> Result<f64, IntegrationError> {
        let y = y.as_ref();
        let d0 = self.error_norm(y, y);
        let d1 = self.error_norm(self.ws.k[0].as_ref(), y);
        if !d1.is_finite() {
            return Err(IntegrationError::Overflow { time: t });
        }
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 { 1e-6 } else { 0.01 * d0 / d1 };
        h0 = h0.min(h_max);
        let n = V::LEN;
        for i in 0..n {
            self.y_next.as_mut()[i] = y[i] + h0 * self.ws.k[0].as_ref()[i];
        }
        let (k1, rest) = self.ws.k.split_at_mut(1);
        f.eval(t + h0, self.y_next.as_ref(), rest[0].as_mut());
        self.stats.evaluations += 1;
        let (k1, k2, atol) = (k1[0].as_ref(), rest[0].as_ref(), self.atol.as_ref());
        let mut sum = 0.0;
        for i in 0..n {
            let s = (k2[i] - k1[i]) / (atol[i] + self.rtol * y[i].abs());
            sum += s * s;
        }
        let d2 = (sum / n as f64).sqrt() / h0;
        let d = d1.max(d2);
        let h1 = if d <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d).powf(0.2)
        };
        Ok((100.0 * h0).min(h1).min(h_max))
    }

    /// One step over a span too short for the step-size controller (an FMU master's
    /// tiny step, an input edge just after an output time): exactly the span asked
    /// for, kept if its error is within the tolerance, and the controller's memory
    /// left as it was, since a step that short says nothing about the next one.
    fn short_advance<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut V,
        t_end: f64,
    ) -> Result<(), IntegrationError> {
        let h = t_end - t;
        let err = dopri5_step(f, t, y, h, t_end, self.rtol, &self.atol, &mut self.ws, &mut self.y_next);
        self.stats.evaluations += 6;
        if !(err <= 1.0) {
            self.stats.rejected += 1;
            return Err(if err.is_finite() {
                IntegrationError::StepSizeUnderflow { time: t, step: h }
            } else {
                IntegrationError::Overflow { time: t }
            });
        }
        *y = self.y_next;
        self.ws.k[0] = self.ws.k[6];
        self.stats.accepted += 1;
        Ok(())
    }

    /// Advances `y` from `t` to exactly `t_end` (> `t`). `k1_valid` says that the
    /// first-same-as-last derivative left by the previous advance is f(t, y) with the
    /// current inputs, so it need not be evaluated again. On error the caller restores
    /// `y` and the memory (the simulator does).
    ///
    /// It is [`Dopri5::begin`] and then [`Dopri5::resume`] without a budget: an advance
    /// taken in slices goes through exactly the same arithmetic.
    #[inline]
    pub fn advance<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t_start: f64,
        y: &mut V,
        t_end: f64,
        k1_valid: bool,
    ) -> Result<(), IntegrationError> {
        if let Some(mut cursor) = self.begin(f, t_start, y, t_end, k1_valid)? {
            self.resume(f, &mut cursor, y, t_end, u64::MAX)?;
        }
        Ok(())
    }

    /// Starts an advance of `y` from `t_start` to `t_end` (> `t_start`) that
    /// [`Dopri5::resume`] carries on: evaluates the first stage unless `k1_valid`
    /// says it holds f(t_start, y), and chooses the first step. A span too short for
    /// the step-size controller is taken at once: then `y` is at `t_end` and the
    /// answer is `None`. On error the caller restores `y` and the memory.
    #[inline]
    pub fn begin<F: RightHandSide>(
        &mut self,
        f: &mut F,
        t_start: f64,
        y: &mut V,
        t_end: f64,
        k1_valid: bool,
    ) -> Result<Option<Dopri5Cursor>, IntegrationError> {
        let t = t_start;
        if !k1_valid {
            f.eval(t, y.as_ref(), self.ws.k[0].as_mut());
            self.stats.evaluations += 1;
        }
        if !all_finite(self.ws.k[0].as_ref()) {
            return Err(IntegrationError::NonFiniteDerivative { time: t });
        }
        if below_resolution(t_end - t, t) {
            self.short_advance(f, t, y, t_end)?;
            return Ok(None);
        }
        let mut h = self.memory.next_step;
        // 0 asks for a first guess; so does a remembered step the controller could not
        // take at this time (one rejected down to the resolution, or from a snapshot).
        if h <= 0.0 || below_resolution(h, t) {
            h = self.initial_step(f, t, y, t_end - t)?;
        }
        Ok(Some(Dopri5Cursor {
            t,
            h,
            rejected_last: false,
            overflowed_last: false,
            steps: 0,
        }))
    }

    /// Carries on the advance `cursor` stands for, with `y` at the cursor's time (as
    /// [`Dopri5::begin`] or the last call left it), for at most `budget` internal
    /// steps (accepted or rejected). Returns whether `y` reached `t_end`; if not, the
    /// cursor and `y` say where it stopped, and the next call continues exactly as if
    /// it had not (the same steps, bit for bit). On error the caller restores `y` and
    /// the memory.
    pub fn resume<F: RightHandSide>(
        &mut self,
        f: &mut F,
        cursor: &mut Dopri5Cursor,
        y: &mut V,
        t_end: f64,
        budget: u64,
    ) -> Result<bool, IntegrationError> {
        let Dopri5Cursor {
            mut t,
            mut h,
            mut rejected_last,
            // The last rejection was for a non-finite stage (an overflow), not for a
            // finite error too large: it decides which cause an underflow reports.
            mut overflowed_last,
            mut steps,
        } = *cursor;
        let stop_at = steps.saturating_add(budget);
        loop {
            if steps >= stop_at {
                *cursor = Dopri5Cursor {
                    t,
                    h,
                    rejected_last,
                    overflowed_last,
                    steps,
                };
                return Ok(false);
            }
            steps += 1;
            if steps > MAX_STEPS_PER_ADVANCE {
                return Err(IntegrationError::TooManySteps {
                    time: t,
                    max_steps: MAX_STEPS_PER_ADVANCE,
                });
            }
            if below_resolution(h, t) {
                return Err(if overflowed_last {
                    IntegrationError::Overflow { time: t }
                } else {
                    IntegrationError::StepSizeUnderflow { time: t, step: h }
                });
            }
            let proposed = h;
            // Stretch or shorten the last step to land exactly on t_end.
            let last = t + 1.01 * h >= t_end;
            if last {
                h = t_end - t;
            }
            let t_new = if last { t_end } else { t + h };
            let err = dopri5_step(f, t, y, h, t_new, self.rtol, &self.atol, &mut self.ws, &mut self.y_next);
            self.stats.evaluations += 6;
            if !err.is_finite() {
                // A stage blew up: shrink hard and try again (underflow ends it).
                self.stats.rejected += 1;
                h *= MAX_SHRINK;
                rejected_last = true;
                overflowed_last = true;
                continue;
            }
            overflowed_last = false;
            // fac = err^EXPO1 / previous^BETA / SAFETY, as one exp of logarithms.
            let ln_err = err.max(1e-300).ln();
            let fac = ((EXPO1 * ln_err - BETA * self.memory.ln_previous_error).exp() / SAFETY)
                .clamp(1.0 / MAX_GROWTH, 1.0 / MAX_SHRINK);
            if err <= 1.0 {
                self.memory.ln_previous_error = ln_err.max(MIN_ERROR.ln());
                let mut h_new = h / fac;
                if rejected_last {
                    h_new = h_new.min(h);
                }
                *y = self.y_next;
                self.ws.k[0] = self.ws.k[6];
                self.stats.accepted += 1;
                t = t_new;
                if last {
                    // A step shortened only to hit t_end says nothing against the longer
                    // step proposed before it; keep the longer one for the next advance.
                    self.memory.next_step = if rejected_last { h_new } else { h_new.max(proposed) };
                    return Ok(true);
                }
                rejected_last = false;
                h = h_new;
            } else {
                self.stats.rejected += 1;
                h /= (1.0 / MAX_SHRINK).min((EXPO1 * ln_err).exp() / SAFETY);
                rejected_last = true;
            }
        }
    }
}

/// Where an advance of DP5(4) stands between two of its internal steps (plain data):
/// with the state at its time, everything [`Dopri5::resume`] needs to carry the
/// advance on exactly as if it had not stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Cursor {
    /// The time the state has reached \[s\].
    t: f64,
    /// The step size to try next \[s\].
    h: f64,
    /// The last attempt was rejected.
    rejected_last: bool,
    /// The last attempt was rejected for a stage that was not finite.
    overflowed_last: bool,
    /// Internal steps attempted so far (accepted and rejected).
    steps: u64,
}

impl Dopri5Cursor {
    /// The time the advance has reached \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Internal steps attempted so far, accepted and rejected.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}
