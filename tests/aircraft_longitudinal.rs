//! AircraftLongitudinal against independent references: its scenarios against an
//! integration of the equations written out again (dimensional, in mass-matrix form,
//! by Cash-Karp), its small rotating-Earth coefficients against Newton's law in body
//! axes, the chapter's printed and described numbers of Ex. 13.7-13.9, and its modes
//! against the chapter's approximations.

mod support;

use attitude::analysis::flight_modes::{
    LongitudinalCoefficients, SecondOrderMode, phugoid, short_period, short_period_matrix,
};
use attitude::analysis::modes::{Mode, analyse, state_indices};
use attitude::environment::{EARTH_ROTATION_RATE, gravity, standard_atmosphere};
use attitude::model::{ModeShape, Model, ParameterSet};
use attitude::models::AircraftLongitudinal;
use attitude::models::aircraft_longitudinal::{AircraftLongitudinalData, Parameters, state};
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

fn data(p: &Parameters) -> AircraftLongitudinalData {
    AircraftLongitudinal.data(p).unwrap()
}

/// The right-hand side written again: dimensional speed change dV [m/s] instead of u,
/// forces in newtons, and the alpha-rate terms of the plunge and pitch equations as a
/// mass matrix solved together (the model divides them out one by one).
fn reference_rhs(p: &Parameters, x: &[f64], elevator: f64) -> Vec<f64> {
    let [h, dv, alpha, theta, q, _lat] = [x[0], x[1], x[2], x[3], x[4], x[5]];
    let (cz_q, cz_ad) = if p.lt > 0.0 {
        (p.Cm_q * p.c / p.lt, p.Cm_alphadot * p.c / p.lt)
    } else {
        (p.Cz_q, p.Cz_alphadot)
    };
    let v = p.v_e + dv;
    let qs = 0.5 * standard_atmosphere(h).density * v * v * p.S;
    let r_e = EARTH_RADIUS + p.h_e;
    let g = gravity(r_e, p.lat_e);
    let (gam, a_e) = (p.gamma_e, p.heading_e);
    let omega_ns = 2.0 * EARTH_ROTATION_RATE * p.lat_e.cos() * a_e.sin();
    let chord_time = p.c / (2.0 * p.v_e);
    // Axial: m dV/dt = X + gravity + the rotating axes' share of the plunge velocity v_e alpha.
    let x_force = qs * (p.Cx_u * dv / p.v_e + p.Cx_alpha * alpha);
    let ddv = x_force / p.m
        - theta * (g.g_c * gam.cos() + g.g_delta * gam.sin() * a_e.cos())
        - p.v_e * alpha * (p.Q_e - p.v_e * gam.cos() / r_e - omega_ns);
    // Plunge and pitch: M [alpha', Q'] = F.
    let z_rest = qs * (p.Cz_u * dv / p.v_e + p.Cz_alpha * alpha + p.Cz_de * elevator + chord_time * cz_q * q);
    let plunge = p.m * p.v_e * q
        + p.m * dv * (p.Q_e - 2.0 * p.v_e * gam.cos() / r_e - omega_ns)
        + p.m * p.v_e * p.v_e / r_e * gam.sin() * (theta - alpha)
        - p.m * theta * (g.g_c * gam.sin() - g.g_delta * gam.cos() * a_e.cos())
        + z_rest;
    let pitch = qs * p.c * (p.Cm_alpha * alpha + p.Cm_de * elevator + chord_time * p.Cm_q * q);
    let mass = Matrix2::new(
        p.m * p.v_e - qs * p.c * cz_ad / (2.0 * p.v_e),
        0.0,
        -qs * p.c * p.c * p.Cm_alphadot / (2.0 * p.v_e),
        p.J_yy,
    );
    let rates = mass.lu().solve(&Vector2::new(plunge, pitch)).unwrap();
    let path = gam + theta - alpha;
    vec![
        v * path.sin(),
        ddv,
        rates.x,
        q,
        rates.y,
        v * path.cos() * a_e.cos() / (EARTH_RADIUS + h),
    ]
}

