//! An integrator for reference solutions, independent of the library's DP5(4):
//! classical RK4 with step doubling. Each step is taken once whole and once as two
//! halves; their difference estimates the error, and the Richardson combination
//! (16 y_half - y_whole)/15 (fifth order) is kept.

/// Integrates dy/dt = f(t, y) from `t0` to `t1` (stopping exactly there) with
/// relative tolerance `rtol` and absolute tolerance `atol` per component.
pub fn integrate(f: &mut dyn FnMut(f64, &[f64]) -> Vec<f64>, t0: f64, y0: &[f64], t1: f64, rtol: f64, atol: &[f64]) -> Vec<f64> {
    let mut t = t0;
    let mut y = y0.to_vec();
    let mut h = (t1 - t0) / 100.0;
    while t < t1 {
        let last = t + h >= t1;
        let step = if last { t1 - t } else { h };
        let whole = rk4(f, t, &y, step);
        let mid = rk4(f, t, &y, step / 2.0);
        let halves = rk4(f, t + step / 2.0, &mid, step / 2.0);
        let error = (0..y.len())
            .map(|i| (halves[i] - whole[i]).abs() / 15.0 / (atol[i] + rtol * halves[i].abs().max(y[i].abs())))
            .fold(0.0, f64::max);
        if error <= 1.0 {
            t = if last { t1 } else { t + step };
            y = (0..y.len()).map(|i| halves[i] + (halves[i] - whole[i]) / 15.0).collect();
        }
        h = step * (0.9 * error.max(1e-10).powf(-0.2)).clamp(0.2, 4.0);
        assert!(h > 1e-12 * t1.abs().max(1.0), "the reference step size fell to {h} s at t = {t} s");
    }
    y
}

fn rk4(f: &mut dyn FnMut(f64, &[f64]) -> Vec<f64>, t: f64, y: &[f64], h: f64) -> Vec<f64> {
    let shifted = |y: &[f64], k: &[f64], a: f64| -> Vec<f64> { y.iter().zip(k).map(|(y, k)| y + a * k).collect() };
    let k1 = f(t, y);
    let k2 = f(t + h / 2.0, &shifted(y, &k1, h / 2.0));
    let k3 = f(t + h / 2.0, &shifted(y, &k2, h / 2.0));
    let k4 = f(t + h, &shifted(y, &k3, h));
    (0..y.len()).map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])).collect()
}
