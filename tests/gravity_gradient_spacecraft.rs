//! GravityGradientSpacecraft against independent references: the closed forms of
//! eq. 13.94-13.100 against the model's own exact Jacobian, the chapter's printed
//! frequencies of Ex. 13.6, the Jacobi integral, the torque of eq. 13.90, an
//! inertial-frame integration written out separately, the full-tensor ISS, and
//! Table 13.8 as printed (the erratum).

mod support;

use attitude::analysis::gravity_gradient::{
    pitch_libration_frequency, roll_yaw_frequencies, stability, stable_equilibrium,
};
use attitude::inertia::tensor;
use attitude::kinematics::dcm_from_quaternion;
use attitude::model::ModeShape;
use attitude::models::gravity_gradient_spacecraft::{EX13_6_ORBIT_RATE, state};
use attitude::scenario::{Scenario, builtin, equilibrium_plant, initial_plant, run};
use attitude::simulator::Linearize;
use nalgebra::{DMatrix, Matrix3, Vector3};
use support::modes::modes;
use support::reference::integrate;
use support::{output_index, outputs, rel};

/// Table 13.8's principal moments: along the velocity, the orbit normal, the vertical.
const ISS: [f64; 3] = [127_538_483.852694, 201_272_329.171876, 106_892_554.975429];
const N: f64 = EX13_6_ORBIT_RATE;

fn scenario(name: &str) -> Scenario {
    Scenario::from_toml(builtin(name).unwrap()).unwrap()
}

/// A plant at the equilibrium omega = (0, n, 0), body axes on the orbit frame, with
/// principal moments `j` about x, y, z.
fn principal_plant(j: [f64; 3]) -> Box<dyn Linearize> {
    let mut s = scenario("ex13_6");
    for (name, v) in ["J_xx", "J_yy", "J_zz"].iter().zip(j) {
        s.set(name, v).unwrap();
    }
    equilibrium_plant(&s).unwrap()
}

fn state_matrix(p: &mut dyn Linearize) -> DMatrix<f64> {
    p.linearize().unwrap().a
}

/// Rad/s of the mean rate of zero crossings of `v` (minus its mean) over `t`: pi per
/// half period.
fn crossing_frequency(t: &[f64], v: &[f64]) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let crossings: Vec<f64> = (1..v.len())
        .filter(|&k| (v[k - 1] - mean) * (v[k] - mean) < 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (v[k - 1] - mean) / (v[k - 1] - v[k]))
        .collect();
    assert!(crossings.len() >= 3, "too few crossings to measure a frequency");
    std::f64::consts::PI * (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0])
}

#[test]
fn ex13_6_linear_frequencies_are_the_chapters() {
    let [fast, slow] = roll_yaw_frequencies(N, ISS[0], ISS[1], ISS[2]).unwrap();
    println!(
        "roll-yaw {slow:.6} and {fast:.6} rad/s, pitch {:.6} rad/s",
        pitch_libration_frequency(N, ISS[0], ISS[1], ISS[2]).unwrap()
    );
    // The chapter prints 0.000919 and 0.00197 rad/s.
    assert_eq!(format!("{slow:.6}"), "0.000919");
    assert_eq!(format!("{fast:.5}"), "0.00197");
    assert!(stability(ISS[0], ISS[1], ISS[2]).is_stable());
    // And the orbit: 93 min, so r = (mu/n^2)^(1/3) = 6,800 km, about 420 km up.
    assert_eq!(N, std::f64::consts::TAU / 5580.0);
    let r = (3.986004e14 / (N * N)).cbrt();
    assert!((r - 6.7996e6).abs() < 100.0, "{r}");
    let s = scenario("ex13_6");
    assert_eq!(s.stop_time, 2.0 * 5580.0);
}

