//! ReactionWheelSpacecraft against independent references: conservation of the
//! total inertial angular momentum (with the wheels driven, saturating and with
//! friction), energy, a single-axis closed form, a mass-matrix integration written
//! out separately, unused wheel slots, axis checks and the command line.

mod support;

use std::process::Command;

use attitude::csv::read_csv;
use attitude::kinematics::dcm_from_quaternion;
use attitude::models::reaction_wheel_spacecraft::{SATURATION_BAND, state};
use attitude::scenario::{Scenario, Trajectory, builtin, initial_plant, run};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use support::reference::integrate;
use support::rel;

fn rw_spinup() -> Scenario {
    Scenario::from_toml(builtin("rw_spinup").unwrap()).unwrap()
}

fn column(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// Largest distance of the reference-frame angular momentum from its start, relative
/// to its magnitude.
fn momentum_drift(tr: &Trajectory) -> f64 {
    let h: Vec<Vec<f64>> = ["H_ref_x", "H_ref_y", "H_ref_z"]
        .iter()
        .map(|n| column(tr, n))
        .collect();
    let h0 = Vector3::new(h[0][0], h[1][0], h[2][0]);
    (0..h[0].len())
        .map(|k| (Vector3::new(h[0][k], h[1][k], h[2][k]) - h0).norm() / h0.norm())
        .fold(0.0, f64::max)
}

#[test]
fn rw_spinup_keeps_the_inertial_momentum_while_wheels_drive_saturate_and_rub() {
    let tr = run(&rw_spinup()).unwrap();
    let drift = momentum_drift(&tr);
    let h_norm = column(&tr, "H_norm");
    println!("|H| = {} N m s, largest drift of H_ref {drift:e} of it", h_norm[0]);
    // The momentum bias: wheel 1 at -300 rad/s with Jw = 0.05 kg m^2 and the body at rest.
    assert_eq!(h_norm[0], 15.0);
    assert_eq!(column(&tr, "H_ref_x")[0], -15.0);
    assert!(drift < 1e-10);
    assert!(h_norm.iter().all(|v| rel(*v, 15.0) < 1e-10));
}

#[test]
fn rw_spinup_body_counter_rotates_and_the_wheel_saturates_for_30_s() {
    let s = rw_spinup();
    let tr = run(&s).unwrap();
    let (t, wx, big_omega) = (column(&tr, "time"), column(&tr, "omega_x"), column(&tr, "Omega_1"));
    let (sat, applied, h1) = (
        column(&tr, "saturated_1"),
        column(&tr, "u_applied_1"),
        column(&tr, "h_1"),
    );
    let hx = column(&tr, "H_x");
    // The body takes the wheel's momentum: J_xx omega_x + h_1 = H_x (-15 N m s about x,
    // body and reference frame alike for a rotation about x).
    for k in 0..t.len() {
        assert!((4000.0 * wx[k] + h1[k] - hx[k]).abs() < 1e-9);
    }
    // Spin-up: while the motor drives wheel 1 forward the body turns the other way.
    let start = t.iter().position(|&v| v >= 89.5).unwrap();
    assert!(
        wx[..start].windows(2).all(|w| w[1] < w[0]),
        "omega_x falls as the wheel speeds up"
    );
    // Saturation: the flag rises once, at about 90 s (friction delays the 89.4 s of a
    // frictionless spin-up), and falls half a second after the torque reverses at
    // 120 s, when the wheel has left the band below its limit.
    let on: Vec<f64> = (0..t.len()).filter(|&k| sat[k] == 1.0).map(|k| t[k]).collect();
    assert!(sat.iter().all(|v| *v == 0.0 || *v == 1.0));
    let (first, last) = (on[0], *on.last().unwrap());
    println!(
        "saturated from {first} s to {last} s; omega_x then {} deg/s",
        wx[start].to_degrees()
    );
    assert!((first - 90.0).abs() < 0.5 && (last - 120.5).abs() < 0.2);
    assert_eq!(
        on.len(),
        ((last - first) / 0.1).round() as usize + 1,
        "the flag stays up in between"
    );
    // At the limit the motor's torque fades and the wheel holds just under the limit:
    // the torque left balances the friction c Omega (2e-5 x 600 = 0.012 N m).
    let limit = 600.0;
    assert!(big_omega.iter().all(|v| *v <= limit));
    let k = t.iter().position(|&v| v == 110.0).unwrap();
    assert!(
        big_omega[k] > limit * (1.0 - SATURATION_BAND) && (applied[k] - 2e-5 * big_omega[k]).abs() < 1e-6,
        "{} rad/s, {} N m",
        big_omega[k],
        applied[k]
    );
    // The body rate holds while the wheel cannot take more momentum: over 15 s it
    // changes by less than it did every 0.01 s of the spin-up (u/J_xx = 1.25e-4 rad/s^2).
    let k95 = t.iter().position(|&v| v == 95.0).unwrap();
    assert!(
        (wx[k] - wx[k95]).abs() < 0.01 * 0.5 / 4000.0,
        "omega_x {} at 95 s, {} at 110 s",
        wx[k95],
        wx[k]
    );
    // Nearly back at rest after the torque reverses (within 1% of the peak rate: the
    // friction took some of the wheel's speed), about 77 deg from where it started.
    let last_row = tr.rows.last().unwrap();
    let w_end = Vector3::new(last_row[8], last_row[9], last_row[10]).norm();
    let roll_end = column(&tr, "phi_321").last().unwrap().to_degrees();
    println!(
        "at 240 s: |omega| {w_end:e} rad/s, roll {roll_end} deg, Omega_1 {} rad/s",
        big_omega.last().unwrap()
    );
    assert!(w_end < 0.01 * wx[k].abs() && (roll_end + 77.0).abs() < 1.0);
}

#[test]
fn saturation_costs_the_integrator_few_steps() {
    // The torque fades over a band instead of being switched off (a switch would hold
    // the wheel in a sliding mode on the limit, chattering between the motor and the
    // friction): the run through the saturation episode takes hardly more steps than
    // one where the limit is out of reach.
    let steps = |limit: f64| {
        let mut s = rw_spinup();
        s.set("Omega_max_1", limit).unwrap();
        let mut p = initial_plant(&s).unwrap();
        let mut t = 0.0;
        for change in s.schedule.iter().filter(|c| c.time > 0.0) {
            if change.time > t {
                p.advance_to(change.time).unwrap();
                t = change.time;
            }
            p.set_input(change.index, change.value).unwrap();
        }
        p.advance_to(s.stop_time).unwrap();
        p.stats()
    };
    let saturating = steps(600.0);
    let free = steps(5000.0);
    println!("with saturation {saturating:?}, without {free:?}");
    assert!(
        saturating.rejected <= free.rejected + 10,
        "{} rejected steps",
        saturating.rejected
    );
    assert!(
        saturating.accepted < free.accepted + 200,
        "{} accepted steps against {}",
        saturating.accepted,
        free.accepted
    );
}

#[test]
fn a_single_wheel_on_a_principal_axis_follows_the_closed_form() {
    // One wheel on x, no friction, constant torque u from rest: the body turns at
    // omega_x = -u t/J_xx and the wheel at Omega = u t (1/Jw + 1/J_xx), exactly.
    let mut s = rw_spinup();
    for (name, v) in [("n_wheels", 1.0), ("c_1", 0.0), ("Omega_1", 0.0), ("Omega_max_1", 1e4)] {
        s.set(name, v).unwrap();
    }
    s.schedule.clear();
    s.set("u_1", 0.3).unwrap();
    s.set_stop_time(50.0).unwrap();
    let tr = run(&s).unwrap();
    let (t, wx, big_omega, phi) = (
        column(&tr, "time"),
        column(&tr, "omega_x"),
        column(&tr, "Omega_1"),
        column(&tr, "phi_321"),
    );
    for k in 0..t.len() {
        assert!((wx[k] + 0.3 * t[k] / 4000.0).abs() < 1e-15 + 1e-12 * wx[k].abs());
        assert!((big_omega[k] - 0.3 * t[k] * (1.0 / 0.05 + 1.0 / 4000.0)).abs() < 1e-10 * big_omega[k].abs().max(1.0));
        // The roll angle is the integral: -u t^2/(2 J_xx).
        assert!((phi[k] + 0.3 * t[k] * t[k] / 8000.0).abs() < 1e-9);
    }
    assert!(
        column(&tr, "omega_y")
            .iter()
            .chain(&column(&tr, "omega_z"))
            .all(|v| *v == 0.0)
    );
}

/// A spinning, tumbling spacecraft with four wheels (the fourth skewed) and no motor
/// torque: the state for the energy tests.
fn free_gyrostat(friction: f64) -> Scenario {
    let mut s = rw_spinup();
    s.schedule.clear();
    s.set_stop_time(300.0).unwrap();
    s.set_output_interval(0.5).unwrap();
    for (name, v) in [
        ("n_wheels", 4.0),
        ("omega_x", 0.02),
        ("omega_y", -0.03),
        ("omega_z", 0.05),
        ("Omega_1", 200.0),
        ("Omega_2", -150.0),
        ("Omega_3", 50.0),
        ("Omega_4", 300.0),
    ] {
        s.set(name, v).unwrap();
    }
    for i in 1..=4 {
        s.set(&format!("c_{i}"), friction).unwrap();
    }
    s
}

#[test]
fn without_torque_or_friction_energy_and_momentum_are_constant() {
    let tr = run(&free_gyrostat(0.0)).unwrap();
    let t_rot = column(&tr, "T_rot");
    let worst_t = t_rot.iter().map(|v| rel(*v, t_rot[0])).fold(0.0, f64::max);
    let drift = momentum_drift(&tr);
    println!(
        "free gyrostat: T_rot {} J drifts {worst_t:e}, H_ref {drift:e}",
        t_rot[0]
    );
    assert!(worst_t < 1e-10 && drift < 1e-10);
    // It does tumble: the body rates change by far more than the drift.
    let wz = column(&tr, "omega_z");
    assert!(wz.iter().fold(0.0_f64, |a, v| a.max((v - wz[0]).abs())) > 1e-3);
}

#[test]
fn bearing_friction_dissipates_energy_and_keeps_momentum() {
    let tr = run(&free_gyrostat(1e-3)).unwrap();
    let t_rot = column(&tr, "T_rot");
    let rise = t_rot.windows(2).map(|w| (w[1] - w[0]) / w[0]).fold(f64::MIN, f64::max);
    let drift = momentum_drift(&tr);
    println!(
        "with friction: T_rot {} -> {} J, largest rise {rise:e}, H_ref drift {drift:e}",
        t_rot[0],
        t_rot.last().unwrap()
    );
    assert!(rise < 1e-10, "energy rose by {rise:e} in an output interval");
    assert!(*t_rot.last().unwrap() < 0.9 * t_rot[0]);
    assert!(drift < 1e-10);
}

#[test]
fn unused_wheel_slots_have_no_effect() {
    let base = rw_spinup();
    let reference = run(&base).unwrap();
    let mut other = base.clone();
    // Slot 4 is unused with n_wheels = 3: give it a non-unit axis, no inertia, a spin
    // and a torque.
    for (name, v) in [
        ("a4_x", 0.0),
        ("a4_y", 0.0),
        ("a4_z", 0.0),
        ("Jw_4", 0.0),
        ("c_4", 5.0),
        ("Omega_max_4", 1.0),
        ("Omega_4", 100.0),
        ("u_4", 2.0),
    ] {
        other.set(name, v).unwrap();
    }
    let changed = run(&other).unwrap();
    let skip = ["u_4", "Omega_4"].map(|n| reference.column_index(n).unwrap());
    for (a, b) in reference.rows.iter().zip(&changed.rows) {
        for i in (0..a.len()).filter(|i| !skip.contains(i)) {
            assert_eq!(
                a[i].to_bits(),
                b[i].to_bits(),
                "column {} changed",
                reference.columns[i].name
            );
        }
    }
    // The unused wheel's speed stays where it was set, and its outputs are zero.
    assert!(column(&changed, "Omega_4").iter().all(|v| *v == 100.0));
    assert!(
        ["h_4", "u_applied_4", "saturated_4"]
            .iter()
            .all(|n| column(&changed, n).iter().all(|v| *v == 0.0))
    );
    // With n_wheels = 2 the third slot is out of play as well, and the bias wheel 1 is
    // the same, so the x motion is unchanged while y and z differ.
    let mut two = base.clone();
    two.set("n_wheels", 2.0).unwrap();
    let mut two_changed = two.clone();
    for (name, v) in [
        ("a3_x", 0.6),
        ("a3_y", 0.0),
        ("a3_z", 0.8),
        ("Jw_3", 9.0),
        ("Omega_3", -50.0),
        ("u_3", 0.7),
    ] {
        two_changed.set(name, v).unwrap();
    }
    let (x, y) = (run(&two).unwrap(), run(&two_changed).unwrap());
    assert_eq!(
        column(&x, "omega_x").last().unwrap().to_bits(),
        column(&y, "omega_x").last().unwrap().to_bits()
    );
    assert_eq!(
        column(&x, "H_ref_z").last().unwrap().to_bits(),
        column(&y, "H_ref_z").last().unwrap().to_bits()
    );
}

#[test]
fn spin_axes_must_be_unit_vectors() {
    let mut p = attitude::models::create_plant("ReactionWheelSpacecraft")
        .unwrap()
        .unwrap();
    p.set_by_name("a2_x", 1.0).unwrap();
    let err = p.apply_parameters().unwrap_err().to_string();
    assert_eq!(
        err,
        "the spin axis of wheel 2 has length 1.414213562; it must be a unit vector"
    );
    // The model keeps the previous (valid) set and refuses to step with the pending one.
    assert!(p.step(0.1).is_err());
    // Within 1e-6 of unit length an axis is accepted (and normalised): |(0.6, 0.8000004)|
    // is 1 + 3.2e-7, as an axis typed to six digits may be.
    p.set_by_name("a2_x", 0.6).unwrap();
    p.set_by_name("a2_y", 0.800_000_4).unwrap();
    p.apply_parameters().unwrap();
    p.step(0.1).unwrap();
    // n_wheels is an integer from 1 to 4.
    let d = p.description();
    let (_, i) = d.find("n_wheels").unwrap();
    assert_eq!(
        p.set_parameter(i, 5.0).unwrap_err().to_string(),
        "the value 5 for n_wheels is outside the range [1, 4]"
    );
    assert_eq!(
        p.set_parameter(i, 2.5).unwrap_err().to_string(),
        "the value 2.5 for n_wheels is not a 32-bit integer"
    );
}

#[test]
fn the_command_line_takes_n_wheels_and_prints_the_saturation_flags() {
    let attitude = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_attitude"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (ok, out, err) = attitude(&[
        "run",
        "rw_spinup",
        "--set",
        "n_wheels=2",
        "--set",
        "Omega_max_1=400",
        "--output-interval",
        "1",
        "--csv",
        "-",
    ]);
    assert!(ok, "{err}");
    let (names, rows) = read_csv(&out).unwrap();
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    // The flags print as 0 and 1; wheel 1 now saturates at 400 rad/s (about 69 s), and
    // the unused wheel 3 neither moves nor reports anything.
    let sat: Vec<f64> = rows.iter().map(|r| r[col("saturated_1")]).collect();
    assert!(sat.iter().all(|v| *v == 0.0 || *v == 1.0) && sat.contains(&1.0));
    let first = rows.iter().find(|r| r[col("saturated_1")] == 1.0).unwrap()[0];
    assert!((first - 70.0).abs() <= 1.0, "saturated from {first} s");
    assert!(
        rows.iter()
            .all(|r| r[col("h_3")] == 0.0 && r[col("saturated_3")] == 0.0 && r[col("Omega_3")] == 0.0)
    );
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "n_wheels=5"]);
    assert!(!ok && err.contains("n_wheels") && err.contains("[1, 4]"), "{err}");
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "n_wheels=1.5"]);
    assert!(!ok && err.contains("integer"), "{err}");
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "a1_y=1"]);
    assert!(!ok && err.contains("wheel 1") && err.contains("unit vector"), "{err}");
}

