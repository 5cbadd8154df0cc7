//! The paper's argument, measured on the sweep's own pixels: per-angle Euler errors in two
//! base frames (they differ), the error pair in the same two frames (it does not), and the
//! single bi-invariant rotation angle with how much of it is tilt.
//!
//! Every measure here is, to first order, the absolute value or the norm of a linear map of
//! the joint errors, so its maximum over the box is at a corner; the comparison therefore
//! evaluates the 8 corners of each pixel's box (the certified method confirms corner maxima
//! for alpha and beta at eps = 0.01 deg).

use super::joint_box::{VERTEX_SIGNS, vertex};
use super::{Pixel, Raster, SweepParams, nominal_at, torsion};
use crate::agile_eye::{camera_axis, rotation_from_platform_axes, tt_frame};
use crate::euler::{Convention, angle_errors};
use crate::rotation_error::{ErrorPair, rotation_angle};
use crate::tilt_torsion::TiltTorsion;
use nalgebra::{Matrix3, Rotation3};
use rayon::prelude::*;

/// The two base frames compared: the robot's own and the T&T frame `Q`.
pub const FRAMES: [&str; 2] = ["robot_base", "tt_base"];

/// The maxima over the box of one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompareMax {
    /// Largest per-angle Euler error, radians: `[convention][frame][angle]` (conventions as
    /// [`Convention::ALL`], frames as [`FRAMES`]).
    pub euler: [[[f64; 3]; 2]; 2],
    /// Largest alpha and beta computed from the orientations as seen in each frame, radians:
    /// `[frame][0 = alpha, 1 = beta]`.
    pub pair: [[f64; 2]; 2],
    /// Largest bi-invariant rotation angle, radians.
    pub rotation_angle: f64,
    /// `alpha^2 / (alpha^2 + beta^2)` at the corner of the largest rotation angle: the share
    /// of the rotation that is tilt of the axis (the rest is torsion about it).
    pub tilt_share: f64,
}

/// The error pair of `r0 -> r1` computed from the orientations as written in the frame `g`
/// (`g^T r`). The relative rotation is formed as `E = I + (g^T r0)^T g^T (r1 - r0)`: the
/// difference `r1 - r0` is small and exact to its own precision, so `E - I` keeps full
/// relative accuracy in either frame (a product of the two rounded matrices would not, for
/// errors of 1e-4 rad).
fn pair_seen_in(
    g: &Matrix3<f64>,
    r0: &Rotation3<f64>,
    r1: &Rotation3<f64>,
    axis: &nalgebra::Vector3<f64>,
) -> ErrorPair {
    let r0g = g * r0.matrix();
    let dg = g * (r1.matrix() - r0.matrix());
    let e = r0g.transpose() * dg; // E - I
    // Scaled quaternion of E: (1 + tr E, axial vector of E - E^T) = (4 + tr e, ...).
    let w = 4.0 + e.trace();
    let s = nalgebra::Vector3::new(e[(2, 1)] - e[(1, 2)], e[(0, 2)] - e[(2, 0)], e[(1, 0)] - e[(0, 1)]);
    ErrorPair::from_scaled_quaternion(w, &s, axis)
}

/// One slice of the comparison, row-major like [`super::Slice`]; `None` outside the disc
/// and where a pose is singular.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareSlice {
    /// Torsion, whole degrees.
    pub sigma_deg: i64,
    pub raster: Raster,
    pub pixels: Vec<Option<CompareMax>>,
}

/// One Euler angle of one convention over a slice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerAngleSummary {
    /// Largest error over the pixels, radians, in each frame (as [`FRAMES`]).
    pub max: [f64; 2],
    /// Largest relative change of a pixel's error between the frames, `|x - y| / max(x, y)`.
    pub largest_change: f64,
    /// Pixels whose error changes by more than 10 % between the frames.
    pub pixels_changing: usize,
}

/// What the comparison of one slice shows, in numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompareSummary {
    /// Torsion, whole degrees.
    pub sigma_deg: i64,
    /// Pixels compared (valid in the sweep and here).
    pub pixels: usize,
    /// `[convention][angle]`, conventions as [`Convention::ALL`].
    pub euler: [[EulerAngleSummary; 3]; 2],
    /// Largest relative difference between the error pair computed in either frame, alpha
    /// and beta alike (rounding: the pair does not depend on the frame).
    pub pair_change: f64,
    /// Largest rotation angle, radians.
    pub rotation_angle_max: f64,
    /// Mean tilt share over the pixels (0 when there are none).
    pub mean_tilt_share: f64,
}

impl CompareSlice {
    /// A map of one quantity, degrees unless `f` says otherwise, NaN where undefined.
    pub fn map(&self, f: impl Fn(&CompareMax) -> f64) -> Vec<f32> {
        self.pixels.iter().map(|p| p.as_ref().map_or(f32::NAN, |m| f(m) as f32)).collect()
    }

    /// The largest error of Euler angle `angle` (0 to 2) of convention `conv` (index in
    /// [`Convention::ALL`]) in frame `frame` (index in [`FRAMES`]), degrees.
    pub fn euler_deg(&self, conv: usize, frame: usize, angle: usize) -> Vec<f32> {
        self.map(|m| m.euler[conv][frame][angle].to_degrees())
    }

    /// `|robot frame - T&T frame|` of [`Self::euler_deg`], degrees.
    pub fn euler_difference_deg(&self, conv: usize, angle: usize) -> Vec<f32> {
        self.map(|m| (m.euler[conv][0][angle] - m.euler[conv][1][angle]).abs().to_degrees())
    }