/// The reference integration (rtol 1e-12) from `x0` (the model's states) to `stop_time`
/// with the elevator held at `elevator`, as the model's states.
fn reference_final_state(p: &Parameters, x0: &[f64], stop_time: f64, elevator: f64) -> Vec<f64> {
    let mut x = x0.to_vec();
    x[state::u] *= p.v_e;
    let atol = [1e-9, 1e-12, 1e-15, 1e-15, 1e-15, 1e-15];
    let mut x_ref = integrate(|_, x| reference_rhs(p, x, elevator), 0.0, &x, stop_time, 1e-12, &atol);
    x_ref[state::u] /= p.v_e;
    x_ref
}

/// The scenario's final state against the reference integration at rtol 1e-12, each
/// state within 1e-8 of the largest magnitude it takes in the run.
fn check_against_reference(name: &str) {
    let s = scenario(name);
    let p = parameters(&s);
    let tr = run(&s).unwrap();
    let last = tr.rows.last().unwrap();
    let x_ref = reference_final_state(&p, &s.initial_state(), s.stop_time, 0.0);
    for (i, v) in s.model.description.states.iter().enumerate() {
        let column = tr.column(v.name).unwrap();
        let scale = column.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let model = last[tr.column_index(v.name).unwrap()];
        assert!(
            (model - x_ref[i]).abs() <= 1e-8 * scale,
            "{name}: {} = {model:e}, reference {:e} (scale {scale:e})",
            v.name,
            x_ref[i]
        );
    }
}

#[test]
fn ex13_7a_equals_the_reference_integration_at_150_s() {
    check_against_reference("ex13_7a");
}

#[test]
fn ex13_7b_equals_the_reference_integration_at_6_s() {
    check_against_reference("ex13_7b");
}

#[test]
fn ex13_8_and_ex13_9_equal_the_reference_integration() {
    check_against_reference("ex13_8");
    check_against_reference("ex13_9");
}

#[test]
fn rotating_earth_coefficients_equal_newtons_law_in_body_axes() {
    // Flight conditions with every term switched on: climb, heading, pitch-up, latitude.
    for (gamma_e, heading_e, q_e, lat_e, v_e) in [
        (0.0, 0.0, 0.0, 0.785, 312.6),
        (0.1, 0.7, 0.15, 0.785, 312.6),
        (-0.5, 2.0, -0.05, -0.3, 5000.0),
    ] {
        let mut p = parameters(&scenario("ex13_7a"));
        (p.gamma_e, p.heading_e, p.Q_e, p.lat_e, p.v_e) = (gamma_e, heading_e, q_e, lat_e, v_e);
        let d = data(&p);
        let frame = Frame {
            r: EARTH_RADIUS + p.h_e,
            lat: lat_e,
            g_c: d.g_c,
            g_delta: d.g_delta,
        };
        let w = Vector3::new(0.0, q_e, 0.0);
        let body = |theta: f64| ned_to_body(heading_e, gamma_e + theta, 0.0);
        let trim = -body_acceleration(&frame, &Vector3::new(v_e, 0.0, 0.0), &w, &body(0.0), &Vector3::zeros());
        // (u, alpha, Theta) -> (du/dt, dalpha/dt) of the law, the aerodynamic force held.
        let jac = jacobian_at_zero(3, |x| {
            let speed = v_e * (1.0 + x[0]);
            let v = speed * Vector3::new(x[1].cos(), 0.0, x[1].sin());
            let a = body_acceleration(&frame, &v, &w, &body(x[2]), &trim);
            vec![v.dot(&a) / speed / v_e, (v.x * a.z - v.z * a.x) / (speed * speed)]
        });
        // Central differences of accelerations near g / v (0.03/s) round to about 1e-11/s.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs() + 1e-10;
        assert!(jac[0][0].abs() < 1e-12, "du/dt does not depend on u through the axes");
        for (got, want, what) in [
            (jac[1][0], d.x_alpha, "du/dt per alpha"),
            (jac[2][0], d.x_theta, "du/dt per Theta"),
            (jac[0][1], d.z_u, "dalpha/dt per u"),
            (jac[1][1], d.z_alpha, "dalpha/dt per alpha"),
            (jac[2][1], d.z_theta, "dalpha/dt per Theta"),
        ] {
            assert!(
                close(want, got),
                "{what}: model {want:e}, Newton {got:e} at gamma_e {gamma_e}"
            );
        }
    }
}

