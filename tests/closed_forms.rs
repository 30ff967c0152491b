//! The closed forms of attitude::analysis against simulations of RigidSpacecraft:
//! axisymmetric precession (eq. 13.38-13.44), the rest-to-rest maneuver (13.56-13.59)
//! and the spin-axis maneuver design (13.60-13.64, Ex. 13.3).

mod support;

use std::f64::consts::PI;

use attitude::analysis::{AxisymmetricSpin, RestToRest, SpinAxisManeuver};
use attitude::kinematics::quaternion_from_euler313;
use attitude::model::VariableGroup;
use attitude::scenario::{InputChange, Scenario, Trajectory, builtin, run};
use support::{output_index, outputs, rigid};

/// A scenario of the RigidSpacecraft at rest in the identity attitude with principal
/// moments `j` [kg m^2], torque `schedule` on input `input`, DP5(4) at 1e-12.
fn torque_scenario(j: [f64; 3], input: &str, schedule: &[(f64, f64)], stop_time: f64) -> Scenario {
    let mut s = Scenario::load("ex13_4").unwrap();
    for (name, v) in ["J_xx", "J_yy", "J_zz"].iter().zip(j) {
        s.set(name, v).unwrap();
    }
    s.equilibrium_state = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    s.disturbance = vec![0.0; 7];
    let index = match s.model.description.find(input) {
        Some((VariableGroup::Input, i)) => i,
        other => panic!("{input} is no input: {other:?}"),
    };
    s.schedule = schedule
        .iter()
        .map(|&(time, value)| InputChange { time, index, value })
        .collect();
    s.set_stop_time(stop_time).unwrap();
    s.set_output_interval(0.01).unwrap();
    s.set_tolerance(1e-12).unwrap();
    s
}

