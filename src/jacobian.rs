//! Exact Jacobians of a model's derivative and output functions by forward-mode dual
//! numbers: the same generic model code, evaluated on `num_dual::Dual64`.
//!
//! These are what FMI directional derivatives and linear-mode analysis are built on.

use nalgebra::DMatrix;
use num_dual::Dual64;

use crate::model::Model;

/// The linearisation of a model about (t, x, u):
/// d(dx/dt) = A dx + B du, dy = C dx + D du (y the calculated outputs).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// d(dx/dt)/dx.
    pub a: DMatrix<f64>,
    /// d(dx/dt)/du.
    pub b: DMatrix<f64>,
    /// dy/dx.
    pub c: DMatrix<f64>,
    /// dy/du.
    pub d: DMatrix<f64>,
}

/// Linearises `model` at time `t` \[s\], state `x` and inputs `u`, exactly (to rounding),
/// by one dual-number evaluation per state and per input.
pub fn linearize<M: Model>(model: &M, data: &M::Data, t: f64, x: &[f64], u: &[f64]) -> Linearization {
    let (nx, nu, ny) = (x.len(), u.len(), model.description().outputs.len());
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DMatrix::zeros(nx, nu);
    let mut c = DMatrix::zeros(ny, nx);
    let mut d = DMatrix::zeros(ny, nu);
    let mut xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut ud: Vec<Dual64> = u.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut dx = vec![Dual64::from_re(0.0); nx];
    let mut y = vec![Dual64::from_re(0.0); ny];
    let td = Dual64::from_re(t);
    for k in 0..nx + nu {
        if k < nx {
            xd[k] = Dual64::new(x[k], 1.0);
        } else {
            ud[k - nx] = Dual64::new(u[k - nx], 1.0);
        }
        model.derivatives(data, td, &xd, &ud, &mut dx);
        model.outputs(data, td, &xd, &ud, &mut y);
        for i in 0..nx {
            if k < nx {
                a[(i, k)] = dx[i].eps
            } else {
                b[(i, k - nx)] = dx[i].eps
            }
        }
        for i in 0..ny {
            if k < nx {
                c[(i, k)] = y[i].eps
            } else {
                d[(i, k - nx)] = y[i].eps
            }
        }
        if k < nx {
            xd[k] = Dual64::from_re(x[k]);
        } else {
            ud[k - nx] = Dual64::from_re(u[k - nx]);
        }
    }
    Linearization { a, b, c, d }
}
