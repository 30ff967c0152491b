//! Linear modes: Euler's stability of a steady spin against its closed form, the
//! chapter's definitions and refusals (the `attitude modes` command is tested in
//! cli/tests/modes_command.rs).

mod support;

use attitude::analysis::modes::{ModesError, analyse, state_indices};
use attitude::models::CATALOG;
use support::rigid;

/// Rates of a spin `n` [rad/s] about body axis `axis` of a principal body `j`.
fn spin(j: [f64; 3], axis: usize, n: f64) -> Box<dyn attitude::Linearize> {
    let mut w = [0.0; 3];
    w[axis] = n;
    rigid(j, w, 1e-10)
}

#[test]
fn a_spin_about_the_major_or_minor_axis_nutates_at_the_closed_form_frequency() {
    let j: [f64; 3] = [400.0, 750.0, 850.0];
    let n: f64 = 0.7;
    for axis in [0, 2] {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        // Linearised Euler equations about the spin: λ² = −n² (J_s − J_a)(J_s − J_b)/(J_a J_b).
        let frequency = n * ((j[axis] - j[a]) * (j[axis] - j[b]) / (j[a] * j[b])).sqrt();
        let mut p = spin(j, axis, n);
        let rates = state_indices(p.as_ref(), &["omega_x", "omega_y", "omega_z"]).unwrap();
        let modes = analyse(p.as_mut(), Some(&rates)).unwrap();
        let oscillating: Vec<_> = modes.modes.iter().filter(|m| m.im > 0.0).collect();
        assert_eq!(oscillating.len(), 1, "{modes:?}");
        let m = oscillating[0];
        assert!(
            m.re.abs() < 1e-12 && (m.im - frequency).abs() < 1e-12 * frequency,
            "axis {axis}: {m:?} vs {frequency}"
        );
        assert!((m.period.unwrap() - std::f64::consts::TAU / frequency).abs() < 1e-9);
        assert_eq!(m.zeta, Some(0.0));
        assert_eq!(m.settling_time, None);
        // The third eigenvalue is the spin itself: neutral.
        assert!(modes.eigenvalues.iter().any(|&(re, im)| re.abs() < 1e-12 && im == 0.0));
    }
}

#[test]
fn a_spin_about_the_intermediate_axis_diverges_at_the_closed_form_rate() {
    let j: [f64; 3] = [400.0, 750.0, 850.0];
    let n: f64 = 0.7;
    let rate = n * ((j[1] - j[0]) * (j[2] - j[1]) / (j[0] * j[2])).sqrt();
    let mut p = spin(j, 1, n);
    let rates = state_indices(p.as_ref(), &["omega_x", "omega_y", "omega_z"]).unwrap();
    let modes = analyse(p.as_mut(), Some(&rates)).unwrap();
    let growing: Vec<_> = modes.modes.iter().filter(|m| m.re > 1e-9).collect();
    assert_eq!(growing.len(), 1, "{modes:?}");
    let m = growing[0];
    assert!(m.im == 0.0 && (m.re - rate).abs() < 1e-12 * rate, "{m:?} vs {rate}");
    assert_eq!((m.zeta, m.period, m.settling_time), (Some(-1.0), None, None));
    assert!((m.time_constant.unwrap() - 1.0 / rate).abs() < 1e-9);
    assert!(
        modes
            .eigenvalues
            .iter()
            .any(|&(re, im)| (re + rate).abs() < 1e-12 * rate && im == 0.0)
    );
}

#[test]
fn a_point_that_is_not_steady_is_refused_naming_the_largest_derivative() {
    // Tumbling (Ex. 13.2's rates): omega is not steady; nor is the attitude of a spin.
    let mut p = rigid([4000.0, 7500.0, 8500.0], [0.1, -0.2, 0.5], 1e-10);
    let err = analyse(p.as_mut(), None).unwrap_err();
    assert!(matches!(err, ModesError::NotAnEquilibrium { .. }), "{err}");
    let mut p = spin([400.0, 750.0, 850.0], 2, 0.7);
    let err = analyse(p.as_mut(), None).unwrap_err().to_string();
    assert!(err.contains("dq") && err.contains("--states"), "{err}");
    let err = state_indices(p.as_ref(), &["omega_w"]).unwrap_err().to_string();
    assert!(err.contains("omega_w") && err.contains("omega_x"), "{err}");
    let err = state_indices(p.as_ref(), &["omega_x", "omega_y", "omega_x"]).unwrap_err();
    assert!(
        matches!(&err, ModesError::DuplicateState { name } if name == "omega_x"),
        "{err}"
    );
}

#[test]
fn a_body_at_rest_has_only_neutral_roots() {
    // At rest every root is 0 (A is nilpotent: the rates drive the quaternion and
    // nothing drives the rates). Rounding splits them by 1e-9 rad/s, which once
    // printed as an unstable mode with a time constant of 5e8 s (ex13_4's equilibrium).
    let mut p = rigid([400.0, 750.0, 850.0], [0.0, 0.0, 0.0], 1e-10);
    let modes = analyse(p.as_mut(), None).unwrap();
    assert!(
        modes.eigenvalues.iter().all(|&(re, im)| re == 0.0 && im == 0.0),
        "{:?}",
        modes.eigenvalues
    );
    assert!(
        modes
            .modes
            .iter()
            .all(|m| m.time_constant.is_none() && m.period.is_none()),
        "{:?}",
        modes.modes
    );
}

#[test]
fn every_scenario_is_analysed_or_refused_with_a_sentence() {
    for (name, _) in attitude::scenario::BUILTIN {
        let s = attitude::scenario::Scenario::load(name).unwrap();
        let mut p = attitude::scenario::equilibrium_plant(&s).unwrap();
        match analyse(p.as_mut(), None) {
            Ok(a) => {
                assert_eq!(a.eigenvalues.len(), p.description().states.len(), "{name}");
                assert!(a.modes.iter().all(|m| m.omega_n.is_finite()), "{name}");
            }
            Err(ModesError::NotAnEquilibrium { .. }) => {}
            Err(e) => panic!("{name}: {e}"),
        }
    }
    assert!(!CATALOG.is_empty());
}
