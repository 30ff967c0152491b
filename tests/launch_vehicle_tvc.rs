//! LaunchVehicleTvc against the chapter's Ex. 13.11 and against closed forms: the
//! printed data and state equation, the step response of each plane in closed form
//! (partial fractions over the exact roots of the pitch-plane cubic), the unstable
//! root and its growth rate, the axisymmetry of the two planes, and the modes.

use std::f64::consts::PI;

use attitude::models::create_plant;
use attitude::models::launch_vehicle_tvc::{input, state};
use attitude::scenario::{Scenario, builtin, equilibrium_plant, run};
use nalgebra::{DMatrix, DVector};

const DEG: f64 = PI / 180.0;

/// Ex. 13.11 as printed (eq. 13.179 and the text before it).
struct Vanguard {
    q_bar: f64,
    v: f64,
    m: f64,
    b: f64,
    s: f64,
    l_x: f64,
    f_t: f64,
    j_yy: f64,
    theta_e: f64,
    cz_alpha: f64,
    cm_alpha: f64,
    /// b/(2v) Cm_q [s].
    b2v_cm_q: f64,
    g: f64,
}

const VANGUARD: Vanguard = Vanguard {
    q_bar: 28_035.0,
    v: 392.0,
    m: 6513.2,
    b: 1.1433,
    s: 1.0262,
    l_x: 8.2317,
    f_t: 133_202.86,
    j_yy: 156_452.8,
    theta_e: 68.5 * DEG,
    cz_alpha: -3.13,
    cm_alpha: 11.27,
    b2v_cm_q: -0.321,
    // Spherical gravity at the standard altitude 11 km: g0 (r0 / (r0 + h))^2.
    g: 9.80665 * (6_356_766.0 / 6_367_766.0) * (6_356_766.0 / 6_367_766.0),
};

/// The coefficients of the pitch plane, written from the state equation of Ex. 13.11.
struct PitchPlane {
    /// q S b^2 Cm_q / (2 v J_yy) [1/s].
    a: f64,
    /// q S b Cm_alpha / J_yy [1/s^2].
    k: f64,
    /// q S Cz_alpha / (m v) [1/s].
    z: f64,
    /// g sin(Theta_e) / v [1/s].
    gamma: f64,
    /// l_x f_T / J_yy [1/s^2].
    b_q: f64,
    /// f_T / (m v) [1/s].
    b_alpha: f64,
}

impl PitchPlane {
    fn of(c: &Vanguard) -> Self {
        let qs = c.q_bar * c.s;
        PitchPlane {
            a: qs * c.b * c.b2v_cm_q / c.j_yy,
            k: qs * c.b * c.cm_alpha / c.j_yy,
            z: qs * c.cz_alpha / (c.m * c.v),
            gamma: c.g * c.theta_e.sin() / c.v,
            b_q: c.l_x * c.f_t / c.j_yy,
            b_alpha: c.f_t / (c.m * c.v),
        }
    }

    /// Coefficients of D(s) = det(sI - A) = s^3 + c2 s^2 + c1 s + c0 of (Q, Theta, alpha).
    fn characteristic(&self) -> [f64; 3] {
        [self.k * self.gamma, self.a * self.z - self.k, -(self.a + self.z)]
    }

    /// The three real roots of D(s), ascending, by Cardano's trigonometric form.
    fn roots(&self) -> [f64; 3] {
        let [c0, c1, c2] = self.characteristic();
        let shift = -c2 / 3.0;
        let p = c1 - c2 * c2 / 3.0;
        let q = 2.0 * c2.powi(3) / 27.0 - c2 * c1 / 3.0 + c0;
        assert!(p < 0.0, "the cubic has three real roots only for p < 0");
        let r = 2.0 * (-p / 3.0).sqrt();
        let cos_arg = 3.0 * q / (p * r);
        assert!(cos_arg.abs() <= 1.0, "three real roots");
        let phi = cos_arg.acos() / 3.0;
        let mut roots = [0, 1, 2].map(|k| shift + r * (phi - 2.0 * PI * k as f64 / 3.0).cos());
        roots.sort_by(f64::total_cmp);
        roots
    }

    fn d(&self, s: f64) -> f64 {
        let [c0, c1, c2] = self.characteristic();
        ((s + c2) * s + c1) * s + c0
    }

    fn d_prime(&self, s: f64) -> f64 {
        let [_, c1, c2] = self.characteristic();
        (3.0 * s + 2.0 * c2) * s + c1
    }

