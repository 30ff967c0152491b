//! DualSpinSpacecraft against independent references: conservation of angular
//! momentum with dissipation, the exact energy balance, closed forms of bearing
//! friction and the motor, the energy-sink criterion (eq. 13.83-13.86) against the
//! simulations, and a reference integration of another formulation of the equations.

mod support;

use attitude::analysis::energy_sink::{DualSpin, chapter_criterion};
use attitude::integrator::Method;
use attitude::models::dual_spin_spacecraft::{output, state};
use attitude::scenario::{Scenario, Trajectory, builtin, initial_plant, run};
use attitude::simulator::Linearize;
use nalgebra::Vector3;
use support::extrapolation::extrapolated_piecewise;

const STABLE: [&str; 2] = ["dualspin_oblate_rotor", "dualspin_prolate_rotor_platform_damped"];
const UNSTABLE: [&str; 2] = ["dualspin_prolate_rotor_rotor_damped", "explorer1"];

fn scenario(name: &str) -> Scenario {
    Scenario::from_toml(builtin(name).unwrap()).unwrap()
}

fn col(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn parameter(s: &Scenario, name: &str) -> f64 {
    let d = s.model.description;
    s.parameters[d.parameters.iter().position(|v| v.name == name).unwrap()]
}

#[test]
fn dissipation_never_adds_energy_and_leaves_the_angular_momentum() {
    for name in STABLE.iter().chain(&UNSTABLE) {
        let tr = run(&scenario(name)).unwrap();
        let (t_rot, h_norm) = (col(&tr, "T_rot"), col(&tr, "H_norm"));
        let h0 = h_norm[0];
        let worst = h_norm.iter().map(|h| (h - h0).abs() / h0).fold(0.0, f64::max);
        assert!(worst < 1e-10, "{name}: |H| moves by {worst:e}");
        for c in ["H_ref_x", "H_ref_y", "H_ref_z"] {
            let v = col(&tr, c);
            let worst = v.iter().map(|x| (x - v[0]).abs() / h0).fold(0.0, f64::max);
            assert!(worst < 1e-10, "{name}: {c} moves by {worst:e} of |H|");
        }
        let rise = t_rot.windows(2).map(|w| (w[1] - w[0]) / w[0]).fold(f64::MIN, f64::max);
        assert!(rise < 1e-10, "{name}: T rises by {rise:e} of itself in one output step");
        assert!(t_rot.last().unwrap() < &t_rot[0], "{name}: T does not fall");
    }
}

#[test]
fn each_scenario_ends_as_the_chapter_says() {
    for name in STABLE {
        let n = col(&run(&scenario(name)).unwrap(), "nutation_angle");
        assert!(
            *n.last().unwrap() < 0.1 * n[0],
            "{name}: the nutation goes from {} to {} deg",
            n[0].to_degrees(),
            n.last().unwrap().to_degrees()
        );
    }
    for name in UNSTABLE {
        let n = col(&run(&scenario(name)).unwrap(), "nutation_angle");
        assert!(
            *n.last().unwrap() > 2.0 * n[0],
            "{name}: the nutation goes from {} to {} deg",
            n[0].to_degrees(),
            n.last().unwrap().to_degrees()
        );
    }
    // Explorer 1 ends in a flat spin about a transverse (major) axis: 90 deg, and the
    // energy of a spin about it, |H|^2 / (2 (J_xx + Jd_p)) (the sphere turns along).
    let s = scenario("explorer1");
    let tr = run(&s).unwrap();
    let (n, t_rot, h) = (col(&tr, "nutation_angle"), col(&tr, "T_rot"), col(&tr, "H_norm"));
    assert!(
        (n.last().unwrap().to_degrees() - 90.0).abs() < 0.2,
        "final nutation {} deg",
        n.last().unwrap().to_degrees()
    );
    let flat = h[0] * h[0] / (2.0 * (parameter(&s, "J_xx") + parameter(&s, "Jd_p")));
    assert!(
        (t_rot.last().unwrap() - flat).abs() < 1e-4 * flat,
        "T ends at {} J, a flat spin has {flat} J",
        t_rot.last().unwrap()
    );
    // It started as a spin about the minor axis with the energy of that spin.
    let spin = h[0] * h[0] / (2.0 * (parameter(&s, "Jp_zz") + parameter(&s, "Jd_p")));
    assert!(t_rot[0] > 0.99 * spin && t_rot[0] > 2.0 * flat);
}

/// dx/dt and the rates of the outputs along it, exactly, by a directional derivative.
fn rates(p: &mut dyn Linearize) -> (Vec<f64>, Vec<f64>) {
    let d = p.description();
    let mut dx = vec![0.0; d.states.len()];
    p.derivatives(&mut dx).unwrap();
    let (mut ddx, mut dy) = (vec![0.0; d.states.len()], vec![0.0; d.outputs.len()]);
    p.directional_derivative(&dx, &vec![0.0; d.inputs.len()], &mut ddx, &mut dy)
        .unwrap();
    (dx, dy)
}

#[test]
fn the_energy_falls_exactly_by_the_dissipated_power_less_the_motor_power() {
    // dT/dt = -(cd_p |w_dp|^2 + cd_r |w_dr|^2 + c_b Omega_r^2) + M Omega_r and
    // dH/dt = 0 in reference axes, at states well inside each run, with both dampers,
    // bearing friction and a motor torque all acting.
    for name in STABLE.iter().chain(&UNSTABLE) {
        let mut s = scenario(name);
        for (n, v) in [("Jd_p", 7.0), ("cd_p", 15.0), ("c_b", 0.3), ("M_motor", 1.1)] {
            s.set(n, v).unwrap();
        }
        if parameter(&s, "Jr_zz") > 0.0 {
            s.set("Jd_r", 4.0).unwrap();
            s.set("cd_r", 30.0).unwrap();
        }
        let mut p = initial_plant(&s).unwrap();
        for t in [0.0, 3.3, 47.9] {
            if t > p.time() {
                p.advance_to(t).unwrap();
            }
            let (_, dy) = rates(p.as_mut());
            let mut y = vec![0.0; p.description().outputs.len()];
            p.outputs(&mut y);
            let motor = 1.1
                * if parameter(&s, "Jr_zz") > 0.0 {
                    p.state()[state::Omega_r]
                } else {
                    0.0
                };
            let expected = -(y[output::P_damper_p] + y[output::P_damper_r] + y[output::P_bearing]) + motor;
            let scale = y[output::P_damper_p] + y[output::P_damper_r] + y[output::P_bearing] + motor.abs();
            assert!(
                (dy[output::T_rot] - expected).abs() < 1e-12 * scale.max(1e-3),
                "{name} t {t}: dT/dt {} vs {expected}",
                dy[output::T_rot]
            );
            for c in [output::H_ref_x, output::H_ref_y, output::H_ref_z, output::H_norm] {
                assert!(
                    dy[c].abs() < 1e-12 * y[output::H_norm],
                    "{name} t {t}: d{}/dt = {}",
                    p.description().outputs[c].name,
                    dy[c]
                );
            }
        }
    }
}

#[test]
fn bearing_friction_and_motor_relax_the_relative_spin_exponentially() {
    // A pure spin, no dampers: J_p d(omega_p)/dt = -(M - c_b Omega_r) and
    // J_r d(omega_p + Omega_r)/dt = M - c_b Omega_r, so Omega_r relaxes to M / c_b at the
    // rate c_b (1/J_p + 1/J_r) while the axial momentum stays.
    let mut s = scenario("dualspin_prolate_rotor_platform_damped");
    for (n, v) in [
        ("Jd_p", 0.0),
        ("cd_p", 0.0),
        ("c_b", 2.0),
        ("M_motor", 4.0),
        ("omega_z", 0.1),
    ] {
        s.set(n, v).unwrap();
    }
    s.disturbance.iter_mut().for_each(|v| *v = 0.0);
    let (j_p, j_r) = (parameter(&s, "Jp_zz"), parameter(&s, "Jr_zz"));
    let rate = 2.0 * (1.0 / j_p + 1.0 / j_r);
    let mut p = initial_plant(&s).unwrap();
    let (spin0, h_a) = (5.0, j_p * 0.1 + j_r * (0.1 + 5.0));
    for t in [10.0, 50.0, 200.0] {
        p.advance_to(t).unwrap();
        let spin = 2.0 + (spin0 - 2.0) * (-rate * t).exp();
        let omega_p = (h_a - j_r * spin) / (j_p + j_r);
        assert!(
            (p.state()[state::Omega_r] - spin).abs() < 1e-9,
            "t {t}: Omega_r {} vs {spin}",
            p.state()[state::Omega_r]
        );
        assert!(
            (p.state()[state::omega_z] - omega_p).abs() < 1e-9,
            "t {t}: omega_p {} vs {omega_p}",
            p.state()[state::omega_z]
        );
    }
}

#[test]
fn with_no_rotor_and_a_free_sphere_the_body_is_rigid_spacecraft() {
    // Explorer 1's body with its damper's viscosity taken away: a rigid body.
    let mut s = scenario("explorer1");
    s.set("cd_p", 0.0).unwrap();
    s.set_stop_time(60.0).unwrap();
    s.method = Method::Rk4 { max_step: 1e-3 };
    let x0 = s.initial_state();
    let mut rigid = attitude::models::create_plant("RigidSpacecraft").unwrap().unwrap();
    for (n, v) in [
        ("J_xx", 1000.0),
        ("J_yy", 1000.0),
        ("J_zz", 400.0),
        ("J_xy", 0.0),
        ("J_xz", 0.0),
        ("J_yz", 0.0),
    ] {
        rigid.set_by_name(n, v).unwrap();
    }
    rigid.apply_parameters().unwrap();
    rigid.set_method(s.method).unwrap();
    rigid
        .set_state(&[x0[0], x0[1], x0[2], x0[4], x0[5], x0[6], x0[7]])
        .unwrap();
    let mut p = initial_plant(&s).unwrap();
    for k in 1..=60 {
        let t = k as f64;
        p.advance_to(t).unwrap();
        rigid.advance_to(t).unwrap();
        for (i, j) in [(0, 0), (1, 1), (2, 2), (4, 3), (5, 4), (6, 5), (7, 6)] {
            assert!(
                (p.state()[i] - rigid.state()[j]).abs() < 1e-12,
                "t {t}: state {i} {} vs {}",
                p.state()[i],
                rigid.state()[j]
            );
        }
    }
}

/// The craft in the energy-sink theory's terms at a state: each body with what spins
/// along with it (a damper's sphere with its host).
fn dual_spin(s: &Scenario, x: &[f64]) -> DualSpin {
    DualSpin {
        j_t: parameter(s, "J_xx") + parameter(s, "Jd_p") + parameter(s, "Jd_r"),
        j_p: parameter(s, "Jp_zz") + parameter(s, "Jd_p"),
        j_r: parameter(s, "Jr_zz") + parameter(s, "Jd_r"),
        omega_p: x[state::omega_z],
        omega_r: if parameter(s, "Jr_zz") > 0.0 {
            x[state::Omega_r]
        } else {
            0.0
        },
    }
}

/// The energy-sink prediction over [t0, t1] of a run: mean dissipation rates of
/// platform and rotor, the predicted and the simulated growth rates of ln(theta).
fn prediction(s: &Scenario, t0: f64, t1: f64) -> (f64, f64, f64, f64) {
    let mut s = s.clone();
    s.set_stop_time(t1).unwrap();
    let tr = run(&s).unwrap();
    let t = col(&tr, "time");
    let window: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= t0).collect();
    let mean = |n: &str| {
        let v = col(&tr, n);
        window.iter().map(|&k| v[k]).sum::<f64>() / window.len() as f64
    };
    let (p_p, p_r) = (mean("P_damper_p"), mean("P_damper_r"));
    let theta = col(&tr, "nutation_angle");
    let (k0, k1) = (window[0], *window.last().unwrap());
    let simulated = (theta[k1] / theta[k0]).ln() / (t[k1] - t[k0]);
    // At the window's middle: d(ln theta)/dt = (d theta/dt) / theta.
    let km = window[window.len() / 2];
    let x: Vec<f64> = tr
        .column_index("omega_x")
        .map(|i| tr.rows[km][i..i + 14].to_vec())
        .unwrap();
    let h = col(&tr, "H_norm")[km];
    let predicted = dual_spin(&s, &x).nutation_angle_rate(h, theta[km], -p_p, -p_r) / theta[km];
    (-p_p, -p_r, predicted, simulated)
}