fn column(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn lateral_rate(tr: &Trajectory, k: usize) -> f64 {
    let (wx, wy) = (
        tr.rows[k][tr.column_index("omega_x").unwrap()],
        tr.rows[k][tr.column_index("omega_y").unwrap()],
    );
    wx.hypot(wy)
}

// ---- Axisymmetric precession ----

/// Simulates `spin` from the attitude of Fig. 13.2 (Z along H) and compares the rates,
/// the 3-1-3 angles and the nutation output with eq. 13.38-13.44 every 0.05 s for 30 s.
fn check_precession_against_simulation(spin: AxisymmetricSpin) {
    let psi0 = 0.3;
    let [wx, wy] = spin.lateral_rate;
    let mut p = rigid(
        [spin.j_transverse, spin.j_transverse, spin.j_axial],
        [wx, wy, spin.spin_rate],
        1e-12,
    );
    let [psi, theta, phi] = spin.initial_euler313(psi0);
    let q = quaternion_from_euler313(psi, theta, phi);
    p.set_state(&[wx, wy, spin.spin_rate, q[0], q[1], q[2], q[3]]).unwrap();
    let (i_psi, i_theta, i_phi, i_beta) = (
        output_index(p.as_ref(), "psi_313"),
        output_index(p.as_ref(), "theta_313"),
        output_index(p.as_ref(), "phi_313"),
        output_index(p.as_ref(), "beta_z"),
    );
    let (i_hx, i_hy, i_hz) = (
        output_index(p.as_ref(), "H_ref_x"),
        output_index(p.as_ref(), "H_ref_y"),
        output_index(p.as_ref(), "H_ref_z"),
    );
    let y0 = outputs(p.as_mut());
    // The frame is the one of Fig. 13.2: H along Z.
    assert!(y0[i_hx].abs() < 1e-12 * spin.angular_momentum() && y0[i_hy].abs() < 1e-12 * spin.angular_momentum());
    assert!((y0[i_hz] - spin.angular_momentum()).abs() < 1e-12 * spin.angular_momentum());
    let (mut worst_rate, mut worst_angle) = (0.0f64, 0.0f64);
    for k in 1..=600 {
        let t = 0.05 * k as f64;
        p.advance_to(t).unwrap();
        let y = outputs(p.as_mut());
        for (w, exact) in p.state().iter().zip(spin.rates(t)) {
            worst_rate = worst_rate.max((w - exact).abs());
        }
        let angles = spin.euler313(psi0, t);
        for (got, want) in [
            (y[i_psi], angles[0]),
            (y[i_theta], angles[1]),
            (y[i_phi], angles[2]),
            (y[i_beta], spin.nutation_angle()),
        ] {
            worst_angle = worst_angle.max((got - want).abs());
        }
    }
    assert!(
        worst_rate < 1e-9,
        "{spin:?}: rates differ from eq. 13.38 by {worst_rate:e} rad/s"
    );
    assert!(
        worst_angle < 1e-9,
        "{spin:?}: angles differ from eq. 13.40/13.44 by {worst_angle:e} rad"
    );
    // The precession really ran: psi turned through several revolutions.
    assert!(spin.precession_rate() * 30.0 > 4.0 * PI);
}

#[test]
fn prolate_precession_equals_eq_13_38_to_13_44() {
    // Ex. 13.3's body right after its first impulse (Table 13.2: omega_y = J3 n tan(60 deg) / J1).
    let spin = AxisymmetricSpin::new(1500.0, 500.0, 1.0, [0.0, 500.0 * 3f64.sqrt() / 1500.0]).unwrap();
    // By hand: H = 500 / cos 60 deg = 1000, psi_dot = 1000 / 1500 = phi_dot = 2/3 rad/s, theta = 60 deg.
    assert!((spin.angular_momentum() - 1000.0).abs() < 1e-12);
    assert!(
        (spin.precession_rate() - 2.0 / 3.0).abs() < 1e-15 && (spin.inertial_spin_rate() - 2.0 / 3.0).abs() < 1e-15
    );
    assert!((spin.nutation_angle() - PI / 3.0).abs() < 1e-15);
    // Prolate (J_xx > J_zz): omega lies between the symmetry axis and H (beta > alpha).
    assert!(spin.body_cone_angle() < spin.nutation_angle());
    check_precession_against_simulation(spin);
}

#[test]
fn oblate_precession_equals_eq_13_38_to_13_44() {
    let spin = AxisymmetricSpin::new(600.0, 900.0, 0.8, [0.15, -0.1]).unwrap();
    // Oblate: precession and inertial spin have opposite signs (section 13.5), beta < alpha.
    assert!(spin.precession_rate() > 0.0 && spin.inertial_spin_rate() < 0.0);
    assert!(spin.body_cone_angle() > spin.nutation_angle());
    check_precession_against_simulation(spin);
}

#[test]
fn precession_rejects_impossible_bodies() {
    assert!(
        AxisymmetricSpin::new(-1.0, 1.0, 1.0, [0.0, 0.0])
            .unwrap_err()
            .contains("J_xx")
    );
    assert!(
        AxisymmetricSpin::new(1.0, f64::NAN, 1.0, [0.0, 0.0])
            .unwrap_err()
            .contains("J_zz")
    );
    assert!(AxisymmetricSpin::new(1.0, 1.0, 1.0, [f64::INFINITY, 0.0]).is_err());
}

// ---- Rest-to-rest ----

/// Runs `m` about body `axis` (0, 1, 2) from rest, checks the angle history against
/// `angle_at` and the end at rest on the target.
fn check_rest_to_rest(m: RestToRest, axis: usize) {
    let mut j = [400.0, 750.0, 850.0];
    j[axis] = m.inertia;
    let input = ["M_x", "M_y", "M_z"][axis];
    let tr = run(&torque_scenario(j, input, &m.torque_schedule(), m.total_time() + 1.0)).unwrap();
    // A single-axis rotation by angle a is the 3-2-1 attitude with a in one slot.
    let angle = column(&tr, ["phi_321", "theta_321", "psi_321"][axis]);
    let rate = column(&tr, ["omega_x", "omega_y", "omega_z"][axis]);
    let t = column(&tr, "time");
    let mut worst = 0.0f64;
    for k in 0..t.len() {
        worst = worst
            .max((angle[k] - m.angle_at(t[k])).abs())
            .max((rate[k] - m.rate_at(t[k])).abs());
        // The other axes never move.
        assert!(
            lateral_rate_off_axis(&tr, k, axis) < 1e-12,
            "off-axis rate at t = {}",
            t[k]
        );
    }
    assert!(
        worst < 1e-9,
        "{m:?}: simulated angle or rate differs from eq. 13.56-13.59 by {worst:e}"
    );
    let last = t.len() - 1;
    assert!(
        (angle[last] - m.angle).abs() < 1e-9,
        "ends at {} rad, not {}",
        angle[last],
        m.angle
    );
    assert!(rate[last].abs() < 1e-12, "ends turning at {} rad/s", rate[last]);
    // The peak rate is reached between the pulses (for bang-bang only at tau, which may
    // fall between two output rows 0.01 s apart).
    let peak = rate.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let slack = m.torque.abs() / m.inertia * 0.01;
    assert!(
        peak <= m.peak_rate().abs() + 1e-9 && peak >= m.peak_rate().abs() - slack,
        "peak {peak} vs {}",
        m.peak_rate()
    );
}

fn lateral_rate_off_axis(tr: &Trajectory, k: usize, axis: usize) -> f64 {
    ["omega_x", "omega_y", "omega_z"]
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != axis)
        .map(|(_, n)| tr.rows[k][tr.column_index(n).unwrap()].abs())
        .fold(0.0, f64::max)
}