    /// Numerators of Q, Theta, alpha over D(s) for a unit step in epsilon, from
    /// (sI - A) x = B by elimination: Theta = [b_q (s - z) + k b_alpha] / D.
    fn numerators(&self, s: f64) -> [f64; 3] {
        let theta = self.b_q * (s - self.z) + self.k * self.b_alpha;
        [
            s * theta,
            theta,
            self.b_alpha * s * (s - self.a) + self.b_q * (s - self.gamma),
        ]
    }

    /// (Q, Theta, alpha)(t) after a step of `epsilon` [rad] at t = 0 from rest:
    /// N(0)/D(0) + sum over the roots of N(l) e^(l t) / (l D'(l)).
    fn step_response(&self, epsilon: f64, t: f64) -> [f64; 3] {
        let mut x = self.numerators(0.0).map(|n| n / self.d(0.0));
        for l in self.roots() {
            let n = self.numerators(l);
            for i in 0..3 {
                x[i] += n[i] * (l * t).exp() / (l * self.d_prime(l));
            }
        }
        x.map(|v| v * epsilon)
    }
}

fn ex13_11() -> Scenario {
    Scenario::from_toml(builtin("ex13_11").unwrap()).unwrap()
}

#[test]
fn defaults_and_the_scenario_are_the_printed_data_of_ex13_11() {
    let s = ex13_11();
    let d = s.model.description;
    let value = |name: &str| s.parameters[d.parameters.iter().position(|v| v.name == name).unwrap()];
    let c = &VANGUARD;
    for (name, printed) in [
        ("q_bar", c.q_bar),
        ("v", c.v),
        ("m", c.m),
        ("b", c.b),
        ("S", c.s),
        ("l_x", c.l_x),
        ("f_T", c.f_t),
        ("J_yy", c.j_yy),
        ("Cz_alpha", c.cz_alpha),
        ("Cm_alpha", c.cm_alpha),
        ("Cl_p", 0.0),
        ("Cm_alphadot", 0.0),
        ("Cl_delta", 0.0),
    ] {
        assert_eq!(value(name), printed, "{name}");
    }
    assert!((value("Theta_e") - c.theta_e).abs() < 1e-15);
    // b/(2v) Cm_q = -0.321 s, to the printed digits and beyond.
    assert!((value("b") / (2.0 * value("v")) * value("Cm_q") - c.b2v_cm_q).abs() < 1e-15);
    // The model's defaults are the scenario's equilibrium; the scenario's forcing is the
    // example's 1 deg step in both deflections at t = 0.
    assert_eq!(s.parameters, d.default_parameters());
    assert_eq!(s.initial_state(), d.default_state());
    assert!(d.default_inputs().iter().all(|u| *u == 0.0));
    let mut inputs = d.default_inputs();
    for change in &s.schedule {
        assert_eq!(change.time, 0.0);
        inputs[change.index] = change.value;
    }
    assert_eq!(
        (inputs[input::epsilon], inputs[input::mu], inputs[input::delta_roll]),
        (1.0 * DEG, 1.0 * DEG, 0.0)
    );
    assert_eq!(d.default_experiment.stop_time, 0.1);
}

#[test]
fn linearisation_is_the_state_equation_of_ex13_11_with_the_sideslip_gravity_corrected() {
    let mut plant = equilibrium_plant(&ex13_11()).unwrap();
    let lin = plant.linearize().unwrap();
    let c = &VANGUARD;
    let pp = PitchPlane::of(c);
    let (q, r, phi, theta, psi, alpha, beta, p) = (
        state::Q,
        state::R,
        state::Phi,
        state::Theta,
        state::Psi,
        state::alpha,
        state::beta,
        state::P,
    );
    let mut a = DMatrix::zeros(8, 8);
    // The printed rows of Q, R, Theta, Psi, alpha (eq. 13.174-13.177 at P = 0).
    a[(q, q)] = pp.a;
    a[(q, alpha)] = pp.k;
    a[(r, r)] = pp.a;
    a[(r, beta)] = -pp.k;
    a[(theta, q)] = 1.0;
    a[(psi, r)] = 1.0 / c.theta_e.cos();
    a[(alpha, q)] = 1.0;
    a[(alpha, theta)] = -pp.gamma;
    a[(alpha, alpha)] = pp.z;
    // Sideslip: the printed row has g sin(Theta_e)/v on Psi; gravity's body-y
    // component is g sin(Phi) cos(Theta), so the corrected row has g cos(Theta_e)/v on Phi.
    a[(beta, r)] = -1.0;
    a[(beta, phi)] = c.g * c.theta_e.cos() / c.v;
    a[(beta, beta)] = pp.z;
    // Roll kinematics 13.163: Phi' = P + R tan(Theta_e).
    a[(phi, p)] = 1.0;
    a[(phi, r)] = c.theta_e.tan();
    let worst = (&lin.a - &a).abs().max();
    assert!(
        worst < 1e-12,
        "A differs from the state equation by {worst:e}:\n{}\nvs\n{}",
        lin.a,
        a
    );
    // The printed B: (l_x f_T / J_yy, 0; 0, -l_x f_T / J_yy; 0 0; 0 0; f_T/(m v), 0; 0, f_T/(m v)).
    let mut b = DMatrix::zeros(8, 3);
    b[(q, input::epsilon)] = pp.b_q;
    b[(r, input::mu)] = -pp.b_q;
    b[(alpha, input::epsilon)] = pp.b_alpha;
    b[(beta, input::mu)] = pp.b_alpha;
    assert!((&lin.b - &b).abs().max() < 1e-12, "B = {}", lin.b);
    // The numbers of the matrix at this flight point.
    assert!(
        (pp.a + 0.067487).abs() < 1e-6 && (pp.k - 2.36937).abs() < 1e-5,
        "a = {}, k = {}",
        pp.a,
        pp.k
    );
    assert!(
        (pp.z + 0.035269).abs() < 1e-6 && (pp.gamma - 0.023196).abs() < 1e-6,
        "z = {}, gamma = {}",
        pp.z,
        pp.gamma
    );
}