#[test]
fn the_energy_sink_criterion_predicts_every_scenario() {
    for name in STABLE.iter().chain(&UNSTABLE) {
        let s = scenario(name);
        let (t_dot_p, t_dot_r, predicted, simulated) = prediction(&s, 10.0, 40.0);
        let x = s.initial_state();
        let craft = dual_spin(&s, &x);
        let stable = STABLE.contains(name);
        assert_eq!(
            craft.nutation_decays(t_dot_p, t_dot_r),
            stable,
            "{name}: Tdot_p {t_dot_p:e}, Tdot_r {t_dot_r:e}"
        );
        // Eq. 13.86 assumes a platform spinning slowly under a rotor; Explorer 1 has none.
        if parameter(&s, "Jr_zz") > 0.0 {
            assert_eq!(
                chapter_criterion(craft.j_t, craft.j_r, t_dot_p, t_dot_r),
                stable,
                "{name}: eq. 13.86"
            );
        }
        // The rate itself, within the energy-sink approximation (a small damper).
        assert!(
            (predicted - simulated).abs() < 0.05 * simulated.abs(),
            "{name}: d ln(theta)/dt {predicted:e} predicted, {simulated:e} simulated"
        );
    }
}

#[test]
fn the_linear_nutation_mode_grows_or_decays_as_the_runs_do() {
    // The exact Jacobian about each equilibrium has one nutation mode, at the frequency
    // the transverse rate turns at in the platform (|lambda_p|), with a real part equal
    // to the growth rate of ln(theta) the nonlinear run shows.
    for name in STABLE.iter().chain(&UNSTABLE) {
        let s = scenario(name);
        let mut p = attitude::scenario::equilibrium_plant(&s).unwrap();
        // Explorer 1's attitude turns with its spin, so only its rates are an equilibrium.
        let rates = [
            "omega_x",
            "omega_y",
            "omega_z",
            "Omega_r",
            "omega_dp_x",
            "omega_dp_y",
            "omega_dp_z",
            "omega_dr_x",
            "omega_dr_y",
            "omega_dr_z",
        ];
        let states = attitude::analysis::modes::state_indices(p.as_ref(), &rates).unwrap();
        let analysis = attitude::analysis::modes::analyse(p.as_mut(), Some(&states)).unwrap();
        let nutation: Vec<_> = analysis.modes.iter().filter(|m| m.name == Some("nutation")).collect();
        assert_eq!(nutation.len(), 1, "{name}: modes {:?}", analysis.modes);
        let craft = dual_spin(&s, &s.equilibrium_state);
        let lambda_p = craft.platform_nutation_frequency().abs();
        assert!(
            (nutation[0].im - lambda_p).abs() < 0.05 * lambda_p,
            "{name}: nutation at {} rad/s, |lambda_p| = {lambda_p}",
            nutation[0].im
        );
        let (_, _, _, simulated) = prediction(&s, 10.0, 40.0);
        assert!(
            (nutation[0].re - simulated).abs() < 0.02 * simulated.abs(),
            "{name}: Re {} vs the run's {simulated:e}",
            nutation[0].re
        );
        assert_eq!(nutation[0].re < 0.0, STABLE.contains(name), "{name}");
    }
}

