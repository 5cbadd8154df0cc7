//! rotacc: rotational accuracy of axisymmetric robot end-effectors.
//!
//! Implements the error pair of Briot & Bonev (tilt `alpha` of the axis of symmetry and
//! torsion `beta` about it) and applies it to the Agile Eye spherical parallel robot.
//! The math modules ([`rotation_error`], [`tilt_torsion`], [`agile_eye`]) do no I/O and
//! know nothing of Rerun, so that they can be tested and benchmarked alone.

// `!(x > tol)` is used on purpose: unlike `x <= tol` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod agile_eye;
pub mod cli;
pub mod error;
pub mod euler;
pub mod export;
pub mod fnv;
pub mod input;
pub mod measure;
pub mod mechanism;
pub mod options;
pub mod pose;
pub mod record;
pub mod robot;
pub mod rotation;
pub mod rotation_error;
pub mod run;
pub mod sweep;
pub mod tilt_torsion;

pub use error::KinematicsError;
