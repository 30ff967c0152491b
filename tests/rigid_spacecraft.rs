//! RigidSpacecraft against independent references: the chapter's Ex. 13.2,
//! conservation laws, Jacobi's closed form, a principal-axes rerun of a full tensor,
//! and Ex. 13.4's torque edges.

mod support;

use attitude::inertia::{principal_axes, tensor};
use attitude::integrator::Method;
use attitude::scenario::{Scenario, builtin, run};
use nalgebra::Vector3;
use support::elliptic::torque_free_rates;
use support::{output_index, outputs, rel, rigid};

#[test]
fn ex13_2_energy_and_momentum_are_constant_over_40_s() {
    let s = Scenario::from_toml(builtin("ex13_2").unwrap()).unwrap();
    let tr = run(&s).unwrap();
    let t_rot = tr.column("T_rot").unwrap();
    let h = tr.column("H_norm").unwrap();
    let h_ref: Vec<Vec<f64>> = ["H_ref_x", "H_ref_y", "H_ref_z"]
        .iter()
        .map(|n| tr.column(n).unwrap())
        .collect();
    // T = (4000 0.1^2 + 7500 0.2^2 + 8500 0.5^2)/2 = 1232.5 J, by hand.
    assert_eq!(t_rot[0], 1232.5);
    let worst_t = t_rot.iter().map(|v| rel(*v, t_rot[0])).fold(0.0, f64::max);
    let worst_h = h.iter().map(|v| rel(*v, h[0])).fold(0.0, f64::max);
    assert!(worst_t < 1e-10, "T_rot drifts by {worst_t:e}");
    assert!(worst_h < 1e-10, "|H| drifts by {worst_h:e}");
    // The inertial angular momentum vector itself is fixed (Basilisk's oracle).
    for c in &h_ref {
        let worst = c.iter().map(|v| (v - c[0]).abs() / h[0]).fold(0.0, f64::max);
        assert!(worst < 1e-10, "H in the reference frame moves by {worst:e} of |H|");
    }
    assert_eq!(tr.rows.len(), 4001);
    assert_eq!(*tr.column("time").unwrap().last().unwrap(), 40.0);
}

#[test]
fn ex13_2_rates_equal_jacobi_closed_form() {
    let s = Scenario::from_toml(builtin("ex13_2").unwrap()).unwrap();
    let tr = run(&s).unwrap();
    let (t, wx, wy, wz) = (
        tr.column("time").unwrap(),
        tr.column("omega_x").unwrap(),
        tr.column("omega_y").unwrap(),
        tr.column("omega_z").unwrap(),
    );
    let mut worst: f64 = 0.0;
    for k in 0..t.len() {
        let exact = torque_free_rates([4000.0, 7500.0, 8500.0], [0.1, -0.2, 0.5], t[k]);
        worst = worst
            .max((wx[k] - exact[0]).abs())
            .max((wy[k] - exact[1]).abs())
            .max((wz[k] - exact[2]).abs());
    }
    assert!(worst < 1e-9, "largest rate error {worst:e} rad/s");
    // The closed form itself moves: omega_z spans the chapter's nutation (about 27.5-30 deg/s).
    let (lo, hi) = wz.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!(
        lo.to_degrees() < 28.0 && hi.to_degrees() > 29.9,
        "omega_z range {lo} .. {hi}"
    );
}

#[test]
fn golden_value_of_the_elliptic_closed_form_in_both_spin_cases() {
    // Jacobi elliptic closed form checked against DOP853 at rtol 1e-13 (Landau & Lifshitz
    // section 37 as Orekit implements it): J = (100, 200, 300).
    let mut p = rigid([100.0, 200.0, 300.0], [0.1, 0.2, 0.5], 1e-12);
    p.advance_to(100.0).unwrap();
    let golden = [0.054113008500494, 0.216960324278485, 0.497637156198835];
    for i in 0..3 {
        assert!(
            (p.state()[i] - golden[i]).abs() < 1e-10,
            "omega[{i}] = {} vs {}",
            p.state()[i],
            golden[i]
        );
    }
    // Minor-axis case, against the closed form.
    let w0 = [0.5, 0.2, 0.1];
    let mut p = rigid([100.0, 200.0, 300.0], w0, 1e-12);
    for k in 1..=50 {
        let t = 4.0 * k as f64;
        p.advance_to(t).unwrap();
        let exact = torque_free_rates([100.0, 200.0, 300.0], w0, t);
        for i in 0..3 {
            assert!(
                (p.state()[i] - exact[i]).abs() < 1e-9,
                "t {t} omega[{i}] {} vs {}",
                p.state()[i],
                exact[i]
            );
        }
    }
}

