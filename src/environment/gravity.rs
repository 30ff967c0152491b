//! Gravity of an oblate Earth with the zonal harmonics J2, J3, J4: the chapter's
//! `gravity(r, delta)`, which returns the radial component g_c and the latitudinal
//! component g_delta used in eq. 13.118 (g = g_c K + g_delta I in the local
//! north-east-down frame I, J, K).
//!
//! Derivation. The zonal potential (positive convention, acceleration = grad U) is
//!
//! U = (mu / r) [1 - sum_{n=2..4} J_n (R / r)^n P_n(sin delta)],
//!
//! with r the distance from the Earth's centre, delta the geocentric latitude and P_n the
//! Legendre polynomials. Down is -r^ and north is the direction of increasing delta, so
//!
//! g_c = -dU/dr = (mu / r^2) [1 - sum (n + 1) J_n (R / r)^n P_n(sin delta)],
//! g_delta = (1 / r) dU/d(delta) = -(mu / r^2) cos(delta) sum J_n (R / r)^n P_n'(sin delta),
//!
//! P_2' = 3 x, P_3' = (15 x^2 - 3) / 2, P_4' = (35 x^3 - 15 x) / 2 (x = sin delta). The
//! chapter calls `gravity(r, delta)` (Tables 13.9-13.11) without listing it; the book's
//! listing of it (ch. 3, `gravity.m`) writes the same g_c but differs in g_delta in two
//! ways this module does not follow: its J4 term has (7 sin^2 delta - 1) where the
//! derivative of P_4 gives (7 sin^2 delta - 3), and it divides the J3 term by sin delta
//! after factoring sin delta out, which is 0/0 (NaN) on the equator. Here the J3 term is
//! written without the division, finite and smooth at every latitude.

use crate::scalar::{Scalar, c};

/// Earth's rotation rate Omega relative to inertial space [rad/s]: the WGS 84 and IERS
/// nominal mean angular velocity 7.292115e-5 rad/s.
pub const EARTH_ROTATION_RATE: f64 = 7.292_115e-5;

/// The constants of a zonal gravity field up to degree 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZonalGravity {
    /// Gravitational parameter mu = G M [m^3/s^2].
    pub mu: f64,
    /// Reference (equatorial) radius R of the harmonic expansion \[m\].
    pub radius: f64,
    /// Unnormalised zonal coefficient J2.
    pub j2: f64,
    /// Unnormalised zonal coefficient J3.
    pub j3: f64,
    /// Unnormalised zonal coefficient J4.
    pub j4: f64,
}

/// Gravitational acceleration in the local horizon frame (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity<S> {
    /// Radial component towards the Earth's centre (down, K) [m/s^2].
    pub g_c: S,
    /// Component along increasing latitude (north, I) [m/s^2].
    pub g_delta: S,
}

impl<S: Scalar> Gravity<S> {
    /// Magnitude sqrt(g_c^2 + g_delta^2) [m/s^2].
    pub fn magnitude(&self) -> S {
        (self.g_c * self.g_c + self.g_delta * self.g_delta).sqrt()
    }
}

impl ZonalGravity {
    /// The Earth of EGM96 (Lemoine et al. 1998, NASA/TP-1998-206861), the default:
    /// mu = 3.986004415e14 m^3/s^2, R = 6 378 136.3 m, and the unnormalised zonals
    /// J2 = 1.08262668355315e-3, J3 = -2.53265648533224e-6, J4 = -1.619621591367e-6
    /// (J_n = -C_n0; the values of Orekit's `Constants.EGM96_EARTH_*`).
    pub const EGM96: ZonalGravity = ZonalGravity {
        mu: 3.986_004_415e14,
        radius: 6_378_136.3,
        j2: 1.082_626_683_553_15e-3,
        j3: -2.532_656_485_332_24e-6,
        j4: -1.619_621_591_367e-6,
    };

