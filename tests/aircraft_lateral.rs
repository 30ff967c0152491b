//! AircraftLateral against independent references: Ex. 13.10 against an
//! integration of the equations written out again (angular momentum and lateral
//! velocity as states, by Cash-Karp), its small rotating-Earth coefficients against
//! Newton's law in body axes, the chapter's described numbers of Ex. 13.10, and its
//! modes against the chapter's approximations (with the F-94 of Ex. 13.12 for the
//! airplane modes).

mod support;

use attitude::analysis::flight_modes::{
    LateralCoefficients, SecondOrderMode, dutch_roll, roll_subsidence, spiral_criterion,
};
use attitude::analysis::modes::{Mode, analyse, state_indices};
use attitude::environment::{EARTH_ROTATION_RATE, gravity, standard_atmosphere};
use attitude::model::{Model, ParameterSet};
use attitude::models::AircraftLateral;
use attitude::models::aircraft_lateral::{AircraftLateralData, Parameters, input, state};
use attitude::models::shared::EARTH_RADIUS;
use attitude::scenario::{Scenario, equilibrium_plant, run};
use nalgebra::{Matrix2, Vector2, Vector3};
use support::flight::{Frame, body_acceleration, jacobian_at_zero, ned_to_body};
use support::reference::integrate;

fn scenario(name: &str) -> Scenario {
    Scenario::load(name).unwrap()
}

fn parameters(s: &Scenario) -> Parameters {
    Parameters::from_values(&s.parameters)
}

fn data(p: &Parameters) -> AircraftLateralData {
    AircraftLateral.data(p).unwrap()
}

/// The right-hand side written again with the lateral velocity v_y = v_e beta [m/s] and
/// the body angular momenta H_x = J_xx P - J_xz R, H_z = J_zz R - J_xz P as states:
/// [h, v, v_y, Phi, H_x, Psi, H_z].
fn reference_rhs(p: &Parameters, x: &[f64], aileron: f64, rudder: f64) -> Vec<f64> {
    let [h, v, v_y, phi, h_x, psi, h_z] = [x[0], x[1], x[2], x[3], x[4], x[5], x[6]];
    let inertia = Matrix2::new(p.J_xx, -p.J_xz, -p.J_xz, p.J_zz);
    let rates = inertia.lu().solve(&Vector2::new(h_x, h_z)).unwrap();
    let (roll, yaw) = (rates.x, rates.y);
    let beta = v_y / p.v_e;
    let (th, ps, lat) = (p.Theta_e, p.Psi_e, p.lat_e);
    let qs = 0.5 * standard_atmosphere(h).density * v * v * p.S;
    // Trajectory: gravity along the path, drag, the Earth's centrifugal acceleration.
    let r = EARTH_RADIUS + h;
    let g = gravity(r, lat);
    let omega2 = EARTH_ROTATION_RATE * EARTH_ROTATION_RATE;
    let along = |g_c: f64, g_delta: f64, r: f64, qs: f64| {
        -g_c * th.sin() + g_delta * th.cos() * ps.cos() - qs * p.CD / p.m
            + omega2 * r * lat.cos() * (th.sin() * lat.cos() - th.cos() * ps.cos() * lat.sin())
    };
    let dv = along(g.g_c, g.g_delta, r, qs);
    // Lateral force per mass [m/s^2]: aerodynamics, gravity on the rolled and turned
    // axes, the horizon's and the Earth's rotation, and the deceleration of v_y / v.
    let r_e = EARTH_RADIUS + p.h_e;
    let ge = gravity(r_e, lat);
    let a_x = along(
        ge.g_c,
        ge.g_delta,
        r_e,
        0.5 * standard_atmosphere(p.h_e).density * p.v_e * p.v_e * p.S,
    );
    let b2v = p.b / (2.0 * p.v_e);
    let side = qs * (p.Cy_beta * beta + p.Cy_dr * rudder + b2v * (p.Cy_p * roll + p.Cy_r * yaw)) / p.m;
    let two_omega = 2.0 * EARTH_ROTATION_RATE;
    let v2r = p.v_e * p.v_e / r_e;
    let earth_terms = v2r * (th.cos() * lat.tan() * ps.cos() - th.sin()) * beta - a_x * beta
        + (ge.g_c * th.cos() + ge.g_delta * th.sin() * ps.cos()
            - v2r * th.cos()
            - two_omega * p.v_e * lat.cos() * ps.sin())
            * phi
        + (-ge.g_delta * ps.cos()
            + v2r * th.cos().powi(2) * lat.tan() * ps.cos()
            + two_omega * p.v_e * lat.cos() * th.sin() * ps.sin())
            * psi;
    let dv_y = side + earth_terms - p.v_e * yaw;
    let moment = qs * p.b;
    let rolling =
        moment * (p.Cl_beta * beta + p.Cl_da * aileron + p.Cl_dr * rudder + b2v * (p.Cl_p * roll + p.Cl_r * yaw));
    let yawing =
        moment * (p.Cn_beta * beta + p.Cn_da * aileron + p.Cn_dr * rudder + b2v * (p.Cn_p * roll + p.Cn_r * yaw));
    vec![
        v * th.sin(),
        dv,
        dv_y,
        roll + yaw * th.tan(),
        rolling,
        yaw / th.cos(),
        yawing,
    ]
}

