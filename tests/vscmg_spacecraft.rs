//! VscmgSpacecraft against independent references: conservation of angular
//! momentum, the motor's energy balance, the rigid spacecraft it reduces to, the
//! chapter's described numbers of Ex. 13.5, and a reference integration of the
//! chapter's eq. 13.69 with the rotor's balance (the corrected eq. 13.70) written in
//! body axes, a formulation different from the model's.

mod support;

use attitude::integrator::Method;
use attitude::scenario::{Scenario, Trajectory, builtin, run};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use support::extrapolation::extrapolated_piecewise;
use support::reference::integrate;

const SCENARIOS: [&str; 4] = ["ex13_5", "ex13_5_text", "ex13_5_400", "ex13_5_text_400"];
/// Motor torque of Table 13.6 on [0, 5), [5, 10) and after 10 s, body axes [N m].
const MOTOR: [[f64; 3]; 3] = [[7.0, -10.0, -200.0], [-7.0, 10.0, 0.0], [0.0, 0.0, 0.0]];
const J: [f64; 3] = [4000.0, 7500.0, 8500.0];

fn scenario(name: &str) -> Scenario {
    Scenario::from_toml(builtin(name).unwrap()).unwrap()
}

fn col(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The 400 s runs at a 2 s output interval (the integration does not depend on it).
fn coarse_run(name: &str) -> Trajectory {
    let mut s = scenario(name);
    s.set_output_interval(s.output_interval.max(s.stop_time / 200.0))
        .unwrap();
    run(&s).unwrap()
}

#[test]
fn total_angular_momentum_is_constant_and_energy_too_once_the_motor_stops() {
    for name in SCENARIOS {
        let tr = coarse_run(name);
        let (t, t_rot, h_norm) = (col(&tr, "time"), col(&tr, "T_rot"), col(&tr, "H_norm"));
        let h0 = h_norm[0];
        for c in ["H_ref_x", "H_ref_y", "H_ref_z"] {
            let v = col(&tr, c);
            let worst = v.iter().map(|x| (x - v[0]).abs() / h0).fold(0.0, f64::max);
            assert!(worst < 1e-10, "{name}: {c} moves by {worst:e} of |H|");
        }
        let worst = h_norm.iter().map(|x| (x - h0).abs() / h0).fold(0.0, f64::max);
        assert!(worst < 1e-10, "{name}: |H| moves by {worst:e}");
        let after: Vec<f64> = (0..t.len()).filter(|&k| t[k] >= 10.0).map(|k| t_rot[k]).collect();
        let worst = after
            .iter()
            .map(|x| (x - after[0]).abs() / after[0])
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "{name}: T moves by {worst:e} after the motor stops");
        // While it runs, the motor does work: the energy rises from 32.2 J (call) or
        // 1264.7 J (text, Ex. 13.2's energy 1232.5 J plus the rotor's share) by a lot.
        assert!(
            after[0] > 1.5 * t_rot[0] && t_rot[0] > 0.0,
            "{name}: T {} -> {}",
            t_rot[0],
            after[0]
        );
    }
    // By hand: T(0) = (0.1, -0.2, 0.5).J_r.(0.1, -0.2, 0.5)/2 = 32.2 J from the call's start.
    let tr = run(&scenario("ex13_5")).unwrap();
    assert!((col(&tr, "T_rot")[0] - 32.2).abs() < 1e-12);
}

#[test]
fn ex13_5_starts_as_the_chapters_call_and_text_say() {
    // ">> q0=quaternion(C)  q0 = 0.707106781186547 0 0 0.707106781186547", and
    // "[0.1 -0.2 0.5 0 0 0 q0]" in the order (omega_r, omega, q).
    #[allow(clippy::approx_constant)] // the chapter's printed digits, not FRAC_1_SQRT_2
    let printed = [0.707106781186547, 0.0, 0.0, 0.707106781186547];
    for (name, w_r, w) in [
        ("ex13_5", [0.1, -0.2, 0.5], [0.0; 3]),
        ("ex13_5_text", [0.0; 3], [0.1, -0.2, 0.5]),
    ] {
        let x = scenario(name).initial_state();
        assert_eq!(&x[0..3], &w_r, "{name}");
        assert_eq!(&x[3..6], &w, "{name}");
        assert!(
            x[6..10].iter().zip(printed).all(|(a, b)| (a - b).abs() < 1e-15),
            "{name}: q0 {:?}",
            &x[6..10]
        );
        assert_eq!(
            &x[10..14],
            &[0.0, 0.0, 0.0, 1.0],
            "{name}: the rotor axes start as the body axes"
        );
    }
    // The model's defaults are the call's start.
    let d = attitude::models::find("VscmgSpacecraft").unwrap().description;
    let x = scenario("ex13_5").initial_state();
    assert!(
        d.default_state().iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-15),
        "{:?} vs {x:?}",
        d.default_state()
    );
}