#[test]
fn ex13_11_response_is_the_closed_form_step_response_of_both_planes() {
    let mut s = ex13_11();
    s.set_tolerance(1e-12).unwrap();
    let pp = PitchPlane::of(&VANGUARD);
    let (tan_e, sec_e) = (VANGUARD.theta_e.tan(), 1.0 / VANGUARD.theta_e.cos());
    let check = |s: &Scenario, tol: f64| {
        let tr = run(s).unwrap();
        let col = |n: &str| tr.column(n).unwrap();
        let (t, q, r, phi, theta, psi, alpha, beta, p) = (
            col("time"),
            col("Q"),
            col("R"),
            col("Phi"),
            col("Theta"),
            col("Psi"),
            col("alpha"),
            col("beta"),
            col("P"),
        );
        let scale = [q.iter(), theta.iter(), alpha.iter()].map(|c| c.fold(0.0f64, |m, v| m.max(v.abs())));
        for k in 0..t.len() {
            let [qe, te, ae] = pp.step_response(1.0 * DEG, t[k]);
            let err = [
                (q[k] - qe) / scale[0],
                (theta[k] - te) / scale[1],
                (alpha[k] - ae) / scale[2],
            ];
            assert!(
                err.iter().all(|e| e.abs() < tol),
                "t = {}: pitch plane off by {err:?} of its range",
                t[k]
            );
            // The yaw plane is the pitch plane mirrored (R = -Q, beta = alpha,
            // Phi = -tan(Theta_e) Theta, Psi = -sec(Theta_e) Theta), and P stays 0.
            assert!(
                (r[k] + qe).abs() < tol * scale[0] && (beta[k] - ae).abs() < tol * scale[2],
                "t = {}",
                t[k]
            );
            assert!(
                (phi[k] + tan_e * te).abs() < tol * tan_e * scale[1]
                    && (psi[k] + sec_e * te).abs() < tol * sec_e * scale[1]
            );
            assert_eq!(p[k], 0.0);
        }
        tr
    };
    let tr = check(&s, 1e-9);
    // Early on the response is the torque's: Q = b_q epsilon t to first order in t.
    let (t, q) = (tr.column("time").unwrap(), tr.column("Q").unwrap());
    assert!((q[1] - pp.b_q * DEG * t[1]).abs() < 1e-3 * q[1]);
    // Over 6 s the unstable root dominates; the closed form still holds.
    s.set_stop_time(6.0).unwrap();
    s.set_output_interval(0.05).unwrap();
    check(&s, 1e-9);
}