#[test]
fn principal_moments_of_the_full_iss_tensor_are_table_13_8s() {
    let j = tensor(
        127_908_568.0,
        107_362_480.0,
        200_432_320.0,
        3_141_229.0,
        7_709_108.0,
        1_345_279.0,
    );
    let moments = attitude::inertia::principal_axes(&j).moments;
    // Ascending: vertical, velocity, normal; the chapter prints them to 0.01 (D of eig).
    for (m, printed) in moments.iter().zip([106_892_554.98, 127_538_483.85, 201_272_329.17]) {
        assert!((m - printed).abs() < 0.005, "{m} vs {printed}");
    }
    for (m, table) in moments.iter().zip([ISS[2], ISS[0], ISS[1]]) {
        assert!(rel(*m, table) < 1e-14, "{m} vs Table 13.8's {table}");
    }
}

#[test]
fn equilibrium_is_exact_and_its_jacobian_has_the_closed_form_librations() {
    let mut p = principal_plant(ISS);
    let mut dx = vec![0.0; 7];
    p.derivatives(&mut dx).unwrap();
    assert!(dx.iter().all(|v| v.abs() < 1e-20), "not an equilibrium: {dx:?}");
    let a = state_matrix(p.as_mut());
    let mut eig: Vec<(f64, f64)> = a.complex_eigenvalues().iter().map(|l| (l.re, l.im)).collect();
    eig.sort_by(|x, y| x.1.total_cmp(&y.1));
    println!("eigenvalues of A: {eig:?}");
    // Seven states, six motions: the extra eigenvalue is the quaternion's norm, which
    // the physics ignores (C(q)/|q|^2), so its row and column of A are zero.
    let zero = eig
        .iter()
        .filter(|(re, im)| re.abs() < 1e-15 * N && im.abs() < 1e-15 * N)
        .count();
    assert_eq!(zero, 1);
    assert!((0..7).all(|i| a[(i, state::q4)] == 0.0 && a[(state::q4, i)] == 0.0));
    let pitch = pitch_libration_frequency(N, ISS[0], ISS[1], ISS[2]).unwrap();
    let [fast, slow] = roll_yaw_frequencies(N, ISS[0], ISS[1], ISS[2]).unwrap();
    let positive: Vec<f64> = eig.iter().filter(|e| e.1 > 1e-3 * N).map(|e| e.1).collect();
    assert_eq!(positive.len(), 3);
    for (got, want) in positive.iter().zip([pitch, slow, fast]) {
        assert!(rel(*got, want) < 1e-12, "{got} vs closed form {want}");
    }
    assert!(eig.iter().all(|(re, _)| re.abs() < 1e-12 * N), "undamped: {eig:?}");
}

/// The linear equations 13.94-13.96 as 6x6 state matrix in (phi, theta, psi and their
/// rates), with the sign `coupling` on the gyroscopic terms (+1: derived from 13.91-
/// 13.93; -1: as printed).
fn chapter_linear_matrix(j: [f64; 3], coupling: f64) -> DMatrix<f64> {
    let [jxx, jyy, jzz] = j;
    let g = jxx - jyy + jzz;
    let mut f = DMatrix::zeros(6, 6);
    for i in 0..3 {
        f[(i, i + 3)] = 1.0;
    }
    f[(3, 0)] = -4.0 * N * N * (jyy - jzz) / jxx;
    f[(3, 5)] = -coupling * g * N / jxx;
    f[(4, 1)] = -3.0 * N * N * (jxx - jzz) / jyy;
    f[(5, 2)] = -N * N * (jyy - jxx) / jzz;
    f[(5, 3)] = coupling * g * N / jzz;
    f
}

