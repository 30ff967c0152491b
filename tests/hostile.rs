//! A hostile user of the core: every model of the catalog given values it does not
//! like (extreme parameters, states and inputs, steps far too long or too short,
//! corrupted snapshots). Each refusal must be one short sentence and leave the plant
//! bit for bit as it was; nothing may panic; an accepted step leaves finite states,
//! and the first step from any value set from outside also finite outputs (later
//! steps leave the outputs to the read, where the adapters refuse a non-finite one).
//! None of these checks names a model.

mod support;

use attitude::integrator::{MAX_RELATIVE_TOLERANCE as MAX_TOLERANCE, MIN_RELATIVE_TOLERANCE as MIN_TOLERANCE, Method};
use attitude::model::{VariableGroup, VariableType};
use attitude::models::{CATALOG, CatalogEntry};
use attitude::simulator::{Linearize, Plant, PlantError, PlantSnapshot};

fn plant(e: &CatalogEntry) -> Box<dyn Linearize> {
    (e.create)().unwrap_or_else(|err| panic!("{} cannot be created at its defaults: {err}", e.description.name))
}

use support::sentence::assert_sentence;

/// The plant refused and is exactly as it was (its snapshot compares bit for bit:
/// `PlantSnapshot` compares f64 values, so NaN-free snapshots compare by value).
fn assert_refused_unchanged(context: &str, p: &dyn Plant, before: &PlantSnapshot, result: Result<(), PlantError>) {
    let err = match result {
        Ok(()) => panic!("{context}: accepted"),
        Err(e) => e,
    };
    assert_sentence(context, &err.to_string());
    let after = p.snapshot();
    assert_eq!(&after, before, "{context}: the refusal changed the plant");
}

/// Values no parameter, state or input should make the engine misbehave with.
const EXTREMES: [f64; 10] = [0.0, -1.0, 1e300, -1e300, 1e-300, -1e-300, 1e30, -1e30, 1e9, -1e9];

#[test]
fn a_step_far_too_long_is_refused_in_one_short_sentence() {
    for e in CATALOG {
        let mut p = plant(e);
        let before = p.snapshot();
        // Either the model is slow enough to cover it, or the step budget runs out.
        if let Err(err) = p.step(1e9) {
            assert_sentence(e.description.name, &err.to_string());
            assert_eq!(p.snapshot(), before, "{}", e.description.name);
        }
    }
}

#[test]
fn refused_parameters_are_refused_in_one_short_sentence() {
    for e in CATALOG {
        let d = e.description;
        for (i, v) in d.parameters.iter().enumerate() {
            if v.ty != VariableType::Real {
                continue;
            }
            for x in EXTREMES {
                let mut p = plant(e);
                let context = format!("{}.{} = {x:e}", d.name, v.name);
                if let Err(err) = p.set_parameter(i, x).and_then(|()| p.apply_parameters()) {
                    assert_sentence(&context, &err.to_string());
                }
            }
        }
    }
}

#[test]
fn a_step_shorter_than_the_time_resolution_is_taken_exactly() {
    for e in CATALOG {
        let name = e.description.name;
        let mut p = plant(e);
        let h = p.description().default_experiment.step_size;
        for tiny in [1e-300, 1e-16, 1e-15] {
            let t = p.time() + tiny;
            p.advance_to(t)
                .unwrap_or_else(|err| panic!("{name}: a step of {tiny:e} s was refused: {err}"));
            assert_eq!(p.time().to_bits(), t.to_bits(), "{name}");
        }
        // At t = 1e6 s, below its resolution of about 3.6e-9 s.
        p.set_time(1e6).unwrap();
        p.advance_to(1e6 + 1e-9)
            .unwrap_or_else(|err| panic!("{name}: a step of 1e-9 s at t = 1e6 s was refused: {err}"));
        // The step size carried to the next ordinary step is still an ordinary one.
        let accepted = p.stats().accepted;
        p.step(h).unwrap_or_else(|err| panic!("{name}: {err}"));
        assert!(
            p.stats().accepted - accepted < 20,
            "{name}: {} steps after a tiny one",
            p.stats().accepted - accepted
        );
    }
}