    /// The constants of the book's `gravity.m` (Tewari, *Atmospheric and Space Flight
    /// Dynamics*, ch. 3), for reproducing its numbers: mu = 3.986004e14 m^3/s^2,
    /// R = 6 378 135 m, J2 = 1.08263e-3, J3 = 2.532153e-7, J4 = 1.6109876e-7. Its J3 and
    /// J4 are a tenth of the Earth's and of the opposite sign (compare [`Self::EGM96`]);
    /// together they change g_c by up to 2.1e-5 relative (near the poles).
    pub const TEWARI: ZonalGravity = ZonalGravity {
        mu: 3.986_004e14,
        radius: 6_378_135.0,
        j2: 1.082_63e-3,
        j3: 2.532_153e-7,
        j4: 1.610_987_6e-7,
    };

    /// A spherical Earth with the EGM96 mu and R: g_c = mu / r^2, g_delta = 0.
    pub const SPHERICAL: ZonalGravity = ZonalGravity {
        j2: 0.0,
        j3: 0.0,
        j4: 0.0,
        ..ZonalGravity::EGM96
    };

    /// The potential U [m^2/s^2] at distance `radius` \[m\] from the centre and geocentric
    /// latitude `latitude` \[rad\] (positive: the acceleration is grad U).
    pub fn potential<S: Scalar>(&self, radius: S, latitude: S) -> S {
        let x = latitude.sin();
        let q = c::<S>(self.radius) / radius;
        let q2 = q * q;
        let [p2, p3, p4] = legendre(x);
        let sum = q2 * (c::<S>(self.j2) * p2 + q * (c::<S>(self.j3) * p3 + q * c::<S>(self.j4) * p4));
        c::<S>(self.mu) / radius * (S::one() - sum)
    }

    /// The gravitational acceleration at distance `radius` \[m\] from the centre and
    /// geocentric latitude `latitude` \[rad\], as g_c (down) and g_delta (north).
    pub fn gravity<S: Scalar>(&self, radius: S, latitude: S) -> Gravity<S> {
        let (x, cos_latitude) = (latitude.sin(), latitude.cos());
        let q = c::<S>(self.radius) / radius;
        let q2 = q * q;
        let mu_r2 = c::<S>(self.mu) / (radius * radius);
        let [p2, p3, p4] = legendre(x);
        let (j2, j3, j4) = (c::<S>(self.j2), c::<S>(self.j3), c::<S>(self.j4));
        let radial = q2 * (c::<S>(3.0) * j2 * p2 + q * (c::<S>(4.0) * j3 * p3 + q * c::<S>(5.0) * j4 * p4));
        let x2 = x * x;
        let dp2 = c::<S>(3.0) * x;
        let dp3 = (c::<S>(15.0) * x2 - c::<S>(3.0)) * c::<S>(0.5);
        let dp4 = (c::<S>(35.0) * x2 - c::<S>(15.0)) * x * c::<S>(0.5);
        let latitudinal = q2 * (j2 * dp2 + q * (j3 * dp3 + q * j4 * dp4));
        Gravity {
            g_c: mu_r2 * (S::one() - radial),
            g_delta: -mu_r2 * cos_latitude * latitudinal,
        }
    }
}

/// The chapter's `gravity(r, delta)` with the EGM96 constants: g_c (down) and g_delta
/// (north) [m/s^2] at distance `radius` \[m\] from the centre and geocentric latitude
/// `latitude` \[rad\].
pub fn gravity<S: Scalar>(radius: S, latitude: S) -> Gravity<S> {
    ZonalGravity::EGM96.gravity(radius, latitude)
}

/// Legendre polynomials P_2, P_3, P_4 at x.
fn legendre<S: Scalar>(x: S) -> [S; 3] {
    let x2 = x * x;
    let p2 = (c::<S>(3.0) * x2 - S::one()) * c::<S>(0.5);
    let p3 = (c::<S>(5.0) * x2 - c::<S>(3.0)) * x * c::<S>(0.5);
    let p4 = ((c::<S>(35.0) * x2 - c::<S>(30.0)) * x2 + c::<S>(3.0)) * c::<S>(0.125);
    [p2, p3, p4]
}