#[test]
fn linearisation_is_equations_13_94_to_13_96_with_the_coupling_sign_of_13_92() {
    let mut p = principal_plant(ISS);
    let a = state_matrix(p.as_mut());
    let states = [
        state::omega_x,
        state::omega_y,
        state::omega_z,
        state::q1,
        state::q2,
        state::q3,
    ];
    let a6 = DMatrix::from_fn(6, 6, |i, j| a[(states[i], states[j])]);
    // Model coordinates from (angles, rates): dq = angles/2 and, by eq. 13.92,
    // d omega = (phi' + n psi, theta', psi' - n phi).
    let mut t = DMatrix::zeros(6, 6);
    for i in 0..3 {
        t[(i, i + 3)] = 1.0;
        t[(i + 3, i)] = 0.5;
    }
    t[(0, 2)] = N;
    t[(2, 0)] = -N;
    // The model's matrix in those coordinates, row by row against the chapter's.
    let f_model = t.clone().try_inverse().unwrap() * &a6 * &t;
    let derived = chapter_linear_matrix(ISS, 1.0);
    let printed = chapter_linear_matrix(ISS, -1.0);
    let worst = (&f_model - &derived).abs().max();
    println!(
        "phi'' row {:?}, psi'' row {:?}",
        f_model.row(3).iter().collect::<Vec<_>>(),
        f_model.row(5).iter().collect::<Vec<_>>()
    );
    assert!(
        worst < 1e-12 * N * N,
        "largest difference {worst:e} from 13.94-13.96 with the derived sign"
    );
    // The printed sign of the gyroscopic coupling, +(J_xx - J_yy + J_zz) n/J_xx in
    // 13.94 and its opposite in 13.96, is that of a frame turning at -n about y.
    let coupling = (ISS[0] - ISS[1] + ISS[2]) * N / ISS[0];
    assert!(((&f_model - &printed)[(3, 5)] + 2.0 * coupling).abs() < 1e-12 * coupling);
    // Both signs give the same characteristic equation 13.98, hence the same roots.
    let roots = |f: DMatrix<f64>| {
        let mut v: Vec<f64> = f
            .complex_eigenvalues()
            .iter()
            .map(|l| l.im)
            .filter(|im| *im > 0.0)
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    for (x, y) in roots(chapter_linear_matrix(ISS, 1.0))
        .iter()
        .zip(roots(chapter_linear_matrix(ISS, -1.0)))
    {
        assert!(rel(*x, y) < 1e-12);
    }
}

/// The largest real part, in units of n, of the eigenvalues of the block of `a` on `states`.
fn growth_rate(a: &DMatrix<f64>, states: &[usize]) -> f64 {
    let block = DMatrix::from_fn(states.len(), states.len(), |r, c| a[(states[r], states[c])]);
    block
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::MIN, f64::max)
        / N
}

/// Checks eq. 13.97 and 13.100 for principal moments `j` against the eigenvalues of the
/// model's Jacobian; returns the verdict, or `None` on a stability boundary (repeated or
/// zero roots, which A alone does not decide).
fn check_ordering(j: [f64; 3]) -> Option<attitude::analysis::gravity_gradient::Stability> {
    let (jx, jz) = attitude::analysis::gravity_gradient::inertia_ratios(j[0], j[1], j[2]);
    let b = 1.0 + 3.0 * jx + jx * jz;
    if (j[0] - j[2]).abs() < 1e-3 * j[0] || (jx * jz).abs() < 1e-3 || (b * b - 16.0 * jx * jz).abs() < 1e-2 {
        return None;
    }
    let a = state_matrix(principal_plant(j).as_mut());
    let verdict = stability(j[0], j[1], j[2]);
    let pitch = growth_rate(&a, &[state::omega_y, state::q2]);
    let roll_yaw = growth_rate(&a, &[state::omega_x, state::omega_z, state::q1, state::q3]);
    for (ok, g, what) in [
        (verdict.pitch, pitch, "pitch"),
        (verdict.roll_yaw, roll_yaw, "roll-yaw"),
    ] {
        if ok {
            assert!(g.abs() < 1e-9, "{what} of {j:?} should be stable but grows at {g} n");
        } else {
            assert!(g > 1e-3, "{what} of {j:?} should be unstable but grows at {g} n");
        }
    }
    // The whole 7x7 A agrees with the two blocks (pitch decouples from roll-yaw).
    let whole = growth_rate(&a, &(0..7).collect::<Vec<_>>());
    assert_eq!(whole > 1e-3, !verdict.is_stable(), "{j:?}: largest growth {whole} n");
    Some(verdict)
}