#[test]
fn bang_bang_rest_to_rest_ends_at_rest_on_the_target() {
    let m = RestToRest::bang_bang(850.0, 90f64.to_radians(), 1000.0).unwrap();
    // By hand: tau = sqrt(theta J / M) = sqrt(1.5708 * 0.85) = 1.15549 s, total 2 tau.
    assert!((m.switch_time - (PI / 2.0 * 0.85).sqrt()).abs() < 1e-15);
    assert_eq!(m.pulse_width, m.switch_time);
    assert!((m.total_time() - 2.0 * m.switch_time).abs() < 1e-15);
    check_rest_to_rest(m, 2);
    // The same in a given time: the torque is 4 theta J / T^2, the maneuver the same.
    let timed = RestToRest::bang_bang_in_time(850.0, 90f64.to_radians(), m.total_time()).unwrap();
    assert!((timed.torque - 1000.0).abs() < 1e-9 && (timed.switch_time - m.switch_time).abs() < 1e-12);
    // Negative angles turn the other way.
    check_rest_to_rest(RestToRest::bang_bang(400.0, -30f64.to_radians(), 250.0).unwrap(), 0);
}

#[test]
fn pulsed_rest_to_rest_obeys_eq_13_59() {
    // Short pulses: theta_d = (M dt / J) tau with tau between the pulse starts.
    let m = RestToRest::with_pulses(750.0, 45f64.to_radians(), 2000.0, 0.05).unwrap();
    assert!((m.impulse() * m.switch_time / m.inertia - m.angle).abs() < 1e-15);
    check_rest_to_rest(m, 1);
    // The widest pulses are the bang-bang ones; wider ones are refused.
    let widest = RestToRest::bang_bang(750.0, 45f64.to_radians(), 2000.0)
        .unwrap()
        .switch_time;
    assert!(RestToRest::with_pulses(750.0, 45f64.to_radians(), 2000.0, widest).is_ok());
    let err = RestToRest::with_pulses(750.0, 45f64.to_radians(), 2000.0, widest * 1.01).unwrap_err();
    assert!(err.contains("at most"), "{err}");
    for bad in [
        RestToRest::bang_bang(0.0, 1.0, 1.0),
        RestToRest::bang_bang(1.0, 0.0, 1.0),
        RestToRest::bang_bang(1.0, 1.0, f64::NAN),
    ] {
        assert!(bad.is_err());
    }
}

// ---- Spin-axis maneuver ----

/// The `ex13_3` scenario with the moments, spin and torque pulses of `design`.
fn spin_axis_scenario(design: &SpinAxisManeuver) -> Scenario {
    let mut s = Scenario::from_toml(builtin("ex13_3").unwrap()).unwrap();
    for (name, v) in [
        ("J_xx", design.j_transverse),
        ("J_yy", design.j_transverse),
        ("J_zz", design.j_axial),
        ("omega_z", design.spin_rate),
    ] {
        s.set(name, v).unwrap();
    }
    let index = match s.model.description.find("M_y") {
        Some((VariableGroup::Input, i)) => i,
        other => panic!("M_y is no input: {other:?}"),
    };
    s.schedule = design
        .torque_schedule()
        .iter()
        .map(|&(time, value)| InputChange { time, index, value })
        .collect();
    s.set_stop_time(design.second_pulse_start() + design.pulse_width + 1.5)
        .unwrap();
    s.set_tolerance(1e-12).unwrap();
    s
}