    /// The largest alpha (`k = 0`) or beta (`k = 1`) computed in frame `frame`, degrees.
    pub fn pair_deg(&self, frame: usize, k: usize) -> Vec<f32> {
        self.map(|m| m.pair[frame][k].to_degrees())
    }

    /// `|robot frame - T&T frame|` of [`Self::pair_deg`], degrees.
    pub fn pair_difference_deg(&self, k: usize) -> Vec<f32> {
        self.map(|m| (m.pair[0][k] - m.pair[1][k]).abs().to_degrees())
    }

    /// The largest rotation angle, degrees.
    pub fn rotation_angle_deg(&self) -> Vec<f32> {
        self.map(|m| m.rotation_angle.to_degrees())
    }

    /// The tilt share at the largest rotation angle, 0 to 1.
    pub fn tilt_share(&self) -> Vec<f32> {
        self.map(|m| m.tilt_share)
    }

    /// The slice's figures. Maxima over no pixel are 0.
    pub fn summary(&self) -> CompareSummary {
        let valid: Vec<&CompareMax> = self.pixels.iter().flatten().collect();
        let max_of = |f: &dyn Fn(&CompareMax) -> f64| valid.iter().map(|m| f(m)).fold(0.0, f64::max);
        let euler = std::array::from_fn(|ci| {
            std::array::from_fn(|a| {
                let frames = |m: &CompareMax| (m.euler[ci][0][a], m.euler[ci][1][a]);
                EulerAngleSummary {
                    max: std::array::from_fn(|fi| max_of(&|m| m.euler[ci][fi][a])),
                    largest_change: max_of(&|m| {
                        let (x, y) = frames(m);
                        (x - y).abs() / x.max(y)
                    }),
                    pixels_changing: valid
                        .iter()
                        .filter(|m| {
                            let (x, y) = frames(m);
                            (x - y).abs() > 0.1 * x.max(y)
                        })
                        .count(),
                }
            })
        });
        let pair_change = max_of(&|m| {
            (0..2).map(|k| (m.pair[0][k] - m.pair[1][k]).abs() / m.pair[0][k].max(m.pair[1][k])).fold(0.0, f64::max)
        });
        CompareSummary {
            sigma_deg: self.sigma_deg,
            pixels: valid.len(),
            euler,
            pair_change,
            rotation_angle_max: max_of(&|m| m.rotation_angle),
            mean_tilt_share: valid.iter().map(|m| m.tilt_share).sum::<f64>() / valid.len().max(1) as f64,
        }
    }
}

/// The comparison at the nominal pose `tt`, over the corners of the box `+-eps`.
pub fn compare_pixel(tt: TiltTorsion, eps: f64, mode: crate::robot::WorkingMode) -> Option<CompareMax> {
    let n = nominal_at(tt, eps, mode)?;
    let r0 = rotation_from_platform_axes(&n.v0);
    let frames: [Matrix3<f64>; 2] = [Matrix3::identity(), tt_frame().matrix().transpose()];
    let seen = |g: &Matrix3<f64>, r: &Rotation3<f64>| g * r.matrix();
    let e0: [[[f64; 3]; 2]; 2] = Convention::ALL.map(|c| frames.map(|g| c.angles(&seen(&g, &r0))));
    let axis = camera_axis().axis().into_inner();
    let mut out =
        CompareMax { euler: [[[0.0; 3]; 2]; 2], pair: [[0.0; 2]; 2], rotation_angle: 0.0, tilt_share: f64::NAN };
    for signs in &VERTEX_SIGNS {
        // Through the sweep's own solve, so that the comparison calls the same poses singular.
        let (v, _) = n.solve(&n.axes(&vertex(eps, signs))).ok()?;
        let r1 = rotation_from_platform_axes(&v);
        for (ci, c) in Convention::ALL.iter().enumerate() {
            for (fi, g) in frames.iter().enumerate() {
                let errs = angle_errors(&e0[ci][fi], &c.angles(&seen(g, &r1)));
                for (kept, e) in out.euler[ci][fi].iter_mut().zip(errs) {
                    *kept = kept.max(e);
                }
            }
        }
        let mut robot_pair = None;
        for (fi, g) in frames.iter().enumerate() {
            let p = pair_seen_in(g, &r0, &r1, &axis);
            out.pair[fi][0] = out.pair[fi][0].max(p.alpha);
            out.pair[fi][1] = out.pair[fi][1].max(p.beta);
            robot_pair.get_or_insert(p);
        }
        let theta = rotation_angle(&r0, &r1);
        if theta > out.rotation_angle {
            out.rotation_angle = theta;
            let p = robot_pair.expect("two frames");
            out.tilt_share = p.alpha * p.alpha / (p.alpha * p.alpha + p.beta * p.beta);
        }
    }
    Some(out)
}

/// The comparison over one slice, pixels in parallel, on the pixels `sweep_pixels` (the
/// sweep's outcomes) marks valid, so that both cover the same ones.
pub fn compare_slice(params: &SweepParams, sigma_deg: i64, sweep_pixels: &[Pixel]) -> CompareSlice {
    let raster = params.raster;
    let sigma = torsion(sigma_deg);
    let pixels = (0..raster.len())
        .into_par_iter()
        .with_min_len(8)
        .map(|index| match (raster.phi_theta_at(index), &sweep_pixels[index]) {
            (Some((phi, theta)), Pixel::Valid(_)) => {
                compare_pixel(TiltTorsion::new(phi, theta, sigma), params.eps, params.mode)
            }
            _ => None,
        })
        .collect();
    CompareSlice { sigma_deg, raster, pixels }
}