#[test]
fn stability_test_13_100_agrees_with_the_jacobian_for_every_ordering() {
    let values = [0.4, 0.7, 1.0, 1.3, 1.9, 2.6];
    let mut points = Vec::new();
    for a in values {
        for b in values {
            for c in values {
                points.push([a * 1e3, b * 1e3, c * 1e3]);
            }
        }
    }
    // The DeBra-Delp region (J_yy smallest, j_x and j_z < 0) is stable only in a thin
    // sliver the grid misses: add points inside it and beside it.
    points.extend([
        [1850.0, 950.0, 1000.0],
        [1600.0, 900.0, 950.0],
        [1900.0, 980.0, 1000.0],
        [1500.0, 500.0, 1000.0],
        [1850.0, 800.0, 1000.0],
    ]);
    let (mut stable, mut unstable, mut debra_delp) = (0, 0, 0);
    for j in points {
        match check_ordering(j) {
            Some(v) if v.is_stable() => {
                stable += 1;
                debra_delp += usize::from(j[1] < j[2]);
            }
            Some(_) => unstable += 1,
            None => {}
        }
    }
    println!("{stable} stable orderings ({debra_delp} in the DeBra-Delp region), {unstable} unstable");
    assert!(stable > 10 && unstable > 50 && debra_delp > 0);
}

#[test]
fn linear_modes_are_named_from_their_participation() {
    let mut p = principal_plant(ISS);
    let a = state_matrix(p.as_mut());
    let pitch = pitch_libration_frequency(N, ISS[0], ISS[1], ISS[2]).unwrap();
    let mut names = Vec::new();
    for m in modes(&a) {
        let name = p.mode_name(&ModeShape {
            re: m.re,
            im: m.im,
            participation: &m.participation,
        });
        println!("{:+.3e} {:+.6e}i {name:?} {:?}", m.re, m.im, m.participation);
        if m.im < 1e-6 * N {
            assert_eq!(name, None, "the quaternion-norm direction has no name");
        } else if rel(m.im, pitch) < 1e-9 {
            assert_eq!(name, Some("pitch libration"));
        } else {
            assert_eq!(name, Some("roll-yaw"));
        }
        names.push(name);
    }
    assert_eq!(names.iter().filter(|n| **n == Some("roll-yaw")).count(), 2);
    assert_eq!(names.iter().filter(|n| **n == Some("pitch libration")).count(), 1);
}

#[test]
fn ex13_6_stays_bounded_and_rolls_between_the_linear_frequencies() {
    let tr = run(&scenario("ex13_6")).unwrap();
    let t = tr.column("time").unwrap();
    let peak = |name: &str| {
        tr.column(name)
            .unwrap()
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()))
            .to_degrees()
    };
    let (roll, pitch, yaw) = (peak("roll"), peak("pitch"), peak("yaw"));
    let roll_frequency = crossing_frequency(&t, &tr.column("roll").unwrap());
    let yaw_frequency = crossing_frequency(&t, &tr.column("yaw").unwrap());
    println!("peaks over 2 orbits: roll {roll:.4} deg, pitch {pitch:.5} deg, yaw {yaw:.4} deg");
    println!(
        "roll oscillates at {roll_frequency:.7} rad/s (chapter: about 0.0016755), yaw at {yaw_frequency:.7} rad/s"
    );
    // Bounded: a yaw-rate kick of 1e-5 rad/s moves the station by less than a degree.
    assert!(yaw < 1.0 && roll < 0.2 && pitch < 0.01);
    // The chapter: yaw has the largest angle, roll the highest rate, pitch is weakly coupled.
    assert!(yaw > roll && roll > pitch && roll_frequency > yaw_frequency);
    assert!(roll_frequency > 0.000919 && roll_frequency < 0.00197);
}