#[test]
fn the_energy_gained_is_the_motor_work() {
    // dT/dt = M_r . omega_r: integrate the motor power over the fine output grid by
    // Simpson's rule on each torque phase (the phases end on grid points).
    for name in ["ex13_5", "ex13_5_text"] {
        let mut s = scenario(name);
        s.set_stop_time(10.0).unwrap();
        s.set_output_interval(1e-3).unwrap();
        let tr = run(&s).unwrap();
        let t = col(&tr, "time");
        let power: Vec<f64> = (0..t.len())
            .map(|k| {
                let phase = if t[k] < 5.0 { 0 } else { 1 };
                let m = MOTOR[phase];
                let w_r = ["omega_r_body_x", "omega_r_body_y", "omega_r_body_z"]
                    .map(|n| tr.rows[k][tr.column_index(n).unwrap()]);
                m[0] * w_r[0] + m[1] * w_r[1] + m[2] * w_r[2]
            })
            .collect();
        let simpson = |from: usize, to: usize, p: &[f64]| {
            let h = t[from + 1] - t[from];
            (from..to)
                .step_by(2)
                .map(|k| h / 3.0 * (p[k] + 4.0 * p[k + 1] + p[k + 2]))
                .sum::<f64>()
        };
        let k5 = t.iter().position(|&v| v == 5.0).unwrap();
        // The power jumps at 5 s; the row at 5 s holds the new torque, so take the
        // first phase's end value from the old one.
        let mut first = power.clone();
        let w_r5 =
            ["omega_r_body_x", "omega_r_body_y", "omega_r_body_z"].map(|n| tr.rows[k5][tr.column_index(n).unwrap()]);
        first[k5] = MOTOR[0][0] * w_r5[0] + MOTOR[0][1] * w_r5[1] + MOTOR[0][2] * w_r5[2];
        let work = simpson(0, k5, &first) + simpson(k5, t.len() - 1, &power);
        let t_rot = col(&tr, "T_rot");
        let gained = t_rot[t.len() - 1] - t_rot[0];
        assert!(
            (work - gained).abs() < 1e-7 * gained,
            "{name}: work {work} J, energy gained {gained} J"
        );
    }
}

/// A RigidSpacecraft scenario with the spacecraft part of `name`: the same start, and
/// the torque -M_r; both run by RK4 on the same grid.
fn rigid_twin(name: &str) -> (Scenario, Scenario) {
    let mut vscmg = scenario(name);
    vscmg.set_stop_time(12.0).unwrap();
    vscmg.method = Method::Rk4 { max_step: 2e-3 };
    let x0 = vscmg.initial_state();
    let toml = format!(
        r#"name = "twin"
title = "twin"
model = "RigidSpacecraft"
stop_time = 12.0
output_interval = {oi}
integrator = {{ method = "rk4", max_step = 2e-3 }}
[initial]
omega_x = {}
omega_y = {}
omega_z = {}
q1 = {}
q2 = {}
q3 = {}
q4 = {}
[[inputs]]
at = 0.0
M_x = -7.0
M_y = 10.0
M_z = 200.0
[[inputs]]
at = 5.0
M_x = 7.0
M_y = -10.0
M_z = 0.0
[[inputs]]
at = 10.0
M_x = 0.0
M_y = 0.0
M_z = 0.0
[[plot]]
variables = ["omega_x"]
"#,
        x0[3],
        x0[4],
        x0[5],
        x0[6],
        x0[7],
        x0[8],
        x0[9],
        oi = vscmg.output_interval
    );
    (vscmg, Scenario::from_toml(&toml).unwrap())
}

#[test]
fn the_spacecraft_turns_exactly_as_a_rigid_one_under_the_motor_reaction() {
    // Frictionless gimbals pass no torque: whatever the rotor does, the spacecraft's
    // rates and attitude are RigidSpacecraft's under -M_r, to the bit on one grid.
    for name in ["ex13_5", "ex13_5_text"] {
        let (vscmg, rigid) = rigid_twin(name);
        let (a, b) = (run(&vscmg).unwrap(), run(&rigid).unwrap());
        for n in ["omega_x", "omega_y", "omega_z", "q1", "q2", "q3", "q4"] {
            let (x, y) = (col(&a, n), col(&b, n));
            assert!(
                x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()),
                "{name}: {n} differs"
            );
        }
        // And the rotor did move: its relative rate is far from its start.
        assert!(col(&a, "omega_r_z").last().unwrap().abs() > 3.0);
    }
}

