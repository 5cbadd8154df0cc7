//! The paper's Section 3.1 as a parallel engine: for each torsion slice sigma, the maximal
//! alpha and beta over the joint-error box at every pixel of the `(phi, theta)` disc.
//!
//! Free of I/O and of Rerun: [`sweep_slice`] returns a [`Slice`], the caller logs or
//! summarises it. Parallel over pixels (rayon); each pixel is computed alone and in a fixed
//! order, so results are bitwise identical for any thread count.

pub mod certified;
pub mod compare;
pub mod description;
pub mod designs;
pub mod grid;
pub mod joint_box;
pub mod method;
pub mod modes;
pub mod nominal;
pub mod raster;
pub mod stats;
pub mod symmetry;
pub mod worst_pose;

pub use certified::Certified;
pub use grid::{Corners, Grid};
pub use joint_box::BoxLocation;
pub use method::{Extremum, Maximizer, PixelMax, Status};
pub use nominal::{LeftAssemblyMode, Nominal};
pub use raster::Raster;
pub use stats::SliceStats;

use crate::mechanism::Mechanism;
use crate::robot::WorkingMode;
use crate::tilt_torsion::TiltTorsion;
use rayon::prelude::*;

/// What the sweep computes: one map set per torsion in `sigmas`.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepParams {
    /// Torsion slices, whole degrees (each slice's key; [`torsion`] gives its radians).
    pub sigmas_deg: Vec<i64>,
    /// The disc and its sampling.
    pub raster: Raster,
    /// Joint-error half-width, radians.
    pub eps: f64,
    /// Working mode of the whole map.
    pub mode: WorkingMode,
    /// The robot and its kinematics.
    pub mechanism: Mechanism,
}

/// The outcome at one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pixel {
    /// Outside the disc.
    Outside,
    /// The nominal pose, or a perturbed one, is singular or leaves the assembly mode.
    Singular,
    /// No configuration of the robot reaches the nominal orientation (some leg cannot close
    /// on it at any joint angle). The Agile Eye reaches every orientation.
    Unreachable,
    /// The maxima.
    Valid(PixelMax),
}

/// One torsion slice: every pixel's outcome, row-major (`index = col + row * P`).
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// Torsion, whole degrees: the slice's key ([`Slice::sigma`] gives its radians).
    pub sigma_deg: i64,
    /// The raster the pixels are on.
    pub raster: Raster,
    /// Joint-error half-width, radians.
    pub eps: f64,
    /// Outcomes.
    pub pixels: Vec<Pixel>,
}

/// The torsion of the slice `sigma_deg` (whole degrees), radians: the one conversion every
/// computation of a slice uses.
pub fn torsion(sigma_deg: i64) -> f64 {
    (sigma_deg as f64).to_radians()
}

impl Slice {
    /// Torsion, radians.
    pub fn sigma(&self) -> f64 {
        torsion(self.sigma_deg)
    }

    /// A map of one quantity of the valid pixels, NaN elsewhere, as f32.
    pub fn map(&self, f: impl Fn(&PixelMax) -> f64) -> Vec<f32> {
        self.pixels
            .iter()
            .map(|p| match p {
                Pixel::Valid(m) => f(m) as f32,
                _ => f32::NAN,
            })
            .collect()
    }

    /// `alpha_max`, degrees.
    pub fn alpha_max_deg(&self) -> Vec<f32> {
        self.map(|m| m.alpha.value.to_degrees())
    }

    /// `beta_max`, degrees.
    pub fn beta_max_deg(&self) -> Vec<f32> {
        self.map(|m| m.beta.value.to_degrees())
    }

    /// Local amplification `alpha_max / eps`.
    pub fn alpha_amplification(&self) -> Vec<f32> {
        self.map(|m| m.alpha.value / self.eps)
    }

    /// Local amplification `beta_max / eps`.
    pub fn beta_amplification(&self) -> Vec<f32> {
        self.map(|m| m.beta.value / self.eps)
    }

    /// Relative gap `(upper - lower) / lower` of alpha, for certifying methods (NaN elsewhere).
    pub fn alpha_gap(&self) -> Vec<f32> {
        self.map(|m| m.alpha.relative_gap().unwrap_or(f64::NAN))
    }

    /// Relative gap of beta, for certifying methods (NaN elsewhere).
    pub fn beta_gap(&self) -> Vec<f32> {
        self.map(|m| m.beta.relative_gap().unwrap_or(f64::NAN))
    }