/// Ex. 13.8's printed flight condition and derivatives (a = 0: see the phugoid test).
fn ex13_8_printed() -> LongitudinalCoefficients {
    LongitudinalCoefficients {
        m: 84891.0,
        J_yy: 3564403.0,
        S: 223.0,
        c: 6.16,
        v_e: 182.0,
        q_bar: 5036.79,
        CL: 0.74,
        a: 0.0,
        Cm_alpha: -0.619,
        Cm_q: -11.4,
        Cm_alphadot: -3.27,
        Cz_alpha: -4.46,
        Cz_q: -3.94,
        Cz_alphadot: -1.13,
        Cz_u: -1.48,
        Cx_u: -0.088,
    }
}

/// `value` rounded to `digits` significant digits.
fn significant(value: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits - 1 - value.abs().log10().floor() as i32);
    (value * scale).round() / scale
}

#[test]
fn ex13_8_phugoid_approximation_gives_the_printed_frequency_and_period() {
    let k = ex13_8_printed();
    let mode = phugoid(&k);
    assert_eq!(significant(mode.omega, 4), 0.07627);
    // The example's T = 2 pi / omega is of the rounded omega.
    assert_eq!(
        significant(
            SecondOrderMode {
                omega: 0.07627,
                zeta: 0.04215
            }
            .period(),
            4
        ),
        82.38
    );
    // Eq. 13.156 as derived gives 0.04194 (settling 1250 s); the printed 0.04215 and
    // 1244 s are eq. 13.156 with the numerator's c Cz_q / (2 v_e) left out.
    assert_eq!(significant(mode.zeta, 4), 0.04194);
    assert_eq!(significant(mode.settling_time(), 4), 1250.0);
    let mu = k.m * k.v_e / (k.q_bar * k.S);
    let denominator = mu * mu + k.m * k.c * k.Cz_q / (2.0 * k.q_bar * k.S);
    let printed_variant = SecondOrderMode {
        omega: mode.omega,
        zeta: -k.Cx_u * mu / (2.0 * mode.omega * denominator),
    };
    assert_eq!(significant(printed_variant.zeta, 4), 0.04215);
    assert_eq!(significant(printed_variant.settling_time(), 4), 1244.0);
    // The oblate-gravity term a enters the damping: a north-pulling g_delta damps.
    assert!(phugoid(&LongitudinalCoefficients { a: 1e-3, ..k }).zeta > mode.zeta);
}

#[test]
fn ex13_9_short_period_matrix_and_mode_are_the_printed_ones() {
    let k = ex13_8_printed();
    let a = short_period_matrix(&k);
    let printed = [[-0.3238, 0.0, 0.9938], [0.0, 0.0, 1.0], [-1.1668, 0.0, -0.4812]];
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(
                (a[(i, j)] * 1e4).round() / 1e4,
                printed[i][j],
                "A[{i}][{j}] = {}",
                a[(i, j)]
            );
        }
    }
    let mode = short_period(&k);
    assert_eq!(significant(mode.omega, 3), 1.15);
    assert_eq!(significant(mode.zeta, 3), 0.351);
    // The example's T and t_s are of the rounded omega and zeta.
    let printed_mode = SecondOrderMode {
        omega: 1.15,
        zeta: 0.351,
    };
    assert_eq!(significant(printed_mode.period(), 3), 5.46);
    assert_eq!(significant(printed_mode.settling_time(), 3), 9.91);
    // damp(A) of the example: -4.03e-1 +- 1.07i and 0, the eigenvalues of the whole matrix.
    let mut eig: Vec<_> = a.complex_eigenvalues().iter().copied().collect();
    eig.sort_by(|x, y| x.im.total_cmp(&y.im));
    assert!(eig[1].norm() < 1e-12);
    assert_eq!((significant(eig[2].re, 3), significant(eig[2].im, 3)), (-0.403, 1.07));
    let (re, im) = mode.eigenvalue();
    assert!((re - eig[2].re).abs() < 1e-12 && (im - eig[2].im).abs() < 1e-12);
}

/// The modes of a scenario's plant at its equilibrium in its `mode_states`, as
/// `attitude modes` finds and names them.
fn named_modes(s: &Scenario) -> Vec<Mode> {
    let mut plant = equilibrium_plant(s).unwrap();
    let names: Vec<&str> = s.mode_states.iter().map(String::as_str).collect();
    let states = state_indices(plant.as_ref(), &names).unwrap();
    analyse(plant.as_mut(), Some(&states)).unwrap().modes
}

