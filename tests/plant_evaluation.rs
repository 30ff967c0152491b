//! The evaluations Model Exchange and directional derivatives are built on, for every
//! model and controller: `peek_outputs` is a pure function of (t, x, u, p) that does
//! not move the unwrapped-angle reference, `derivatives` is the integrator's
//! right-hand side, `linearize` agrees with central differences, a model without
//! states steps in time only, and the refusals name their real cause.

use attitude::integrator::{MIN_RELATIVE_TOLERANCE, Method};
use attitude::models::CatalogEntry;
use attitude::{Plant, PlantError};

fn every_entry() -> impl Iterator<Item = &'static CatalogEntry> {
    attitude::models::CATALOG.iter().chain(attitude::controllers::CATALOG)
}

/// A state and inputs away from the defaults, so nothing is zero by symmetry.
fn perturbed(entry: &CatalogEntry) -> Box<dyn Plant> {
    let mut p = (entry.create)().unwrap();
    let d = entry.description;
    let x: Vec<f64> = d.states.iter().enumerate().map(|(i, v)| v.start + 0.05 * v.nominal * (1.0 + i as f64).sin()).collect();
    p.set_state(&x).unwrap();
    let u: Vec<f64> = d.inputs.iter().enumerate().map(|(i, v)| v.start + 0.3 * v.nominal * (2.0 + i as f64).cos()).collect();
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
fn derivatives_are_the_integrators_right_hand_side() {
    // One explicit Euler step of the derivative agrees with the integrated state to
    // second order in h.
    for entry in every_entry() {
        let mut p = perturbed(entry);
        // A first tiny step projects the state onto its manifold (a unit quaternion),
        // which the next step would otherwise do before integrating.
        p.step(1e-9).unwrap();
        let n = entry.description.states.len();
        let x0 = p.state().to_vec();
        let mut dx = vec![0.0; n];
        p.derivatives(&mut dx).unwrap();
        assert!(dx.iter().all(|v| v.is_finite()), "{entry:?}");
        let h = 1e-4;
        p.set_method(Method::Dopri5 { rtol: 1e-12 }).unwrap();
        p.step(h).unwrap();
        for i in 0..n {
            let euler = x0[i] + h * dx[i];
            let scale = entry.description.states[i].nominal;
            assert!((p.state()[i] - euler).abs() <= 1e-6 * scale, "{entry:?} state {i}: {} vs {euler}", p.state()[i]);
        }
    }
}

#[test]
fn linearize_agrees_with_central_differences() {
    for entry in every_entry() {
        let mut p = perturbed(entry);
        let d = entry.description;
        let lin = p.linearize().unwrap();
        let (nx, nu, ny) = (d.states.len(), d.inputs.len(), d.outputs.len());
        let eval = |x: &[f64], u: &[f64]| {
            let mut q = (entry.create)().unwrap();
            q.set_state(x).unwrap();
            q.set_inputs(u).unwrap();
            let (mut dx, mut y) = (vec![0.0; nx], vec![0.0; ny]);
            q.derivatives(&mut dx).unwrap();
            q.peek_outputs(&mut y);
            (dx, y)
        };
        for k in 0..nx + nu {
            let (mut xp, mut xm, mut up, mut um) = (p.state().to_vec(), p.state().to_vec(), p.inputs().to_vec(), p.inputs().to_vec());
            let step = if k < nx { 1e-6 * d.states[k].nominal } else { 1e-6 * d.inputs[k - nx].nominal };
            if k < nx {
                xp[k] += step;
                xm[k] -= step;
            } else {
                up[k - nx] += step;
                um[k - nx] -= step;
            }
            let ((fp, yp), (fm, ym)) = (eval(&xp, &up), eval(&xm, &um));
            let column = |i: usize, plus: &[f64], minus: &[f64]| (plus[i] - minus[i]) / (2.0 * step);
            for i in 0..nx {
                let exact = if k < nx { lin.a[(i, k)] } else { lin.b[(i, k - nx)] };
                let fd = column(i, &fp, &fm);
                assert!((exact - fd).abs() <= 1e-6 * exact.abs().max(1e-3), "{entry:?} d(dx{i})/d({k}): {exact} vs {fd}");
            }
            for i in 0..ny {
                let exact = if k < nx { lin.c[(i, k)] } else { lin.d[(i, k - nx)] };
                let fd = column(i, &yp, &ym);
                assert!((exact - fd).abs() <= 1e-6 * exact.abs().max(1e-3), "{entry:?} d(y{i})/d({k}): {exact} vs {fd}");
            }
        }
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
        assert!(m.contains("double precision") && m.contains(&attitude::format::Short(rtol).to_string()), "{m}");
        assert!(m.len() < 160, "short numbers: {m}");
    }
    p.set_method(Method::Dopri5 { rtol: MIN_RELATIVE_TOLERANCE }).unwrap();
}

#[test]
fn an_overflowing_step_says_it_overflows() {
    for entry in attitude::models::CATALOG.iter().filter(|e| !e.description.inputs.is_empty()) {
        let mut p = (entry.create)().unwrap();
        let u = vec![1e308; entry.description.inputs.len()];
        p.set_inputs(&u).unwrap();
        let before = p.snapshot();
        let e = p.step(0.01).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, PlantError::Integration(_)), "{entry:?}: {m}");
        assert!(m.contains("overflow") || m.contains("not finite"), "{entry:?}: {m}");
        assert!(!m.contains("too small"), "{m}");
        assert_eq!(p.snapshot(), before, "{entry:?}: a failed step changed the plant");
    }
}

#[test]
fn restore_refuses_every_corrupt_field_with_a_sentence() {
    for entry in attitude::models::CATALOG {
        let mut p = (entry.create)().unwrap();
        p.step(0.1).unwrap();
        let mut y = vec![0.0; entry.description.outputs.len()];
        p.outputs(&mut y);
        let good = p.snapshot();
        let cases: Vec<(&str, Box<dyn Fn(&mut attitude::PlantSnapshot)>)> = vec![
            ("next step", Box::new(|s| s.dopri5.next_step = f64::NAN)),
            ("negative next step", Box::new(|s| s.dopri5.next_step = -1.0)),
            ("controller memory", Box::new(|s| s.dopri5.ln_previous_error = f64::INFINITY)),
            ("angle reference", Box::new(|s| s.angle_reference.as_mut().unwrap()[0] = f64::NAN)),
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
                    assert_eq!(q.snapshot(), fresh, "{entry:?}: a refused restore ({what}) changed the plant");
                }
            }
        }
        let mut q = (entry.create)().unwrap();
        q.restore(&good).unwrap();
        assert_eq!(q.snapshot(), good);
    }
}