#[test]
fn full_tensor_run_equals_principal_axes_run_rotated_back() {
    // Ex. 13.1's body: integrate once with the full tensor, once in its principal axes
    // from omega_p(0) = C_p^T omega(0); then omega(t) = C_p omega_p(t) (eq. 13.28).
    let j = tensor(100.0, 250.0, 300.0, 10.0, 35.0, 50.0);
    let pa = principal_axes(&j);
    let w0 = Vector3::new(0.1, -0.2, 0.5);
    let wp0 = pa.c_p.transpose() * w0;
    let mut full = support::rigid([1.0, 1.0, 1.0], [w0.x, w0.y, w0.z], 1e-12);
    for (name, v) in ["J_xx", "J_yy", "J_zz", "J_xy", "J_xz", "J_yz"]
        .iter()
        .zip([100.0, 250.0, 300.0, 10.0, 35.0, 50.0])
    {
        full.set_by_name(name, v).unwrap();
    }
    full.apply_parameters().unwrap();
    let mut principal = rigid(
        [pa.moments[0], pa.moments[1], pa.moments[2]],
        [wp0.x, wp0.y, wp0.z],
        1e-12,
    );
    for k in 1..=40 {
        let t = k as f64;
        full.advance_to(t).unwrap();
        principal.advance_to(t).unwrap();
        let wp = Vector3::new(principal.state()[0], principal.state()[1], principal.state()[2]);
        let w = pa.c_p * wp;
        for i in 0..3 {
            assert!(
                (full.state()[i] - w[i]).abs() < 1e-9,
                "t {t}: {} vs {}",
                full.state()[i],
                w[i]
            );
        }
    }
    // And the scenario of the same body conserves energy with products of inertia.
    let tr = run(&Scenario::from_toml(builtin("ex13_1").unwrap()).unwrap()).unwrap();
    let t_rot = tr.column("T_rot").unwrap();
    assert!(t_rot.iter().all(|v| rel(*v, t_rot[0]) < 1e-10));
}

#[test]
fn pure_spin_about_a_principal_axis_of_a_full_tensor_is_steady() {
    let j = tensor(100.0, 250.0, 300.0, 10.0, 35.0, 50.0);
    let axis = principal_axes(&j).c_p.column(2).into_owned() * 0.7;
    let mut p = rigid([1.0, 1.0, 1.0], [axis.x, axis.y, axis.z], 1e-12);
    for (name, v) in ["J_xx", "J_yy", "J_zz", "J_xy", "J_xz", "J_yz"]
        .iter()
        .zip([100.0, 250.0, 300.0, 10.0, 35.0, 50.0])
    {
        p.set_by_name(name, v).unwrap();
    }
    p.advance_to(60.0).unwrap();
    for i in 0..3 {
        assert!((p.state()[i] - axis[i]).abs() < 1e-10);
    }
}