#[test]
fn jacobi_integral_is_constant_without_external_torque() {
    let tr = run(&scenario("ex13_6")).unwrap();
    let e = tr.column("E_jacobi").unwrap();
    // Its value at the equilibrium, and the disturbance's share of it.
    let mut p = equilibrium_plant(&scenario("ex13_6")).unwrap();
    let index = output_index(p.as_ref(), "E_jacobi");
    let e_eq = outputs(p.as_mut())[index];
    let kick = e[0] - e_eq;
    let worst = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
    println!(
        "E_jacobi {} J, of which the disturbance {kick:e} J; largest change {worst:e} J",
        e[0]
    );
    // By hand: the kick adds J_zz (1e-5)^2/2 = 5.34e-3 J.
    assert!(rel(kick, ISS[2] * 1e-10 / 2.0) < 1e-6);
    assert!(worst < 1e-10 * e[0].abs());
    assert!(
        worst < 1e-8 * kick,
        "the change is {:e} of the disturbance energy",
        worst / kick
    );
}

#[test]
fn gravity_gradient_torque_is_equation_13_90() {
    let mut p = principal_plant(ISS);
    let q = [0.3, -0.2, 0.5, 0.7];
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    for (i, v) in q.iter().enumerate() {
        p.set_state_value(state::q1 + i, v / norm).unwrap();
    }
    let y = outputs(p.as_mut());
    let mu = 3.986004e14;
    let r = (mu / (N * N)).cbrt();
    // The position (from the planet) in body axes: r times the vertical o3.
    let c = dcm_from_quaternion(&[q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm]);
    let (x, yy, z) = (r * c[(0, 2)], r * c[(1, 2)], r * c[(2, 2)]);
    let k = 3.0 * mu / r.powi(5);
    let [jxx, jyy, jzz] = ISS;
    let expected = [
        k * yy * z * (jzz - jyy),
        k * x * z * (jxx - jzz),
        k * x * yy * (jyy - jxx),
    ];
    let scale = expected.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    for (name, e) in ["M_gg_x", "M_gg_y", "M_gg_z"].iter().zip(expected) {
        let got = y[output_index(p.as_ref(), name)];
        assert!((got - e).abs() < 1e-12 * scale, "{name}: {got} vs {e}");
    }
}

/// Euler's equations with the gravity gradient in the inertial frame, written out
/// again: state (omega, C_BI row-major), the vertical at angle n t in the orbit
/// plane, the full tensor solved by LU. Another formulation than the model's
/// orbit-relative quaternion.
fn inertial_reference(
    j: Matrix3<f64>,
    omega0: Vector3<f64>,
    c0: Matrix3<f64>,
    t_end: f64,
) -> (Vector3<f64>, Matrix3<f64>) {
    let mu = 3.986004e14;
    let r = (mu / (N * N)).cbrt();
    let lu = j.lu();
    let f = |t: f64, y: &[f64]| -> Vec<f64> {
        let w = Vector3::new(y[0], y[1], y[2]);
        let c_bi = Matrix3::from_row_slice(&y[3..12]);
        // The orbit frame turns at n about o2 = Y: the vertical is (sin nt, 0, cos nt).
        let vertical = c_bi * Vector3::new((N * t).sin(), 0.0, (N * t).cos());
        let torque = vertical.cross(&(j * vertical)) * (3.0 * mu / r.powi(3));
        let dw = lu.solve(&(torque - w.cross(&(j * w)))).unwrap();
        let skew = Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
        let dc = -skew * c_bi;
        let mut out = vec![dw.x, dw.y, dw.z];
        out.extend((0..9).map(|k| dc[(k / 3, k % 3)]));
        out
    };
    let mut y0 = vec![omega0.x, omega0.y, omega0.z];
    y0.extend((0..9).map(|k| c0[(k / 3, k % 3)]));
    let mut atol = vec![1e-17; 3];
    atol.extend([1e-14; 9]);
    let y = integrate(f, 0.0, &y0, t_end, 1e-12, &atol);
    let c_bi = Matrix3::from_row_slice(&y[3..12]);
    // Back to the orbit frame at t_end: C_BO = C_BI C_OI^T, C_OI = C2(n t).
    let (s, co) = (N * t_end).sin_cos();
    let c_oi = Matrix3::new(co, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, co);
    (Vector3::new(y[0], y[1], y[2]), c_bi * c_oi.transpose())
}

