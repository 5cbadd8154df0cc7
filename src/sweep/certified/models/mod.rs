//! Taylor models on regions of the joint-error box: first order with a rigorous remainder
//! (`affine.rs`) and second order (`quadratic.rs`), with the arithmetic that propagates them
//! through the kinematics.

pub(crate) mod affine;
pub(crate) mod quadratic;