fn the_mode(all: &[Mode], name: &str) -> SecondOrderMode {
    let found: Vec<_> = all.iter().filter(|m| m.name == Some(name)).collect();
    assert_eq!(found.len(), 1, "one {name}: {all:?}");
    SecondOrderMode::from_eigenvalue(found[0].re, found[0].im)
}

#[test]
fn the_full_model_of_the_transport_has_both_modes_close_to_the_approximations() {
    let s = scenario("ex13_8");
    let all = named_modes(&s);
    // Two oscillatory modes, both named.
    assert_eq!(all.len(), 2, "{all:?}");
    assert!(all.iter().all(|m| m.im > 0.0 && m.name.is_some()), "{all:?}");
    let k = data(&parameters(&s)).approximation_coefficients();
    let (full_sp, approx_sp) = (the_mode(&all, "short period"), short_period(&k));
    assert!(
        (full_sp.omega / approx_sp.omega - 1.0).abs() < 0.005,
        "{full_sp:?} vs {approx_sp:?}"
    );
    assert!(
        (full_sp.zeta / approx_sp.zeta - 1.0).abs() < 0.005,
        "{full_sp:?} vs {approx_sp:?}"
    );
    let (full_ph, approx_ph) = (the_mode(&all, "phugoid"), phugoid(&k));
    assert!(
        (full_ph.omega / approx_ph.omega - 1.0).abs() < 0.05,
        "{full_ph:?} vs {approx_ph:?}"
    );
    // Cx_alpha = 0.392 couples alpha into the speed equation and lowers the damping.
    assert!(
        full_ph.zeta > 0.5 * approx_ph.zeta && full_ph.zeta < approx_ph.zeta,
        "{full_ph:?} vs {approx_ph:?}"
    );
    // Both as the chapter prints them for this airplane, to its two digits.
    assert_eq!(significant(full_sp.omega, 2), 1.1);
    assert_eq!(significant(full_sp.zeta, 2), 0.35);
}

#[test]
fn the_scenarios_linearise_the_states_that_are_steady() {
    // h and latitude move in steady flight (the latitude whenever the heading is not
    // east or west), so `attitude modes` linearises u, alpha, Theta, Q.
    for name in ["ex13_7a", "ex13_7b", "ex13_8", "ex13_9"] {
        assert_eq!(scenario(name).mode_states, ["u", "alpha", "Theta", "Q"], "{name}");
    }
    let text = attitude::scenario::builtin("ex13_9")
        .unwrap()
        .replace("mode_states = [\"u\"", "mode_states = [\"speed\"");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("speed") && e.contains("not a state"), "{e}");
}

#[test]
fn modes_of_altitude_or_latitude_alone_have_no_name() {
    let d = data(&parameters(&scenario("ex13_7a")));
    for i in [state::h, state::latitude] {
        let mut w = [0.0; state::COUNT];
        w[i] = 1.0;
        assert_eq!(
            AircraftLongitudinal.mode_name(
                &d,
                &ModeShape {
                    re: 0.0,
                    im: 0.0,
                    participation: &w
                }
            ),
            None
        );
    }
    // The altitude dominates both oscillations' eigenvectors (metres against radians);
    // the names follow from u against alpha.
    let w = [1.0, 3e-4, 1e-5, 4e-4, 3e-5, 1e-7];
    assert_eq!(
        AircraftLongitudinal.mode_name(
            &d,
            &ModeShape {
                re: -0.002,
                im: 0.07,
                participation: &w
            }
        ),
        Some("phugoid")
    );
    let w = [1.0, 5e-4, 2e-2, 2e-2, 2e-2, 1e-8];
    assert_eq!(
        AircraftLongitudinal.mode_name(
            &d,
            &ModeShape {
                re: -0.4,
                im: 1.07,
                participation: &w
            }
        ),
        Some("short period")
    );
}

