//! A tight-tolerance reference integration for the model tests: DP5(4) steps from the
//! library (`dopri5_step`) under a plain step-size loop written here, so that a
//! test's own right-hand side (another formulation of the model's equations) runs
//! without the engine, its controller, its projection or its output code.

use attitude::integrator::{Dopri5Workspace, dopri5_step};

/// Integrates dy/dt = f(t, y) from (t0, y0) to t1 at relative tolerance `rtol` (and
/// absolute tolerance `rtol` too), ending exactly on t1. No projection of any kind.
pub fn integrate<const N: usize>(mut f: impl FnMut(f64, &[f64], &mut [f64]), y0: [f64; N], t0: f64, t1: f64, rtol: f64) -> [f64; N] {
    let atol = [rtol; N];
    let mut ws = Dopri5Workspace::<[f64; N]>::default();
    let (mut t, mut y) = (t0, y0);
    f(t, &y, &mut ws.k[0]);
    let mut h = (t1 - t0).min(1e-3);
    while t < t1 {
        let last = h >= t1 - t;
        let (h_try, t_out) = if last { (t1 - t, t1) } else { (h, t + h) };
        let mut y_new = y;
        let err = dopri5_step(&mut f, t, &y, h_try, t_out, rtol, &atol, &mut ws, &mut y_new);
        assert!(err.is_finite(), "the reference integration diverged at t = {t}");
        if err <= 1.0 {
            t = t_out;
            y = y_new;
            ws.k[0] = ws.k[6];
        }
        h = h_try * (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
        assert!(h > 1e-12, "the reference step size underflowed at t = {t}");
    }
    y
}

/// Integrates over consecutive intervals, calling `f(segment, t, y, dy)` with the
/// index of the interval [times[k], times[k+1]] (a piecewise-constant input changes
/// only at the given times, each of which is a step end).
pub fn integrate_piecewise<const N: usize>(mut f: impl FnMut(usize, f64, &[f64], &mut [f64]), y0: [f64; N], times: &[f64], rtol: f64) -> [f64; N] {
    let mut y = y0;
    for k in 0..times.len() - 1 {
        y = integrate(|t, x, dx| f(k, t, x, dx), y, times[k], times[k + 1], rtol);
    }
    y
}

/// Integrates dy/dt = f(t, y) from (t0, y0) to t1 by Gragg-Bulirsch-Stoer
/// extrapolation: each macro step of at most `h` runs the modified midpoint rule with
/// 2, 4, ..., 2 `levels` substeps and extrapolates to zero substep (order 2 `levels`).
/// Returns the state and the largest difference, relative to the state's norm, between
/// the last two extrapolations of any macro step: the method's own error estimate.
#[allow(clippy::needless_range_loop)] // three tables indexed in lockstep
pub fn integrate_extrapolated<const N: usize>(mut f: impl FnMut(f64, &[f64], &mut [f64]), y0: [f64; N], t0: f64, t1: f64, h: f64, levels: usize) -> ([f64; N], f64) {
    let steps = ((t1 - t0) / h).ceil().max(1.0) as usize;
    let big_h = (t1 - t0) / steps as f64;
    let mut y = y0;
    let mut worst: f64 = 0.0;
    let n = |k: usize| 2 * (k + 1);
    // table[k][j]: level k (n(k) substeps) extrapolated j times.
    let mut table: Vec<Vec<[f64; N]>> = vec![vec![[0.0; N]; levels]; levels];
    for s in 0..steps {
        let t = t0 + s as f64 * big_h;
        for k in 0..levels {
            table[k][0] = modified_midpoint(&mut f, t, &y, big_h, n(k));
            for j in 1..=k {
                let ratio = (n(k) as f64 / n(k - j) as f64).powi(2);
                for i in 0..N {
                    table[k][j][i] = table[k][j - 1][i] + (table[k][j - 1][i] - table[k - 1][j - 1][i]) / (ratio - 1.0);
                }
            }
        }
        let best = table[levels - 1][levels - 1];
        let next_best = table[levels - 1][levels - 2];
        let norm = best.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = best.iter().zip(&next_best).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        worst = worst.max(diff / norm);
        y = best;
    }
    (y, worst)
}

/// n substeps of the modified midpoint rule over [t, t + h], with Gragg's smoothing.
fn modified_midpoint<const N: usize>(f: &mut impl FnMut(f64, &[f64], &mut [f64]), t: f64, y: &[f64; N], h: f64, n: usize) -> [f64; N] {
    let dt = h / n as f64;
    let mut dy = [0.0; N];
    f(t, y, &mut dy);
    let mut prev = *y;
    let mut cur = [0.0; N];
    for i in 0..N {
        cur[i] = y[i] + dt * dy[i];
    }
    for m in 1..n {
        f(t + m as f64 * dt, &cur, &mut dy);
        for i in 0..N {
            let next = prev[i] + 2.0 * dt * dy[i];
            prev[i] = cur[i];
            cur[i] = next;
        }
    }
    f(t + h, &cur, &mut dy);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = 0.5 * (prev[i] + cur[i] + dt * dy[i]);
    }
    out
}

/// [`integrate_extrapolated`] over consecutive intervals, `f(segment, t, y, dy)` as in
/// [`integrate_piecewise`]; returns the state and the largest error estimate.
pub fn extrapolated_piecewise<const N: usize>(mut f: impl FnMut(usize, f64, &[f64], &mut [f64]), y0: [f64; N], times: &[f64], h: f64, levels: usize) -> ([f64; N], f64) {
    let (mut y, mut worst) = (y0, 0.0f64);
    for k in 0..times.len() - 1 {
        let (next, estimate) = integrate_extrapolated(|t, x, dx| f(k, t, x, dx), y, times[k], times[k + 1], h, levels);
        y = next;
        worst = worst.max(estimate);
    }
    (y, worst)
}