/// The reference integration (rtol 1e-12) from the model's state `x0` to `stop_time`.
fn reference_final_state(p: &Parameters, x0: &[f64], stop_time: f64, aileron: f64, rudder: f64) -> Vec<f64> {
    let to_momentum = |x: &[f64]| {
        let (roll, yaw) = (x[state::P], x[state::R]);
        vec![
            x[0],
            x[1],
            x[2] * p.v_e,
            x[3],
            p.J_xx * roll - p.J_xz * yaw,
            x[5],
            p.J_zz * yaw - p.J_xz * roll,
        ]
    };
    let atol = [1e-9, 1e-9, 1e-14, 1e-15, 1e-15, 1e-15, 1e-15];
    let y = integrate(
        |_, y| reference_rhs(p, y, aileron, rudder),
        0.0,
        &to_momentum(x0),
        stop_time,
        1e-12,
        &atol,
    );
    let rates = Matrix2::new(p.J_xx, -p.J_xz, -p.J_xz, p.J_zz)
        .lu()
        .solve(&Vector2::new(y[4], y[6]))
        .unwrap();
    vec![y[0], y[1], y[2] / p.v_e, y[3], rates.x, y[5], rates.y]
}

/// Each state of a run's last row within 1e-8 of the largest magnitude it takes.
fn assert_final_state_matches(s: &Scenario, x_ref: &[f64]) {
    let tr = run(s).unwrap();
    let last = tr.rows.last().unwrap();
    for (i, v) in s.model.description.states.iter().enumerate() {
        let column = tr.column(v.name).unwrap();
        let scale = column.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let got = last[tr.column_index(v.name).unwrap()];
        assert!(
            (got - x_ref[i]).abs() <= 1e-8 * scale,
            "{}: {} = {got:e}, reference {:e} (scale {scale:e})",
            s.name,
            v.name,
            x_ref[i]
        );
    }
}

#[test]
fn ex13_10_equals_the_reference_integration_at_2_s() {
    let s = scenario("ex13_10");
    let x_ref = reference_final_state(&parameters(&s), &s.initial_state(), s.stop_time, 0.0, 0.0);
    assert_final_state_matches(&s, &x_ref);
}

#[test]
fn aileron_and_rudder_runs_of_an_airplane_equal_the_reference_integration() {
    // An airplane with a product of inertia, every derivative and both controls.
    let mut s = f94();
    for (name, value) in [
        ("Cl_da", 0.08),
        ("Cn_da", -0.004),
        ("Cy_dr", 0.1),
        ("Cl_dr", 0.01),
        ("Cn_dr", -0.06),
        ("Cy_p", -0.1),
        ("Cn_p", -0.03),
    ] {
        s.set(name, value).unwrap();
    }
    s.set("delta_a", 0.02).unwrap();
    s.set("delta_r", -0.01).unwrap();
    s.set_stop_time(20.0).unwrap();
    let x_ref = reference_final_state(&parameters(&s), &s.initial_state(), s.stop_time, 0.02, -0.01);
    assert_final_state_matches(&s, &x_ref);
}