#[test]
fn the_full_phugoid_tends_to_the_approximation_under_its_assumptions() {
    // The approximation holds alpha at zero and leaves out Cx_alpha: a stiff pitch
    // (Cm_alpha x 100) and Cx_alpha = 0 bring the full model to it.
    let mut s = scenario("ex13_8");
    s.set("Cx_alpha", 0.0).unwrap();
    s.set("Cm_alpha", -61.9).unwrap();
    let full = the_mode(&named_modes(&s), "phugoid");
    let approx = phugoid(&data(&parameters(&s)).approximation_coefficients());
    assert!(
        (full.omega / approx.omega - 1.0).abs() < 0.002,
        "{full:?} vs {approx:?}"
    );
    assert!((full.zeta / approx.zeta - 1.0).abs() < 0.01, "{full:?} vs {approx:?}");
}

#[test]
fn ex13_7a_shows_the_short_period_and_phugoid_of_figs_13_22_and_13_23() {
    let s = scenario("ex13_7a");
    let all = named_modes(&s);
    let sp = the_mode(&all, "short period");
    let ph = the_mode(&all, "phugoid");
    // "A rapid and well-damped oscillation ... with settling time about 1 s", "a slower,
    // less damped oscillation ... with a settling time of about 150 s".
    assert!(sp.settling_time() > 0.8 && sp.settling_time() < 1.3, "{sp:?}");
    assert!(ph.settling_time() > 100.0 && ph.settling_time() < 250.0, "{ph:?}");
    assert!(ph.zeta < sp.zeta);
    let tr = run(&s).unwrap();
    let t = tr.column("time").unwrap();
    let range = |name: &str, until: f64, scale: f64| {
        let col = tr.column(name).unwrap();
        let v: Vec<f64> = (0..t.len())
            .filter(|&k| t[k] <= until)
            .map(|k| col[k] * scale)
            .collect();
        (
            v.iter().copied().fold(f64::MAX, f64::min),
            v.iter().copied().fold(f64::MIN, f64::max),
        )
    };
    let deg = 180.0 / std::f64::consts::PI;
    // Fig. 13.22 (2 s): alpha from 0.57 deg, Theta down to about -0.56 deg, Q to about -2 deg/s.
    assert_eq!(range("alpha", 2.0, deg).1, 0.01 * deg);
    let (theta_min, _) = range("Theta", 2.0, deg);
    assert!(theta_min > -0.6 && theta_min < -0.5, "{theta_min}");
    let (q_min, q_max) = range("Q", 2.0, deg);
    assert!(q_min > -2.1 && q_min < -1.9 && q_max < 0.5, "{q_min} {q_max}");
    // Fig. 13.23 (150 s): h within 1960-2000 m, u within (-1, 2) x 1e-3, Theta within +-0.6 deg.
    let (h_min, h_max) = range("h", 150.0, 1.0);
    assert!(h_min > 1965.0 && h_min < 1975.0 && h_max <= 2000.0, "{h_min} {h_max}");
    let (u_min, u_max) = range("u", 150.0, 1.0);
    assert!(
        u_min > -1.1e-3 && u_min < -0.9e-3 && u_max > 1.9e-3 && u_max < 2.1e-3,
        "{u_min} {u_max}"
    );
    // No appreciable alpha in the phugoid: after the short period alpha stays below 2 % of its start.
    let alpha = tr.column("alpha").unwrap();
    let late = (0..t.len())
        .filter(|&k| t[k] > 1.5)
        .map(|k| alpha[k].abs())
        .fold(0.0, f64::max);
    assert!(late < 2e-4, "alpha after 1.5 s reaches {late:e} rad");
}

#[test]
fn ex13_7b_climbs_at_about_its_speed_after_the_short_period() {
    let tr = run(&scenario("ex13_7b")).unwrap();
    let last = tr.rows.last().unwrap();
    let at = |name: &str| last[tr.column_index(name).unwrap()];
    // The corrected speed equation keeps the speed (Table 13.9's -Q0 loses it all).
    assert!(at("u") < 0.0 && at("u") > -0.02, "u = {}", at("u"));
    // The pitch-up's alpha transient settles; the path stays near gamma_e + Theta.
    assert!(at("alpha").abs() < 1e-3);
    assert!((at("gamma") - 0.18).abs() < 0.01, "gamma = {}", at("gamma"));
    assert!(at("h") > 2300.0 && at("h") < 2400.0, "h = {}", at("h"));
}

