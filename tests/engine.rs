//! The stepping engine's promises: exact step ends, errors that leave the plant as it
//! was (bad values, bad steps, a NaN-producing or panicking model), snapshots that
//! continue bit for bit, first-same-as-last reuse, and exact Jacobians.

mod support;

use attitude::integrator::Method;
use attitude::jacobian::linearize;
use attitude::model::{Model, ParameterSet};
use attitude::models::rigid_spacecraft::Parameters;
use attitude::models::{RigidSpacecraft, create_plant};
use attitude::simulator::{Plant, PlantError, Simulator};
use nalgebra::DMatrix;

/// dx/dt = -k x + u, which panics for u > 1 and returns NaN for u < -1.
mod misbehaving {
    use attitude::model::{DefaultExperiment, Model, ParameterError, Variable};
    use attitude::scalar::{Scalar, c};

    #[derive(Default)]
    pub struct Misbehaving;

    attitude::declare_model! {
        model: Misbehaving,
        name: "Misbehaving",
        description: "First-order lag that panics or returns NaN on purpose",
        documentation: "",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-10 },
        parameters { k: f64 = Variable::real("1/s", 0.5, "Rate constant") }
        inputs { u = Variable::real("1", 0.0, "Input") }
        states { x = Variable::real("1", 1.0, "State") }
        outputs { y = Variable::real("1", 0.0, "Twice the state") }
    }

    impl Model for Misbehaving {
        type Data = f64;
        fn data(&self, p: &Parameters) -> Result<f64, ParameterError> {
            if p.k > 0.0 {
                Ok(p.k)
            } else {
                Err(ParameterError::NotPositive { name: "k", value: p.k })
            }
        }
        fn derivatives<S: Scalar>(&self, k: &f64, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
            if u[input::u] > c(1.0) {
                panic!("the input is above 1");
            }
            dx[state::x] = if u[input::u] < c(-1.0) {
                c(f64::NAN)
            } else {
                -c::<S>(*k) * x[state::x] + u[input::u]
            };
        }
        fn outputs<S: Scalar>(&self, _k: &f64, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
            y[output::y] = x[state::x] * c(2.0);
        }
    }
}

use misbehaving::Misbehaving;