fn final_rate_and_attitude(s: &Scenario) -> (Vector3<f64>, Matrix3<f64>) {
    let mut p = initial_plant(s).unwrap();
    p.advance_to(s.stop_time).unwrap();
    let x = p.state();
    (
        Vector3::new(x[0], x[1], x[2]),
        dcm_from_quaternion(&[x[3], x[4], x[5], x[6]]),
    )
}

#[test]
fn ex13_6_final_state_equals_an_independent_inertial_frame_integration() {
    let s = scenario("ex13_6");
    let (w, c) = final_rate_and_attitude(&s);
    let x0 = s.initial_state();
    let j = Matrix3::from_diagonal(&Vector3::from(ISS));
    let (w_ref, c_ref) = inertial_reference(j, Vector3::new(x0[0], x0[1], x0[2]), Matrix3::identity(), s.stop_time);
    let dw = (w - w_ref).norm();
    let dc = (c - c_ref).abs().max();
    // The librations themselves are ~1e-5 rad/s and ~1e-2 rad: compare to them too.
    let lateral = Vector3::new(w_ref.x, 0.0, w_ref.z).norm();
    println!(
        "after 2 orbits: |d omega| = {dw:e} rad/s ({:e} of |omega|, {:e} of the lateral rate), max |dC| = {dc:e}",
        dw / w_ref.norm(),
        dw / lateral
    );
    assert!(dw < 1e-8 * w_ref.norm() && dc < 1e-8);
    assert!(dw < 1e-5 * lateral);
}

#[test]
fn full_tensor_iss_moves_as_the_principal_axes_run_seen_in_its_own_axes() {
    let full = scenario("ex13_6_full_tensor");
    let principal = scenario("ex13_6");
    let j = tensor(
        127_908_568.0,
        107_362_480.0,
        200_432_320.0,
        3_141_229.0,
        7_709_108.0,
        1_345_279.0,
    );
    // The scenario's equilibrium is the library's, and its disturbance is 1e-5 rad/s
    // about the vertical (the minor principal axis).
    let (q_eq, w_eq) = stable_equilibrium(&j, N);
    let x_eq = &full.equilibrium_state;
    for i in 0..3 {
        assert!((x_eq[i] - w_eq[i]).abs() < 1e-18, "omega {i}");
    }
    for i in 0..4 {
        assert!((x_eq[3 + i] - q_eq[i]).abs() < 1e-15, "q {i}");
    }
    let p_axes = dcm_from_quaternion(&q_eq);
    for i in 0..3 {
        assert!((full.disturbance[i] - 1e-5 * p_axes[(i, 2)]).abs() < 1e-20);
    }
    let mut dx = vec![0.0; 7];
    equilibrium_plant(&full).unwrap().derivatives(&mut dx).unwrap();
    assert!(dx.iter().all(|v| v.abs() < 1e-17), "not an equilibrium: {dx:?}");
    // Same motion in other axes: omega_full = P omega, C_full = P C with P the
    // equilibrium's orbit-to-body matrix (principal axes in body components).
    let a = run(&full).unwrap();
    let b = run(&principal).unwrap();
    let (mut worst_w, mut worst_c) = (0.0_f64, 0.0_f64);
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        let w_a = Vector3::new(ra[4], ra[5], ra[6]);
        let w_b = p_axes * Vector3::new(rb[4], rb[5], rb[6]);
        let c_a = dcm_from_quaternion(&[ra[7], ra[8], ra[9], ra[10]]);
        let c_b = p_axes * dcm_from_quaternion(&[rb[7], rb[8], rb[9], rb[10]]);
        worst_w = worst_w.max((w_a - w_b).norm() / w_b.norm());
        worst_c = worst_c.max((c_a - c_b).abs().max());
    }
    println!("full tensor against principal axes: omega {worst_w:e} relative, C {worst_c:e}");
    assert!(worst_w < 1e-8 && worst_c < 1e-8);
    // And its linear modes are the same librations.
    let mut p = equilibrium_plant(&full).unwrap();
    let mut im: Vec<f64> = state_matrix(p.as_mut())
        .complex_eigenvalues()
        .iter()
        .map(|l| l.im)
        .filter(|v| *v > 1e-3 * N)
        .collect();
    im.sort_by(f64::total_cmp);
    let [fast, slow] = roll_yaw_frequencies(N, ISS[0], ISS[1], ISS[2]).unwrap();
    for (got, want) in im.iter().zip([
        pitch_libration_frequency(N, ISS[0], ISS[1], ISS[2]).unwrap(),
        slow,
        fast,
    ]) {
        assert!(rel(*got, want) < 1e-9, "{got} vs {want}");
    }
}