#[test]
fn a_prolate_rotor_needs_the_platform_to_dissipate_fast_enough() {
    // Both dampers on the prolate-rotor craft; the rotor's viscosity sets the share.
    // Eq. 13.86 decides, from the dissipation the run shows, and the run agrees.
    let mut decided = (false, false);
    for cd_r in [5.0, 20.0, 40.0, 80.0] {
        let mut s = scenario("dualspin_prolate_rotor_platform_damped");
        for (n, v) in [("Jd_p", 10.0), ("cd_p", 20.0), ("Jd_r", 10.0), ("cd_r", cd_r)] {
            s.set(n, v).unwrap();
        }
        let (t_dot_p, t_dot_r, _, simulated) = prediction(&s, 10.0, 60.0);
        let craft = dual_spin(&s, &s.initial_state());
        let stable = chapter_criterion(craft.j_t, craft.j_r, t_dot_p, t_dot_r);
        assert_eq!(
            stable,
            craft.nutation_decays(t_dot_p, t_dot_r),
            "cd_r {cd_r}: the two criteria disagree"
        );
        assert_eq!(
            stable,
            simulated < 0.0,
            "cd_r {cd_r}: criterion {stable}, simulated d ln(theta)/dt {simulated:e}"
        );
        if stable { decided.0 = true } else { decided.1 = true }
    }
    assert!(decided.0 && decided.1, "the sweep does not cross the threshold");
}