/// The motor torque a wheel gets, written out again: full when it slows the wheel,
/// faded by 1 - smoothstep over the band below the limit when it speeds it up.
fn applied(u: f64, speed: f64, limit: f64) -> f64 {
    if u * speed <= 0.0 {
        return u;
    }
    let s = ((speed.abs() - limit * (1.0 - SATURATION_BAND)) / (limit * SATURATION_BAND)).clamp(0.0, 1.0);
    u * (1.0 - s * s * (3.0 - 2.0 * s))
}

/// Everything the mass-matrix reference needs from a scenario.
struct Rig {
    j: Matrix3<f64>,
    axes: Vec<Vector3<f64>>,
    jw: Vec<f64>,
    c: Vec<f64>,
    limit: Vec<f64>,
}

impl Rig {
    fn of(s: &Scenario) -> Rig {
        let d = s.model.description;
        let p = |name: &str| s.parameters[d.find(name).unwrap().1];
        let n = p("n_wheels") as usize;
        let j = attitude::inertia::tensor(p("J_xx"), p("J_yy"), p("J_zz"), p("J_xy"), p("J_xz"), p("J_yz"));
        let axes = (1..=n)
            .map(|i| Vector3::new(p(&format!("a{i}_x")), p(&format!("a{i}_y")), p(&format!("a{i}_z"))).normalize())
            .collect();
        let each = |prefix: &str| (1..=n).map(|i| p(&format!("{prefix}{i}"))).collect();
        Rig {
            j,
            axes,
            jw: each("Jw_"),
            c: each("c_"),
            limit: each("Omega_max_"),
        }
    }

