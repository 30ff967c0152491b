//! InertiaCoupledAircraft against the chapter's Ex. 13.12 and independent
//! references: the printed data, every feature the text describes for phase (a)
//! (0-10 s), the same physics integrated again here in 3-2-1 Euler angles (eq. 13.65)
//! and as a rotation matrix with Euler's equations solved by the inertia tensor's
//! inverse, the listing's kinematics typo as the source of the chapter's later phases,
//! torque-free conservation laws, and the lateral and longitudinal modes at the trim.

mod support;

use std::f64::consts::PI;

use attitude::environment::{EARTH_ROTATION_RATE, ZonalGravity, standard_atmosphere};
use attitude::models::create_plant;
use attitude::models::inertia_coupled_aircraft::SEA_LEVEL_SPEED_OF_SOUND;
use attitude::scenario::{Scenario, Trajectory, builtin, equilibrium_plant, run};
use nalgebra::{DMatrix, Matrix3, Vector3};

const DEG: f64 = PI / 180.0;

fn ex13_12() -> Scenario {
    Scenario::from_toml(builtin("ex13_12").unwrap()).unwrap()
}

/// A parameter of a scenario by name.
fn parameter(s: &Scenario, name: &str) -> f64 {
    s.parameters[s
        .model
        .description
        .parameters
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no parameter {name}"))]
}

/// The airplane and its flight condition, read by name from a scenario, with the
/// environment at the equilibrium.
struct Airplane {
    m: f64,
    /// Inertia tensor of eq. 13.16 with the aeronautical product J_xz: entry (x, z) is -J_xz.
    j: Matrix3<f64>,
    b: f64,
    c: f64,
    s: f64,
    v_e: f64,
    rho: f64,
    theta_e: f64,
    psi_e: f64,
    lat_e: f64,
    /// Gravity (north, east, down) [m/s^2].
    g_ned: Vector3<f64>,
    /// Distance from the Earth's centre [m].
    r: f64,
    d: std::collections::HashMap<&'static str, f64>,
}

impl Airplane {
    fn of(s: &Scenario) -> Self {
        let p = |n: &str| parameter(s, n);
        let r = ZonalGravity::EGM96.radius + p("h_e");
        let g = ZonalGravity::EGM96.gravity(r, p("lat_e"));
        let names = [
            "Cx_u",
            "Cx_alpha",
            "Cz_u",
            "Cz_alpha",
            "Cz_alphadot",
            "Cz_q",
            "Cm_alpha",
            "Cm_alphadot",
            "Cm_q",
            "Cy_beta",
            "Cy_p",
            "Cy_r",
            "Cl_beta",
            "Cl_p",
            "Cl_r",
            "Cn_beta",
            "Cn_p",
            "Cn_r",
        ];
        Airplane {
            m: p("m"),
            j: Matrix3::new(
                p("J_xx"),
                0.0,
                -p("J_xz"),
                0.0,
                p("J_yy"),
                0.0,
                -p("J_xz"),
                0.0,
                p("J_zz"),
            ),
            b: p("b"),
            c: p("c"),
            s: p("S"),
            v_e: p("v_e"),
            rho: standard_atmosphere(p("h_e")).density,
            theta_e: p("Theta_e"),
            psi_e: p("Psi_e"),
            lat_e: p("lat_e"),
            g_ned: Vector3::new(g.g_delta, 0.0, g.g_c),
            r,
            d: names.iter().map(|n| (*n, p(n))).collect(),
        }
    }

    /// Gravity in body axes at 3-2-1 angles (psi, theta, phi) from the local horizon,
    /// the product C1(phi) C2(theta) C3(psi) written out.
    fn gravity_body(&self, psi: f64, theta: f64, phi: f64) -> Vector3<f64> {
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = psi.sin_cos();
        let [gn, _, gd] = [self.g_ned.x, self.g_ned.y, self.g_ned.z];
        Vector3::new(
            ct * cp * gn - st * gd,
            (sf * st * cp - cf * sp) * gn + sf * ct * gd,
            (cf * st * cp + sf * sp) * gn + cf * ct * gd,
        )
    }

    /// Rates of (P, Q, R) and (alpha, beta, u) for body rates w, flow state (alpha,
    /// beta, u), gravity `g_body` in body axes and control torque `torque`.
    /// Euler's equations J w' = M - w x J w are solved with J's inverse (not eq. 13.180).
    fn rates(
        &self,
        w: Vector3<f64>,
        flow: [f64; 3],
        g_body: Vector3<f64>,
        torque: Vector3<f64>,
    ) -> (Vector3<f64>, [f64; 3]) {
        let d = |n: &str| self.d[n];
        let [alpha, beta, u] = flow;
        let v = self.v_e * (1.0 + u);
        let qs = 0.5 * self.rho * v * v * self.s;
        let (kb, kc) = (self.b / (2.0 * v), self.c / (2.0 * v));
        let dg = g_body - self.gravity_body(self.psi_e, self.theta_e, 0.0);
        let mv = self.m * self.v_e;
        let omega = EARTH_ROTATION_RATE;
        // Table 13.11's Earth-rate and curvature terms.
        let alpha_u = 2.0 * self.v_e / self.r + 2.0 * omega * self.lat_e.cos() * self.psi_e.sin();
        let beta_beta = self.v_e / self.r * self.theta_e.cos().powi(2) * self.psi_e.cos() * self.lat_e.tan()
            + 2.0 * omega * self.lat_e.cos() * self.theta_e.sin() * self.psi_e.sin();
        // mv alpha' = qS [Cz_u u + Cz_alpha alpha + c/2v (Cz_alphadot alpha' + Cz_q Q)] + m dg_z + mv (Q + alpha_u u).
        let numerator = qs * (d("Cz_u") * u + d("Cz_alpha") * alpha + kc * d("Cz_q") * w.y)
            + self.m * dg.z
            + mv * (w.y + alpha_u * u);
        let alpha_dot = numerator / (mv - qs * kc * d("Cz_alphadot"));
        let u_dot = (qs * (d("Cx_u") * u + d("Cx_alpha") * alpha) + self.m * dg.x) / mv;
        let beta_dot = -w.z
            + beta_beta * beta
            + (qs * (d("Cy_beta") * beta + kb * (d("Cy_p") * w.x + d("Cy_r") * w.z)) + self.m * dg.y) / mv;
        let moment = Vector3::new(
            qs * self.b * (d("Cl_beta") * beta + kb * (d("Cl_p") * w.x + d("Cl_r") * w.z)),
            qs * self.c * (d("Cm_alpha") * alpha + kc * (d("Cm_q") * w.y + d("Cm_alphadot") * alpha_dot)),
            qs * self.b * (d("Cn_beta") * beta + kb * (d("Cn_p") * w.x + d("Cn_r") * w.z)),
        ) + torque;
        let w_dot = self.j.try_inverse().unwrap() * (moment - w.cross(&(self.j * w)));
        (w_dot, [alpha_dot, beta_dot, u_dot])
    }

    /// The Euler-angle formulation: x = (P, Q, R, phi, theta, psi, alpha, beta, u) with
    /// angles from the local horizon. `listing_phi_dot` uses Table 13.11's
    /// phi' = P + (Q sin phi + R cos phi)/cos theta instead of eq. 13.65.
    fn euler_rhs(&self, x: &[f64; 9], listing_phi_dot: bool) -> [f64; 9] {
        let [p, q, r, phi, theta, psi, alpha, beta, u] = *x;
        let (w_dot, flow_dot) = self.rates(
            Vector3::new(p, q, r),
            [alpha, beta, u],
            self.gravity_body(psi, theta, phi),
            Vector3::zeros(),
        );
        let (sf, cf) = phi.sin_cos();
        let yaw_like = (q * sf + r * cf) / theta.cos();
        let phi_dot = if listing_phi_dot {
            p + yaw_like
        } else {
            p + yaw_like * theta.sin()
        };
        [
            w_dot.x,
            w_dot.y,
            w_dot.z,
            phi_dot,
            q * cf - r * sf,
            yaw_like,
            flow_dot[0],
            flow_dot[1],
            flow_dot[2],
        ]
    }

    /// The rotation-matrix formulation: x = (P, Q, R, C row by row, alpha, beta, u) with C
    /// from the local horizon to body axes, C' = -[w x] C.
    fn dcm_rhs(&self, x: &[f64; 15]) -> [f64; 15] {
        let w = Vector3::new(x[0], x[1], x[2]);
        let dcm = Matrix3::from_row_slice(&x[3..12]);
        let (w_dot, flow_dot) = self.rates(w, [x[12], x[13], x[14]], dcm * self.g_ned, Vector3::zeros());
        let dcm_dot = -w.cross_matrix() * dcm;
        let mut out = [0.0; 15];
        out[..3].copy_from_slice(w_dot.as_slice());
        for i in 0..3 {
            for k in 0..3 {
                out[3 + 3 * i + k] = dcm_dot[(i, k)];
            }
        }
        out[12..].copy_from_slice(&flow_dot);
        out
    }
}

/// Cash-Karp 5(4) with error control on every component against
/// `rtol |x| + atol`: a different integrator from the library's DP5(4).
fn integrate<const N: usize>(
    f: &dyn Fn(&[f64; N]) -> [f64; N],
    x0: [f64; N],
    t_end: f64,
    rtol: f64,
    atol: f64,
) -> [f64; N] {
    const A: [[f64; 5]; 6] = [
        [0.0; 5],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
        [3.0 / 10.0, -9.0 / 10.0, 6.0 / 5.0, 0.0, 0.0],
        [-11.0 / 54.0, 5.0 / 2.0, -70.0 / 27.0, 35.0 / 27.0, 0.0],
        [
            1631.0 / 55296.0,
            175.0 / 512.0,
            575.0 / 13824.0,
            44275.0 / 110592.0,
            253.0 / 4096.0,
        ],
    ];
    const B5: [f64; 6] = [37.0 / 378.0, 0.0, 250.0 / 621.0, 125.0 / 594.0, 0.0, 512.0 / 1771.0];
    const B4: [f64; 6] = [
        2825.0 / 27648.0,
        0.0,
        18575.0 / 48384.0,
        13525.0 / 55296.0,
        277.0 / 14336.0,
        1.0 / 4.0,
    ];
    let (mut t, mut x, mut h): (f64, [f64; N], f64) = (0.0, x0, 1e-3);
    while t < t_end {
        h = h.min(t_end - t);
        let mut k = [[0.0; N]; 6];
        for s in 0..6 {
            let mut xs = x;
            for (i, xi) in xs.iter_mut().enumerate() {
                *xi += h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
            }
            k[s] = f(&xs);
        }
        let mut x_new = x;
        let mut err: f64 = 0.0;
        for i in 0..N {
            let high: f64 = (0..6).map(|s| B5[s] * k[s][i]).sum();
            let low: f64 = (0..6).map(|s| B4[s] * k[s][i]).sum();
            x_new[i] = x[i] + h * high;
            err = err.max((h * (high - low)).abs() / (rtol * x_new[i].abs().max(x[i].abs()) + atol));
        }
        if err <= 1.0 {
            t += h;
            x = x_new;
        }
        h *= (0.9 * err.powf(-0.2)).clamp(0.2, 5.0);
    }
    x
}

/// The column `name` of a trajectory.
fn col(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The largest |value| of `c` over the rows whose time lies in [from, to].
fn peak(t: &[f64], c: &[f64], from: f64, to: f64) -> f64 {
    t.iter()
        .zip(c)
        .filter(|(t, _)| **t >= from && **t <= to)
        .map(|(_, v)| v.abs())
        .fold(0.0, f64::max)
}

/// Times of the local extrema of `c` (sign changes of its increments).
fn extrema(t: &[f64], c: &[f64]) -> Vec<f64> {
    (1..c.len() - 1)
        .filter(|&i| (c[i] - c[i - 1]) * (c[i + 1] - c[i]) < 0.0)
        .map(|i| t[i])
        .collect()
}

#[test]
fn defaults_and_the_scenario_are_the_printed_data_of_ex13_12() {
    let s = ex13_12();
    let d = s.model.description;
    let p = |n: &str| parameter(&s, n);
    // F-94 lateral data (Exercise 13.14) and the example's longitudinal data.
    for (name, printed) in [
        ("m", 6178.15),
        ("J_xx", 15_004.5),
        ("J_xz", 455.75),
        ("J_zz", 50_066.26),
        ("J_yy", 36_110.67),
        ("b", 11.37),
        ("c", 1.95),
        ("S", 22.22),
        ("Cn_beta", 0.1),
        ("Cn_r", -0.134),
        ("Cy_beta", -0.546),
        ("Cy_r", 0.287),
        ("Cl_p", -0.39),
        ("Cl_beta", -0.0654),
        ("Cl_r", 0.043),
        ("Cm_alpha", -0.44),
        ("Cz_alpha", -5.287),
        ("Cz_u", -0.185),
        ("Cx_alpha", 0.0),
        ("Cx_u", -0.0426),
        ("h_e", 0.0),
        ("Theta_e", 0.0),
    ] {
        assert_eq!(p(name), printed, "{name}");
    }
    assert!((p("lat_e") - 45.0 * DEG).abs() < 1e-15 && (p("Psi_e") - 45.0 * DEG).abs() < 1e-15);
    // The rate derivatives are printed times c/(2 v_e).
    let chord_time = p("c") / (2.0 * p("v_e"));
    for (name, printed) in [
        ("Cm_q", -0.0305),
        ("Cm_alphadot", -0.0159),
        ("Cz_q", -0.01055),
        ("Cz_alphadot", -0.0055),
    ] {
        assert!((chord_time * p(name) - printed).abs() < 1e-15, "{name}");
    }
    // lt = 5.64 m gives the normal-force rate derivatives from the moment ones: Cz = (c/lt) Cm.
    let c_over_lt = p("c") / 5.64;
    assert!((c_over_lt * -0.0305 - -0.01055).abs() < 5e-6 && (c_over_lt * -0.0159 - -0.0055).abs() < 5e-5);
    // M = 0.797 at sea level, and the equilibrium lift coefficient CL = m g / (q S): the
    // data give 0.0605; with the listing's gravity(rm + h0, delta) at the equatorial radius,
    // g_c = 9.790 m/s^2, it is 0.0604 (0.0605 would need g = 9.795-9.811 m/s^2, as the
    // standard 9.80665 or the effective sea-level gravity at 45 deg, 9.806, give).
    assert!((SEA_LEVEL_SPEED_OF_SOUND - standard_atmosphere(0.0).speed_of_sound).abs() < 1e-12);
    let mut plant = attitude::scenario::initial_plant(&s).unwrap();
    let y = support::outputs(plant.as_mut());
    let mach = y[support::output_index(plant.as_ref(), "mach")];
    assert!((mach - 0.797).abs() < 1e-12, "M = {mach}");
    let q_bar = y[support::output_index(plant.as_ref(), "q_bar")];
    let g = Airplane::of(&s).g_ned.norm();
    let cl = p("m") * g / (q_bar * p("S"));
    assert!(
        (g - 9.7903).abs() < 1e-4 && (cl - 0.06042).abs() < 1e-5 && ((cl - 0.0605) / 0.0605).abs() < 2e-3,
        "g = {g}, CL = {cl}"
    );
    // The model's defaults are the example: its default experiment is Ex. 13.12.
    assert_eq!(s.parameters, d.default_parameters());
    assert_eq!(s.initial_state(), d.default_state());
    assert_eq!(s.initial_state()[0], 0.5);
    assert_eq!(s.equilibrium_state.iter().sum::<f64>(), 1.0, "the trim has only q4 = 1");
    assert_eq!(d.default_experiment.stop_time, 180.0);
}

#[test]
fn phase_a_holds_roll_yaw_and_sideslip_decay_while_the_longitudinal_motion_stays_put() {
    let mut s = ex13_12();
    s.set_stop_time(10.0).unwrap();
    s.set_output_interval(0.01).unwrap();
    let tr = run(&s).unwrap();
    let t = col(&tr, "time");
    let (p, r, beta) = (col(&tr, "P"), col(&tr, "R"), col(&tr, "beta"));
    // (a) "the roll rate, yaw rate, and sideslip angle undergo a rapidly decaying
    // oscillation": each swings back and forth (the Dutch roll, period 1.3 s) ...
    for (name, c) in [("P", &p), ("R", &r), ("beta", &beta)] {
        let turns = extrema(&t, c);
        assert!(turns.len() >= 12, "{name} has {} extrema in 10 s", turns.len());
        let periods: Vec<f64> = turns.windows(3).map(|w| w[2] - w[0]).collect();
        assert!(
            periods.iter().skip(2).all(|p| (p - 1.32).abs() < 0.05),
            "{name} periods {periods:?}"
        );
    }
    // ... and dies out: the roll rate falls from 28.6 deg/s to below 1 % of that within
    // a second (roll subsidence), the oscillation of yaw rate and sideslip to below a
    // fifth within 5 s (Dutch roll, zeta omega = 0.44 1/s: e^-2.2 = 0.11).
    assert!(
        peak(&t, &p, 1.0, 10.0) < 0.01 * 0.5,
        "P after 1 s: {}",
        peak(&t, &p, 1.0, 10.0)
    );
    let swing = |c: &[f64], from: f64, to: f64| {
        let seg: Vec<f64> = t
            .iter()
            .zip(c)
            .filter(|(t, _)| **t >= from && **t <= to)
            .map(|(_, v)| *v)
            .collect();
        seg.iter().copied().fold(f64::MIN, f64::max) - seg.iter().copied().fold(f64::MAX, f64::min)
    };
    for (name, c) in [("R", &r), ("beta", &beta)] {
        let (early, late) = (swing(c, 0.0, 2.0), swing(c, 5.0, 7.0));
        assert!(
            late < 0.2 * early,
            "{name}: swing {early:e} in 0-2 s, {late:e} in 5-7 s"
        );
    }
    // "the speed, pitch angle, pitch rate, and angle of attack are unchanged": on the
    // scales of Figs. 13.30-13.32 (u to 1.2, Theta to 220 deg, Q to 15 deg/s, alpha
    // to 1.2 deg) they do not move: u < 0.05 %, Theta < 0.1 deg, Q < 0.02 deg/s, alpha < 0.005 deg.
    let (u, theta, q, alpha) = (col(&tr, "u"), col(&tr, "Theta"), col(&tr, "Q"), col(&tr, "alpha"));
    assert!(peak(&t, &u, 0.0, 10.0) < 5e-4, "u {}", peak(&t, &u, 0.0, 10.0));
    assert!(
        peak(&t, &theta, 0.0, 10.0) < 0.1 * DEG,
        "Theta {}",
        peak(&t, &theta, 0.0, 10.0) / DEG
    );
    assert!(
        peak(&t, &q, 0.0, 10.0) < 0.02 * DEG,
        "Q {}",
        peak(&t, &q, 0.0, 10.0) / DEG
    );
    assert!(
        peak(&t, &alpha, 0.0, 10.0) < 0.005 * DEG,
        "alpha {}",
        peak(&t, &alpha, 0.0, 10.0) / DEG
    );
    // "the bank and yaw angles increase": the roll rate's decay leaves the bank angle
    // near P(0) / |lambda_roll| of eq. 13.167, 2 v_e J_xx P(0) / (q S b^2 |Cl_p|) = 4.62 deg;
    // the heading then grows slowly and steadily in the gentle turn.
    let (phi, psi) = (col(&tr, "Phi"), col(&tr, "Psi"));
    let a = Airplane::of(&s);
    let q_s = 0.5 * a.rho * a.v_e * a.v_e * a.s;
    let phi_167 = 0.5 * 2.0 * a.v_e * a.j[(0, 0)] / (q_s * a.b * a.b * 0.39);
    assert!((phi_167 / DEG - 4.62).abs() < 0.01);
    let at = |c: &[f64], time: f64| c[(time / 0.01).round() as usize];
    assert!(
        phi.iter().all(|v| *v >= 0.0) && ((at(&phi, 2.0) - phi_167) / phi_167).abs() < 0.06,
        "Phi(2 s) = {} deg",
        at(&phi, 2.0) / DEG
    );
    for k in 2..10 {
        let (t0, t1) = (k as f64, k as f64 + 1.0);
        let rate = (at(&psi, t1) - at(&psi, t0)) / DEG;
        assert!(rate > 0.05 && rate < 0.3, "Psi grows by {rate} deg in [{t0}, {t1}] s");
    }
    assert!(at(&psi, 10.0) / DEG > 1.0);
    // With eq. 13.65 the bank angle itself then holds (within 0.2 deg over 2-10 s; the
    // stable spiral lets it decay over minutes). The chapter's slow increase of the bank
    // angle is its listing's phi' typo: see the test below.
    assert!(
        (at(&phi, 10.0) - at(&phi, 2.0)).abs() < 0.2 * DEG,
        "Phi {} -> {} deg",
        at(&phi, 2.0) / DEG,
        at(&phi, 10.0) / DEG
    );
}

#[test]
fn phase_a_equals_an_euler_angle_integration_of_eq_13_65() {
    let mut s = ex13_12();
    s.set_stop_time(10.0).unwrap();
    s.set_output_interval(1.0).unwrap();
    s.set_tolerance(1e-12).unwrap();
    let tr = run(&s).unwrap();
    let a = Airplane::of(&s);
    let x0 = [0.5, 0.0, 0.0, 0.0, a.theta_e, a.psi_e, 0.0, 0.0, 0.0];
    let reference = integrate(&|x| a.euler_rhs(x, false), x0, 10.0, 1e-13, 1e-15);
    let last = tr.rows.len() - 1;
    let model = |n: &str| col(&tr, n)[last];
    let pairs = [
        ("P", model("P"), reference[0]),
        ("Q", model("Q"), reference[1]),
        ("R", model("R"), reference[2]),
        ("Phi", model("Phi"), reference[3]),
        ("Theta", model("Theta"), reference[4] - a.theta_e),
        ("Psi", model("Psi"), reference[5] - a.psi_e),
        ("alpha", model("alpha"), reference[6]),
        ("beta", model("beta"), reference[7]),
        ("u", model("u"), reference[8]),
    ];
    for (name, ours, theirs) in pairs {
        // Relative to the variable, or to its range over the run where it sits near zero.
        let range = peak(&col(&tr, "time"), &col(&tr, name), 0.0, 10.0);
        assert!(
            (ours - theirs).abs() < 1e-8 * theirs.abs().max(0.1 * range),
            "{name}: {ours:e} vs {theirs:e}"
        );
    }
}

#[test]
fn the_whole_run_equals_a_rotation_matrix_integration() {
    let mut s = ex13_12();
    s.set_output_interval(10.0).unwrap();
    s.set_tolerance(1e-12).unwrap();
    let tr = run(&s).unwrap();
    let a = Airplane::of(&s);
    let c_e = attitude::kinematics::dcm_from_euler321(a.psi_e, a.theta_e, 0.0);
    let mut x0 = [0.0; 15];
    x0[0] = 0.5;
    x0[3..12].copy_from_slice(c_e.transpose().as_slice());
    let x = integrate(&|x| a.dcm_rhs(x), x0, 180.0, 1e-13, 1e-15);
    let last = tr.rows.len() - 1;
    let model = |n: &str| col(&tr, n)[last];
    // The body-to-trim rotation of the reference against the model's quaternion.
    let dcm = Matrix3::from_row_slice(&x[3..12]);
    let relative = dcm * c_e.transpose();
    let q = [model("q1"), model("q2"), model("q3"), model("q4")];
    let ours = attitude::kinematics::dcm_from_quaternion(&q);
    assert!(
        (ours - relative).abs().max() < 1e-8,
        "attitude differs by {:e}",
        (ours - relative).abs().max()
    );
    for (i, name) in ["P", "Q", "R"].iter().enumerate() {
        assert!(
            (model(name) - x[i]).abs() < 1e-8 * 0.5,
            "{name}: {} vs {}",
            model(name),
            x[i]
        );
    }
    for (i, name) in ["alpha", "beta", "u"].iter().enumerate() {
        let range = peak(&col(&tr, "time"), &col(&tr, name), 0.0, 180.0);
        assert!(
            (model(name) - x[12 + i]).abs() < 1e-8 * range,
            "{name}: {} vs {}",
            model(name),
            x[12 + i]
        );
    }
}

#[test]
fn the_chapters_growing_bank_and_later_phases_come_from_the_listings_phi_dot() {
    let s = ex13_12();
    let a = Airplane::of(&s);
    let x0 = [0.5, 0.0, 0.0, 0.0, a.theta_e, a.psi_e, 0.0, 0.0, 0.0];
    // Over phase (a), Table 13.11's phi' = P + (Q sin phi + R cos phi)/cos(theta) adds
    // the heading rate to the bank rate: the bank angle grows with the heading.
    let ours = |t| integrate(&|x| a.euler_rhs(x, false), x0, t, 1e-11, 1e-13);
    let listing = |t| integrate(&|x| a.euler_rhs(x, true), x0, t, 1e-11, 1e-13);
    let (ours_2, ours_10, listing_2, listing_10) = (ours(2.0), ours(10.0), listing(2.0), listing(10.0));
    let bank_rise = listing_10[3] - listing_2[3];
    let heading_rise = listing_10[5] - listing_2[5];
    assert!(
        bank_rise > 0.5 * DEG && (bank_rise - heading_rise).abs() < 0.3 * heading_rise,
        "bank +{} deg, heading +{} deg",
        bank_rise / DEG,
        heading_rise / DEG
    );
    assert!((ours_10[3] - ours_2[3]).abs() < 0.2 * DEG);
    // Linearised at the trim, that feedback from yaw rate to bank (through gravity's side
    // force back into sideslip and yaw) turns the stable spiral into a divergence.
    let spiral = |listing_phi_dot: bool| {
        let x = [0.0, 0.0, 0.0, 0.0, a.theta_e, a.psi_e, 0.0, 0.0, 0.0];
        let jac = DMatrix::from_fn(9, 9, |i, j| {
            let h = 1e-7;
            let (mut up, mut down) = (x, x);
            up[j] += h;
            down[j] -= h;
            (a.euler_rhs(&up, listing_phi_dot)[i] - a.euler_rhs(&down, listing_phi_dot)[i]) / (2.0 * h)
        });
        // The real root of smallest nonzero magnitude (the heading root is ~0).
        jac.complex_eigenvalues()
            .iter()
            .filter(|l| l.im == 0.0 && l.re.abs() > 1e-6)
            .map(|l| l.re)
            .min_by(|x, y| x.abs().total_cmp(&y.abs()))
            .unwrap()
    };
    let (ours_spiral, listing_spiral) = (spiral(false), spiral(true));
    assert!(
        ours_spiral < 0.0 && (ours_spiral + 0.00402).abs() < 2e-5,
        "spiral root with eq. 13.65: {ours_spiral}"
    );
    assert!(
        (listing_spiral - 0.0314).abs() < 1e-3,
        "spiral root with the listing's phi': {listing_spiral}"
    );
    // So with the listing's phi' the airplane spirals into a dive, the chapter's phases
    // (b)-(c): by 100 s banked past 90 deg, nose 30 deg down and 20 % faster; with
    // eq. 13.65 it flies a gentle turn (the scenario's 180 s: bank below 5 deg, pitch
    // within 0.2 deg, speed within 0.2 %).
    let dive = integrate(&|x| a.euler_rhs(x, true), x0, 100.0, 1e-10, 1e-12);
    assert!(
        dive[3] > 90.0 * DEG && dive[4] < -30.0 * DEG && dive[8] > 0.2,
        "bank {} deg, pitch {} deg, u {}",
        dive[3] / DEG,
        dive[4] / DEG,
        dive[8]
    );
    let mut scenario = ex13_12();
    scenario.set_output_interval(1.0).unwrap();
    let tr = run(&scenario).unwrap();
    let t = col(&tr, "time");
    assert!(peak(&t, &col(&tr, "Phi"), 0.0, 180.0) < 5.0 * DEG && peak(&t, &col(&tr, "Theta"), 0.0, 180.0) < 0.2 * DEG);
    assert!(peak(&t, &col(&tr, "u"), 0.0, 180.0) < 2e-3);
}

#[test]
fn without_aerodynamic_torques_energy_and_angular_momentum_are_conserved() {
    // Eq. 13.180 is Euler's equations for the tensor with product J_xz: with every
    // derivative zero there is no torque, so T_rot, |H| and H in a fixed frame stay constant.
    let mut plant = create_plant("InertiaCoupledAircraft").unwrap().unwrap();
    let derivatives: Vec<&str> = plant
        .description()
        .parameters
        .iter()
        .map(|v| v.name)
        .filter(|n| n.starts_with('C') && n.contains('_'))
        .collect();
    assert_eq!(derivatives.len(), 18);
    for name in derivatives {
        plant.set_by_name(name, 0.0).unwrap();
    }
    plant
        .set_state(&[0.5, 0.2, -0.3, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        .unwrap();
    plant
        .set_method(attitude::integrator::Method::Dopri5 { rtol: 1e-12 })
        .unwrap();
    let [it, ix, iy, iz] = ["T_rot", "H_x", "H_y", "H_z"].map(|n| support::output_index(plant.as_ref(), n));
    let inertial = |plant: &mut Box<dyn attitude::Linearize>| {
        let y = support::outputs(plant.as_mut());
        let x = plant.state();
        let c = attitude::kinematics::dcm_from_quaternion(&[x[3], x[4], x[5], x[6]]);
        (y[it], c.transpose() * Vector3::new(y[ix], y[iy], y[iz]))
    };
    let (t0, h0) = inertial(&mut plant);
    // By hand: J w = (15004.5 0.5 + 455.75 0.3, 36110.67 0.2, -50066.26 0.3 - 455.75 0.5).
    assert!(
        (h0.x - 7638.975).abs() < 1e-9 && (h0.z + 15247.753).abs() < 1e-9,
        "{h0}"
    );
    for k in 1..=30 {
        plant.advance_to(k as f64).unwrap();
        let (t, h) = inertial(&mut plant);
        assert!(
            ((t - t0) / t0).abs() < 1e-10 && (h - h0).norm() / h0.norm() < 1e-10,
            "t = {k} s: T {t} vs {t0}, H {h} vs {h0}"
        );
    }
}

#[test]
fn modes_at_the_trim_are_the_f94s_lateral_and_longitudinal_modes() {
    let s = ex13_12();
    let mut plant = equilibrium_plant(&s).unwrap();
    let modes = attitude::analysis::modes::analyse(plant.as_mut(), None).unwrap().modes;
    let named = |name: &str| {
        let found: Vec<_> = modes.iter().filter(|m| m.name == Some(name)).collect();
        assert_eq!(found.len(), 1, "{name}: {modes:?}");
        found[0].clone()
    };
    let (roll, dutch, spiral) = (named("roll subsidence"), named("Dutch roll"), named("spiral"));
    let (short, phugoid) = (named("short period"), named("phugoid"));
    // The two zero roots: a turn about the gravity vector, and the quaternion's norm
    // (which the eigenvector cannot tell apart from it).
    assert_eq!(
        modes
            .iter()
            .filter(|m| m.name == Some("heading") && m.omega_n < 1e-9)
            .count(),
        2,
        "{modes:?}"
    );
    assert_eq!(modes.len(), 7);
    // At the trim the longitudinal states (Q, q2, alpha, u) and the lateral ones (P, R,
    // q1, q3, beta) decouple, but for g_delta's and the Earth rate's terms below 1e-4.
    let a = plant.linearize().unwrap().a;
    let (lon, lat) = ([1, 4, 7, 9], [0, 2, 3, 5, 8]);
    for (rows, cols) in [(&lon[..], &lat[..]), (&lat[..], &lon[..])] {
        for &i in rows {
            for &j in cols {
                assert!(a[(i, j)].abs() < 1e-4, "A[{i}][{j}] = {:e}", a[(i, j)]);
            }
        }
    }
    // The chapter's lateral approximations at this flight point.
    let a = Airplane::of(&s);
    let (jxx, jzz) = (a.j[(0, 0)], a.j[(2, 2)]);
    let q_s = 0.5 * a.rho * a.v_e * a.v_e * a.s;
    let d = |n: &str| a.d[n];
    // Roll subsidence (13.166): lambda = q S b^2 Cl_p / (2 v_e J_xx) = -6.20 1/s; full model -6.28.
    let roll_166 = q_s * a.b * a.b * d("Cl_p") / (2.0 * a.v_e * jxx);
    assert!((roll_166 + 6.2014).abs() < 1e-3 && roll.im == 0.0, "{roll_166}");
    assert!(
        ((roll.re - roll_166) / roll_166).abs() < 0.02,
        "{} vs {roll_166}",
        roll.re
    );
    // Dutch roll (13.169): omega = sqrt(q S b Cn_beta / J_zz) = 4.768 rad/s; full 4.780.
    let omega_169 = (q_s * a.b * d("Cn_beta") / jzz).sqrt();
    assert!(
        (omega_169 - 4.768).abs() < 1e-3 && ((dutch.omega_n - omega_169) / omega_169).abs() < 0.01,
        "{} vs {omega_169}",
        dutch.omega_n
    );
    // Its damping (13.170, from 13.168: 2 zeta omega = -q S b^2 Cn_r / (2 v_e J_zz), that is
    // zeta = -Cn_r sqrt(rho S b^3 / (32 J_zz Cn_beta))) is 0.067; the full model's 0.092
    // adds the side force's damping Cy_beta, which 13.168 leaves out.
    let zeta_170 = -d("Cn_r") * (a.rho * a.s * a.b.powi(3) / (32.0 * jzz * d("Cn_beta"))).sqrt();
    assert!(
        (zeta_170 - 0.0670).abs() < 1e-3 && dutch.zeta.unwrap() > zeta_170 && dutch.zeta.unwrap() < 1.5 * zeta_170,
        "{:?} vs {zeta_170}",
        dutch.zeta
    );
    // Spiral criterion (13.173): Cl_beta Cn_r - Cn_beta Cl_r = 0.00446 > 0, so the spiral is stable.
    let criterion = d("Cl_beta") * d("Cn_r") - d("Cn_beta") * d("Cl_r");
    assert!(
        (criterion - 0.004464).abs() < 1e-6 && spiral.re < 0.0 && spiral.re > -0.01,
        "{spiral:?}"
    );
    // The longitudinal pair: a short period faster than the Dutch roll and a slow phugoid.
    assert!(
        short.omega_n > 4.0 && short.zeta.unwrap() > 0.3 && phugoid.omega_n < 0.1 && phugoid.zeta.unwrap() > 0.0,
        "{short:?} {phugoid:?}"
    );
}

#[test]
fn the_quaternion_norm_changes_nothing_and_bad_parameters_are_refused() {
    let mut plant = create_plant("InertiaCoupledAircraft").unwrap().unwrap();
    let mut x = [0.3, 0.1, -0.2, 0.1, -0.2, 0.3, 0.9, 0.01, -0.02, 0.05];
    let mut dx = [0.0; 10];
    plant.set_state(&x).unwrap();
    plant.derivatives(&mut dx).unwrap();
    let y = support::outputs(plant.as_mut());
    x[3..7].iter_mut().for_each(|v| *v *= 1.5);
    let mut dx_scaled = [0.0; 10];
    plant.set_state(&x).unwrap();
    plant.derivatives(&mut dx_scaled).unwrap();
    let y_scaled = support::outputs(plant.as_mut());
    for i in (0..3).chain(7..10) {
        assert!((dx[i] - dx_scaled[i]).abs() < 1e-12 * dx[i].abs().max(1e-6), "{i}");
    }
    for i in 0..y.len() {
        assert!((y[i] - y_scaled[i]).abs() < 1e-12 * y[i].abs().max(1.0), "output {i}");
    }
    for (name, value) in [("m", 0.0), ("v_e", 0.0), ("J_xz", 30_000.0), ("Theta_e", 0.5 * PI)] {
        let mut plant = create_plant("InertiaCoupledAircraft").unwrap().unwrap();
        plant.set_by_name(name, value).unwrap();
        let err = plant.apply_parameters().unwrap_err().to_string();
        assert!(err.contains(name), "{name}: {err}");
    }
}

#[test]
fn a_speed_disturbance_that_leaves_no_forward_speed_is_refused() {
    // u = -2 is v = -v_e: accepted, it flew backwards through the aerodynamic terms.
    for u in [-1.0, -2.0, -1e6] {
        let mut plant = create_plant("InertiaCoupledAircraft").unwrap().unwrap();
        let mut x = plant.state().to_vec();
        x[attitude::models::inertia_coupled_aircraft::state::u] = u;
        let err = plant.set_state(&x).unwrap_err().to_string();
        assert!(err.contains("forward speed"), "{err}");
    }
}
