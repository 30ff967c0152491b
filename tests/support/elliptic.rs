//! Jacobi elliptic functions and the incomplete elliptic integral of the first kind,
//! for the torque-free closed form (test oracle only).
//!
//! sn, cn, dn by the descending Landen transformation (arithmetic-geometric mean,
//! Abramowitz and Stegun 16.4); F(phi | m) by Carlson's symmetric integral R_F.
//! Parameter convention: m = k^2.

/// (sn, cn, dn)(u | m) for 0 <= m < 1.
pub fn jacobi_sn_cn_dn(u: f64, m: f64) -> (f64, f64, f64) {
    assert!((0.0..1.0).contains(&m), "parameter m = {m} outside [0, 1)");
    if m < 1e-300 {
        return (u.sin(), u.cos(), 1.0);
    }
    let mut a = [0.0f64; 32];
    let mut c = [0.0f64; 32];
    a[0] = 1.0;
    let mut b = (1.0 - m).sqrt();
    c[0] = m.sqrt();
    let mut n = 0;
    while c[n].abs() > 1e-17 && n < 31 {
        a[n + 1] = 0.5 * (a[n] + b);
        c[n + 1] = 0.5 * (a[n] - b);
        b = (a[n] * b).sqrt();
        n += 1;
    }
    let mut phi = 2f64.powi(n as i32) * a[n] * u;
    let mut phi_next = phi;
    for i in (1..=n).rev() {
        phi_next = phi;
        phi = 0.5 * (phi + (c[i] / a[i] * phi.sin()).asin());
    }
    (phi.sin(), phi.cos(), phi.cos() / (phi_next - phi).cos())
}

/// Carlson's R_F(x, y, z) by duplication.
pub fn carlson_rf(mut x: f64, mut y: f64, mut z: f64) -> f64 {
    for _ in 0..100 {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let l = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + l);
        y = 0.25 * (y + l);
        z = 0.25 * (z + l);
        let mean = (x + y + z) / 3.0;
        let dx = 1.0 - x / mean;
        let dy = 1.0 - y / mean;
        let dz = 1.0 - z / mean;
        if dx.abs().max(dy.abs()).max(dz.abs()) < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / mean.sqrt();
        }
    }
    panic!("R_F did not converge");
}

/// Complete integral K(m).
pub fn complete_k(m: f64) -> f64 {
    carlson_rf(0.0, 1.0 - m, 1.0)
}

/// Incomplete integral F(phi | m) for any real phi.
pub fn incomplete_f(phi: f64, m: f64) -> f64 {
    let k = (phi / std::f64::consts::PI).round();
    let r = phi - k * std::f64::consts::PI;
    let (s, c) = r.sin_cos();
    2.0 * k * complete_k(m) + s * carlson_rf(c * c, 1.0 - m * s * s, 1.0)
}

/// Body rates of a torque-free rigid body with principal moments j (any order, not
/// an axisymmetric one) from w0, at time t, by Jacobi's closed form (Landau and
/// Lifshitz section 37). Rates and moments in principal axes.
pub fn torque_free_rates(j: [f64; 3], w0: [f64; 3], t: f64) -> [f64; 3] {
    // Sort the axes so that j[a] < j[b] < j[c].
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&x, &y| j[x].total_cmp(&j[y]));
    let (j1, j2, j3) = (j[idx[0]], j[idx[1]], j[idx[2]]);
    let (w1, w2, w3) = (w0[idx[0]], w0[idx[1]], w0[idx[2]]);
    let two_t = j1 * w1 * w1 + j2 * w2 * w2 + j3 * w3 * w3;
    let h2 = (j1 * w1).powi(2) + (j2 * w2).powi(2) + (j3 * w3).powi(2);
    // In the minor-axis case the formulas hold with axes 1 and 3 exchanged; a swap of
    // two axes reverses handedness, which flips the sign of time in Euler's equations.
    let major = h2 > two_t * j2;
    let (ja, jc, wa, wb, wc, time_sign) = if major {
        (j1, j3, w1, w2, w3, 1.0)
    } else {
        (j3, j1, w3, w2, w1, -1.0)
    };
    let amp_a = ((two_t * jc - h2) / (ja * (jc - ja))).sqrt();
    let amp_b = ((two_t * jc - h2) / (j2 * (jc - j2))).sqrt();
    let amp_c = ((h2 - two_t * ja) / (jc * (jc - ja))).sqrt();
    let m = ((j2 - ja) * (two_t * jc - h2)) / ((jc - j2) * (h2 - two_t * ja));
    let s = wc.signum();
    // lambda from d(omega_a)/dt = (j2 - jc)/ja omega_b omega_c with omega_a = A_a cn u.
    let lambda = (jc - j2) * amp_b * amp_c / (ja * amp_a);
    let phi0 = (wb / (s * amp_b)).atan2(wa / amp_a);
    let u = time_sign * lambda * t + incomplete_f(phi0, m);
    let (sn, cn, dn) = jacobi_sn_cn_dn(u, m);
    let (ra, rb, rc) = (amp_a * cn, s * amp_b * sn, s * amp_c * dn);
    let sorted = if major { [ra, rb, rc] } else { [rc, rb, ra] };
    let mut out = [0.0; 3];
    for (k, &i) in idx.iter().enumerate() {
        out[i] = sorted[k];
    }
    out
}