    /// The T&T angles of pixel `index` in this slice.
    pub fn tt_at(&self, index: usize) -> Option<TiltTorsion> {
        self.raster.phi_theta_at(index).map(|(phi, theta)| TiltTorsion::new(phi, theta, self.sigma()))
    }

    /// Summary statistics.
    pub fn stats(&self) -> SliceStats {
        SliceStats::of(self)
    }
}

/// The Agile Eye's nominal pose at T&T angles `tt` in working mode `mode`, prepared for the
/// error pair of joint errors within `eps`; `None` where the pose itself is singular (its IK
/// is undefined).
pub fn nominal_at(tt: TiltTorsion, eps: f64, mode: WorkingMode) -> Option<Nominal> {
    let eye = Mechanism::agile_eye();
    eye.nominal(&eye.orientation_from_tt(tt), eps, mode.signs()).ok()
}

/// What a pixel's nominal orientation shares with every slice: `phi.sin_cos()` and the
/// part that does not depend on sigma ([`TiltTorsion::framed_part`] in a robot's T&T frame).
#[derive(Clone, Copy, Debug)]
struct PixelAngles {
    phi_sin_cos: (f64, f64),
    part: nalgebra::Matrix3<f64>,
}

/// The angles of every pixel of `raster` (`None` outside the disc) in the T&T frame `q`,
/// computed once for all the slices of a sweep (an arctangent, two sines and a matrix product
/// per pixel: a sixth of a certified pixel's cost). The last table stays allocated, one per
/// process whatever the number of slices: 96 bytes a pixel, 3.1 MB at P = 181.
fn pixel_angles(raster: Raster, q: &nalgebra::Matrix3<f64>) -> std::sync::Arc<Vec<Option<PixelAngles>>> {
    type Table = std::sync::Arc<Vec<Option<PixelAngles>>>;
    static LAST: std::sync::Mutex<Option<(Raster, nalgebra::Matrix3<f64>, Table)>> = std::sync::Mutex::new(None);
    let last = || LAST.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((r, frame, table)) = last().as_ref()
        && *r == raster
        && frame == q
    {
        return table.clone();
    }
    // Computed without the lock: a rayon worker waiting in this loop may run another sweep.
    let table: Table = std::sync::Arc::new(
        (0..raster.len())
            .into_par_iter()
            .map(|index| {
                raster.phi_theta_at(index).map(|(phi, theta)| {
                    let phi_sin_cos = phi.sin_cos();
                    PixelAngles { phi_sin_cos, part: TiltTorsion::framed_part(q, phi_sin_cos, theta.sin_cos()) }
                })
            })
            .collect(),
    );
    *last() = Some((raster, *q, table.clone()));
    table
}

/// Computes the slice of torsion `sigma_deg` (whole degrees) with `method`, calling
/// `progress(n)` as pixels complete (from any thread), in the current rayon pool: each pixel's
/// nominal through the mechanism's T&T frame and IK, its maxima through `method`.
pub fn sweep_slice(
    params: &SweepParams,
    sigma_deg: i64,
    method: &dyn Maximizer,
    progress: &(dyn Fn(u64) + Sync),
) -> Slice {
    let (raster, mechanism) = (params.raster, &params.mechanism);
    let signs = params.mode.signs();
    let frame = mechanism.tt_frame();
    let q = frame.matrix();
    let shifted_sigma = (torsion(sigma_deg) - mechanism.sigma0()).sin_cos();
    let angles = pixel_angles(raster, q);
    let nominals = mechanism.nominals();
    let pixels: Vec<Pixel> = (0..raster.len())
        .into_par_iter()
        .with_min_len(8)
        .map(|index| {
            let pixel = match &angles[index] {
                None => Pixel::Outside,
                Some(pixel) => {
                    let r0 = TiltTorsion::framed_orientation(q, &pixel.part, pixel.phi_sin_cos, shifted_sigma);
                    match nominals.at(&r0, params.eps, signs) {
                        Err(nominal::NoNominal::Unreachable) => Pixel::Unreachable,
                        Err(nominal::NoNominal::Singular) => Pixel::Singular,
                        Ok(nominal) => method.maximize(&nominal).map_or(Pixel::Singular, Pixel::Valid),
                    }
                }
            };
            // Report in batches of a row to keep the counter off the hot path.
            if (index + 1) % raster.pixels == 0 {
                progress(raster.pixels as u64);
            }
            pixel
        })
        .collect();
    Slice { sigma_deg, raster, eps: params.eps, pixels }
}