#[test]
fn ex13_10_shows_the_described_descent_and_oscillation() {
    let tr = run(&scenario("ex13_10")).unwrap();
    let t = tr.column("time").unwrap();
    let col = |name: &str| tr.column(name).unwrap();
    let (h, v, p) = (col("h"), col("v"), col("P"));
    let last = t.len() - 1;
    // "In the 2 s ... the altitude drops by nearly 10 km while the speed decays to
    // approximately 4650 m/s" (Fig. 13.26).
    let drop = h[0] - h[last];
    assert!(drop > 9500.0 && drop < 10000.0, "altitude drop {drop} m");
    assert!((v[last] - 4650.0).abs() < 10.0, "final speed {} m/s", v[last]);
    assert!(
        tr.column("mach").unwrap().iter().all(|m| *m > 14.0),
        "hypersonic throughout"
    );
    // "The roll rate remains nearly constant" while beta, Phi, Psi and R oscillate
    // with a decreasing amplitude (Fig. 13.25).
    assert!(
        (p[last] / p[0] - 1.0).abs() < 0.01,
        "P changes from {} to {}",
        p[0],
        p[last]
    );
    for name in ["beta", "R"] {
        let x = col(name);
        let peak = |from: f64, to: f64| {
            (0..t.len())
                .filter(|&k| t[k] >= from && t[k] <= to)
                .map(|k| x[k].abs())
                .fold(0.0, f64::max)
        };
        let crossings = x.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
        assert!(crossings > 15, "{name} crosses zero {crossings} times");
        assert!(peak(1.6, 2.0) < 0.6 * peak(0.0, 0.4), "{name} does not decay");
    }
    for name in ["Phi", "Psi"] {
        let x = col(name);
        let swing = |from: f64, to: f64| {
            let v: Vec<f64> = (0..t.len())
                .filter(|&k| t[k] >= from && t[k] <= to)
                .map(|k| x[k])
                .collect();
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        assert!(swing(1.6, 2.0) < 0.6 * swing(0.0, 0.4), "{name} does not decay");
    }
}

#[test]
fn rotating_earth_coefficients_equal_newtons_law_in_body_axes() {
    for (theta_e, psi_e, lat_e, v_e) in [
        (-85f64.to_radians(), 190f64.to_radians(), 45f64.to_radians(), 5000.0),
        (0.0, 0.5, 0.8, 250.0),
        (0.3, -2.0, -0.4, 900.0),
    ] {
        let mut p = parameters(&scenario("ex13_10"));
        (p.Theta_e, p.Psi_e, p.lat_e, p.v_e) = (theta_e, psi_e, lat_e, v_e);
        let d = data(&p);
        let frame = Frame {
            r: EARTH_RADIUS + p.h_e,
            lat: lat_e,
            g_c: gravity(EARTH_RADIUS + p.h_e, lat_e).g_c,
            g_delta: gravity(EARTH_RADIUS + p.h_e, lat_e).g_delta,
        };
        let w = Vector3::zeros();
        let body = |phi: f64, psi: f64| ned_to_body(psi_e + psi, theta_e, phi);
        // The force per mass that leaves the equilibrium with the model's axial acceleration a_x.
        let force = Vector3::new(d.a_x, 0.0, 0.0)
            - body_acceleration(
                &frame,
                &Vector3::new(v_e, 0.0, 0.0),
                &w,
                &body(0.0, 0.0),
                &Vector3::zeros(),
            );
        let jac = jacobian_at_zero(3, |x| {
            let v = v_e * Vector3::new(x[0].cos(), x[0].sin(), 0.0);
            let a = body_acceleration(&frame, &v, &w, &body(x[1], x[2]), &force);
            vec![(v.x * a.y - v.y * a.x) / (v_e * v_e)]
        });
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs() + 1e-10;
        for (got, want, what) in [
            (jac[0][0], d.beta_beta, "beta"),
            (jac[1][0], d.beta_phi, "Phi"),
            (jac[2][0], d.beta_psi, "Psi"),
        ] {
            assert!(
                close(want, got),
                "dbeta/dt per {what}: model {want:e}, Newton {got:e} at Theta_e {theta_e}"
            );
        }
    }
}

/// The F-94 of Ex. 13.12 (lateral data of the catalog) in level flight at Mach 0.797 at
/// sea level, on the equator, as an AircraftLateral, disturbed by beta = 0.01 rad.
fn f94() -> Scenario {
    let mut s = scenario("ex13_10");
    let v = 0.797 * standard_atmosphere(0.0).speed_of_sound;
    let values = [
        ("m", 6178.15),
        ("J_xx", 15004.5),
        ("J_xz", 455.75),
        ("J_zz", 50066.26),
        ("b", 11.37),
        ("S", 22.22),
        ("Cn_beta", 0.1),
        ("Cn_r", -0.134),
        ("Cy_beta", -0.546),
        ("Cy_r", 0.287),
        ("Cl_p", -0.39),
        ("Cl_beta", -0.0654),
        ("Cl_r", 0.043),
        ("CD", 0.0),
        ("v_e", v),
        ("h_e", 0.0),
        ("lat_e", 0.0),
        ("Theta_e", 0.0),
        ("Psi_e", 0.0),
        ("h", 0.0),
        ("v", v),
    ];
    for (name, value) in values {
        s.set(name, value).unwrap();
    }
    s.disturbance = vec![0.0; 7];
    s.disturbance[state::beta] = 0.01;
    s
}

/// The modes of a scenario's plant at its equilibrium in its `mode_states` (the lateral
/// states), as `attitude modes` finds and names them.
fn named_modes(s: &Scenario) -> Vec<Mode> {
    let mut plant = equilibrium_plant(s).unwrap();
    let names: Vec<&str> = s.mode_states.iter().map(String::as_str).collect();
    let states = state_indices(plant.as_ref(), &names).unwrap();
    analyse(plant.as_mut(), Some(&states)).unwrap().modes
}

fn the_mode<'a>(all: &'a [Mode], name: &str) -> &'a Mode {
    let found: Vec<_> = all.iter().filter(|m| m.name == Some(name)).collect();
    assert_eq!(found.len(), 1, "one {name}: {all:?}");
    found[0]
}