fn torque_free_error(method: Method, t_end: f64, comm_step: f64) -> f64 {
    let j = [4000.0, 7500.0, 8500.0];
    let w0 = [0.1, -0.2, 0.5];
    let mut p = rigid(j, w0, 1e-6);
    p.set_method(method).unwrap();
    let n = (t_end / comm_step).round() as usize;
    for k in 1..=n {
        p.advance_to(k as f64 * comm_step).unwrap();
    }
    let exact = torque_free_rates(j, w0, t_end);
    (0..3).map(|i| (p.state()[i] - exact[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn rk4_converges_with_order_four() {
    let errors: Vec<f64> = [0.4, 0.2, 0.1]
        .iter()
        .map(|&h| torque_free_error(Method::Rk4 { max_step: h }, 20.0, h))
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.25,
            "measured order {order} from errors {errors:?}"
        );
    }
}

#[test]
fn dopri5_step_converges_with_order_five() {
    use attitude::integrator::dopri5_step;
    use attitude::model::Model;
    use attitude::models::RigidSpacecraft;
    use attitude::models::rigid_spacecraft::Parameters;
    let model = RigidSpacecraft;
    let p = Parameters {
        J_xx: 4000.0,
        J_yy: 7500.0,
        J_zz: 8500.0,
        J_xy: 0.0,
        J_xz: 0.0,
        J_yz: 0.0,
    };
    let data = model.data(&p).unwrap();
    let w0 = [0.1, -0.2, 0.5];
    let mut f = |t: f64, x: &[f64], dx: &mut [f64]| model.derivatives(&data, t, x, &[0.0, 0.0, 0.0], dx);
    let t_end: f64 = 20.0;
    let mut errors = Vec::new();
    for &h in &[0.4, 0.2, 0.1] {
        let mut ws = attitude::integrator::Dopri5Workspace::<[f64; 7]>::default();
        let mut y = [w0[0], w0[1], w0[2], 0.0, 0.0, 0.0, 1.0];
        let mut y_next = y;
        let n = (t_end / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            f(t, &y, &mut ws.k[0]);
            dopri5_step(&mut f, t, &y, h, t + h, 1e-6, &[1e-6; 7], &mut ws, &mut y_next);
            y = y_next;
        }
        let exact = torque_free_rates([4000.0, 7500.0, 8500.0], w0, t_end);
        errors.push((0..3).map(|i| (y[i] - exact[i]).abs()).fold(0.0, f64::max));
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 5.0).abs() < 0.3,
            "measured order {order} from errors {errors:?}"
        );
    }
}

#[test]
fn adaptive_error_follows_the_tolerance() {
    let loose = torque_free_error(Method::Dopri5 { rtol: 1e-6 }, 40.0, 0.5);
    let tight = torque_free_error(Method::Dopri5 { rtol: 1e-10 }, 40.0, 0.5);
    assert!(
        loose < 1e-4 && tight < 1e-8 && tight < loose / 100.0,
        "rtol 1e-6: {loose:e}, rtol 1e-10: {tight:e}"
    );
}

#[test]
fn ex13_4_torque_edges_are_hit_exactly() {
    let s = Scenario::from_toml(builtin("ex13_4").unwrap()).unwrap();
    let tr = run(&s).unwrap();
    let t = tr.column("time").unwrap();
    let t_rot = tr.column("T_rot").unwrap();
    let mx = tr.column("M_x").unwrap();
    // Between the pulses and after them there is no torque: the energy must be constant
    // from the very edge on, which it is only if no step straddles an edge.
    for (from, to) in [(1.0, 5.0), (5.97, 10.0)] {
        let seg: Vec<f64> = (0..t.len())
            .filter(|&k| t[k] >= from && t[k] <= to)
            .map(|k| t_rot[k])
            .collect();
        let worst = seg.iter().map(|v| rel(*v, seg[0])).fold(0.0, f64::max);
        assert!(worst < 1e-10, "T_rot varies by {worst:e} on [{from}, {to}]");
    }
    // While the first pulse acts, the energy rises: dT/dt = omega . M > 0.
    let k1 = t.iter().position(|&v| v == 1.0).unwrap();
    assert!(t_rot[k1] > 100.0 && t_rot[k1 / 2] < t_rot[k1]);
    assert_eq!(mx[k1], 0.0, "the row at t = 1 s shows the input from 1 s on");
    // The run stops on the edges whatever the output interval: with rows only every
    // 2.5 s (so 1, 5 and 5.97 are no output times) the state at 10 s is the same.
    let coarse_row = tr.rows.last().unwrap().clone();
    let mut other = s.clone();
    other.set_output_interval(2.5).unwrap();
    let other_row = run(&other).unwrap().rows.last().unwrap().clone();
    for i in 1..8 {
        assert!(
            (coarse_row[i] - other_row[i]).abs() < 1e-8,
            "state {i}: {} vs {}",
            coarse_row[i],
            other_row[i]
        );
    }
    // Against an independent fixed-step RK4 on a grid that contains every edge.
    let mut rk = s.clone();
    rk.method = Method::Rk4 { max_step: 1e-3 };
    let rk_row = run(&rk).unwrap().rows.last().unwrap().clone();
    for i in 1..8 {
        assert!(
            (coarse_row[i] - rk_row[i]).abs() < 1e-7,
            "state {i}: {} vs RK4 {}",
            coarse_row[i],
            rk_row[i]
        );
    }
}

