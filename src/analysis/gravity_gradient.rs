//! Closed forms of gravity-gradient attitude motion in a circular orbit of rate n
//! (section 13.7.3): the linear pitch libration (eq. 13.95, 13.97), the roll-yaw
//! characteristic equation (13.98-13.99), the stability conditions (13.100), and the
//! equilibrium attitude of a body given by a full inertia tensor.
//!
//! Axes as in [`crate::models::gravity_gradient_spacecraft`]: at equilibrium body x is
//! along the orbital velocity, y along the orbit normal and z along the local
//! vertical; `j_xx`, `j_yy`, `j_zz` are the principal moments about those axes [kg m^2].

use nalgebra::Matrix3;

use crate::inertia::principal_axes;
use crate::kinematics::quaternion_from_dcm;

/// The inertia ratios of eq. 13.99: j_x = (J_yy - J_zz)/J_xx, j_z = (J_yy - J_xx)/J_zz.
pub fn inertia_ratios(j_xx: f64, j_yy: f64, j_zz: f64) -> (f64, f64) {
    ((j_yy - j_zz) / j_xx, (j_yy - j_xx) / j_zz)
}

/// The two roots s^2 [1/s^2] of the roll-yaw characteristic equation 13.98,
/// s^4 + n^2 (1 + 3 j_x + j_x j_z) s^2 + 4 n^4 j_x j_z = 0, as (re, im) pairs.
pub fn roll_yaw_s2_roots(n: f64, j_xx: f64, j_yy: f64, j_zz: f64) -> [(f64, f64); 2] {
    let (jx, jz) = inertia_ratios(j_xx, j_yy, j_zz);
    let b = n * n * (1.0 + 3.0 * jx + jx * jz);
    let c = 4.0 * n.powi(4) * jx * jz;
    let discriminant = b * b - 4.0 * c;
    if discriminant >= 0.0 {
        let root = discriminant.sqrt();
        [((-b - root) / 2.0, 0.0), ((-b + root) / 2.0, 0.0)]
    } else {
        let root = (-discriminant).sqrt();
        [(-b / 2.0, -root / 2.0), (-b / 2.0, root / 2.0)]
    }
}

/// The roll-yaw (nutation) frequencies [rad/s], larger first, when eq. 13.98 has two
/// negative real roots s^2 = -omega^2; `None` when the roll-yaw motion is unstable.
pub fn roll_yaw_frequencies(n: f64, j_xx: f64, j_yy: f64, j_zz: f64) -> Option<[f64; 2]> {
    let [(a, a_im), (b, b_im)] = roll_yaw_s2_roots(n, j_xx, j_yy, j_zz);
    (a_im == 0.0 && b_im == 0.0 && a < 0.0 && b < 0.0).then(|| [(-a).sqrt(), (-b).sqrt()])
}

/// The pitch libration frequency n sqrt(3 (J_xx - J_zz)/J_yy) of eq. 13.97 [rad/s];
/// `None` when J_xx <= J_zz, where eq. 13.95 diverges instead.
pub fn pitch_libration_frequency(n: f64, j_xx: f64, j_yy: f64, j_zz: f64) -> Option<f64> {
    (j_xx > j_zz).then(|| n * (3.0 * (j_xx - j_zz) / j_yy).sqrt())
}

/// Linear stability of the gravity-gradient equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stability {
    /// The pitch libration is an oscillation: J_xx > J_zz (eq. 13.97).
    pub pitch: bool,
    /// The roll-yaw motion is an oscillation: eq. 13.100,
    /// 1 + 3 j_x + j_x j_z >= 4 sqrt(j_x j_z) and j_x j_z > 0.
    pub roll_yaw: bool,
}

impl Stability {
    /// Both motions are oscillations (no eigenvalue with a positive real part).
    pub fn is_stable(&self) -> bool {
        self.pitch && self.roll_yaw
    }
}

/// The stability conditions of eq. 13.97 and 13.100 for principal moments about the
/// equilibrium's velocity, orbit-normal and vertical axes.
pub fn stability(j_xx: f64, j_yy: f64, j_zz: f64) -> Stability {
    let (jx, jz) = inertia_ratios(j_xx, j_yy, j_zz);
    let product = jx * jz;
    Stability {
        pitch: j_xx > j_zz,
        roll_yaw: product > 0.0 && 1.0 + 3.0 * jx + product >= 4.0 * product.sqrt(),
    }
}

/// The stable equilibrium of a body with inertia tensor `j` (body axes, full tensor):
/// the orbit-to-body quaternion (q4 >= 0) that puts the major principal axis on the
/// orbit normal, the minor one on the local vertical and the intermediate one along
/// the velocity (J_yy > J_xx > J_zz in the chapter's labels, the only ordering
/// stable with internal energy dissipation), and the inertial body rate n o2 there.
pub fn stable_equilibrium(j: &Matrix3<f64>, n: f64) -> ([f64; 4], [f64; 3]) {
    let axes = principal_axes(j);
    // Columns of C_p are the principal axes in body components, moments ascending:
    // minor, intermediate, major. The orbit-to-body matrix has the body components
    // of o1, o2, o3 as its columns: intermediate, major, minor.
    let (minor, intermediate, major) = (axes.c_p.column(0), axes.c_p.column(1), axes.c_p.column(2));
    let mut dcm = Matrix3::from_columns(&[intermediate.into_owned(), major.into_owned(), minor.into_owned()]);
    if dcm.determinant() < 0.0 {
        // The axes have no sign; keep a rotation by reversing the vertical.
        let flipped = -dcm.column(2).into_owned();
        dcm.set_column(2, &flipped);
    }
    let normal = dcm.column(1) * n;
    (quaternion_from_dcm(&dcm), [normal.x, normal.y, normal.z])
}