fn coefficients(s: &Scenario) -> LateralCoefficients {
    data(&parameters(s)).approximation_coefficients()
}

#[test]
fn ex13_10_modes_are_the_roll_subsidence_and_dutch_roll_of_the_approximations() {
    let s = scenario("ex13_10");
    let all = named_modes(&s);
    let k = coefficients(&s);
    // Roll is decoupled (no Cl_beta, Cl_r, J_xz): eq. 13.166 is its exact eigenvalue.
    let roll = the_mode(&all, "roll subsidence");
    assert!((roll.re / roll_subsidence(&k) - 1.0).abs() < 1e-9, "{roll:?}");
    // |Cl_p| / J_xx << |Cn_r| / J_zz: the roll decays far slower than the yaw.
    let dutch = the_mode(&all, "Dutch roll");
    let full = SecondOrderMode::from_eigenvalue(dutch.re, dutch.im);
    let approx = dutch_roll(&k);
    assert!(
        (full.omega / approx.omega - 1.0).abs() < 0.002,
        "{full:?} vs {approx:?}"
    );
    assert!(roll.re.abs() < 0.01 * dutch.re.abs());
    // Eq. 13.168 leaves out the side force: the full damping is the approximation's
    // plus the side force's -q S Cy_beta / (2 m v_e) and the deceleration's a_x / (2 v_e).
    let p = parameters(&s);
    let d = data(&p);
    let side = -k.q_bar * p.S * p.Cy_beta / (2.0 * p.m * p.v_e) - d.beta_beta / 2.0;
    let damping = full.zeta * full.omega;
    assert!(
        (damping / (approx.zeta * approx.omega + side) - 1.0).abs() < 0.01,
        "{damping} vs {} + {side}",
        approx.zeta * approx.omega
    );
    // The slow real mode of bank and heading is the spiral; the neutral heading has no name.
    assert!(the_mode(&all, "spiral").re < 0.0);
    assert_eq!(
        all.iter().filter(|m| m.name.is_none()).count(),
        all.len() - 3,
        "{all:?}"
    );
}