#[test]
fn the_elevator_enters_as_its_derivatives_say() {
    let mut s = scenario("ex13_9");
    s.set("Cz_de", -0.35).unwrap();
    s.set("Cm_de", -1.2).unwrap();
    let p = parameters(&s);
    let d = data(&p);
    let mut plant = equilibrium_plant(&s).unwrap();
    let b = plant.linearize().unwrap().b;
    let qs = 0.5 * standard_atmosphere(p.h_e).density * p.v_e * p.v_e * p.S;
    let denominator = p.m * p.v_e - qs * p.c * d.cz_alphadot / (2.0 * p.v_e);
    let alpha_rate = qs * p.Cz_de / denominator;
    let pitch_rate = qs * p.c * (p.Cm_de + p.c / (2.0 * p.v_e) * p.Cm_alphadot * alpha_rate) / p.J_yy;
    assert!((b[(state::alpha, 0)] - alpha_rate).abs() < 1e-14 * alpha_rate.abs());
    assert!((b[(state::Q, 0)] - pitch_rate).abs() < 1e-14 * pitch_rate.abs());
    assert_eq!(b[(state::u, 0)], 0.0);
    // A 1-degree step from the trim: the run equals the reference integration with the
    // elevator, and a trailing-edge-down deflection (Cm_de < 0) pitches the nose down.
    let step = 1f64.to_radians();
    s.set("delta_e", step).unwrap();
    s.disturbance = vec![0.0; 6];
    let tr = run(&s).unwrap();
    let x_ref = reference_final_state(&p, &s.initial_state(), s.stop_time, step);
    let last = tr.rows.last().unwrap();
    for (i, v) in s.model.description.states.iter().enumerate() {
        let column = tr.column(v.name).unwrap();
        let scale = column.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let got = last[tr.column_index(v.name).unwrap()];
        assert!(
            (got - x_ref[i]).abs() <= 1e-8 * scale,
            "{} = {got:e}, reference {:e}",
            v.name,
            x_ref[i]
        );
    }
    let q = tr.column("Q").unwrap();
    assert!(q[1] < 0.0 && tr.column("Theta").unwrap().last().unwrap() < &0.0);
}

#[test]
fn the_defaults_are_example_13_7_a() {
    let s = scenario("ex13_7a");
    let plant = attitude::models::create_plant("AircraftLongitudinal").unwrap().unwrap();
    assert_eq!(plant.parameters(), s.parameters.as_slice());
    assert_eq!(plant.state(), s.initial_state().as_slice());
    // v_e is Mach 0.94 at 2000 m.
    let p = parameters(&s);
    assert!((p.v_e - 0.94 * standard_atmosphere(2000.0).speed_of_sound).abs() < 1e-12);
    assert_eq!(s.model.description.default_experiment.stop_time, s.stop_time);
}

#[test]
fn inadmissible_parameters_and_states_are_refused_with_a_sentence() {
    let p = parameters(&scenario("ex13_7a"));
    for bad in [
        Parameters { m: 0.0, ..p },
        Parameters { v_e: -1.0, ..p },
        Parameters { lt: -1.0, ..p },
        Parameters { c: 0.0, ..p },
    ] {
        let e = AircraftLongitudinal.data(&bad).unwrap_err().to_string();
        assert!(!e.is_empty() && !e.contains('\n'));
    }
    let mut x = scenario("ex13_7a").initial_state();
    assert!(AircraftLongitudinal.check_state(&x).is_ok());
    x[state::h] = -6000.0;
    assert!(
        AircraftLongitudinal
            .check_state(&x)
            .unwrap_err()
            .to_string()
            .contains("-5 km")
    );
    x[state::h] = 2000.0;
    x[state::u] = -1.0;
    assert!(AircraftLongitudinal.check_state(&x).is_err());
}

#[test]
fn a_latitude_off_the_globe_or_an_altitude_below_the_atmosphere_is_refused_when_set() {
    let mut plant = attitude::models::create_plant("AircraftLongitudinal").unwrap().unwrap();
    for (name, value) in [("lat_e", 10.0), ("lat_e", -2.0), ("h_e", -10_000.0)] {
        let err = plant.set_by_name(name, value).unwrap_err().to_string();
        assert!(
            err.contains(name) && (err.contains("range") || err.contains("minimum")),
            "{err}"
        );
    }
}
