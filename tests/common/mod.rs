//! Shared helpers of the integration tests: seeded random rotations and poses.
#![allow(dead_code)]

use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3, Vector4};
use rand::{Rng, SeedableRng, rngs::StdRng};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// A unit vector uniform on the sphere (rejection from the cube).
pub fn random_unit(rng: &mut StdRng) -> Unit<Vector3<f64>> {
    loop {
        let v = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            return Unit::new_normalize(v);
        }
    }
}

/// A rotation uniform on SO(3) (unit quaternion uniform on S^3 by rejection).
pub fn random_rotation(rng: &mut StdRng) -> Rotation3<f64> {
    loop {
        let v = Vector4::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            return UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(v / n)).to_rotation_matrix();
        }
    }
}

/// A rotation by an angle in `[0, max_angle]` about a random axis.
pub fn random_small_rotation(rng: &mut StdRng, max_angle: f64) -> Rotation3<f64> {
    let axis = random_unit(rng);
    Rotation3::from_axis_angle(&axis, rng.random_range(0.0..=max_angle))
}

/// A robot of the symmetric form with parameters drawn at random (link angles 40 to 110 deg,
/// cones 0 to 75 and 15 to 80 deg, the platform's offset -90 to 90 deg), drawn again until the
/// robot file's checks accept it; with its file's text.
pub fn random_design(rng: &mut StdRng, name: &str) -> (rotacc::robot::Robot, String) {
    loop {
        let text = format!(
            "name = \"{name}\"\n[symmetric]\nalpha1_deg = {:.4}\nalpha2_deg = {:.4}\nbase_cone_deg = {:.4}\n\
             platform_cone_deg = {:.4}\nplatform_offset_deg = {:.4}\n",
            rng.random_range(40.0..110.0),
            rng.random_range(40.0..110.0),
            rng.random_range(0.0..75.0),
            rng.random_range(15.0..80.0),
            rng.random_range(-90.0..90.0),
        );
        if let Ok(robot) = rotacc::robot::file::parse(&text, name) {
            return (robot, text);
        }
    }
}