#[test]
fn f94_lateral_modes_are_named_and_near_the_approximations() {
    let s = f94();
    let all = named_modes(&s);
    let k = coefficients(&s);
    let roll = the_mode(&all, "roll subsidence");
    assert!(
        roll.re < 0.0 && (roll.re / roll_subsidence(&k) - 1.0).abs() < 0.1,
        "{roll:?} vs {}",
        roll_subsidence(&k)
    );
    let dutch = the_mode(&all, "Dutch roll");
    let full = SecondOrderMode::from_eigenvalue(dutch.re, dutch.im);
    assert!(
        (full.omega / dutch_roll(&k).omega - 1.0).abs() < 0.02,
        "{full:?} vs {:?}",
        dutch_roll(&k)
    );
    let spiral = the_mode(&all, "spiral");
    assert!(spiral.re.abs() < 0.01 * roll.re.abs(), "the spiral is slow: {spiral:?}");
    // The criterion (13.173) is positive for the F-94 and its spiral is stable.
    assert!(spiral_criterion(&k) > 0.0 && spiral.re < 0.0);
}

#[test]
fn the_spiral_criterion_tells_the_sign_of_the_spiral_root() {
    // Cl_beta Cn_r = Cn_beta Cl_r is the boundary: 20 % either side of it the spiral
    // root of the full model changes sign as eq. 13.173 says.
    let base = f94();
    let k = coefficients(&base);
    let boundary = k.Cn_beta * k.Cl_r / k.Cn_r;
    for factor in [0.8, 1.2] {
        let mut s = base.clone();
        s.set("Cl_beta", boundary * factor).unwrap();
        let criterion = spiral_criterion(&coefficients(&s));
        let spiral = the_mode(&named_modes(&s), "spiral").re;
        assert_eq!(
            criterion > 0.0,
            spiral < 0.0,
            "Cl_beta {}: criterion {criterion:e}, root {spiral:e}",
            boundary * factor
        );
    }
}

#[test]
fn the_approximations_are_the_derived_formulas() {
    // Units and limiting cases by hand: Ex. 13.10's numbers at 25 km and 5000 m/s.
    let s = scenario("ex13_10");
    let k = coefficients(&s);
    let q = 0.5 * standard_atmosphere(25000.0).density * 5000.0 * 5000.0;
    assert!((k.q_bar / q - 1.0).abs() < 1e-15);
    let roll = q * 0.152 * 0.22 * 0.22 * -0.002 / (2.0 * 5000.0 * 0.972);
    assert!((roll_subsidence(&k) - roll).abs() < 1e-15 * roll.abs());
    let dutch = dutch_roll(&k);
    let omega = (q * 0.152 * 0.22 * 0.52 / 9.32).sqrt();
    assert!((dutch.omega - omega).abs() < 1e-12 * omega);
    // 2 zeta omega is the yaw damping q S b^2 |Cn_r| / (2 v J_zz), and zeta is the
    // printed form with rho / 2 for q: -Cn_r sqrt(rho S b^3 / (32 J_zz Cn_beta)).
    let two_zeta_omega = q * 0.152 * 0.22 * 0.22 * 8.0 / (2.0 * 5000.0 * 9.32);
    assert!((2.0 * dutch.zeta * dutch.omega - two_zeta_omega).abs() < 1e-12 * two_zeta_omega);
    let rho = standard_atmosphere(25000.0).density;
    assert!(
        (dutch.zeta - 8.0 * (rho * 0.152 * 0.22f64.powi(3) / (32.0 * 9.32 * 0.52)).sqrt()).abs() < 1e-12 * dutch.zeta
    );
}

