//! The kinematics conventions (attitude::kinematics), checked against hand-derived values and against each other.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

use attitude::inertia::{check_tensor, parallel_axes, principal_axes, tensor, violates_triangle_inequality};
use attitude::kinematics::*;
use nalgebra::{Matrix3, Vector3};

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
    (a - b).abs().max() < tol
}

#[test]
fn ex13_5_check_313_angles_to_quaternion() {
    // The convention: 3-1-3 angles (0, pi/2, 0) give q = (0.7071, 0, 0, 0.7071).
    let q = quaternion_from_euler313(0.0, FRAC_PI_2, 0.0);
    let expected = [FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2];
    for i in 0..4 {
        assert!((q[i] - expected[i]).abs() < 1e-15, "{q:?}");
    }
}

#[test]
fn quaternion_dcm_is_a_frame_rotation() {
    // q = (sin(a/2) e, cos(a/2)) about z maps reference components to body components:
    // the reference X axis seen from a body turned by +a about Z is (cos a, -sin a, 0).
    let a: f64 = 0.3;
    let q = [0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()];
    let c = dcm_from_quaternion(&q);
    let x_body = c * Vector3::x();
    assert!((x_body - Vector3::new(a.cos(), -a.sin(), 0.0)).norm() < 1e-15);
    assert!(close(&(c * c.transpose()), &Matrix3::identity(), 1e-15));
    assert!((c.determinant() - 1.0).abs() < 1e-15);
}

#[test]
fn euler_angles_round_trip_through_quaternion_and_dcm() {
    for &(psi, theta, phi) in &[(0.3, 1.1, -2.0), (-2.9, 0.2, 3.0), (1.0, 2.9, -0.5)] {
        let q = quaternion_from_euler313(psi, theta, phi);
        let back = euler313_from_dcm(&dcm_from_quaternion(&q));
        for (a, b) in back.iter().zip([psi, theta, phi]) {
            assert!((a - b).abs() < 1e-12, "313 {back:?} vs {:?}", (psi, theta, phi));
        }
        assert!(close(
            &dcm_from_quaternion(&q),
            &dcm_from_euler313(psi, theta, phi),
            1e-14
        ));
    }
    for &(psi, theta, phi) in &[(0.3, 1.1, -2.0), (-2.9, -0.2, 3.0), (1.0, 1.4, -0.5)] {
        let q = quaternion_from_euler321(psi, theta, phi);
        let back = euler321_from_dcm(&dcm_from_quaternion(&q));
        for (a, b) in back.iter().zip([psi, theta, phi]) {
            assert!((a - b).abs() < 1e-12, "321 {back:?} vs {:?}", (psi, theta, phi));
        }
    }
    // Shepperd's method on all four branches (each component largest once).
    for q in [
        [0.9, 0.1, 0.3, 0.3],
        [0.1, 0.9, 0.3, 0.3],
        [0.1, 0.3, 0.9, 0.3],
        [0.1, 0.3, 0.3, 0.9],
    ] {
        let n = q.iter().map(|v: &f64| v * v).sum::<f64>().sqrt();
        let q = q.map(|v| v / n);
        let back = quaternion_from_dcm(&dcm_from_quaternion(&q));
        for i in 0..4 {
            assert!((back[i] - q[i]).abs() < 1e-14);
        }
    }
}

#[test]
fn nutation_is_cos_theta_cos_phi_for_321() {
    // eq. 13.66: cos(beta) = C33 = cos(theta) cos(phi) for 3-2-1 angles.
    let (theta, phi) = (0.4, -1.2);
    let c = dcm_from_euler321(0.7, theta, phi);
    assert!((c[(2, 2)] - f64::cos(theta) * f64::cos(phi)).abs() < 1e-15);
}

#[test]
fn kinematic_equations_agree_with_the_rotating_dcm() {
    // Propagate dC/dt = -S(w) C exactly for constant w (C(t) = exp(-S(w) t) C0) and
    // compare the rates of quaternion and Euler angles (eq. 13.41, 13.65, 13.71).
    let w = Vector3::new(0.3, -0.2, 0.5);
    let c0 = dcm_from_euler313(0.4, 1.0, -0.6);
    let rot = |t: f64| -> Matrix3<f64> {
        let angle: f64 = w.norm() * t;
        let e: Vector3<f64> = w / w.norm();
        // Frame rotation about e by angle: cos I + (1 - cos) e e^T - sin S(e).
        (Matrix3::identity() * angle.cos() + e * e.transpose() * (1.0 - angle.cos()) - skew(&e) * angle.sin()) * c0
    };
    let h = 1e-5;
    let q_at = |t: f64| quaternion_from_dcm(&rot(t));
    let q0 = q_at(0.0);
    let dq = quaternion_derivative(&q0, &w);
    for i in 0..4 {
        let numeric = (q_at(h)[i] - q_at(-h)[i]) / (2.0 * h);
        assert!((numeric - dq[i]).abs() < 1e-9, "dq[{i}] {numeric} vs {}", dq[i]);
    }
    let e313 = |t: f64| euler313_from_dcm(&rot(t));
    let rates = euler313_rates(e313(0.0), &w);
    for i in 0..3 {
        let numeric = (e313(h)[i] - e313(-h)[i]) / (2.0 * h);
        assert!(
            (numeric - rates[i]).abs() < 1e-8,
            "313 rate {i}: {numeric} vs {}",
            rates[i]
        );
    }
    let e321 = |t: f64| euler321_from_dcm(&rot(t));
    let rates = euler321_rates(e321(0.0), &w);
    for i in 0..3 {
        let numeric = (e321(h)[i] - e321(-h)[i]) / (2.0 * h);
        assert!(
            (numeric - rates[i]).abs() < 1e-8,
            "321 rate {i}: {numeric} vs {}",
            rates[i]
        );
    }
}