#[test]
fn the_response_grows_at_the_unstable_root_of_the_pitch_plane() {
    let pp = PitchPlane::of(&VANGUARD);
    let [stable, slow, unstable] = pp.roots();
    // Cm_alpha > 0: k > 0 puts a real root in the right half plane; gravity adds a slow one.
    assert!(
        (unstable - 1.475840).abs() < 1e-6 && (stable + 1.601843).abs() < 1e-6 && (slow - 0.023248).abs() < 1e-6,
        "{:?}",
        pp.roots()
    );
    // Without gravity (gamma = 0) the (Q, alpha) block decouples from Theta:
    // s = ((a + z) +- sqrt((a - z)^2 + 4k)) / 2, within 1 % of the full root.
    let decoupled = 0.5 * ((pp.a + pp.z) + ((pp.a - pp.z).powi(2) + 4.0 * pp.k).sqrt());
    assert!(
        (decoupled - 1.48798).abs() < 1e-5 && ((decoupled - unstable) / unstable).abs() < 0.01,
        "{decoupled}"
    );
    // The exact Jacobian has each root twice (pitch and yaw planes) and two zeros (roll, heading).
    let mut plant = create_plant("LaunchVehicleTvc").unwrap().unwrap();
    let mut eig: Vec<f64> = plant
        .linearize()
        .unwrap()
        .a
        .complex_eigenvalues()
        .iter()
        .map(|l| {
            assert!(l.im.abs() < 1e-12);
            l.re
        })
        .collect();
    eig.sort_by(f64::total_cmp);
    let expected = [stable, stable, 0.0, 0.0, slow, slow, unstable, unstable];
    for (e, x) in eig.iter().zip(expected) {
        assert!((e - x).abs() < 1e-7, "eigenvalues {eig:?} vs {expected:?}");
    }
    // The simulated growth rate: d ln(Theta)/dt over 5-6 s equals the unstable root
    // within 0.1 % (the other roots are then e^-8 and e^-7 behind).
    let mut s = ex13_11();
    s.set_stop_time(6.0).unwrap();
    s.set_output_interval(1.0).unwrap();
    let tr = run(&s).unwrap();
    let theta = tr.column("Theta").unwrap();
    let rate = (theta[6] / theta[5]).ln();
    assert!(
        ((rate - unstable) / unstable).abs() < 1e-3,
        "growth rate {rate} vs {unstable}"
    );
    // Far beyond small disturbances by then: the linear model says tens of degrees.
    assert!(theta[6] / DEG > 20.0, "Theta(6 s) = {} deg", theta[6] / DEG);
}

#[test]
fn the_chapters_printed_yaw_plane_differs_from_the_corrected_one_by_little_over_0_1_s() {
    // The printed state equation on (Q, R, Theta, Psi, alpha, beta), with +g sin(Theta_e)/v
    // on Psi in the sideslip row, integrated exactly by the matrix exponential of the
    // augmented system [[A, B u], [0, 0]].
    let c = &VANGUARD;
    let pp = PitchPlane::of(c);
    let mut aug = DMatrix::<f64>::zeros(7, 7);
    let (iq, ir, ith, ips, ial, ibe) = (0, 1, 2, 3, 4, 5);
    aug[(iq, iq)] = pp.a;
    aug[(iq, ial)] = pp.k;
    aug[(ir, ir)] = pp.a;
    aug[(ir, ibe)] = -pp.k;
    aug[(ith, iq)] = 1.0;
    aug[(ips, ir)] = 1.0 / c.theta_e.cos();
    aug[(ial, iq)] = 1.0;
    aug[(ial, ith)] = -pp.gamma;
    aug[(ial, ial)] = pp.z;
    aug[(ibe, ir)] = -1.0;
    aug[(ibe, ips)] = pp.gamma;
    aug[(ibe, ibe)] = pp.z;
    let u = 1.0 * DEG;
    aug[(iq, 6)] = pp.b_q * u;
    aug[(ir, 6)] = -pp.b_q * u;
    aug[(ial, 6)] = pp.b_alpha * u;
    aug[(ibe, 6)] = pp.b_alpha * u;
    let mut e = DVector::zeros(7);
    e[6] = 1.0;
    let printed = (aug * 0.1).exp() * e;
    let tr = run(&ex13_11()).unwrap();
    let last = tr.rows.len() - 1;
    let ours = |n: &str| tr.column(n).unwrap()[last];
    // The pitch plane is the same equation: equal to integration accuracy.
    assert!((printed[iq] - ours("Q")).abs() < 1e-9 * ours("Q").abs());
    assert!((printed[ial] - ours("alpha")).abs() < 1e-9 * ours("alpha").abs());
    // The yaw plane differs by the gravity term, which has had 0.1 s to act: about 0.1 %.
    for (i, name) in [(ir, "R"), (ips, "Psi"), (ibe, "beta")] {
        let rel = (printed[i] - ours(name)).abs() / ours(name).abs();
        assert!(
            rel < 3e-3 && rel > 1e-9,
            "{name}: printed {} vs ours {} ({rel:e})",
            printed[i],
            ours(name)
        );
    }
}

