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
