//! What the FMU's Model Exchange and FMU states rely on, for every model and
//! controller: `peek_outputs` is a pure function of (t, x, u, p) that does not move
//! the unwrapped-angle reference, a model without states steps in time only, the
//! refusals name their real cause, and a restore checks every field. (Derivatives and
//! Jacobians are checked against differences by tests/conformance.rs and, through the
//! FMU, by fmu/tests/states_and_derivatives.rs.)

use attitude::integrator::{MIN_RELATIVE_TOLERANCE, Method};
use attitude::models::CatalogEntry;
use attitude::{Plant, PlantError};

/// A named way of damaging a saved state.
type Corruption = Box<dyn Fn(&mut attitude::PlantSnapshot)>;

fn every_entry() -> impl Iterator<Item = &'static CatalogEntry> {
    attitude::models::CATALOG.iter().chain(attitude::controllers::CATALOG)
}

/// A state and inputs away from the defaults, so nothing is zero by symmetry.
fn perturbed(entry: &CatalogEntry) -> Box<dyn Plant> {
    let mut p = (entry.create)().unwrap();
    let d = entry.description;
    let x: Vec<f64> = d
        .states
        .iter()
        .enumerate()
        .map(|(i, v)| v.start + 0.05 * v.nominal * (1.0 + i as f64).sin())
        .collect();
    p.set_state(&x).unwrap();
    let u: Vec<f64> = d
        .inputs
        .iter()
        .enumerate()
        .map(|(i, v)| v.start + 0.3 * v.nominal * (2.0 + i as f64).cos())
        .collect();
    p.set_inputs(&u).unwrap();
    p
}

#[test]
fn peek_outputs_is_pure_and_outputs_moves_the_reference() {
    for entry in every_entry() {
        let mut p = perturbed(entry);
        let n = entry.description.outputs.len();
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        p.outputs(&mut a);
        p.step(0.05).unwrap();
        p.peek_outputs(&mut b);
        p.peek_outputs(&mut c);
        assert_eq!(b, c, "{entry:?}: two peeks at the same point differ");
        // A peek does not move the reference: a full read after it gives the same values.
        p.outputs(&mut c);
        assert_eq!(b, c, "{entry:?}");
        // The snapshot taken after peeks equals the one taken without them.
        let s = p.snapshot();
        p.peek_outputs(&mut b);
        assert_eq!(p.snapshot(), s, "{entry:?}: a peek changed the plant");
    }
}

#[test]
fn a_model_without_states_steps_in_time_only() {
    for entry in every_entry().filter(|e| e.description.states.is_empty()) {
        let mut p = perturbed(entry);
        let mut before = vec![0.0; entry.description.outputs.len()];
        p.outputs(&mut before);
        p.advance_to(12.5).unwrap();
        assert_eq!(p.time(), 12.5);
        let mut after = vec![0.0; before.len()];
        p.outputs(&mut after);
        assert_eq!(before, after, "{entry:?}");
        assert_eq!(p.stats().evaluations, 0);
    }
}

#[test]
fn a_tolerance_no_step_can_meet_is_refused_when_set() {
    let mut p = (attitude::models::CATALOG[0].create)().unwrap();
    for rtol in [1e-300, 1e-16, MIN_RELATIVE_TOLERANCE / 2.0] {
        let e = p.set_method(Method::Dopri5 { rtol }).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("double precision") && m.contains(&attitude::format::Short(rtol).to_string()),
            "{m}"
        );
        assert!(m.len() < 160, "short numbers: {m}");
    }
    p.set_method(Method::Dopri5 {
        rtol: MIN_RELATIVE_TOLERANCE,
    })
    .unwrap();
}

#[test]
fn an_overflowing_step_says_it_overflows() {
    // Torques of 1e308 overflow a rigid body's rates within a step; a model whose
    // inputs saturate or enter only through bounded functions may take the step.
    let mut failed = 0;
    for entry in attitude::models::CATALOG
        .iter()
        .filter(|e| !e.description.inputs.is_empty())
    {
        let mut p = (entry.create)().unwrap();
        let u = vec![1e308; entry.description.inputs.len()];
        if p.set_inputs(&u).is_err() {
            continue;
        }
        let before = p.snapshot();
        let Err(e) = p.step(0.01) else { continue };
        failed += 1;
        let m = e.to_string();
        assert!(matches!(e, PlantError::Integration(_)), "{entry:?}: {m}");
        assert!(m.contains("overflow") || m.contains("not finite"), "{entry:?}: {m}");
        assert!(!m.contains("too small"), "{m}");
        assert_eq!(p.snapshot(), before, "{entry:?}: a failed step changed the plant");
    }
    assert!(failed > 0, "no model overflowed, so nothing was checked");
}

#[test]
fn restore_refuses_every_corrupt_field_with_a_sentence() {
    for entry in attitude::models::CATALOG {
        let mut p = (entry.create)().unwrap();
        p.step(0.1).unwrap();
        let mut y = vec![0.0; entry.description.outputs.len()];
        p.outputs(&mut y);
        let good = p.snapshot();
        let cases: Vec<(&str, Corruption)> = vec![
            ("next step", Box::new(|s| s.dopri5.next_step = f64::NAN)),
            ("negative next step", Box::new(|s| s.dopri5.next_step = -1.0)),
            (
                "controller memory",
                Box::new(|s| s.dopri5.ln_previous_error = f64::INFINITY),
            ),
            (
                "angle reference",
                Box::new(|s| s.angle_reference.as_mut().unwrap()[0] = f64::NAN),
            ),
            ("time", Box::new(|s| s.time = f64::NAN)),
            ("state", Box::new(|s| s.state[0] = f64::INFINITY)),
            ("zero state", Box::new(|s| s.state.iter_mut().for_each(|v| *v = 0.0))),
            ("model", Box::new(|s| s.model = "Elsewhere".into())),
            ("method", Box::new(|s| s.method = Method::Dopri5 { rtol: 1e-300 })),
        ];
        for (what, corrupt) in cases {
            let mut s = good.clone();
            corrupt(&mut s);
            let mut q = (entry.create)().unwrap();
            let fresh = q.snapshot();
            match q.restore(&s) {
                // A model whose zero state is admissible restores it: then it must run.
                Ok(()) if what == "zero state" => q.step(0.01).map(|_| ()).unwrap(),
                Ok(()) => panic!("{entry:?}: a snapshot with a corrupt {what} was accepted"),
                Err(e) => {
                    let m = e.to_string();
                    assert!(!m.is_empty() && !m.contains(". ") && m.len() < 200, "{what}: {m}");
                    assert_eq!(
                        q.snapshot(),
                        fresh,
                        "{entry:?}: a refused restore ({what}) changed the plant"
                    );
                }
            }
        }
        let mut q = (entry.create)().unwrap();
        q.restore(&good).unwrap();
        assert_eq!(q.snapshot(), good);
    }
}