fn assert_unchanged(p: &dyn Plant, time: f64, state: &[f64]) {
    assert_eq!(p.time().to_bits(), time.to_bits());
    assert!(p.state().iter().zip(state).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn steps_end_exactly_where_asked_and_match_the_closed_form() {
    let mut p = Simulator::new(Misbehaving).unwrap();
    p.set_input(0, 0.25).unwrap();
    for k in 1..=10 {
        let t = 0.1 * k as f64;
        p.advance_to(t).unwrap();
        assert_eq!(p.time(), t);
        // x(t) = u/k + (x0 - u/k) e^{-k t}
        let exact = 0.5 + 0.5 * (-0.5 * t).exp();
        assert!((p.state()[0] - exact).abs() < 1e-11);
    }
}

#[test]
fn bad_values_and_steps_are_refused_without_effect() {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    p.step(0.5).unwrap();
    let (t, x) = (p.time(), p.state().to_vec());
    assert!(matches!(
        p.set_input(0, f64::NAN),
        Err(PlantError::NonFiniteValue { .. })
    ));
    assert!(matches!(
        p.set_inputs(&[1.0, f64::INFINITY, 0.0]),
        Err(PlantError::NonFiniteValue { .. })
    ));
    assert!(matches!(p.set_inputs(&[1.0]), Err(PlantError::WrongLength { .. })));
    assert!(matches!(p.set_state(&[0.0; 7]), Err(PlantError::InvalidState(_))));
    assert!(matches!(p.set_input(9, 1.0), Err(PlantError::IndexOutOfRange { .. })));
    assert!(matches!(
        p.set_by_name("T_rot", 1.0),
        Err(PlantError::NotSettable { .. })
    ));
    assert!(matches!(
        p.set_by_name("nope", 1.0),
        Err(PlantError::UnknownVariable { .. })
    ));
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(p.step(h).is_err(), "step {h} accepted");
    }
    assert!(p.advance_to(t).is_err());
    assert!(p.set_method(Method::Dopri5 { rtol: -1.0 }).is_err());
    assert_unchanged(p.as_ref(), t, &x);
    assert_eq!(p.inputs(), &[0.0, 0.0, 0.0]);
    // Every error is one sentence.
    let e = p.step(-0.1).unwrap_err().to_string();
    assert!(e.contains("-0.1") || e.contains("0.4"), "{e}");
}

#[test]
fn inadmissible_parameters_wait_and_do_not_take_effect() {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    let (t, x) = (p.time(), p.state().to_vec());
    p.set_by_name("J_xx", -5.0).unwrap();
    let err = p.apply_parameters().unwrap_err();
    assert!(err.to_string().contains("positive definite"), "{err}");
    assert!(p.step(0.1).is_err());
    assert_unchanged(p.as_ref(), t, &x);
    // Setting it right again lets the plant go on with the fixed set.
    p.set_by_name("J_xx", 4000.0).unwrap();
    p.step(0.1).unwrap();
}

#[test]
fn a_panicking_model_is_an_error_and_the_plant_is_unchanged() {
    let mut p = Simulator::new(Misbehaving).unwrap();
    p.step(0.3).unwrap();
    let (t, x) = (p.time(), p.state().to_vec());
    p.set_input(0, 2.0).unwrap();
    let err = p.step(0.1).unwrap_err();
    assert!(
        matches!(&err, PlantError::ModelPanicked { message, .. } if message.contains("above 1")),
        "{err}"
    );
    assert_unchanged(&p, t, &x);
    p.set_input(0, -2.0).unwrap();
    assert!(p.step(0.1).is_err());
    assert_unchanged(&p, t, &x);
    // And it goes on normally once the input is fine.
    p.set_input(0, 0.0).unwrap();
    p.step(0.1).unwrap();
    assert!((p.state()[0] - (-0.5f64 * 0.4).exp()).abs() < 1e-11);
}

#[test]
fn snapshots_continue_bit_for_bit() {
    let mut a = create_plant("RigidSpacecraft").unwrap().unwrap();
    a.set_inputs(&[1.0, -2.0, 0.5]).unwrap();
    let mut y = vec![0.0; 24];
    for _ in 0..37 {
        a.step(0.01).unwrap();
        a.all_outputs(&mut y);
    }
    let snap = a.snapshot();
    let mut b = create_plant("RigidSpacecraft").unwrap().unwrap();
    b.restore(&snap).unwrap();
    let mut yb = vec![0.0; 24];
    for _ in 0..200 {
        a.step(0.01).unwrap();
        b.step(0.01).unwrap();
        a.all_outputs(&mut y);
        b.all_outputs(&mut yb);
        assert!(y.iter().zip(&yb).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
    let mut wrong = Simulator::new(Misbehaving).unwrap();
    assert!(wrong.restore(&snap).is_err());
}

#[test]
fn unchanged_inputs_reuse_the_last_derivative() {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    p.set_method(Method::Dopri5 { rtol: 1e-6 }).unwrap();
    p.step(0.01).unwrap();
    let before = p.stats().evaluations;
    for _ in 0..100 {
        p.set_inputs(&[0.0, 0.0, 0.0]).unwrap();
        p.step(0.01).unwrap();
    }
    // At rtol 1e-6 one internal step covers 10 ms: six new stages per step, not seven.
    assert_eq!(p.stats().evaluations - before, 600);
    p.set_inputs(&[1.0, 0.0, 0.0]).unwrap();
    let before = p.stats().evaluations;
    p.step(0.01).unwrap();
    assert_eq!(p.stats().evaluations - before, 7);
}

#[test]
fn dual_number_jacobian_equals_finite_differences_and_eq_13_46() {
    let model = RigidSpacecraft;
    let p = [4000.0, 7500.0, 8500.0, 30.0, -20.0, 10.0];
    let data = model.data(&Parameters::from_values(&p)).unwrap();
    let x = [0.1, -0.2, 0.5, 0.3, 0.1, -0.2, 0.927];
    let u = [10.0, -5.0, 2.0];
    let lin = linearize(&model, &data, 0.0, &x, &u);
    let f = |x: &[f64], u: &[f64]| {
        let mut dx = vec![0.0; 7];
        model.derivatives(&data, 0.0, x, u, &mut dx);
        dx
    };
    let mut fd = DMatrix::zeros(7, 10);
    for k in 0..10 {
        let h = 1e-6;
        let (mut xp, mut xm, mut up, mut um) = (x.to_vec(), x.to_vec(), u.to_vec(), u.to_vec());
        if k < 7 {
            xp[k] += h;
            xm[k] -= h;
        } else {
            up[k - 7] += h;
            um[k - 7] -= h;
        }
        let (fp, fm) = (f(&xp, &up), f(&xm, &um));
        for i in 0..7 {
            fd[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let exact = DMatrix::from_fn(7, 10, |i, k| if k < 7 { lin.a[(i, k)] } else { lin.b[(i, k - 7)] });
    assert!((&exact - &fd).abs().max() < 1e-8, "{exact}\n{fd}");
    // Torque-free pure spin n about z of a principal body: the omega_x, omega_y block
    // is [[0, -k1], [k2, 0]] with k1 = n (Jzz - Jyy)/Jxx, k2 = n (Jzz - Jxx)/Jyy (eq. 13.46).
    let data = model
        .data(&Parameters::from_values(&[4000.0, 7500.0, 8500.0, 0.0, 0.0, 0.0]))
        .unwrap();
    let n = 0.5;
    let lin = linearize(&model, &data, 0.0, &[0.0, 0.0, n, 0.0, 0.0, 0.0, 1.0], &[0.0; 3]);
    let (k1, k2) = (n * (8500.0 - 7500.0) / 4000.0, n * (8500.0 - 4000.0) / 7500.0);
    assert!((lin.a[(0, 1)] + k1).abs() < 1e-15 && (lin.a[(1, 0)] - k2).abs() < 1e-15);
    assert!(lin.a[(0, 0)].abs() < 1e-15 && lin.a[(2, 2)].abs() < 1e-15);
    // Torque enters as J^-1: d(omega_dot_x)/dM_x = 1/Jxx.
    assert!((lin.b[(0, 0)] - 1.0 / 4000.0).abs() < 1e-18);
    // Outputs too: d T_rot / d omega_z = Jzz omega_z.
    let t_rot = model
        .description()
        .outputs
        .iter()
        .position(|v| v.name == "T_rot")
        .unwrap();
    assert!((lin.c[(t_rot, 2)] - 8500.0 * n).abs() < 1e-9);
}

#[test]
fn the_step_size_is_carried_across_communication_steps() {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    p.set_method(Method::Dopri5 { rtol: 1e-8 }).unwrap();
    // One long advance lets the controller find its natural step ...
    p.advance_to(5.0).unwrap();
    let natural = p.snapshot().dopri5.next_step;
    assert!(natural > 0.01 && natural < 5.0, "natural step {natural}");
    // ... which short communication steps neither reset nor shrink to their own length.
    for k in 1..=100 {
        p.advance_to(5.0 + 1e-3 * k as f64).unwrap();
    }
    let carried = p.snapshot().dopri5.next_step;
    assert!(carried > 0.5 * natural, "carried {carried} vs natural {natural}");
    // A 1 ms step costs one internal step (six new stages), not a restart.
    let before = p.stats();
    p.advance_to(5.101).unwrap();
    assert_eq!(p.stats().accepted - before.accepted, 1);
    assert_eq!(p.stats().evaluations - before.evaluations, 6);
}