/// States and calculated outputs of a plant now.
fn all_outputs(p: &mut dyn Plant) -> Vec<f64> {
    let d = p.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    p.all_outputs(&mut y);
    y
}

/// The plant at its defaults with one parameter, state or input set to `x`, if the
/// setter and the parameter check take it.
fn with_value(e: &CatalogEntry, group: VariableGroup, i: usize, x: f64) -> Option<Box<dyn Linearize>> {
    let mut p = plant(e);
    let set = match group {
        VariableGroup::Parameter => p.set_parameter(i, x).and_then(|()| p.apply_parameters()),
        VariableGroup::State => p.set_state_value(i, x),
        VariableGroup::Input => p.set_input(i, x),
        VariableGroup::Output => unreachable!(),
    };
    set.ok().map(|()| p)
}

#[test]
fn an_accepted_step_never_leaves_an_output_that_is_not_finite() {
    for e in CATALOG {
        let d = e.description;
        let h = d.default_experiment.step_size;
        for group in [VariableGroup::Parameter, VariableGroup::State, VariableGroup::Input] {
            for (i, v) in d.group(group).iter().enumerate() {
                for x in [1e300, -1e300, 1e-300] {
                    let Some(mut p) = with_value(e, group, i, x) else {
                        continue;
                    };
                    let context = format!("{}.{} = {x:e}", d.name, v.name);
                    let before = p.snapshot();
                    match p.step(h) {
                        Ok(()) => {
                            let y = all_outputs(p.as_mut());
                            assert!(
                                y.iter().all(|v| v.is_finite()),
                                "{context}: an accepted step left {y:?}"
                            );
                        }
                        Err(err) => {
                            assert_sentence(&context, &err.to_string());
                            assert_eq!(p.snapshot(), before, "{context}: the refused step changed the plant");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn a_point_whose_outputs_are_not_finite_fails_the_state_check() {
    for e in CATALOG {
        let d = e.description;
        for (i, v) in d.parameters.iter().enumerate() {
            let Some(mut p) = with_value(e, VariableGroup::Parameter, i, 1e300) else {
                continue;
            };
            let y = all_outputs(p.as_mut());
            if y.iter().any(|v| !v.is_finite()) {
                // What an adapter asks before its first step (FMI's exit from
                // initialisation, the plant server's create) must say so.
                let err = p.check_state().expect_err(&format!(
                    "{}.{} = 1e300 leaves outputs {y:?} but passes check_state",
                    d.name, v.name
                ));
                assert_sentence(v.name, &err.to_string());
            }
        }
    }
}

#[test]
fn derivatives_and_linearisations_that_are_not_finite_are_refused() {
    for e in CATALOG {
        let d = e.description;
        for group in [VariableGroup::Parameter, VariableGroup::State] {
            for (i, v) in d.group(group).iter().enumerate() {
                for x in [1e300, -1e300] {
                    let Some(mut p) = with_value(e, group, i, x) else {
                        continue;
                    };
                    let context = format!("{}.{} = {x:e}", d.name, v.name);
                    let mut dx = vec![0.0; d.states.len()];
                    match p.derivatives(&mut dx) {
                        Ok(()) => assert!(dx.iter().all(|v| v.is_finite()), "{context}: derivatives {dx:?}"),
                        Err(err) => assert_sentence(&context, &err.to_string()),
                    }
                    // (Rows of C and D may be infinite: an output can lack a derivative.)
                    match p.linearize() {
                        Ok(lin) => assert!(
                            lin.a.iter().chain(lin.b.iter()).all(|v| v.is_finite()),
                            "{context}: A or B not finite"
                        ),
                        Err(err) => assert_sentence(&context, &err.to_string()),
                    }
                    let (mut ddx, mut dy) = (vec![0.0; d.states.len()], vec![0.0; d.outputs.len()]);
                    let seed_x = vec![1.0; d.states.len()];
                    let seed_u = vec![1.0; d.inputs.len()];
                    match p.directional_derivative(&seed_x, &seed_u, &mut ddx, &mut dy) {
                        Ok(()) => assert!(
                            ddx.iter().all(|v| v.is_finite()),
                            "{context}: a directional derivative that is not finite"
                        ),
                        Err(err) => assert_sentence(&context, &err.to_string()),
                    }
                }
            }
        }
    }
}

#[test]
fn a_corrupted_snapshot_is_refused_at_restore_and_changes_nothing() {
    type Corruption = (&'static str, fn(&mut PlantSnapshot));
    let corruptions: [Corruption; 15] = [
        ("a NaN step size", |s| s.dopri5.next_step = f64::NAN),
        ("an infinite step size", |s| s.dopri5.next_step = f64::INFINITY),
        ("a negative step size", |s| s.dopri5.next_step = -1.0),
        ("a NaN error memory", |s| s.dopri5.ln_previous_error = f64::NAN),
        ("an infinite error memory", |s| {
            s.dopri5.ln_previous_error = f64::INFINITY
        }),
        ("an error memory below its floor", |s| {
            s.dopri5.ln_previous_error = -1e300
        }),
        ("an error memory above an accepted step's", |s| {
            s.dopri5.ln_previous_error = 1.0
        }),
        ("a zero tolerance", |s| s.method = Method::Dopri5 { rtol: 0.0 }),
        ("a tolerance below rounding", |s| {
            s.method = Method::Dopri5 { rtol: 1e-300 }
        }),
        ("a tolerance of 1e300", |s| s.method = Method::Dopri5 { rtol: 1e300 }),
        ("a NaN RK4 step", |s| s.method = Method::Rk4 { max_step: f64::NAN }),
        ("states of 1e300", |s| s.state.iter_mut().for_each(|x| *x = 1e300)),
        ("a NaN saved output", |s| {
            s.angle_reference = s.angle_reference.take().map(|r| r.iter().map(|_| f64::NAN).collect())
        }),
        ("another model's name", |s| s.model.push('X')),
        ("an unwrapped angle of 1e300 rad", |s| {
            let d = attitude::models::find(&s.model).unwrap().description;
            if let Some(r) = &mut s.angle_reference {
                for (v, value) in d.outputs.iter().zip(r.iter_mut()) {
                    if v.unwrapped_angle {
                        *value = 1e300;
                    }
                }
            }
        }),
    ];
    for e in CATALOG {
        let mut p = plant(e);
        p.step(p.description().default_experiment.step_size).unwrap();
        all_outputs(p.as_mut());
        let good = p.snapshot();
        for (what, corrupt) in corruptions {
            let mut bad = good.clone();
            corrupt(&mut bad);
            if bad == good {
                continue;
            }
            let context = format!("{}: {what}", e.description.name);
            let result = p.restore(&bad);
            if result.is_ok() && what == "states of 1e300" {
                // A linear model can take such a state, but only with finite outputs.
                assert!(all_outputs(p.as_mut()).iter().all(|v| v.is_finite()), "{context}");
                p.restore(&good).unwrap();
                continue;
            }
            // Accepted, the others would fail later and far from their cause.
            let err = result.expect_err(&context);
            assert_sentence(&context, &err.to_string());
            assert_eq!(p.snapshot(), good, "{context}: the refusal changed the plant");
        }
    }
}

#[test]
fn a_remembered_step_below_the_time_resolution_is_chosen_afresh() {
    for e in CATALOG {
        let mut p = plant(e);
        let h = p.description().default_experiment.step_size;
        p.step(h).unwrap();
        let mut s = p.snapshot();
        s.dopri5.next_step = 1e-300;
        p.restore(&s)
            .unwrap_or_else(|err| panic!("{}: a tiny step size is a valid hint: {err}", e.description.name));
        p.step(h).unwrap_or_else(|err| panic!("{}: {err}", e.description.name));
    }
}

#[test]
fn tolerances_the_controller_cannot_meet_are_refused_when_set() {
    for e in CATALOG {
        let mut p = plant(e);
        let before = p.snapshot();
        for rtol in [
            0.0,
            -1e-10,
            1e-300,
            MIN_TOLERANCE / 2.0,
            2.0,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ] {
            let result = p.set_method(Method::Dopri5 { rtol });
            assert_refused_unchanged(
                &format!("{} rtol {rtol:e}", e.description.name),
                p.as_ref(),
                &before,
                result,
            );
        }
        for rtol in [MIN_TOLERANCE, 1e-14, MAX_TOLERANCE] {
            p.set_method(Method::Dopri5 { rtol })
                .unwrap_or_else(|err| panic!("{} rtol {rtol:e}: {err}", e.description.name));
        }
    }
}

/// The panic message of `f`, if it panics.
fn panic_of(f: impl FnOnce()) -> Option<String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .err()
        .map(|payload| attitude::simulator::panic_message(payload.as_ref()))
}

#[test]
fn buffers_of_the_wrong_length_are_refused_or_panic_saying_so() {
    for e in CATALOG {
        let d = e.description;
        let (nx, nu, ny) = (d.states.len(), d.inputs.len(), d.outputs.len());
        let mut p = plant(e);
        let before = p.snapshot();
        for delta in [-1_isize, 1] {
            let len = |n: usize| (n as isize + delta).max(0) as usize;
            let context = format!("{} with buffers off by {delta}", d.name);
            // The methods that can fail refuse with a sentence and change nothing.
            for result in [
                p.set_state(&vec![0.5; len(nx)]),
                p.set_inputs(&vec![0.0; len(nu)]),
                p.derivatives(&mut vec![0.0; len(nx)]),
                p.directional_derivative(
                    &vec![0.0; len(nx)],
                    &vec![0.0; nu],
                    &mut vec![0.0; nx],
                    &mut vec![0.0; ny],
                ),
                p.directional_derivative(
                    &vec![0.0; nx],
                    &vec![0.0; nu],
                    &mut vec![0.0; nx],
                    &mut vec![0.0; len(ny)],
                ),
            ] {
                assert!(
                    matches!(result, Err(PlantError::WrongLength { .. })),
                    "{context}: {result:?}"
                );
                assert_sentence(&context, &result.unwrap_err().to_string());
            }
            assert_eq!(p.snapshot(), before, "{context}");
            // The reads that cannot fail panic, naming the lengths, rather than
            // writing part of the buffer.
            let message =
                panic_of(|| p.outputs(&mut vec![0.0; len(ny)])).unwrap_or_else(|| panic!("{context}: outputs took it"));
            assert!(
                message.contains(d.name) && message.contains(&len(ny).to_string()),
                "{context}: {message}"
            );
            let message = panic_of(|| p.all_outputs(&mut vec![0.0; len(nx + ny)]))
                .unwrap_or_else(|| panic!("{context}: all_outputs took it"));
            assert!(
                message.contains(d.name) && message.contains(&len(nx + ny).to_string()),
                "{context}: {message}"
            );
        }
    }
}

#[test]
fn unwrapped_angles_read_rarely_are_the_same_angle_less_whole_turns() {
    use std::f64::consts::TAU;
    for e in CATALOG {
        let d = e.description;
        let x = d.default_experiment;
        let unwrapped: Vec<usize> = (0..d.outputs.len()).filter(|&i| d.outputs[i].unwrapped_angle).collect();
        if unwrapped.is_empty() {
            continue;
        }
        let steps = (((x.stop_time - x.start_time) / x.step_size).round() as usize).min(4000);
        let end = x.start_time + steps as f64 * x.step_size;
        let (mut often, mut rarely) = (plant(e), plant(e));
        let mut y = vec![0.0; d.outputs.len()];
        for k in 1..=steps {
            let t = if k == steps {
                end
            } else {
                x.start_time + k as f64 * x.step_size
            };
            often.advance_to(t).unwrap();
            rarely.advance_to(t).unwrap();
            often.outputs(&mut y);
        }
        let mut y_rarely = vec![0.0; d.outputs.len()];
        rarely.outputs(&mut y_rarely);
        for i in unwrapped {
            let (a, b) = (y[i], y_rarely[i]);
            let turns = (a - b) / TAU;
            // The plant read every step has counted the turns in between; the other
            // reads the angle as the model computes it, congruent to that.
            assert!(
                (turns - turns.round()).abs() < 1e-9,
                "{}.{}: {a} and {b} are not the same angle",
                d.name,
                d.outputs[i].name
            );
        }
    }
}

#[test]
fn refused_and_read_only_calls_between_steps_do_not_change_the_trajectory() {
    for e in CATALOG {
        for method in [Method::Dopri5 { rtol: 1e-10 }, Method::Rk4 { max_step: 1e-3 }] {
            let run = |meddle: bool| {
                let mut p = plant(e);
                p.set_method(method).unwrap();
                let d = p.description();
                let h = d.default_experiment.step_size;
                let mut bits = Vec::new();
                for _ in 0..50 {
                    if meddle {
                        // Every one of these is refused or reads only.
                        let t = p.time();
                        assert!(
                            p.step(0.0).is_err()
                                && p.step(-h).is_err()
                                && p.step(f64::NAN).is_err()
                                && p.advance_to(t).is_err()
                        );
                        assert!(p.set_state(&vec![f64::NAN; d.states.len()]).is_err());
                        assert!(p.set_inputs(&vec![f64::INFINITY; d.inputs.len()]).is_err() || d.inputs.is_empty());
                        assert!(p.set_method(Method::Dopri5 { rtol: 0.0 }).is_err());
                        let _ = p.check_state();
                        let _ = p.derivatives(&mut vec![0.0; d.states.len()]);
                        let _ = p.linearize();
                        let _ = p.directional_derivative(
                            &vec![1.0; d.states.len()],
                            &vec![0.0; d.inputs.len()],
                            &mut vec![0.0; d.states.len()],
                            &mut vec![0.0; d.outputs.len()],
                        );
                        let _ = p.snapshot();
                    }
                    p.step(h).unwrap();
                    bits.extend(p.state().iter().map(|v| v.to_bits()));
                }
                bits.extend(all_outputs(p.as_mut()).iter().map(|v| v.to_bits()));
                bits
            };
            assert_eq!(run(false), run(true), "{} {method:?}", e.description.name);
        }
    }
}

#[test]
fn parameters_at_the_ends_of_their_declared_ranges_step_or_are_refused_at_once() {
    for e in CATALOG {
        let d = e.description;
        let h = d.default_experiment.step_size;
        for (i, v) in d.parameters.iter().enumerate() {
            for bound in [v.min, v.max].into_iter().filter(|b| b.is_finite()) {
                let context = format!("{}.{} = {}", d.name, v.name, bound);
                let mut p = plant(e);
                p.set_parameter(i, bound)
                    .unwrap_or_else(|err| panic!("{context}: the declared bound is refused: {err}"));
                // Refused by the model as a whole (a zero inertia, a pole), or good
                // for steps: not accepted only to fail at the first one.
                if p.apply_parameters().and_then(|()| p.check_state()).is_ok() {
                    p.step(h)
                        .unwrap_or_else(|err| panic!("{context}: accepted, then the first step failed: {err}"));
                }
            }
        }
    }
}

/// dx/dt = -x + u, which panics in every function a model supplies, each on its cue.
mod tantrum {
    use attitude::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
    use attitude::scalar::{Scalar, c, re};

    #[derive(Default)]
    pub struct Tantrum;

    attitude::declare_model! {
        model: Tantrum,
        name: "Tantrum",
        description: "First-order lag that panics on cue in each of its functions",
        documentation: "",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-10 },
        parameters { sulk: bool = Variable::boolean(false, "The parameter check panics") }
        inputs { u = Variable::real("1", 0.0, "Input: above 1 the outputs panic, below -1 the derivatives") }
        states { x = Variable::real("1", 1.0, "State: above 1000 the state check panics, below -1000 the projection") }
        outputs { y = Variable::real("1", 0.0, "Twice the state") }
    }

    impl Model for Tantrum {
        type Data = ();
        fn data(&self, p: &Parameters) -> Result<(), ParameterError> {
            assert!(!p.sulk, "data sulks");
            Ok(())
        }
        fn derivatives<S: Scalar>(&self, _: &(), _t: S, x: &[S], u: &[S], dx: &mut [S]) {
            assert!(re(u[input::u]) >= -1.0, "derivatives sulk");
            dx[state::x] = u[input::u] - x[state::x];
        }
        fn outputs<S: Scalar>(&self, _: &(), _t: S, x: &[S], u: &[S], y: &mut [S]) {
            assert!(re(u[input::u]) <= 1.0, "outputs sulk");
            y[output::y] = x[state::x] * c(2.0);
        }
        fn project(&self, x: &mut [f64]) -> bool {
            assert!(x[state::x] >= -1000.0, "the projection sulks");
            false
        }
        fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
            assert!(x[state::x] <= 1000.0, "the state check sulks");
            Ok(())
        }
        fn mode_name(&self, _: &(), _: &ModeShape) -> Option<&'static str> {
            panic!("naming sulks")
        }
    }
}

#[test]
fn a_model_that_panics_anywhere_gets_a_refusal_and_an_unchanged_plant() {
    use attitude::model::ModeShape;
    use attitude::simulator::Simulator;
    use tantrum::{Tantrum, input, parameter, state};
    let fresh = || -> Box<dyn Linearize> { Box::new(Simulator::new(Tantrum).unwrap()) };
    let panicked = |r: Result<(), PlantError>| matches!(r, Err(PlantError::ModelPanicked { .. }));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // The parameter check.
        let mut p = fresh();
        p.set_parameter(parameter::sulk, 1.0).unwrap();
        let before = p.snapshot();
        assert!(panicked(p.apply_parameters()));
        assert!(panicked(p.step(0.1)));
        assert_eq!(p.snapshot(), before);
        // The state check, whole or at the next step.
        let mut p = fresh();
        let before = p.snapshot();
        assert!(panicked(p.set_state(&[2000.0])));
        assert_eq!(p.snapshot(), before);
        p.set_state_value(state::x, 2000.0).unwrap();
        let before = p.snapshot();
        assert!(panicked(p.check_state()) && panicked(p.step(0.1)));
        assert_eq!(p.snapshot(), before);
        // The projection, before a step and after it.
        let mut p = fresh();
        p.set_state_value(state::x, -2000.0).unwrap();
        let before = p.snapshot();
        assert!(panicked(p.step(0.1)));
        assert_eq!(p.snapshot(), before);
        // The outputs: the step that would end on them is refused; a read does not panic.
        let mut p = fresh();
        p.set_input(input::u, 2.0).unwrap();
        let before = p.snapshot();
        assert!(panicked(p.step(0.1)) && panicked(p.check_state()));
        assert_eq!(p.snapshot(), before);
        let mut y = [0.0];
        p.outputs(&mut y);
        assert!(y[0].is_nan());
        // The derivatives, stepped or evaluated.
        let mut p = fresh();
        p.set_input(input::u, -2.0).unwrap();
        let before = p.snapshot();
        assert!(panicked(p.step(0.1)) && panicked(p.derivatives(&mut [0.0])));
        assert!(matches!(p.linearize(), Err(PlantError::ModelPanicked { .. })));
        assert!(panicked(p.directional_derivative(
            &[1.0],
            &[0.0],
            &mut [0.0],
            &mut [0.0]
        )));
        assert_eq!(p.snapshot(), before);
        // A snapshot whose state the check panics on.
        let mut p = fresh();
        let mut bad = p.snapshot();
        bad.state[0] = 5000.0;
        let before = p.snapshot();
        assert!(panicked(p.restore(&bad)));
        assert_eq!(p.snapshot(), before);
        // A name is optional: the panic gives none.
        assert_eq!(
            p.mode_name(&ModeShape {
                re: -1.0,
                im: 0.0,
                participation: &[1.0]
            }),
            None
        );
    }));
    assert!(
        outcome.is_ok(),
        "a panic escaped the plant: {:?}",
        outcome.err().map(|e| attitude::simulator::panic_message(e.as_ref()))
    );
}

/// The quaternions among a model's states: the index of each `q1` whose `q2`, `q3`
/// and `q4` (same prefix) follow it.
fn quaternions(e: &CatalogEntry) -> Vec<usize> {
    let states = e.description.states;
    (0..states.len().saturating_sub(3))
        .filter(|&i| {
            let Some(prefix) = states[i].name.strip_suffix('1') else {
                return false;
            };
            prefix.starts_with('q') && (2..=4).all(|k| states[i + k - 1].name == format!("{prefix}{k}"))
        })
        .collect()
}

/// One rule for a non-unit initial quaternion, wherever a run starts: it is the
/// attitude it points along, so the state and every output at the start are those
/// of the normalised quaternion (not those of the quaternion as given, which the
/// first step would renormalise), and the trajectory is that of the unit one.
#[test]
fn a_non_unit_initial_quaternion_starts_the_run_normalised() {
    let mut checked = 0;
    for e in CATALOG {
        for q1 in quaternions(e) {
            let name = e.description.name;
            let mut scaled = plant(e);
            let mut unit = plant(e);
            // A quarter turn about z, given three times too long.
            let (c, s) = (std::f64::consts::FRAC_PI_8.cos(), std::f64::consts::FRAC_PI_8.sin());
            let given = [0.0, 0.0, 3.0 * s, 3.0 * c];
            let mut normalised = given;
            attitude::kinematics::normalize_quaternion(&mut normalised);
            for k in 0..4 {
                scaled.set_state_value(q1 + k, given[k]).unwrap();
                unit.set_state_value(q1 + k, normalised[k]).unwrap();
            }
            scaled.start_from_state().unwrap_or_else(|err| panic!("{name}: {err}"));
            unit.start_from_state().unwrap_or_else(|err| panic!("{name}: {err}"));
            let (a, b) = (all_outputs(scaled.as_mut()), all_outputs(unit.as_mut()));
            assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{name}: the start from ({given:?}) is not that of its unit quaternion"
            );
            let h = e.description.default_experiment.step_size;
            scaled.advance_to(h).unwrap();
            unit.advance_to(h).unwrap();
            assert_eq!(
                all_outputs(scaled.as_mut()),
                all_outputs(unit.as_mut()),
                "{name} after a step"
            );
            // A scenario's run (the command line's, Python's attitude.run) agrees.
            let rows = |q: &[f64; 4]| {
                let mut s = attitude::scenario::Scenario::new(name).unwrap();
                for k in 0..4 {
                    s.set(e.description.states[q1 + k].name, q[k]).unwrap();
                }
                attitude::scenario::run(&s).unwrap().rows
            };
            assert_eq!(rows(&given)[0], rows(&normalised)[0], "{name}: a scenario's first row");
            // A zero quaternion is still refused, and changes nothing.
            let mut zero = plant(e);
            for k in 0..4 {
                zero.set_state_value(q1 + k, 0.0).unwrap();
            }
            let before = zero.snapshot();
            let refused = zero.start_from_state();
            assert_refused_unchanged(&format!("{name} zero quaternion"), zero.as_ref(), &before, refused);
            checked += 1;
        }
    }
    assert!(checked > 0, "no model of the catalog has a quaternion state");
}
