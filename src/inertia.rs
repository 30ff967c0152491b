//! Inertia tensors: principal axes (eq. 13.27-13.31) and the parallel-axes theorem
//! (footnote 6 of section 13.7).
//!
//! A tensor is the matrix of eq. 13.16 with its entries as written in the chapter's
//! examples: `J_xy` is the (x, y) entry of the matrix [kg m^2].

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::format::Short;

/// The six independent entries of a symmetric inertia tensor, as a matrix [kg m^2].
pub fn tensor(j_xx: f64, j_yy: f64, j_zz: f64, j_xy: f64, j_xz: f64, j_yz: f64) -> Matrix3<f64> {
    Matrix3::new(j_xx, j_xy, j_xz, j_xy, j_yy, j_yz, j_xz, j_yz, j_zz)
}

/// Principal moments and axes of an inertia tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalAxes {
    /// Principal moments, ascending [kg m^2].
    pub moments: Vector3<f64>,
    /// C_p of eq. 13.27: its columns are the principal axes in body components, so
    /// omega = C_p omega_p and J_p = C_p^T J C_p (eq. 13.31). A proper rotation
    /// (det = +1) with a non-negative diagonal where the axes allow it.
    pub c_p: Matrix3<f64>,
}

/// Principal axes of a symmetric tensor by symmetric eigen-decomposition.
pub fn principal_axes(j: &Matrix3<f64>) -> PrincipalAxes {
    let eig = SymmetricEigen::new(*j);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mut moments = Vector3::zeros();
    let mut c_p = Matrix3::zeros();
    for (k, &i) in order.iter().enumerate() {
        moments[k] = eig.eigenvalues[i];
        let mut axis = eig.eigenvectors.column(i).into_owned();
        // Eigenvectors have no sign; choose the one pointing along its own body axis,
        // as MATLAB's eig does for Ex. 13.1.
        if axis[k] < 0.0 {
            axis = -axis;
        }
        c_p.set_column(k, &axis);
    }
    if c_p.determinant() < 0.0 {
        // Keep a right-handed frame: flip the axis least aligned with its body axis.
        let k = (0..3)
            .min_by(|&a, &b| c_p[(a, a)].abs().total_cmp(&c_p[(b, b)].abs()))
            .unwrap_or(2);
        let flipped = -c_p.column(k).into_owned();
        c_p.set_column(k, &flipped);
    }
    PrincipalAxes { moments, c_p }
}

/// Inertia tensor about a point displaced by `offset` \[m\] from the centre of mass,
/// for a body of `mass` \[kg\] whose tensor about its centre of mass is `j_cm`:
/// J = J' + m (|d|^2 I - d d^T), the matrix of footnote 6.
pub fn parallel_axes(j_cm: &Matrix3<f64>, mass: f64, offset: &Vector3<f64>) -> Matrix3<f64> {
    j_cm + (Matrix3::identity() * offset.norm_squared() - offset * offset.transpose()) * mass
}

/// Says why a tensor cannot be used as a rigid body's inertia, if it cannot: it must
/// be finite and positive definite. The triangle inequality J1 + J2 >= J3 of real mass
/// distributions is not required (see [`violates_triangle_inequality`]): the chapter's
/// own Ex. 13.1 tensor violates it, and Euler's equations do not need it.
pub fn check_tensor(j: &Matrix3<f64>) -> Result<(), InertiaError> {
    if j.iter().any(|v| !v.is_finite()) {
        return Err(InertiaError::NotFinite);
    }
    let moments = principal_axes(j).moments;
    if moments[0] <= 0.0 {
        return Err(InertiaError::NotPositiveDefinite {
            moments: [moments[0], moments[1], moments[2]],
        });
    }
    Ok(())
}

/// Why a tensor is no rigid body's inertia ([`check_tensor`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum InertiaError {
    /// An entry is NaN or infinite.
    #[error("the inertia tensor has an entry that is not finite")]
    NotFinite,
    /// The smallest principal moment is zero or negative.
    #[error(
        "the inertia tensor is not positive definite: its principal moments are {}, {}, {} kg m^2",
        Short(moments[0]),
        Short(moments[1]),
        Short(moments[2])
    )]
    NotPositiveDefinite {
        /// The principal moments, ascending [kg m^2].
        moments: [f64; 3],
    },
}

/// Whether the principal moments break J1 + J2 >= J3, which every real mass
/// distribution satisfies (equality for a lamina). Ex. 13.1's tensor does break it
/// (94.04 + 219.85 < 336.12 kg m^2).
pub fn violates_triangle_inequality(moments: &Vector3<f64>) -> bool {
    moments[0] + moments[1] < moments[2] * (1.0 - 1e-9)
}
