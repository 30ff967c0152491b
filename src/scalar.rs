//! The scalar type every model is written over.
//!
//! Models are generic over `S: Scalar` so that the same derivative function runs on
//! `f64` in the stepping engine and on dual numbers (`num_dual::Dual64`) when an exact
//! Jacobian is wanted (see [`crate::jacobian`]).

use nalgebra::RealField;

/// A real scalar a model can be evaluated on: `f64`, or a dual number.
pub trait Scalar: RealField + Copy {}

impl<T: RealField + Copy> Scalar for T {}

/// Lifts an `f64` constant (a parameter, a literal) into the scalar type `S`.
#[inline(always)]
pub fn c<S: Scalar>(value: f64) -> S {
    S::from_subset(&value)
}

/// The real part of a scalar as an `f64` (the value itself for `f64`).
#[inline(always)]
pub fn re<S: Scalar>(value: S) -> f64 {
    value.to_subset_unchecked()
}

/// atan2(y, x) in [-pi, pi] with a derivative that is right everywhere but the
/// origin (where it is taken as zero).
///
/// `num_dual` computes the derivative of atan2 through atan(y/x), which is NaN where
/// x = 0 (a 3-2-1 roll angle of exactly 90 deg, say). This evaluates atan of the
/// smaller ratio instead, so the derivative (x dy - y dx)/(x^2 + y^2) comes out
/// finite, and fixes the value with a constant offset taken from the real parts.
pub fn atan2<S: Scalar>(y: S, x: S) -> S {
    let (yr, xr) = (re(y), re(x));
    let exact = yr.atan2(xr);
    if xr == 0.0 && yr == 0.0 {
        // No direction at the origin: the value atan2 gives, and no derivative.
        return c(exact);
    }
    let branch = if xr.abs() >= yr.abs() {
        (y / x).atan()
    } else {
        -(x / y).atan()
    };
    // The offset is a multiple of pi/2, chosen from the real parts; adding a constant
    // leaves the derivative alone.
    branch + c::<S>(exact - re(branch))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn atan2_has_the_right_value_and_derivative_in_every_quadrant_and_on_the_axes() {
        for k in 0..16 {
            let angle = -std::f64::consts::PI + (k as f64 + 0.5) * std::f64::consts::TAU / 16.0;
            for a in [
                angle,
                0.0,
                std::f64::consts::FRAC_PI_2,
                -std::f64::consts::FRAC_PI_2,
                std::f64::consts::PI,
            ] {
                let (x, y) = (2.0 * a.cos(), 2.0 * a.sin());
                assert!((atan2(y, x) - y.atan2(x)).abs() < 1e-15, "{a}");
                // d/dx and d/dy of atan2(y, x) are -y/r^2 and x/r^2.
                let by_x = atan2(Dual64::from_re(y), Dual64::new(x, 1.0));
                let by_y = atan2(Dual64::new(y, 1.0), Dual64::from_re(x));
                assert!((by_x.re - y.atan2(x)).abs() < 1e-15);
                assert!(
                    (by_x.eps + y / 4.0).abs() < 1e-15 && (by_y.eps - x / 4.0).abs() < 1e-15,
                    "{a}: {} {}",
                    by_x.eps,
                    by_y.eps
                );
            }
        }
        for (y, x) in [(0.0f64, 0.0f64), (0.0, -0.0), (-0.0, -0.0)] {
            assert_eq!(atan2(y, x).to_bits(), f64::atan2(y, x).to_bits());
            assert_eq!(atan2(Dual64::new(y, 1.0), Dual64::new(x, 1.0)).eps, 0.0);
        }
    }
}