#[test]
fn ex13_4_ends_in_a_slow_nearly_constant_rotation() {
    // The chapter: "at the end of the maneuver, the angular velocity becomes a
    // near-zero constant" (Fig. 13.10), against 140 deg/s during it.
    let tr = run(&Scenario::from_toml(builtin("ex13_4").unwrap()).unwrap()).unwrap();
    let last = tr.rows.last().unwrap();
    let w_end = (last[1] * last[1] + last[2] * last[2] + last[3] * last[3]).sqrt();
    let peak = tr.column("omega_x").unwrap().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        w_end.to_degrees() < 5.0 && peak.to_degrees() > 130.0,
        "end {} deg/s, peak {} deg/s",
        w_end.to_degrees(),
        peak.to_degrees()
    );
}

#[test]
fn runs_are_deterministic_to_the_bit() {
    let s = Scenario::from_toml(builtin("ex13_4").unwrap()).unwrap();
    let a = run(&s).unwrap();
    let b = run(&s).unwrap();
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        for (x, y) in ra.iter().zip(rb) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
}

#[test]
fn ex13_2_initial_angles_and_nutation_outputs() {
    let s = Scenario::from_toml(builtin("ex13_2").unwrap()).unwrap();
    let mut p = attitude::scenario::initial_plant(&s).unwrap();
    let y = outputs(p.as_mut());
    assert!((y[output_index(p.as_ref(), "theta_313")] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!(y[output_index(p.as_ref(), "psi_313")].abs() < 1e-15);
    // beta_z = acos(C33) equals theta_313 for a 3-1-3 attitude (C33 = cos theta).
    p.advance_to(7.3).unwrap();
    let y = outputs(p.as_mut());
    assert!((y[output_index(p.as_ref(), "beta_z")] - y[output_index(p.as_ref(), "theta_313")]).abs() < 1e-12);
    // Phi_principal = 2 acos(q4).
    assert!((y[output_index(p.as_ref(), "Phi_principal")] - 2.0 * p.state()[6].acos()).abs() < 1e-15);
    // The quaternion stays a unit quaternion.
    let n: f64 = p.state()[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((n - 1.0).abs() < 1e-12);
}

#[test]
fn ex13_3_direct_method_deflects_the_spin_axis_by_120_deg() {
    let s = Scenario::from_toml(builtin("ex13_3").unwrap()).unwrap();
    let tr = run(&s).unwrap();
    let (t, beta) = (tr.column("time").unwrap(), tr.column("beta_z").unwrap());
    let (wx, wy) = (tr.column("omega_x").unwrap(), tr.column("omega_y").unwrap());
    let at = |time: f64| t.iter().position(|&v| (v - time).abs() < 1e-9).unwrap();
    // After the first pulse: omega_y = M T / J_xx = 86602.54 0.01 / 1500 = 0.5774 rad/s
    // (33 deg/s, Fig. 13.8), and the spin axis cones about H at theta_d/2 = 60 deg.
    let k = at(0.5);
    let w_xy = (wx[k] * wx[k] + wy[k] * wy[k]).sqrt();
    assert!((w_xy - 0.577_350_269).abs() < 2e-3, "lateral rate {w_xy}");
    // Half a precession period later the axis is 2 x 60 = 120 deg away (eq. 13.64) ...
    let k = at(4.72);
    assert!(
        (beta[k].to_degrees() - 120.0).abs() < 1.0,
        "beta at t_1/2 {}",
        beta[k].to_degrees()
    );
    // ... where the second pulse stops the precession and the axis stays (Fig. 13.9).
    let k = at(6.0);
    assert!(
        (beta[k].to_degrees() - 120.0).abs() < 1.0,
        "final beta {}",
        beta[k].to_degrees()
    );
    let w_xy_end = (wx[k] * wx[k] + wy[k] * wy[k]).sqrt();
    assert!(w_xy_end < 0.05 * w_xy, "precession left: {w_xy_end} rad/s");
}

#[test]
fn the_principal_form_equals_the_full_tensor_form_for_a_diagonal_tensor() {
    use attitude::model::{Model, ParameterSet};
    use attitude::models::RigidSpacecraft;
    use attitude::models::rigid_spacecraft::{Parameters, RigidSpacecraftData};
    let model = RigidSpacecraft;
    let fast = model
        .data(&Parameters::from_values(&[400.0, 750.0, 850.0, 0.0, 0.0, 0.0]))
        .unwrap();
    assert!(fast.principal.is_some());
    let full = RigidSpacecraftData {
        principal: None,
        ..fast
    };
    // Not principal once a product of inertia is set.
    assert!(
        model
            .data(&Parameters::from_values(&[400.0, 750.0, 850.0, 1.0, 0.0, 0.0]))
            .unwrap()
            .principal
            .is_none()
    );
    let x = [0.3, -0.2, 0.7, 0.1, 0.5, -0.3, 0.8];
    let u = [12.0, -3.0, 4.5];
    let (mut a, mut b) = ([0.0f64; 7], [0.0f64; 7]);
    model.derivatives(&fast, 0.0, &x, &u, &mut a);
    model.derivatives(&full, 0.0, &x, &u, &mut b);
    for i in 0..7 {
        assert!(
            (a[i] - b[i]).abs() <= 1e-15 * (1.0 + b[i].abs()),
            "{i}: {} vs {}",
            a[i],
            b[i]
        );
    }
}

#[test]
fn ex13_3a_precesses_and_spins_in_step_to_180_deg_by_t_half() {
    // Table 13.2's initial response: psi and phi both reach 180 deg at t_1/2 = pi/|n (1 - J3/J1)|
    // (the chapter's synchronisation), with the nutation angle fixed at theta_d/2 = 60 deg and
    // the transverse rate constant (Figs. 13.6-13.7).
    let s = attitude::scenario::Scenario::load("ex13_3a").unwrap();
    let t = attitude::scenario::run(&s).unwrap();
    let col = |name: &str| t.column(name).unwrap();
    let t_half = std::f64::consts::PI / (1.0f64 - 500.0 / 1500.0);
    assert!((s.stop_time - t_half).abs() < 1e-12);
    let (psi, phi, theta, w_xy) = (col("psi_313"), col("phi_313"), col("theta_313"), col("omega_xy"));
    let last = psi.len() - 1;
    assert!(
        (psi[last].to_degrees() - 180.0).abs() < 1e-6 && (phi[last].to_degrees() - 180.0).abs() < 1e-6,
        "{} {}",
        psi[last],
        phi[last]
    );
    assert!(theta.iter().all(|th| (th.to_degrees() - 60.0).abs() < 1e-7));
    assert!(w_xy.iter().all(|w| (w - 500.0 * 3f64.sqrt() / 1500.0).abs() < 1e-9));
    // omega_y has turned to its opposite: the second pulse of Ex. 13.3 cancels it.
    assert!((col("omega_y")[last] + 500.0 * 3f64.sqrt() / 1500.0).abs() < 1e-9 && col("omega_x")[last].abs() < 1e-9);
}
