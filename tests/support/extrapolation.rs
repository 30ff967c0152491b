//! A reference integrator of very high order for the models' tests:
//! Gragg-Bulirsch-Stoer extrapolation of the modified midpoint rule (Hairer, Norsett
//! and Wanner, *Solving ODEs I*, section II.9), a method and code path unlike the
//! engine's DP5(4). At order 16 it reaches rounding over runs whose sensitivity makes a
//! 1e-12 DP5 reference too coarse for a 1e-8 comparison (a tumbling rotor over 400 s).

/// Integrates dy/dt = f(t, y) from (t0, y0) to t1 by Gragg-Bulirsch-Stoer
/// extrapolation: each macro step of at most `h` runs the modified midpoint rule with
/// 2, 4, ..., 2 `levels` substeps and extrapolates to zero substep (order 2 `levels`).
/// Returns the state and the largest difference, relative to the state's norm, between
/// the last two extrapolations of any macro step: the method's own error estimate.
pub fn integrate_extrapolated<const N: usize>(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    y0: [f64; N],
    t0: f64,
    t1: f64,
    h: f64,
    levels: usize,
) -> ([f64; N], f64) {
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
        let diff = best
            .iter()
            .zip(&next_best)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(diff / norm);
        y = best;
    }
    (y, worst)
}

/// n substeps of the modified midpoint rule over [t, t + h], with Gragg's smoothing.
fn modified_midpoint<const N: usize>(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64; N],
    h: f64,
    n: usize,
) -> [f64; N] {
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
pub fn extrapolated_piecewise<const N: usize>(
    mut f: impl FnMut(usize, f64, &[f64], &mut [f64]),
    y0: [f64; N],
    times: &[f64],
    h: f64,
    levels: usize,
) -> ([f64; N], f64) {
    let (mut y, mut worst) = (y0, 0.0f64);
    for k in 0..times.len() - 1 {
        let (next, estimate) = integrate_extrapolated(|t, x, dx| f(k, t, x, dx), y, times[k], times[k + 1], h, levels);
        y = next;
        worst = worst.max(estimate);
    }
    (y, worst)
}
