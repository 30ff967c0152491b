//! Linear modes of a state matrix for the tests: eigenvalues with eigenvectors and
//! the participation of each state (|v_i| scaled so the largest is 1), as
//! `attitude::model::ModeShape` carries them.

use nalgebra::{Complex, DMatrix};

/// One eigenvalue (im >= 0 of each conjugate pair) with its participation vector.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Real part [1/s].
    pub re: f64,
    /// Imaginary part [rad/s].
    pub im: f64,
    /// |v_i| / max |v|.
    pub participation: Vec<f64>,
}

/// The modes of `a`: every real eigenvalue and one of each complex pair, with the
/// eigenvector from the null space of (A - lambda I) by a complex SVD.
pub fn modes(a: &DMatrix<f64>) -> Vec<Mode> {
    let n = a.nrows();
    let scale = a.abs().max().max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for lambda in a.complex_eigenvalues().iter() {
        if lambda.im < -1e-12 * scale {
            continue;
        }
        let shifted = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(a[(i, j)], 0.0) - if i == j { *lambda } else { Complex::new(0.0, 0.0) }
        });
        let svd = shifted.svd(false, true);
        let k = (0..n)
            .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
            .unwrap();
        let v_t = svd.v_t.unwrap();
        let magnitudes: Vec<f64> = (0..n).map(|i| v_t[(k, i)].norm()).collect();
        let largest = magnitudes.iter().cloned().fold(0.0, f64::max);
        out.push(Mode {
            re: lambda.re,
            im: lambda.im.max(0.0),
            participation: magnitudes.iter().map(|m| m / largest).collect(),
        });
    }
    out
}
