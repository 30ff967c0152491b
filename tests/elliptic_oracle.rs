//! The closed-form oracle checked on its own, so that a failing model test cannot be
//! blamed on it.

mod support;

use support::elliptic::{complete_k, incomplete_f, jacobi_sn_cn_dn};

#[test]
fn jacobi_functions_satisfy_their_identities_and_derivatives() {
    for &m in &[0.0, 0.1, 0.5, 0.9, 0.999] {
        for k in -20..=20 {
            let u = 0.37 * k as f64;
            let (sn, cn, dn) = jacobi_sn_cn_dn(u, m);
            assert!((sn * sn + cn * cn - 1.0).abs() < 1e-14);
            // dn = cos(phi0)/cos(phi1 - phi0) carries a few ulps of rounding.

            assert!(
                (dn * dn + m * sn * sn - 1.0).abs() < 1e-13,
                "m {m} u {u}: {:e}",
                dn * dn + m * sn * sn - 1.0
            );
            // d sn/du = cn dn, by a central difference.
            let h = 1e-5;
            let d = (jacobi_sn_cn_dn(u + h, m).0 - jacobi_sn_cn_dn(u - h, m).0) / (2.0 * h);
            assert!((d - cn * dn).abs() < 1e-9, "m {m} u {u}: {d} vs {}", cn * dn);
        }
    }
}

#[test]
fn limits_and_inverse_relation() {
    let (sn, cn, dn) = jacobi_sn_cn_dn(0.8, 0.0);
    assert!((sn - 0.8f64.sin()).abs() < 1e-15 && (cn - 0.8f64.cos()).abs() < 1e-15 && dn == 1.0);
    // K(0) = pi/2, and sn(K | m) = 1.
    assert!((complete_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    for &m in &[0.2, 0.7] {
        assert!((jacobi_sn_cn_dn(complete_k(m), m).0 - 1.0).abs() < 1e-13);
        // sn(F(phi | m) | m) = sin(phi) for phi anywhere, including past pi/2.
        for &phi in &[-2.5, -0.3, 0.9, 1.9, 4.0] {
            let (sn, cn, _) = jacobi_sn_cn_dn(incomplete_f(phi, m), m);
            assert!(
                (sn - f64::sin(phi)).abs() < 1e-13 && (cn - f64::cos(phi)).abs() < 1e-13,
                "phi {phi} m {m}"
            );
        }
    }
    // A published value: K(0.5) = 1.8540746773013719.
    assert!((complete_k(0.5) - 1.854_074_677_301_372).abs() < 1e-14);
}