#[test]
fn with_no_rotor_the_model_is_rigid_spacecraft() {
    // J_r = 0 and no motor torque: Example 13.2 exactly as RigidSpacecraft runs it.
    let mut vscmg = scenario("ex13_5_text");
    for n in [
        "Jr_xx", "Jr_yy", "Jr_zz", "Jr_xy", "Jr_xz", "Jr_yz", "Mr_x", "Mr_y", "Mr_z",
    ] {
        vscmg.set(n, 0.0).unwrap();
    }
    vscmg.method = Method::Rk4 { max_step: 2e-3 };
    let mut rigid = scenario("ex13_2");
    rigid.method = Method::Rk4 { max_step: 2e-3 };
    rigid.set_output_interval(vscmg.output_interval).unwrap();
    let (a, b) = (run(&vscmg).unwrap(), run(&rigid).unwrap());
    for n in [
        "omega_x", "omega_y", "omega_z", "q1", "q2", "q3", "q4", "T_rot", "H_norm", "H_ref_x", "H_ref_y", "H_ref_z",
    ] {
        let (x, y) = (col(&a, n), col(&b, n));
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() <= 1e-12 * q.abs().max(1.0), "{n}: {p} vs {q}");
        }
    }
    // Same for the derivative itself, to the bit, at a state away from the start.
    let mut p = attitude::scenario::initial_plant(&vscmg).unwrap();
    p.advance_to(3.7).unwrap();
    let mut r = attitude::scenario::initial_plant(&rigid).unwrap();
    r.set_state(&p.state()[3..10]).unwrap();
    let (mut dx, mut dr) = (vec![0.0; 14], vec![0.0; 7]);
    p.derivatives(&mut dx).unwrap();
    r.derivatives(&mut dr).unwrap();
    assert_eq!(
        dx[3..10].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        dr.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert!(dx[..3].iter().all(|v| *v == 0.0), "omega_r is carried along");
}

/// Means of the rotor's relative rates in rotor axes over 5 s < t <= 40 s [deg/s],
/// and the spread (max - min) of the z one.
fn relative_rate_means(tr: &Trajectory) -> ([f64; 3], f64) {
    let t = col(tr, "time");
    let pick = |n: &str| -> Vec<f64> {
        (0..t.len())
            .filter(|&k| t[k] > 5.0)
            .map(|k| tr.rows[k][tr.column_index(n).unwrap()].to_degrees())
            .collect()
    };
    let z = pick("omega_r_z");
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let spread = z.iter().fold(f64::MIN, |a, v| a.max(*v)) - z.iter().fold(f64::MAX, |a, v| a.min(*v));
    ([mean(&pick("omega_r_x")), mean(&pick("omega_r_y")), mean(&z)], spread)
}

#[test]
fn ex13_5_relative_rates_have_the_means_the_text_describes() {
    // "An almost constant relative speed about oz after 5 s, with small amplitude
    // oscillation about a mean value of -225 deg/s (-3.93 rad/s)"; omega_rx, omega_ry
    // "about mean values of 0 and -22.5 deg/s" (from the text's start, see below).
    let tr = run(&scenario("ex13_5_text")).unwrap();
    let (m, spread) = relative_rate_means(&tr);
    assert!((m[2] + 225.0).abs() < 0.5, "mean omega_rz {} deg/s", m[2]);
    assert!((m[1] + 22.5).abs() < 1.0, "mean omega_ry {} deg/s", m[1]);
    assert!(m[0].abs() < 1.0, "mean omega_rx {} deg/s", m[0]);
    // Small beside the "much larger amplitude oscillations" of omega_rx and omega_ry.
    let x = col(&tr, "omega_r_x");
    let x_spread = (x.iter().fold(f64::MIN, |a, v| a.max(*v)) - x.iter().fold(f64::MAX, |a, v| a.min(*v))).to_degrees();
    assert!(
        spread < 0.2 * 225.0 && spread < 0.25 * x_spread,
        "omega_rz spreads over {spread} deg/s, omega_rx over {x_spread}"
    );
}

