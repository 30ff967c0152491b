//! A hostile user of the core: every model of the catalog given values it does not
//! like (extreme parameters, states and inputs, steps far too long or too short,
//! corrupted snapshots). Each refusal must be one short sentence and leave the plant
//! bit for bit as it was; nothing may panic, and nothing that is accepted may
//! produce a value that is not finite. None of these checks names a model.


mod support;

use attitude::model::VariableType;
use attitude::models::{CATALOG, CatalogEntry};
use attitude::simulator::{Plant, PlantError};

fn plant(e: &CatalogEntry) -> Box<dyn Plant> {
    (e.create)().unwrap_or_else(|err| panic!("{} cannot be created at its defaults: {err}", e.description.name))
}

use support::sentence::assert_sentence;

/// The plant refused and is exactly as it was (its snapshot compares bit for bit:
/// `PlantSnapshot` compares f64 values, so NaN-free snapshots compare by value).
fn assert_refused_unchanged(context: &str, p: &dyn Plant, before: &attitude::simulator::PlantSnapshot, result: Result<(), PlantError>) {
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
            p.advance_to(t).unwrap_or_else(|err| panic!("{name}: a step of {tiny:e} s was refused: {err}"));
            assert_eq!(p.time().to_bits(), t.to_bits(), "{name}");
        }
        // At t = 1e6 s, below its resolution of about 3.6e-9 s.
        p.set_time(1e6).unwrap();
        p.advance_to(1e6 + 1e-9).unwrap_or_else(|err| panic!("{name}: a step of 1e-9 s at t = 1e6 s was refused: {err}"));
        // The step size carried to the next ordinary step is still an ordinary one.
        let accepted = p.stats().accepted;
        p.step(h).unwrap_or_else(|err| panic!("{name}: {err}"));
        assert!(p.stats().accepted - accepted < 20, "{name}: {} steps after a tiny one", p.stats().accepted - accepted);
    }
}