/// Runs the design and returns (final deflection beta_z [rad], final lateral rate over
/// the lateral rate between the pulses).
fn simulate_spin_axis(design: &SpinAxisManeuver) -> (f64, f64) {
    let tr = run(&spin_axis_scenario(design)).unwrap();
    let beta = column(&tr, "beta_z");
    let t = column(&tr, "time");
    let last = t.len() - 1;
    // After the second pulse the axis stays where it is.
    let after = t
        .iter()
        .position(|&v| v > design.second_pulse_start() + design.pulse_width)
        .unwrap();
    let drift = beta[after..].iter().fold(0.0f64, |a, b| a.max((b - beta[last]).abs()));
    assert!(
        drift < 1e-9,
        "the spin axis still moves by {drift:e} rad after the maneuver"
    );
    let mid = t.iter().position(|&v| v >= design.second_pulse_start() / 2.0).unwrap();
    (beta[last], lateral_rate(&tr, last) / lateral_rate(&tr, mid))
}

#[test]
#[allow(clippy::approx_constant)] // 1.0472 is the chapter's printed value, not pi/3.
fn ex13_3_design_gives_the_chapter_numbers() {
    let d = SpinAxisManeuver::design(1500.0, 500.0, 1.0, 120f64.to_radians(), 0.01).unwrap();
    // spacesymmthrust.m prints thd2 = 1.0472 and Ts = 4.7124; the text My = 86,602.54.
    assert!(
        (d.nutation_angle - 1.0472).abs() < 5e-5 && (d.nutation_angle - PI / 3.0).abs() < 1e-12,
        "{}",
        d.nutation_angle
    );
    assert!((d.half_spin_time() - 4.7124).abs() < 5e-5 && (d.half_spin_time() - 1.5 * PI).abs() < 1e-12);
    assert!((d.pulse_torque() - 86_602.54).abs() < 5e-3, "{}", d.pulse_torque());
    // Eq. 13.64: 120 deg is this body's largest (synchronous) deflection.
    assert!((d.synchronous_deflection().unwrap() - 120f64.to_radians()).abs() < 1e-12);
    assert!((d.precession_angle() - PI).abs() < 1e-12);
    assert!((d.precession_rate() - d.inertial_spin_rate()).abs() < 1e-15);
}

#[test]
fn ex13_3_scenario_uses_the_design_numbers() {
    let d = SpinAxisManeuver::design(1500.0, 500.0, 1.0, 120f64.to_radians(), 0.01).unwrap();
    let s = Scenario::from_toml(builtin("ex13_3").unwrap()).unwrap();
    let edges: Vec<(f64, f64)> = s.schedule.iter().map(|c| (c.time, c.value)).collect();
    // Table 13.4: pulses on [0, T] and [T + t_1/2, 2 T + t_1/2], both of the design torque.
    let expected = [
        (0.0, d.pulse_torque()),
        (0.01, 0.0),
        (0.01 + d.half_spin_time(), d.pulse_torque()),
        (0.02 + d.half_spin_time(), 0.0),
    ];
    assert_eq!(edges.len(), 4);
    for ((t, m), (te, me)) in edges.iter().zip(expected) {
        assert!(
            (t - te).abs() < 1e-12 && (m - me).abs() < 1e-9 * me.abs().max(1.0),
            "scenario ({t}, {m}) vs design ({te}, {me})"
        );
    }
}

#[test]
fn ex13_3_scenario_built_from_the_design_deflects_by_120_deg() {
    let d = SpinAxisManeuver::design(1500.0, 500.0, 1.0, 120f64.to_radians(), 0.01).unwrap();
    let (beta, residual) = simulate_spin_axis(&d);
    assert!(
        (beta.to_degrees() - 120.0).abs() < 0.01,
        "final beta_z {} deg",
        beta.to_degrees()
    );
    assert!(
        residual < 1e-9,
        "{:.2e} of the lateral rate is left after the second pulse",
        residual
    );
    // Table 13.4's later second pulse (the ex13_3 scenario) leaves about |k| T of it.
    let tr = run(&Scenario::from_toml(builtin("ex13_3").unwrap()).unwrap()).unwrap();
    let chapter_residual = lateral_rate(&tr, tr.rows.len() - 1) / lateral_rate(&tr, 200);
    assert!((chapter_residual - 2.0 / 3.0 * 0.01).abs() < 1e-6, "{chapter_residual}");
}

