//! Linear modes of a plant at its current point, for the mode-naming tests: the
//! eigenvalues of the exact Jacobian A and, for each, how much every state takes part.

use attitude::model::ModeShape;
use attitude::simulator::Plant;
use nalgebra::{Complex, DMatrix};

/// One mode: its eigenvalue and |v_i| of its eigenvector scaled so the largest is 1.
#[derive(Debug, Clone)]
pub struct Mode {
    /// The eigenvalue (imaginary part >= 0 for a complex pair's representative) [1/s].
    pub eigenvalue: Complex<f64>,
    /// |v_i| / max |v|, per state.
    pub participation: Vec<f64>,
    /// The model's name for it.
    pub name: Option<&'static str>,
}

impl Mode {
    /// Natural frequency |lambda| [rad/s].
    pub fn frequency(&self) -> f64 {
        self.eigenvalue.norm()
    }

    /// Damping ratio -Re(lambda)/|lambda|.
    pub fn damping(&self) -> f64 {
        -self.eigenvalue.re / self.eigenvalue.norm()
    }

    /// The participation of the state called `name`.
    pub fn of(&self, plant: &dyn Plant, name: &str) -> f64 {
        let i = plant.description().states.iter().position(|v| v.name == name).unwrap_or_else(|| panic!("no state {name}"));
        self.participation[i]
    }
}

/// The modes of `plant` at its current point: eigenvalues of A = d(dx/dt)/dx
/// (nalgebra's `complex_eigenvalues`), one per complex pair, each with the null
/// vector of A - lambda I (the right singular vector of the smallest singular value).
pub fn modes(plant: &mut dyn Plant) -> Vec<Mode> {
    let a = plant.linearize().unwrap().a;
    let n = a.nrows();
    let mut out = Vec::new();
    for lambda in a.complex_eigenvalues().iter().filter(|l| l.im >= 0.0) {
        let shifted = DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, j)], 0.0) - if i == j { *lambda } else { Complex::new(0.0, 0.0) });
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.unwrap();
        let k = (0..n).min_by(|&x, &y| svd.singular_values[x].total_cmp(&svd.singular_values[y])).unwrap();
        let magnitudes: Vec<f64> = (0..n).map(|i| v_t[(k, i)].norm()).collect();
        let largest = magnitudes.iter().copied().fold(0.0, f64::max);
        let participation: Vec<f64> = magnitudes.iter().map(|m| m / largest).collect();
        let name = plant.mode_name(&ModeShape { re: lambda.re, im: lambda.im, participation: &participation });
        out.push(Mode { eigenvalue: *lambda, participation, name });
    }
    out
}