/// Table 13.8 transcribed as printed: Euler's equations 13.91 with the printed
/// phi_dot = p + (q sin phi + r cos phi)/cos theta and the inertial rates fed to the
/// 3-2-1 kinematics as if they were orbit-relative.
fn table_13_8(_t: f64, x: &[f64]) -> Vec<f64> {
    let mu = 3.986004e14;
    let [jxx, jyy, jzz] = ISS;
    let r = (mu / (N * N)).cbrt();
    let (big_x, big_y, big_z) = (
        -r * x[4].sin(),
        r * x[3].sin() * x[4].cos(),
        r * x[3].cos() * x[4].cos(),
    );
    let k = 3.0 * mu / r.powi(5);
    vec![
        -(jzz - jyy) * (x[1] * x[2] - k * big_y * big_z) / jxx,
        -(jxx - jzz) * (x[0] * x[2] - k * big_x * big_z) / jyy,
        -(jyy - jxx) * (x[0] * x[1] - k * big_x * big_y) / jzz,
        x[0] + (x[1] * x[3].sin() + x[2] * x[3].cos()) / x[4].cos(),
        x[1] * x[3].cos() - x[2] * x[3].sin(),
        (x[1] * x[3].sin() + x[2] * x[3].cos()) / x[4].cos(),
    ]
}

#[test]
fn table_13_8_as_printed_has_the_chapters_roll_frequency_but_no_orbit() {
    // Started as the chapter must have started it, omega = (0, 0, 1e-5) (with the
    // orbit rate in omega_y its pitch angle would run away at n), sampled every 10 s.
    let mut x = vec![0.0, 0.0, 1e-5, 0.0, 0.0, 0.0];
    let (mut t, mut roll, mut yaw) = (vec![0.0], vec![0.0], vec![0.0]);
    for k in 1..=1116 {
        let t1 = k as f64 * 10.0;
        x = integrate(
            table_13_8,
            t1 - 10.0,
            &x,
            t1,
            1e-12,
            &[1e-17, 1e-17, 1e-17, 1e-14, 1e-14, 1e-14],
        );
        t.push(t1);
        roll.push(x[3]);
        yaw.push(x[5]);
    }
    let frequency = crossing_frequency(&t, &roll);
    println!(
        "Table 13.8 as printed: roll at {frequency:.7} rad/s, yaw drifts to {:.3} deg",
        yaw.last().unwrap().to_degrees()
    );
    assert!(rel(frequency, 0.0016755) < 5e-3, "{frequency}");
    // Its yaw has no restoring torque (the vertical stays fixed in inertial space): it
    // drifts at the disturbance rate, 1e-5 rad/s x 11,160 s = 6.4 deg.
    assert!(yaw.windows(2).all(|w| w[1] >= w[0]) && (yaw.last().unwrap() - 0.1116).abs() < 1e-3);
    // With the orbit rate in the state, as omega = (0, n, 0) requires, it cannot even hold
    // the equilibrium: theta' = n.
    let at_rest = table_13_8(0.0, &[0.0, N, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(at_rest[4], N);
}