#[test]
fn the_controls_enter_through_the_inverse_inertia() {
    let mut s = f94();
    for (name, value) in [
        ("Cl_da", 0.08),
        ("Cn_da", -0.004),
        ("Cy_dr", 0.1),
        ("Cl_dr", 0.01),
        ("Cn_dr", -0.06),
    ] {
        s.set(name, value).unwrap();
    }
    let p = parameters(&s);
    let mut plant = equilibrium_plant(&s).unwrap();
    let b = plant.linearize().unwrap().b;
    let qsb = 0.5 * standard_atmosphere(0.0).density * p.v_e * p.v_e * p.S * p.b;
    let det = p.J_xx * p.J_zz - p.J_xz * p.J_xz;
    let (l, n) = (qsb * p.Cl_da, qsb * p.Cn_da);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-13 * b.abs();
    assert!(close(b[(state::P, input::delta_a)], (p.J_zz * l + p.J_xz * n) / det));
    assert!(close(b[(state::R, input::delta_a)], (p.J_xz * l + p.J_xx * n) / det));
    assert!(close(
        b[(state::beta, input::delta_r)],
        qsb / p.b * p.Cy_dr / (p.m * p.v_e)
    ));
    assert_eq!(b[(state::beta, input::delta_a)], 0.0);
}

#[test]
fn the_defaults_are_example_13_10() {
    let s = scenario("ex13_10");
    let plant = attitude::models::create_plant("AircraftLateral").unwrap().unwrap();
    assert_eq!(plant.parameters(), s.parameters.as_slice());
    assert_eq!(plant.state(), s.initial_state().as_slice());
    assert_eq!(s.model.description.default_experiment.stop_time, s.stop_time);
    let p = parameters(&s);
    assert!((p.Theta_e.to_degrees() + 85.0).abs() < 1e-12 && (p.Psi_e.to_degrees() - 190.0).abs() < 1e-12);
}

#[test]
fn inadmissible_parameters_and_states_are_refused_with_a_sentence() {
    let p = parameters(&scenario("ex13_10"));
    for bad in [
        Parameters { J_xz: 3.1, ..p },
        Parameters { m: 0.0, ..p },
        Parameters { b: -1.0, ..p },
        Parameters { v_e: 0.0, ..p },
    ] {
        let e = AircraftLateral.data(&bad).unwrap_err().to_string();
        assert!(!e.is_empty() && !e.contains('\n'), "{e}");
    }
    let mut x = scenario("ex13_10").initial_state();
    assert!(AircraftLateral.check_state(&x).is_ok());
    x[state::v] = 0.0;
    assert!(
        AircraftLateral
            .check_state(&x)
            .unwrap_err()
            .to_string()
            .contains("speed")
    );
    x[state::v] = 5000.0;
    x[state::h] = -1e7;
    assert!(AircraftLateral.check_state(&x).is_err());
}

#[test]
fn a_trim_at_the_pole_or_off_the_globe_is_refused_when_set() {
    // The heading kinematics divide by cos(lat_e): accepted, a trim at the pole needed
    // a million internal steps before the first communication step failed.
    let mut plant = attitude::models::create_plant("AircraftLateral").unwrap().unwrap();
    plant.set_by_name("lat_e", std::f64::consts::FRAC_PI_2).unwrap();
    let err = plant.apply_parameters().unwrap_err().to_string();
    assert!(err.contains("lat_e") && err.contains("poles"), "{err}");
    for (name, value) in [("lat_e", 10.0), ("lat_e", -2.0), ("h_e", -10_000.0)] {
        let err = plant.set_by_name(name, value).unwrap_err().to_string();
        assert!(err.contains(name), "{err}");
    }
}
