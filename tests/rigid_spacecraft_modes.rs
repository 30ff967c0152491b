//! RigidSpacecraft names the nutation of a steady spin: the body rates linearised
//! alone (the attitude held, as `attitude modes --states omega_x,omega_y,omega_z`
//! does) have an imaginary pair at Euler's closed-form frequency about the major and
//! the minor axis, and a real pair about the intermediate one.

mod support;

use attitude::model::ModeShape;
use nalgebra::DMatrix;
use support::modes::modes;
use support::rigid;

/// The modes of the body rates about a steady spin `w0` of principal inertia `j`,
/// with a participation vector over all seven states (zero for the held quaternion).
fn rate_modes(j: [f64; 3], w0: [f64; 3]) -> Vec<(f64, f64, Option<&'static str>)> {
    let mut p = rigid(j, w0, 1e-10);
    let a = p.linearize().unwrap().a;
    let rates = DMatrix::from_fn(3, 3, |r, c| a[(r, c)]);
    modes(&rates)
        .into_iter()
        .map(|m| {
            let mut participation = m.participation.clone();
            participation.extend([0.0; 4]);
            (
                m.re,
                m.im,
                p.mode_name(&ModeShape {
                    re: m.re,
                    im: m.im,
                    participation: &participation,
                }),
            )
        })
        .collect()
}

#[test]
fn a_steady_spin_about_the_major_or_minor_axis_nutates_at_eulers_frequency() {
    let j: [f64; 3] = [4000.0, 7500.0, 8500.0];
    let n: f64 = 0.5;
    for (axis, w0) in [(2, [0.0, 0.0, n]), (0, [n, 0.0, 0.0])] {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        let nutation = n * ((j[axis] - j[a]) * (j[axis] - j[b]) / (j[a] * j[b])).sqrt();
        let found = rate_modes(j, w0);
        println!("spin about axis {axis}: {found:?}, closed form {nutation}");
        let named: Vec<_> = found.iter().filter(|m| m.2 == Some("nutation")).collect();
        assert_eq!(named.len(), 1);
        assert!((named[0].1 - nutation).abs() < 1e-12 * nutation && named[0].0.abs() < 1e-12 * nutation);
        // The other eigenvalue is the zero along the spin axis, unnamed.
        assert!(
            found
                .iter()
                .any(|m| m.2.is_none() && m.0.abs() < 1e-12 && m.1.abs() < 1e-12)
        );
    }
}

#[test]
fn a_spin_about_the_intermediate_axis_diverges_and_is_not_called_nutation() {
    let j: [f64; 3] = [4000.0, 7500.0, 8500.0];
    let n: f64 = 0.5;
    let found = rate_modes(j, [0.0, n, 0.0]);
    let growth = n * ((j[1] - j[0]) * (j[2] - j[1]) / (j[0] * j[2])).sqrt();
    println!("spin about the intermediate axis: {found:?}, closed-form growth {growth}");
    assert!(found.iter().all(|m| m.2.is_none()));
    assert!(found.iter().any(|m| (m.0 - growth).abs() < 1e-12 * growth));
}

#[test]
fn a_mode_carried_by_the_attitude_is_not_nutation() {
    let p = rigid([4000.0, 7500.0, 8500.0], [0.0, 0.0, 0.5], 1e-10);
    let mode = ModeShape {
        re: 0.0,
        im: 0.3,
        participation: &[0.1, 0.1, 0.0, 1.0, 0.5, 0.0, 0.0],
    };
    assert_eq!(p.mode_name(&mode), None);
    let short = ModeShape {
        re: 0.0,
        im: 0.3,
        participation: &[1.0],
    };
    assert_eq!(p.mode_name(&short), None);
}