/// Another formulation: the spheres' absolute rates and the rotor's absolute axial
/// rate as states, each body's momentum balance solved in turn, the platform last.
/// State (omega, omega_R, q, omega_dp_abs, omega_dr_abs).
fn absolute_rhs(c: &[f64; 9], m: f64, x: &[f64], dx: &mut [f64]) {
    let [jxx, jyy, jp, jr, cb, jdp, cdp, jdr, cdr] = *c;
    let w = Vector3::new(x[0], x[1], x[2]);
    let omega_rotor = Vector3::new(x[0], x[1], x[3]);
    let (wdp, wdr) = (Vector3::new(x[8], x[9], x[10]), Vector3::new(x[11], x[12], x[13]));
    let spin = x[3] - x[2];
    let torque_p = if jdp > 0.0 { (wdp - w) * cdp } else { Vector3::zeros() };
    let torque_r = if jdr > 0.0 {
        (wdr - omega_rotor) * cdr
    } else {
        Vector3::zeros()
    };
    let dwdp = if jdp > 0.0 {
        -w.cross(&wdp) - torque_p / jdp
    } else {
        Vector3::zeros()
    };
    let dwdr = if jdr > 0.0 {
        -w.cross(&wdr) - torque_r / jdr
    } else {
        Vector3::zeros()
    };
    let d_omega_r = if jr > 0.0 {
        (m - cb * spin + torque_r.z) / jr
    } else {
        0.0
    };
    let h = Vector3::new(jxx * x[0], jyy * x[1], jp * x[2] + jr * x[3]) + wdp * jdp + wdr * jdr;
    // d/dt (J_t w_xy + (J_p w_z + J_r omega_R) k + spheres) = -w x H.
    let rhs = -w.cross(&h) - dwdp * jdp - dwdr * jdr;
    dx[0] = rhs.x / jxx;
    dx[1] = rhs.y / jyy;
    dx[2] = (rhs.z - jr * d_omega_r) / jp;
    dx[3] = if jr > 0.0 { d_omega_r } else { dx[2] };
    let q = [x[4], x[5], x[6], x[7]];
    dx[4] = 0.5 * (w.z * q[1] - w.y * q[2] + w.x * q[3]);
    dx[5] = 0.5 * (-w.z * q[0] + w.x * q[2] + w.y * q[3]);
    dx[6] = 0.5 * (w.y * q[0] - w.x * q[1] + w.z * q[3]);
    dx[7] = -0.5 * (w.x * q[0] + w.y * q[1] + w.z * q[2]);
    dx[8..11].copy_from_slice(dwdp.as_slice());
    dx[11..14].copy_from_slice(dwdr.as_slice());
}