/// The chapter's listing (Table 13.6) as printed: eq. 13.70 without the spacecraft's
/// rate, J_r fixed in body axes. State (omega_r, omega, q) as the call orders it, then
/// the integral of omega_r [deg] for its mean.
fn table_13_6(mr: Vector3<f64>, x: &[f64]) -> Vec<f64> {
    let j = Matrix3::from_diagonal(&Vector3::from(J));
    let jr = Matrix3::new(50.0, -10.0, 0.0, -10.0, 100.0, 15.0, 0.0, 15.0, 250.0);
    let wr = Vector3::new(x[0], x[1], x[2]);
    let w = Vector3::new(x[3], x[4], x[5]);
    let dwr = jr.try_inverse().unwrap() * (mr - wr.cross(&(jr * wr)));
    let dw = -(j + jr).try_inverse().unwrap()
        * (w.cross(&(j * w)) + jr * (dwr + w.cross(&wr)) + (w + wr).cross(&(jr * (w + wr))));
    let q = [x[6], x[7], x[8], x[9]];
    let mut dx = vec![0.0; 13];
    dx[..3].copy_from_slice(dwr.as_slice());
    dx[3..6].copy_from_slice(dw.as_slice());
    dx[6..10].copy_from_slice(&omega_matrix_times(&w, &q));
    (0..3).for_each(|i| dx[10 + i] = x[i].to_degrees());
    dx
}

#[test]
fn the_described_means_are_those_of_the_chapters_listing_from_the_texts_start() {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    // Means over 5 s < t < 40 s, and the state at 40 s.
    let means = |x0: [f64; 10]| {
        let mut x: Vec<f64> = x0.iter().copied().chain([0.0; 3]).collect();
        let mut at_5 = vec![];
        for (k, (t0, t1)) in [(0.0, 5.0), (5.0, 10.0), (10.0, 40.0)].into_iter().enumerate() {
            x = integrate(
                |_, y| table_13_6(Vector3::from(MOTOR[k]), y),
                t0,
                &x,
                t1,
                1e-11,
                &[1e-11; 13],
            );
            if k == 0 {
                at_5 = x[10..13].to_vec();
            }
        }
        ([0, 1, 2].map(|i| (x[10 + i] - at_5[i]) / 35.0), x)
    };
    let (text, x_end) = means([0.0, 0.0, 0.0, 0.1, -0.2, 0.5, s, 0.0, 0.0, s]);
    assert!(
        (text[2] + 225.0).abs() < 1.0 && (text[1] + 22.5).abs() < 0.5 && text[0].abs() < 1.5,
        "listing, text's start: {text:?}"
    );
    let (call, _) = means([0.1, -0.2, 0.5, 0.0, 0.0, 0.0, s, 0.0, 0.0, s]);
    assert!((call[2] + 225.0).abs() > 20.0, "listing, call's start: {call:?}");
    // The listing does not conserve angular momentum (this model does).
    let h0 = momentum_in_reference_axes(&[0.0, 0.0, 0.0, 0.1, -0.2, 0.5, s, 0.0, 0.0, s]);
    let h1 = momentum_in_reference_axes(&x_end);
    assert!((h1 - h0).norm() > 1e-3 * h0.norm(), "listing H {h0} -> {h1}");
}

/// The chapter's H (eq. 13.67) with J_r fixed in body axes, in reference axes.
fn momentum_in_reference_axes(x: &[f64]) -> Vector3<f64> {
    let j = Matrix3::from_diagonal(&Vector3::from(J));
    let jr = Matrix3::new(50.0, -10.0, 0.0, -10.0, 100.0, 15.0, 0.0, 15.0, 250.0);
    let (wr, w) = (Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5]));
    dcm(&[x[6], x[7], x[8], x[9]]).transpose() * (j * w + jr * (w + wr))
}

/// (1/2) Omega(w) q with Omega the 4x4 matrix of eq. 13.72, written out.
fn omega_matrix_times(w: &Vector3<f64>, q: &[f64; 4]) -> [f64; 4] {
    let m = [
        [0.0, w.z, -w.y, w.x],
        [-w.z, 0.0, w.x, w.y],
        [w.y, -w.x, 0.0, w.z],
        [-w.x, -w.y, -w.z, 0.0],
    ];
    let mut out = [0.0; 4];
    for i in 0..4 {
        out[i] = 0.5 * (0..4).map(|j| m[i][j] * q[j]).sum::<f64>();
    }
    out
}

