//! The robot at a slice's worst pixel: the nominal configuration and the actual one that
//! the joint offsets of the maximum give, for the recording to draw.

use super::Slice;
use super::stats::Worst;
use crate::mechanism::Mechanism;
use crate::robot::{Joints, WorkingMode};
use nalgebra::Rotation3;

/// Joints and platform orientation of the robot.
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
/// their orientation from the DK in the same mode, on the branch through the nominal; `None`
/// where either is singular.
pub fn worst_pose(slice: &Slice, worst: &Worst, mode: WorkingMode, mechanism: &Mechanism) -> Option<WorstPose> {
    let tt = slice.tt_at(worst.pixel)?;
    let dq = worst.joint_offsets_deg.map(f64::to_radians);
    let r0 = mechanism.orientation_from_tt(tt);
    let q0 = mechanism.inverse_kinematics(&r0, mode).ok()?;
    let q1 = [q0[0] + dq[0], q0[1] + dq[1], q0[2] + dq[2]];
    let r1 = mechanism.direct_kinematics_near(&q1, mode, &r0).ok()?;
    Some(WorstPose {
        nominal: Configuration { joints: q0, orientation: r0 },
        actual: Configuration { joints: q1, orientation: r1 },
    })
}
