//! The robot in 3D: at home, static, and at each slice's worst-alpha pixel.

use super::geometry::RobotDrawing;
use super::{At, RecordError, Recording, colors};
use crate::mechanism::Mechanism;
use crate::sweep::worst_pose::{Configuration, WorstPose};

/// `home/robot/*` and `robot/actuators`: the actuators in both views, the robot at home (q = 0).
pub(super) fn log_home(rec: &Recording, robot: &Mechanism) -> Result<(), RecordError> {
    let home = RobotDrawing::of(robot, &[0.0; 3], &nalgebra::Rotation3::identity());
    log_actuators(rec, "home/robot", &home)?;
    log_actuators(rec, "robot", &home)?;
    log_robot(rec, "home/robot", At::Static, &home, colors::NOMINAL)
}

/// `robot/nominal/*` (blue) and `robot/actual/*` (orange).
pub(super) fn log_worst_pose(rec: &Recording, at: At, pose: &WorstPose, robot: &Mechanism) -> Result<(), RecordError> {
    let drawing = |c: &Configuration| RobotDrawing::of(robot, &c.joints, &c.orientation);
    log_robot(rec, "robot/nominal", at, &drawing(&pose.nominal), colors::NOMINAL)?;
    log_robot(rec, "robot/actual", at, &drawing(&pose.actual), colors::ACTUAL)
}

/// `{base}/actuators`: the actuator axes u1, u2, u3 (they do not move).
fn log_actuators(rec: &Recording, base: &str, drawing: &RobotDrawing) -> Result<(), RecordError> {
    rec.log(
        format!("{base}/actuators"),
        At::Static,
        &rerun::Arrows3D::from_vectors(drawing.actuators.iter().map(|s| s[1]))
            .with_labels(["u1", "u2", "u3"])
            .with_colors([colors::BASE])
            .with_radii([rerun::Radius::new_ui_points(2.5)]),
    )
}

/// `{base}/{proximal,distal,platform,camera}`: links, platform and camera axis in `color`.
fn log_robot(rec: &Recording, base: &str, at: At, drawing: &RobotDrawing, color: [u8; 3]) -> Result<(), RecordError> {
    let thin = rerun::Radius::new_ui_points(2.0);
    rec.log(
        format!("{base}/proximal"),
        at,
        &rerun::LineStrips3D::new(drawing.proximal.clone()).with_colors([colors::BASE]).with_radii([thin]),
    )?;
    rec.log(
        format!("{base}/distal"),
        at,
        &rerun::LineStrips3D::new(drawing.distal.clone()).with_colors([color]).with_radii([thin]),
    )?;
    rec.log(
        format!("{base}/platform"),
        at,
        &rerun::LineStrips3D::new([drawing.platform.clone()]).with_colors([color]).with_radii([thin]),
    )?;
    rec.log(
        format!("{base}/camera"),
        at,
        &rerun::Arrows3D::from_vectors([drawing.camera])
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(3.0)]),
    )
}