/// Direction cosines (reference or body to the rotated frame) of a quaternion, q4 scalar.
fn dcm(q: &[f64; 4]) -> Matrix3<f64> {
    let [q1, q2, q3, q4] = *q;
    Matrix3::new(
        q4 * q4 + q1 * q1 - q2 * q2 - q3 * q3,
        2.0 * (q1 * q2 + q3 * q4),
        2.0 * (q1 * q3 - q2 * q4),
        2.0 * (q1 * q2 - q3 * q4),
        q4 * q4 - q1 * q1 + q2 * q2 - q3 * q3,
        2.0 * (q2 * q3 + q1 * q4),
        2.0 * (q1 * q3 + q2 * q4),
        2.0 * (q2 * q3 - q1 * q4),
        q4 * q4 - q1 * q1 - q2 * q2 + q3 * q3,
    )
}

/// Eq. 13.69 with the rotor's full balance, both in body axes, solved together for
/// (d omega/dt, d omega_r/dt) as one 6 x 6 system; J_r(t) = C_r^T J_r C_r turns with
/// the rotor. State (omega_r in body axes, omega, q, q_r).
fn body_axes_rhs(m_r: Vector3<f64>, x: &[f64], dx: &mut [f64]) {
    let j = Matrix3::from_diagonal(&Vector3::from(J));
    let jr0 = Matrix3::new(50.0, -10.0, 0.0, -10.0, 100.0, 15.0, 0.0, 15.0, 250.0);
    let wr = Vector3::new(x[0], x[1], x[2]);
    let w = Vector3::new(x[3], x[4], x[5]);
    let q = [x[6], x[7], x[8], x[9]];
    let qr = [x[10], x[11], x[12], x[13]];
    let cr = dcm(&qr);
    let jr = cr.transpose() * jr0 * cr;
    let big = w + wr;
    let gyro = jr * w.cross(&wr) + big.cross(&(jr * big));
    let mut a = Matrix6::zeros();
    a.fixed_view_mut::<3, 3>(0, 0).copy_from(&(j + jr));
    a.fixed_view_mut::<3, 3>(0, 3).copy_from(&jr);
    a.fixed_view_mut::<3, 3>(3, 0).copy_from(&jr);
    a.fixed_view_mut::<3, 3>(3, 3).copy_from(&jr);
    let top = -w.cross(&(j * w)) - gyro;
    let bottom = m_r - gyro;
    let b = Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z);
    let sol = a.lu().solve(&b).unwrap();
    for i in 0..3 {
        dx[i] = sol[3 + i];
        dx[3 + i] = sol[i];
    }
    dx[6..10].copy_from_slice(&omega_matrix_times(&w, &q));
    dx[10..14].copy_from_slice(&omega_matrix_times(&(cr * wr), &qr));
}

/// The relative error of `got` against `want`, as vectors.
fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    let d: f64 = got.iter().zip(want).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    d / want.iter().map(|b| b * b).sum::<f64>().sqrt()
}

/// The model's final (omega_r in rotor axes, omega, q, C_r) from a run.
fn final_state(tr: &Trajectory) -> (Vector3<f64>, Vector3<f64>, [f64; 4], Matrix3<f64>) {
    let last = tr.rows.last().unwrap();
    let get = |n: &str| last[tr.column_index(n).unwrap()];
    let v = |names: [&str; 3]| Vector3::from(names.map(get));
    let qr = ["qr1", "qr2", "qr3", "qr4"].map(get);
    (
        v(["omega_r_x", "omega_r_y", "omega_r_z"]),
        v(["omega_x", "omega_y", "omega_z"]),
        ["q1", "q2", "q3", "q4"].map(get),
        dcm(&qr),
    )
}

fn assert_close(name: &str, what: &str, got: &[f64], want: &[f64], tol: f64) {
    let e = rel_err(got, want);
    assert!(
        e < tol,
        "{name}: {what} ends {got:?}, the reference {want:?} (relative error {e:e})"
    );
}

