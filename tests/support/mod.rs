//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod elliptic;
pub mod extrapolation;
pub mod flight;
pub mod modes;
pub mod reference;
pub mod sentence;

use attitude::integrator::Method;
use attitude::models::create_plant;
use attitude::simulator::{Linearize, Plant};

/// A RigidSpacecraft plant with principal (diagonal) inertia `j` [kg m^2], rates `w0`
/// [rad/s], identity attitude, DP5(4) at `rtol`.
pub fn rigid(j: [f64; 3], w0: [f64; 3], rtol: f64) -> Box<dyn Linearize> {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    for (name, v) in ["J_xx", "J_yy", "J_zz"].iter().zip(j) {
        p.set_by_name(name, v).unwrap();
    }
    for name in ["J_xy", "J_xz", "J_yz"] {
        p.set_by_name(name, 0.0).unwrap();
    }
    p.apply_parameters().unwrap();
    p.set_state(&[w0[0], w0[1], w0[2], 0.0, 0.0, 0.0, 1.0]).unwrap();
    p.set_method(Method::Dopri5 { rtol }).unwrap();
    p
}

/// Index of a calculated output of the plant's model.
pub fn output_index(p: &dyn Plant, name: &str) -> usize {
    p.description()
        .outputs
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no output {name}"))
}

/// Calculated outputs of the plant now.
pub fn outputs(p: &mut dyn Plant) -> Vec<f64> {
    let mut y = vec![0.0; p.description().outputs.len()];
    p.outputs(&mut y);
    y
}

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