#[test]
fn every_scenario_ends_where_another_formulation_ends() {
    for name in STABLE.iter().chain(&UNSTABLE) {
        let s = scenario(name);
        let c = ["J_xx", "J_yy", "Jp_zz", "Jr_zz", "c_b", "Jd_p", "cd_p", "Jd_r", "cd_r"].map(|n| parameter(&s, n));
        let x = s.initial_state();
        let spin = if c[3] > 0.0 { x[state::Omega_r] } else { 0.0 };
        let mut y0 = [0.0; 14];
        y0[..3].copy_from_slice(&x[..3]);
        y0[3] = x[2] + spin;
        y0[4..8].copy_from_slice(&x[4..8]);
        for i in 0..3 {
            y0[8 + i] = x[i] + x[8 + i];
            y0[11 + i] = x[i] + x[11 + i] + if i == 2 { spin } else { 0.0 };
        }
        let (y, estimate) = extrapolated_piecewise(
            |_, _, y, dy| absolute_rhs(&c, 0.0, y, dy),
            y0,
            &[0.0, s.stop_time],
            0.02,
            8,
        );
        assert!(
            estimate < 1e-13,
            "{name}: the reference's own error estimate is {estimate:e}"
        );
        let mut coarse = s.clone();
        coarse.set_output_interval(s.stop_time / 20.0).unwrap();
        let tr = run(&coarse).unwrap();
        let last = tr.rows.last().unwrap();
        let i0 = tr.column_index("omega_x").unwrap();
        let got = &last[i0..i0 + 14];
        let mut want = [0.0; 14];
        want[..3].copy_from_slice(&y[..3]);
        want[3] = if c[3] > 0.0 { y[3] - y[2] } else { got[3] };
        want[4..8].copy_from_slice(&y[4..8]);
        for i in 0..3 {
            want[8 + i] = if c[5] > 0.0 { y[8 + i] - y[i] } else { got[8 + i] };
            want[11 + i] = if c[7] > 0.0 {
                y[11 + i] - y[i] - if i == 2 { y[3] - y[2] } else { 0.0 }
            } else {
                got[11 + i]
            };
        }
        for (what, range) in [("omega", 0..3), ("Omega_r", 3..4), ("q", 4..8), ("dampers", 8..14)] {
            // Rates against all the rates (a decayed nutation leaves omega small beside the spin).
            let scale = if what == "q" {
                1.0
            } else {
                want[..4].iter().chain(&want[8..]).map(|v| v * v).sum::<f64>().sqrt()
            };
            let err = got[range.clone()]
                .iter()
                .zip(&want[range.clone()])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
                / scale;
            assert!(
                err < 1e-8,
                "{name}: {what} ends {:?}, the reference {:?} (relative error {err:e})",
                &got[range.clone()],
                &want[range]
            );
        }
    }
}