#[test]
fn ex13_3_initial_response_agrees_with_the_direct_simulation() {
    // Method (a) of the chapter (Tables 13.2-13.3): the precession after the first impulse
    // as torque-free motion from omega_y(0) = Delta H / J_xx. Its spin axis leaves the
    // original one at 2 asin(sin beta |sin(psi_dot t / 2)|); method (b), the direct run
    // with finite pulses, must follow it between the pulses.
    let d = SpinAxisManeuver::design(1500.0, 500.0, 1.0, 120f64.to_radians(), 0.01).unwrap();
    let spin = AxisymmetricSpin::new(1500.0, 500.0, 1.0, [0.0, d.lateral_rate()]).unwrap();
    assert!((spin.nutation_angle() - d.nutation_angle).abs() < 1e-12);
    let tr = run(&spin_axis_scenario(&d)).unwrap();
    let (t, beta) = (column(&tr, "time"), column(&tr, "beta_z"));
    let mut worst = 0.0f64;
    for k in (0..t.len()).filter(|&k| t[k] > 0.05 && t[k] < d.second_pulse_start()) {
        // The finite pulse acts as an impulse at its centre.
        let tc = t[k] - d.pulse_width / 2.0;
        let predicted = 2.0 * (spin.nutation_angle().sin() * (spin.precession_rate() * tc / 2.0).sin().abs()).asin();
        worst = worst.max((beta[k] - predicted).abs());
    }
    assert!(
        worst.to_degrees() < 0.005,
        "direct simulation and initial response differ by {} deg",
        worst.to_degrees()
    );
}

#[test]
fn other_deflections_and_an_oblate_body_are_designed_exactly() {
    for (j_t, j_a, n, deflection_deg) in [
        (1500.0, 500.0, 1.0, 90.0),
        (1500.0, 500.0, 1.0, 30.0),
        (600.0, 900.0, 0.5, 30.0),
        (1000.0, 200.0, 2.0, 150.0),
    ] {
        let d = SpinAxisManeuver::design(j_t, j_a, n, f64::to_radians(deflection_deg), 0.01).unwrap();
        // Never less than half the deflection (a deflection is at most 2 beta).
        assert!(d.nutation_angle >= d.deflection / 2.0 - 1e-15);
        let (beta, residual) = simulate_spin_axis(&d);
        assert!(
            (beta.to_degrees() - deflection_deg).abs() < 0.01,
            "J ({j_t}, {j_a}), n {n}: wanted {deflection_deg} deg, got {} deg",
            beta.to_degrees()
        );
        assert!(residual < 1e-9, "{residual:e} of the lateral rate left");
    }
    // An oblate body has no synchronous deflection (eq. 13.64 needs J_xx > 2 J_zz).
    assert!(
        SpinAxisManeuver::design(600.0, 900.0, 0.5, 0.5, 0.01)
            .unwrap()
            .synchronous_deflection()
            .is_none()
    );
}

#[test]
fn spin_axis_design_rejects_what_cannot_be_flown() {
    let cases = [
        (SpinAxisManeuver::design(1500.0, 1500.0, 1.0, 1.0, 0.01), "J_xx = J_zz"),
        (SpinAxisManeuver::design(1500.0, 500.0, -1.0, 1.0, 0.01), "spin rate"),
        (SpinAxisManeuver::design(1500.0, 500.0, 1.0, PI, 0.01), "deflection"),
        (
            SpinAxisManeuver::design(1500.0, 500.0, 1.0, 1.0, 5.0),
            "shorter than half",
        ),
        (SpinAxisManeuver::design(f64::NAN, 500.0, 1.0, 1.0, 0.01), "J_xx"),
    ];
    for (result, needle) in cases {
        let err = result.unwrap_err();
        assert!(err.contains(needle), "{err}");
    }
}