#[test]
fn quaternion_product_composes_rotations() {
    let a = quaternion_from_euler321(0.3, -0.4, 1.2);
    let b = quaternion_from_euler313(-1.0, 0.7, 0.2);
    let ab = quaternion_multiply(&a, &b);
    assert!(close(
        &dcm_from_quaternion(&ab),
        &(dcm_from_quaternion(&b) * dcm_from_quaternion(&a)),
        1e-14
    ));
    let identity = quaternion_multiply(&a, &quaternion_conjugate(&a));
    assert!((identity[3].abs() - 1.0).abs() < 1e-15);
    assert!((principal_angle(&quaternion_from_euler313(0.0, 0.5, 0.0)) - 0.5).abs() < 1e-15);
}

#[test]
fn unwrapping_continues_angles_past_pi() {
    assert_eq!(wrap_to_pi(PI), PI);
    assert!((wrap_to_pi(-PI) - PI).abs() < 1e-15);
    assert!((wrap_to_pi(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
    let mut angle = 0.0;
    let mut unwrapped = 0.0;
    for _ in 0..100 {
        angle += 0.3;
        unwrapped = unwrap_angle(unwrapped, wrap_to_pi(angle));
    }
    assert!((unwrapped - 30.0).abs() < 1e-12);
}

#[test]
fn ex13_1_principal_moments_and_axes() {
    let j = tensor(100.0, 250.0, 300.0, 10.0, 35.0, 50.0);
    let p = principal_axes(&j);
    // The chapter's printed values (MATLAB eig), to their printed precision.
    let moments = [94.0366, 219.8462, 336.1172];
    for i in 0..3 {
        assert!((p.moments[i] - moments[i]).abs() < 5e-5, "{}", p.moments[i]);
    }
    let cp = Matrix3::new(
        0.9862, -0.0754, 0.1473, -0.0103, 0.8605, 0.5094, -0.1651, -0.5039, 0.8479,
    );
    assert!(close(&p.c_p, &cp, 5e-5), "{}", p.c_p);
    // eq. 13.31: J_p = C_p^T J C_p is diagonal; C_p is a proper rotation.
    let jp = p.c_p.transpose() * j * p.c_p;
    assert!(close(&jp, &Matrix3::from_diagonal(&p.moments), 1e-11));
    assert!((p.c_p.determinant() - 1.0).abs() < 1e-12);
}

#[test]
fn parallel_axes_equal_the_tensor_of_point_masses() {
    // Point masses about their centre of mass, and about a displaced point, both by the
    // defining integrals of eq. 13.15 (J_xy entry = -sum m x y).
    let masses = [
        (2.0, Vector3::new(1.0, 0.5, -0.2)),
        (1.0, Vector3::new(-1.3, 0.4, 0.9)),
        (3.0, Vector3::new(0.2, -0.8, 0.1)),
    ];
    let total: f64 = masses.iter().map(|m| m.0).sum();
    let cm = masses.iter().map(|(m, r)| r * *m).sum::<Vector3<f64>>() / total;
    let tensor_about = |origin: Vector3<f64>| {
        masses.iter().fold(Matrix3::zeros(), |acc, (m, r)| {
            let d = r - origin;
            acc + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
    };
    let j_cm = tensor_about(cm);
    let offset = Vector3::new(0.3, -1.1, 0.6);
    let direct = tensor_about(cm + offset);
    assert!(close(&parallel_axes(&j_cm, total, &offset), &direct, 1e-12));
    assert!(check_tensor(&j_cm).is_ok());
    assert!(check_tensor(&tensor(1.0, 1.0, -1.0, 0.0, 0.0, 0.0)).is_err());
    assert!(check_tensor(&tensor(1.0, 1.0, 1.0, 0.0, f64::NAN, 0.0)).is_err());
    // No mass distribution has J1 + J2 < J3 (a lamina has equality), and Ex. 13.1's does.
    assert!(violates_triangle_inequality(
        &principal_axes(&tensor(100.0, 250.0, 300.0, 10.0, 35.0, 50.0)).moments
    ));
    assert!(!violates_triangle_inequality(&Vector3::new(0.5, 0.5, 1.0)));
    assert!(!violates_triangle_inequality(&principal_axes(&j_cm).moments));
}

/// A quaternion the integrator left far from unit length (a fixed RK4 step far too
/// long for the rate) with entries beyond 1.3e154: its squared norm overflows, and
/// dividing by that infinite norm made it the zero quaternion every check refuses.
#[test]
fn a_quaternion_whose_squared_norm_overflows_is_renormalised_to_unit_length() {
    for q0 in [
        [3e200, 0.0, 0.0, 4e200],
        [-1e160, 1e160, -1e160, 1e160],
        [f64::MAX, 0.0, 0.0, 0.0],
    ] {
        let mut q = q0;
        assert!(normalize_quaternion(&mut q));
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-15, "{q0:?} became {q:?}");
        assert!(check_quaternion(&q).is_ok());
    }
}
