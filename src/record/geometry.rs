//! Pure geometry of what the recording draws: the polar frame over the maps, the colour
//! legend, the singularity marks in image coordinates, and the Agile Eye's links in 3D.
//! No Rerun types here, so that it can be tested alone.

use crate::agile_eye::singularity::SingularityCurve;
use crate::mechanism::Mechanism;
use crate::robot::Joints;
use crate::sweep::Raster;
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

/// A 2D polyline in image coordinates.
pub type Strip2 = Vec<[f32; 2]>;
/// A 3D polyline.
pub type Strip3 = Vec<[f32; 3]>;

fn to_image(raster: &Raster, phi: f64, theta: f64) -> [f32; 2] {
    let (u, v) = raster.image_coords(phi, theta);
    [u as f32, v as f32]
}

/// Tilt rings every `step` (radians) up to `theta_max`, each with its label position.
pub fn rings(raster: &Raster, step: f64) -> Vec<(f64, Strip2)> {
    let n = (raster.theta_max / step + 1e-9).floor() as usize;
    (1..=n)
        .map(|k| {
            let theta = k as f64 * step;
            let strip = (0..=180).map(|j| to_image(raster, j as f64 * 2.0 * PI / 180.0, theta)).collect();
            (theta, strip)
        })
        .collect()
}

/// Azimuth spokes every `step` (radians), from the center to the rim, with their azimuths.
pub fn spokes(raster: &Raster, step: f64) -> Vec<(f64, Strip2)> {
    let n = (2.0 * PI / step).round() as usize;
    (0..n)
        .map(|k| {
            let phi = k as f64 * step;
            (phi, vec![to_image(raster, phi, 0.0), to_image(raster, phi, raster.theta_max)])
        })
        .collect()
}

/// Where a label for `(phi, theta)` goes.
pub fn label_at(raster: &Raster, phi: f64, theta: f64) -> [f32; 2] {
    to_image(raster, phi, theta)
}

/// The point `distance` (image units) from `p` toward the centre of the disc of `raster`;
/// `p` itself at the centre.
pub fn toward_centre(raster: &Raster, p: [f32; 2], distance: f32) -> [f32; 2] {
    let c = raster.pixels as f32 / 2.0;
    let (dx, dy) = (c - p[0], c - p[1]);
    let len = dx.hypot(dy);
    if len <= distance { [c, c] } else { [p[0] + dx / len * distance, p[1] + dy / len * distance] }
}

/// A cross (two strokes) of half-size `s` at `p`.
pub fn cross(p: [f32; 2], s: f32) -> [Strip2; 2] {
    [vec![[p[0] - s, p[1] - s], [p[0] + s, p[1] + s]], vec![[p[0] - s, p[1] + s], [p[0] + s, p[1] - s]]]
}

/// The points where the slice `sigma` meets `curves`, inside the disc: `(curve, image position)`.
pub fn slice_crosses(curves: &[SingularityCurve], raster: &Raster, sigma: f64) -> Vec<(SingularityCurve, [f32; 2])> {
    curves
        .iter()
        .copied()
        .filter_map(|c| c.slice_point(sigma).map(|tt| (c, tt)))
        .filter(|(_, tt)| tt.theta <= raster.theta_max)
        .map(|(c, tt)| (c, to_image(raster, tt.phi, tt.theta)))
        .collect()
}

/// Those of `curves` lying whole in the slice `sigma`, clipped to the disc and cut into dashes of
/// `dash` samples (the paper draws them dotted).
pub fn slice_curves(
    curves: &[SingularityCurve],
    raster: &Raster,
    sigma: f64,
    dash: usize,
) -> Vec<(SingularityCurve, Vec<Strip2>)> {
    curves
        .iter()
        .copied()
        .filter(|c| c.lies_in_slice(sigma))
        .map(|c| {
            let mut dashes = Vec::new();
            let mut current: Strip2 = Vec::new();
            for (k, tt) in c.sample(721).into_iter().enumerate() {
                let on = (k / dash).is_multiple_of(2) && tt.theta <= raster.theta_max;
                if on {
                    current.push(to_image(raster, tt.phi, tt.theta));
                } else if !current.is_empty() {
                    dashes.push(std::mem::take(&mut current));
                }
            }
            if current.len() >= 2 {
                dashes.push(current);
            }
            dashes.retain(|d| d.len() >= 2);
            (c, dashes)
        })
        .collect()
}

/// The lowest torsion of the 3D T&T view, degrees; the view spans `[-60, 300)` so that each
/// `C+` curve (torsion `120 + 2t`, `t in [-90, 90]`) is drawn in one piece.
pub const TT_SPACE_SIGMA_MIN_DEG: f64 = -60.0;

/// A point of T&T space in the 3D view: `(theta cos phi, theta sin phi, sigma)`, degrees,
/// with sigma in `[-60, 300)`.
pub fn tt_space_point(phi: f64, theta: f64, sigma: f64) -> [f32; 3] {
    let t = theta.to_degrees();
    let s = (sigma.to_degrees() - TT_SPACE_SIGMA_MIN_DEG).rem_euclid(360.0) + TT_SPACE_SIGMA_MIN_DEG;
    [(t * phi.cos()) as f32, (t * phi.sin()) as f32, s as f32]
}

