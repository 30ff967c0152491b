//! Linear modes of a plant for the models' tests: eigenvalues of the exact Jacobian
//! (nalgebra) and eigenvector participations by inverse iteration, in the form a
//! model names them (`attitude::model::ModeShape`).

use nalgebra::{Complex, DMatrix, DVector};

/// One mode: eigenvalue re + i im (im >= 0 for a pair) and |v_i| scaled to a largest 1.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Real part [1/s].
    pub re: f64,
    /// Imaginary part [rad/s].
    pub im: f64,
    /// Participation of each state.
    pub participation: Vec<f64>,
}

/// The modes of `a`, one per real eigenvalue and one per complex pair.
pub fn modes(a: &DMatrix<f64>) -> Vec<Mode> {
    let n = a.nrows();
    let ac: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    let scale = a.amax().max(1e-300);
    a.complex_eigenvalues()
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|l| {
            // Inverse iteration on a slightly shifted eigenvalue.
            let shift = *l + Complex::new(1e-10 * scale, 1e-11 * scale);
            let lu = (&ac - DMatrix::<Complex<f64>>::identity(n, n) * shift).lu();
            let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
            for _ in 0..4 {
                v = lu.solve(&v).expect("shifted matrix is regular");
                let norm = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
                v /= Complex::new(norm, 0.0);
            }
            let participation: Vec<f64> = v.iter().map(|c| c.norm()).collect();
            let top = participation.iter().copied().fold(0.0, f64::max);
            Mode { re: l.re, im: l.im.abs(), participation: participation.iter().map(|p| p / top).collect() }
        })
        .collect()
}