#[test]
fn the_40_s_examples_end_where_eq_13_69_integrated_in_body_axes_ends() {
    for name in ["ex13_5", "ex13_5_text"] {
        let s = scenario(name);
        // The model's omega_r is in rotor axes; at t = 0 they are the body axes.
        let mut y0 = [0.0; 14];
        y0.copy_from_slice(&s.initial_state());
        let (y, estimate) = extrapolated_piecewise(
            |k, _, y, dy| body_axes_rhs(Vector3::from(MOTOR[k]), y, dy),
            y0,
            &[0.0, 5.0, 10.0, s.stop_time],
            0.05,
            8,
        );
        assert!(
            estimate < 1e-13,
            "{name}: the reference's own error estimate is {estimate:e}"
        );
        let (w_r, w, q, c_r) = final_state(&coarse_run(name));
        let c_r_ref = dcm(&[y[10], y[11], y[12], y[13]]);
        assert_close(name, "omega_r", (c_r.transpose() * w_r).as_slice(), &y[0..3], 1e-8);
        assert_close(name, "omega", w.as_slice(), &y[3..6], 1e-8);
        assert_close(name, "q", &q, &y[6..10], 1e-8);
        assert_close(name, "C_r", c_r.as_slice(), c_r_ref.as_slice(), 1e-8);
    }
}

/// Each body's angular momentum balance in reference axes, the rotor by its momentum
/// h_r (reference axes) and its own attitude q_R (reference to rotor axes): a third
/// formulation, with the spacecraft's Euler equations in principal-axes form. State
/// (omega, q, h_r, q_R).
fn momentum_rhs(m_r: Vector3<f64>, x: &[f64], dx: &mut [f64]) {
    let jr0 = Matrix3::new(50.0, -10.0, 0.0, -10.0, 100.0, 15.0, 0.0, 15.0, 250.0);
    let [w1, w2, w3] = [x[0], x[1], x[2]];
    let q = [x[3], x[4], x[5], x[6]];
    let h_r = Vector3::new(x[7], x[8], x[9]);
    let q_big = [x[10], x[11], x[12], x[13]];
    dx[0] = (-m_r.x - (J[2] - J[1]) * w2 * w3) / J[0];
    dx[1] = (-m_r.y - (J[0] - J[2]) * w3 * w1) / J[1];
    dx[2] = (-m_r.z - (J[1] - J[0]) * w1 * w2) / J[2];
    dx[3..7].copy_from_slice(&omega_matrix_times(&Vector3::new(w1, w2, w3), &q));
    let h_dot = dcm(&q).transpose() * m_r;
    dx[7..10].copy_from_slice(h_dot.as_slice());
    let big_omega = jr0.try_inverse().unwrap() * (dcm(&q_big) * h_r);
    dx[10..14].copy_from_slice(&omega_matrix_times(&big_omega, &q_big));
}

#[test]
fn every_example_ends_where_each_bodys_momentum_balance_ends() {
    let jr0 = Matrix3::new(50.0, -10.0, 0.0, -10.0, 100.0, 15.0, 0.0, 15.0, 250.0);
    for name in SCENARIOS {
        let s = scenario(name);
        let x0 = s.initial_state();
        let (w_r0, w0) = (Vector3::new(x0[0], x0[1], x0[2]), Vector3::new(x0[3], x0[4], x0[5]));
        let q0 = [x0[6], x0[7], x0[8], x0[9]];
        // At t = 0 the rotor axes are the body axes.
        let h_r0 = dcm(&q0).transpose() * (jr0 * (w0 + w_r0));
        let y0 = [
            w0.x, w0.y, w0.z, q0[0], q0[1], q0[2], q0[3], h_r0.x, h_r0.y, h_r0.z, q0[0], q0[1], q0[2], q0[3],
        ];
        let (y, estimate) = extrapolated_piecewise(
            |k, _, y, dy| momentum_rhs(Vector3::from(MOTOR[k]), y, dy),
            y0,
            &[0.0, 5.0, 10.0, s.stop_time],
            0.05,
            8,
        );
        assert!(
            estimate < 1e-13,
            "{name}: the reference's own error estimate is {estimate:e}"
        );
        let (c, c_big) = (dcm(&[y[3], y[4], y[5], y[6]]), dcm(&[y[10], y[11], y[12], y[13]]));
        let w_ref = Vector3::new(y[0], y[1], y[2]);
        let c_r_ref = c_big * c.transpose();
        let w_r_ref = jr0.try_inverse().unwrap() * (c_big * Vector3::new(y[7], y[8], y[9])) - c_r_ref * w_ref;
        let (w_r, w, q, c_r) = final_state(&coarse_run(name));
        assert_close(name, "omega_r", w_r.as_slice(), w_r_ref.as_slice(), 1e-8);
        assert_close(name, "omega", w.as_slice(), w_ref.as_slice(), 1e-8);
        assert_close(name, "q", &q, &y[3..7], 1e-8);
        assert_close(name, "C_r", c_r.as_slice(), c_r_ref.as_slice(), 1e-8);
    }
}