/// `curves` in T&T space, for theta up to 180 deg.
pub fn tt_space_curves(curves: &[SingularityCurve]) -> Vec<(SingularityCurve, Strip3)> {
    curves
        .iter()
        .copied()
        .map(|c| {
            let pts = c.sample(721);
            let strip = match c.branch {
                crate::agile_eye::singularity::Branch::Plus => {
                    // sigma = 120 + 2t runs over [-60, 300]: unwrap rather than wrap, so the
                    // curve stays one piece with both ends at theta = 0.
                    let (a, b) = c.parameter_range();
                    pts.iter()
                        .enumerate()
                        .map(|(k, tt)| {
                            let t = a + (b - a) * k as f64 / (pts.len() - 1) as f64;
                            let s = 120.0 + 2.0 * t.to_degrees();
                            let th = tt.theta.to_degrees();
                            [(th * tt.phi.cos()) as f32, (th * tt.phi.sin()) as f32, s as f32]
                        })
                        .collect()
                }
                crate::agile_eye::singularity::Branch::Minus => {
                    pts.iter().map(|tt| tt_space_point(tt.phi, tt.theta, tt.sigma)).collect()
                }
            };
            (c, strip)
        })
        .collect()
}

/// A circle of radius `theta_max` at torsion `sigma` in the 3D T&T view: the slice.
pub fn tt_space_slice_ring(theta_max: f64, sigma: f64) -> Strip3 {
    (0..=120).map(|k| tt_space_point(k as f64 * 2.0 * PI / 120.0, theta_max, sigma)).collect()
}

/// The great-circle arc from unit `a` to unit `b` at `radius`, `n + 1` points.
pub fn arc(a: &Vector3<f64>, b: &Vector3<f64>, radius: f64, n: usize) -> Strip3 {
    let angle = a.angle(b);
    let axis = a.cross(b);
    let axis = if axis.norm() > 1e-12 { nalgebra::Unit::new_normalize(axis) } else { Vector3::z_axis() };
    (0..=n)
        .map(|k| {
            let p = Rotation3::from_axis_angle(&axis, angle * k as f64 / n as f64) * a * radius;
            [p.x as f32, p.y as f32, p.z as f32]
        })
        .collect()
}

/// Radius of the proximal links' arcs (actuator to intermediate joint).
pub const PROXIMAL_RADIUS: f64 = 1.0;
/// Radius of the distal links' arcs (intermediate joint to platform).
pub const DISTAL_RADIUS: f64 = 0.8;

/// A robot at joints `q` and platform orientation `r`, as polylines.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDrawing {
    /// Actuator axes `u_i`, from the center, length 1.25.
    pub actuators: [Strip3; 3],
    /// Proximal links: arcs `u_i -> w_i` at radius 1.
    pub proximal: [Strip3; 3],
    /// Distal links: arcs `w_i -> v_i` at radius 0.8.
    pub distal: [Strip3; 3],
    /// Platform: the triangle `v1 v2 v3` at radius 0.8.
    pub platform: Strip3,
    /// The axis of symmetry `d = R a`, from the center, length 1.4.
    pub camera: [f32; 3],
}

fn f32s(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl RobotDrawing {
    /// The drawing of `mechanism` in configuration `(q, r)`.
    pub fn of(mechanism: &Mechanism, q: &Joints, r: &Rotation3<f64>) -> Self {
        let (u, w, v) = (mechanism.base_axes(), mechanism.intermediate_axes(q), mechanism.platform_axes(r));
        RobotDrawing {
            actuators: u.map(|u| vec![[0.0; 3], f32s(&(u * 1.25))]),
            proximal: [0, 1, 2].map(|i| arc(&u[i], &w[i], PROXIMAL_RADIUS, 24)),
            distal: [0, 1, 2].map(|i| arc(&w[i], &v[i], DISTAL_RADIUS, 24)),
            platform: [0, 1, 2, 0].iter().map(|&i| f32s(&(v[i] * DISTAL_RADIUS))).collect(),
            camera: f32s(&(mechanism.axis_at(r) * 1.4)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curves_in_tt_space_stay_within_a_half_turn_of_tilt() {
        for (curve, strip) in tt_space_curves(&SingularityCurve::all()) {
            assert!(strip.len() > 100, "{}", curve.name());
            for p in &strip {
                let radius = (p[0] as f64).hypot(p[1] as f64);
                assert!(radius <= 180.0 + 1e-3, "{} at {p:?}: tilt above 180 deg", curve.name());
                if curve.branch == crate::agile_eye::singularity::Branch::Minus {
                    assert!((p[2] - 120.0).abs() < 1e-3 && radius >= 70.0, "{} at {p:?}", curve.name());
                }
            }
        }
    }

    #[test]
    fn the_slice_at_120_deg_draws_the_minus_curves_inside_the_disc() {
        let raster = Raster { pixels: 181, theta_max: 90f64.to_radians() };
        let all = SingularityCurve::all();
        let curves = slice_curves(&all, &raster, 120f64.to_radians(), 6);
        assert_eq!(curves.len(), 3);
        for (_, dashes) in &curves {
            assert!(dashes.len() > 10);
            for p in dashes.iter().flatten() {
                let (x, y) = (p[0] as f64 - 90.5, 90.5 - p[1] as f64);
                assert!(x.hypot(y) <= 90.5 + 1e-3, "{p:?} outside the disc");
            }
        }
        assert!(slice_curves(&all, &raster, 0.0, 6).is_empty());
    }
}