#[test]
fn roll_responds_to_roll_control_as_a_first_order_lag() {
    // With damping in roll, P' = (q S b / J_xx)(b/(2v) Cl_p P + Cl_delta delta):
    // P(t) = P_ss (1 - e^(lambda t)), lambda = q S b^2 Cl_p / (2 v J_xx) (eq. 13.166).
    let mut plant = create_plant("LaunchVehicleTvc").unwrap().unwrap();
    for (name, value) in [
        ("Cl_p", -5.0),
        ("Cl_delta", 0.02),
        ("epsilon", 0.0),
        ("mu", 0.0),
        ("delta_roll", 2.0 * DEG),
    ] {
        plant.set_by_name(name, value).unwrap();
    }
    plant
        .set_method(attitude::integrator::Method::Dopri5 { rtol: 1e-12 })
        .unwrap();
    let c = &VANGUARD;
    let j_xx = plant.parameters()[plant
        .description()
        .parameters
        .iter()
        .position(|v| v.name == "J_xx")
        .unwrap()];
    let qsb = c.q_bar * c.s * c.b;
    let lambda = qsb * c.b / (2.0 * c.v) * -5.0 / j_xx;
    let p_ss = -qsb * 0.02 * 2.0 * DEG / (j_xx * lambda);
    for k in 1..=20 {
        let t = 0.02 * k as f64;
        plant.advance_to(t).unwrap();
        let p = plant.state()[state::P];
        let exact = p_ss * (1.0 - (lambda * t).exp());
        assert!((p - exact).abs() < 1e-9 * p_ss.abs(), "t {t}: P {p} vs {exact}");
        // The pitch plane is untouched (the yaw plane feels Phi through gravity).
        assert_eq!(plant.state()[state::Q], 0.0);
    }
    let mut y = vec![0.0; 3];
    plant.outputs(&mut y);
    assert!((y[0] - qsb * 0.02 * 2.0 * DEG).abs() < 1e-9);
}

#[test]
fn modes_are_named_divergence_subsidence_gravity_turn_and_heading() {
    let mut plant = equilibrium_plant(&ex13_11()).unwrap();
    let modes = attitude::modes::analyse(plant.as_mut(), None).unwrap().modes;
    let pp = PitchPlane::of(&VANGUARD);
    let [stable, slow, unstable] = pp.roots();
    let name_of = |root: f64| {
        let names: Vec<_> = modes
            .iter()
            .filter(|m| (m.re - root).abs() < 1e-7)
            .map(|m| m.name)
            .collect();
        assert_eq!(names.len(), 2, "root {root} twice in {modes:?}");
        assert_eq!(names[0], names[1]);
        names[0]
    };
    assert_eq!(name_of(unstable), Some("static divergence"));
    assert_eq!(name_of(stable), Some("pitch/yaw subsidence"));
    assert_eq!(name_of(slow), Some("gravity turn divergence"));
    // The double zero (free roll and heading, Cl_p = 0) gets one direction each.
    let mut neutral: Vec<_> = modes
        .iter()
        .filter(|m| m.re == 0.0 && m.im == 0.0)
        .map(|m| m.name)
        .collect();
    neutral.sort();
    assert_eq!(
        neutral,
        [Some("heading (neutral)"), Some("roll (neutral)")],
        "{modes:?}"
    );
    // With damping in roll the roll mode is a subsidence of its own.
    let mut damped = create_plant("LaunchVehicleTvc").unwrap().unwrap();
    damped.set_by_name("Cl_p", -5.0).unwrap();
    let modes = attitude::modes::analyse(damped.as_mut(), None).unwrap().modes;
    assert!(
        modes.iter().any(|m| m.name == Some("roll subsidence") && m.re < 0.0),
        "{modes:?}"
    );
    // A statically stable vehicle (Cm_alpha < 0) has a weathercock oscillation instead.
    let mut stable_vehicle = create_plant("LaunchVehicleTvc").unwrap().unwrap();
    stable_vehicle.set_by_name("Cm_alpha", -11.27).unwrap();
    let modes = attitude::modes::analyse(stable_vehicle.as_mut(), None).unwrap().modes;
    let oscillation: Vec<_> = modes.iter().filter(|m| m.im > 0.1).collect();
    assert_eq!(oscillation.len(), 2, "{modes:?}");
    assert!(oscillation.iter().all(|m| m.name == Some("weathercock oscillation")));
}

#[test]
fn parameters_that_cannot_be_flown_are_refused() {
    for (name, value) in [("v", 0.0), ("m", 0.0), ("J_yy", 0.0), ("Theta_e", 0.5 * PI)] {
        let mut plant = create_plant("LaunchVehicleTvc").unwrap().unwrap();
        plant.set_by_name(name, value).unwrap();
        let err = plant.apply_parameters().unwrap_err().to_string();
        assert!(err.contains(name), "{name}: {err}");
    }
}