    /// The system as one mass matrix, the other way round from the model: with
    /// J_tot = J + sum Jw a a^T,
    /// [J_tot, Jw_i a_i; Jw_i a_i^T, Jw_i] [omega'; Omega'] = [M - omega x H; tau_i],
    /// solved by LU; attitude as a direction-cosine matrix, C' = -S(omega) C.
    /// State: omega (3), C row-major (9), Omega (n); inputs u (n) and M (3).
    fn derivative(&self, y: &[f64], u: &[f64], m: Vector3<f64>) -> Vec<f64> {
        let n = self.axes.len();
        let w = Vector3::new(y[0], y[1], y[2]);
        let speeds = &y[12..12 + n];
        let mut mass = DMatrix::zeros(3 + n, 3 + n);
        let mut rhs = DVector::zeros(3 + n);
        let mut h = self.j * w;
        let mut j_tot = self.j;
        for i in 0..n {
            let a = self.axes[i];
            j_tot += a * a.transpose() * self.jw[i];
            h += a * self.jw[i] * (a.dot(&w) + speeds[i]);
            for r in 0..3 {
                mass[(r, 3 + i)] = self.jw[i] * a[r];
                mass[(3 + i, r)] = self.jw[i] * a[r];
            }
            mass[(3 + i, 3 + i)] = self.jw[i];
            rhs[3 + i] = applied(u[i], speeds[i], self.limit[i]) - self.c[i] * speeds[i];
        }
        mass.view_mut((0, 0), (3, 3)).copy_from(&j_tot);
        let body = m - w.cross(&h);
        rhs.rows_mut(0, 3).copy_from(&body);
        let acc = mass.lu().solve(&rhs).unwrap();
        let c = Matrix3::from_row_slice(&y[3..12]);
        let skew = Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
        let dc = -skew * c;
        let mut out = vec![acc[0], acc[1], acc[2]];
        out.extend((0..9).map(|k| dc[(k / 3, k % 3)]));
        out.extend(acc.iter().skip(3));
        out
    }
}

