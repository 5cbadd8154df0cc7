//! The robot at a slice's worst pixel: the nominal configuration and the actual one that
//! the joint offsets of the maximum give, for the recording to draw.

use super::Slice;
use super::stats::Worst;
use crate::agile_eye::{Joints, WorkingMode, direct_kinematics_in_mode, inverse_kinematics, orientation_from_tt};
use nalgebra::Rotation3;

/// Joints and platform orientation of the Agile Eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Configuration {
    pub joints: Joints,
    pub orientation: Rotation3<f64>,
}

/// The nominal configuration at a pixel and the actual one at its maximum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorstPose {
    pub nominal: Configuration,
    pub actual: Configuration,
}

/// The pose of `worst` (a pixel of `slice` in working mode `mode`): the nominal joints from
/// the IK, the actual ones offset by the maximum's joint offsets as reported (degrees) and
/// their orientation from the DK in the same mode; `None` where either is singular.
pub fn worst_pose(slice: &Slice, worst: &Worst, mode: WorkingMode) -> Option<WorstPose> {
    let r0 = orientation_from_tt(slice.tt_at(worst.pixel)?);
    let q0 = inverse_kinematics(&r0, mode).ok()?;
    let dq = worst.joint_offsets_deg.map(f64::to_radians);
    let q1 = [q0[0] + dq[0], q0[1] + dq[1], q0[2] + dq[2]];
    let r1 = direct_kinematics_in_mode(&q1, mode).ok()?;
    Some(WorstPose {
        nominal: Configuration { joints: q0, orientation: r0 },
        actual: Configuration { joints: q1, orientation: r1 },
    })
}
