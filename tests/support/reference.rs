//! An independent reference integrator for the models' tests: the Cash-Karp
//! Runge-Kutta 4(5) pair (Numerical Recipes, section 17.2) with its own step-size
//! control, a different method and code path from the engine's DP5(4).

const C: [f64; 6] = [0.0, 0.2, 0.3, 0.6, 1.0, 0.875];
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [0.2, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [0.3, -0.9, 1.2, 0.0, 0.0],
    [-11.0 / 54.0, 2.5, -70.0 / 27.0, 35.0 / 27.0, 0.0],
    [
        1631.0 / 55296.0,
        175.0 / 512.0,
        575.0 / 13824.0,
        44275.0 / 110592.0,
        253.0 / 4096.0,
    ],
];
const B5: [f64; 6] = [37.0 / 378.0, 0.0, 250.0 / 621.0, 125.0 / 594.0, 0.0, 512.0 / 1771.0];
const B4: [f64; 6] = [
    2825.0 / 27648.0,
    0.0,
    18575.0 / 48384.0,
    13525.0 / 55296.0,
    277.0 / 14336.0,
    0.25,
];

/// Integrates dx/dt = f(t, x) from `t0` to `t1` with relative tolerance `rtol` and
/// absolute tolerance `atol[i]` per component; returns x(t1).
pub fn integrate(
    f: impl Fn(f64, &[f64]) -> Vec<f64>,
    t0: f64,
    x0: &[f64],
    t1: f64,
    rtol: f64,
    atol: &[f64],
) -> Vec<f64> {
    let n = x0.len();
    let (mut t, mut x) = (t0, x0.to_vec());
    let mut h = (t1 - t0) * 1e-4;
    while t < t1 {
        h = h.min(t1 - t);
        let mut k: Vec<Vec<f64>> = Vec::with_capacity(6);
        for s in 0..6 {
            let xs: Vec<f64> = (0..n)
                .map(|i| x[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>())
                .collect();
            k.push(f(t + C[s] * h, &xs));
        }
        let x5: Vec<f64> = (0..n)
            .map(|i| x[i] + h * (0..6).map(|s| B5[s] * k[s][i]).sum::<f64>())
            .collect();
        let err = (0..n)
            .map(|i| {
                let e = h * (0..6).map(|s| (B5[s] - B4[s]) * k[s][i]).sum::<f64>();
                (e / (atol[i] + rtol * x[i].abs().max(x5[i].abs()))).abs()
            })
            .fold(0.0, f64::max);
        if err <= 1.0 {
            t = if t1 - t - h < 1e-12 * t1.abs().max(1.0) {
                t1
            } else {
                t + h
            };
            x = x5;
        }
        h *= (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
    }
    x
}