/// Runs `s` through the reference, stopping on every input change, and compares the
/// final state with the model's.
fn compare_with_mass_matrix_reference(s: &Scenario) -> (f64, f64, f64) {
    let d = s.model.description;
    let rig = Rig::of(s);
    let n = rig.axes.len();
    let x0 = s.initial_state();
    let c0 = dcm_from_quaternion(&[x0[3], x0[4], x0[5], x0[6]]);
    let mut y = vec![x0[0], x0[1], x0[2]];
    y.extend((0..9).map(|k| c0[(k / 3, k % 3)]));
    y.extend((0..n).map(|i| x0[state::Omega_1 + i]));
    // Inputs held for the whole run (Scenario::set), then the schedule's changes.
    let mut inputs = d.default_inputs();
    for &(index, value) in &s.held_inputs {
        inputs[index] = value;
    }
    let mut t = 0.0;
    let mut edges: Vec<f64> = s
        .schedule
        .iter()
        .map(|c| c.time)
        .filter(|&e| e > 0.0 && e < s.stop_time)
        .collect();
    edges.push(s.stop_time);
    edges.dedup();
    let mut atol = vec![1e-16; 3];
    atol.extend([1e-14; 9]);
    atol.extend(vec![1e-11; n]);
    for edge in edges {
        for change in s.schedule.iter().filter(|c| c.time == t || (t == 0.0 && c.time <= 0.0)) {
            inputs[change.index] = change.value;
        }
        let u: Vec<f64> = inputs[..n].to_vec();
        let m = Vector3::new(inputs[4], inputs[5], inputs[6]);
        y = integrate(|_t, y| rig.derivative(y, &u, m), t, &y, edge, 1e-12, &atol);
        t = edge;
    }
    let mut p = initial_plant(s).unwrap();
    let mut t_model = 0.0;
    for change in s.schedule.iter().filter(|c| c.time > 0.0 && c.time < s.stop_time) {
        if change.time > t_model {
            p.advance_to(change.time).unwrap();
            t_model = change.time;
        }
        p.set_input(change.index, change.value).unwrap();
    }
    p.advance_to(s.stop_time).unwrap();
    let x = p.state();
    let w = Vector3::new(x[0], x[1], x[2]);
    let w_ref = Vector3::new(y[0], y[1], y[2]);
    let c = dcm_from_quaternion(&[x[3], x[4], x[5], x[6]]);
    let c_ref = Matrix3::from_row_slice(&y[3..12]);
    let speeds = DVector::from_iterator(n, (0..n).map(|i| x[state::Omega_1 + i]));
    let speeds_ref = DVector::from_iterator(n, y[12..].iter().copied());
    (
        (w - w_ref).norm() / w_ref.norm().max(1e-300),
        (c - c_ref).abs().max(),
        (speeds - &speeds_ref).norm() / speeds_ref.norm(),
    )
}

#[test]
fn rw_spinup_final_state_equals_an_independent_mass_matrix_integration() {
    let (dw, dc, dspeed) = compare_with_mass_matrix_reference(&rw_spinup());
    println!("rw_spinup at 240 s: omega {dw:e} relative, C {dc:e}, wheel speeds {dspeed:e} relative");
    assert!(dw < 1e-8 && dc < 1e-8 && dspeed < 1e-8);
}

#[test]
fn four_skewed_wheels_with_external_torque_equal_the_mass_matrix_integration() {
    let mut s = free_gyrostat(2e-4);
    s.set_stop_time(100.0).unwrap();
    s.set("J_xy", 120.0).unwrap();
    s.set("J_yz", -80.0).unwrap();
    for (name, v) in [
        ("u_1", 0.1),
        ("u_4", 0.3),
        ("M_x", 0.02),
        ("M_z", -0.01),
        ("Omega_max_4", 310.0),
    ] {
        s.set(name, v).unwrap();
    }
    let (dw, dc, dspeed) = compare_with_mass_matrix_reference(&s);
    println!(
        "four wheels with external torque at 100 s: omega {dw:e} relative, C {dc:e}, wheel speeds {dspeed:e} relative"
    );
    assert!(dw < 1e-8 && dc < 1e-8 && dspeed < 1e-8);
    // The external torque changes the momentum: H_ref moves by the torque's impulse.
    let tr = run(&s).unwrap();
    assert!(momentum_drift(&tr) > 1e-3);
}
