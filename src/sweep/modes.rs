//! `--mode all`: one slice in each of the eight working modes, how far their maps are apart,
//! and the robot's symmetries measured on the same slice (see [`super::symmetry`]).

use super::symmetry::{self, SymmetryCheck};
use super::{Maximizer, Raster, Slice, SweepParams, sweep_slice, torsion};
use crate::robot::WorkingMode;

/// The alpha and beta maps of one working mode, degrees, NaN where no value (as [`Slice::map`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ModeMaps {
    pub mode: WorkingMode,
    pub alpha_max_deg: Vec<f32>,
    pub beta_max_deg: Vec<f32>,
}

/// One slice in every working mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ModesSlice {
    /// Torsion, whole degrees.
    pub sigma_deg: i64,
    /// The raster the maps are on, row-major like [`Slice`].
    pub raster: Raster,
    /// The maps of each mode, in the order of [`WorkingMode::all`].
    pub maps: Vec<ModeMaps>,
    /// Largest `|x - y| / max(x, y)` between a mode's map and the main slice's, over the
    /// pixels where both are finite, alpha and beta alike (the maps are f32).
    pub largest_difference: f64,
    /// The symmetry check on [`symmetry::poses`] of the slice, in the main slice's mode.
    pub symmetry: SymmetryCheck,
}

/// Sweeps the slice of `main` (computed with `params` and `method`) in every working mode and
/// checks the symmetries on it, in the current rayon pool.
pub fn sweep_modes(params: &SweepParams, main: &Slice, method: &dyn Maximizer) -> ModesSlice {
    let sigma_deg = main.sigma_deg;
    let (main_alpha, main_beta) = (main.alpha_max_deg(), main.beta_max_deg());
    let mut largest_difference: f64 = 0.0;
    let mut maps = Vec::new();
    for mode in WorkingMode::all() {
        let slice = sweep_slice(&SweepParams { mode, ..params.clone() }, sigma_deg, method, &|_| {});
        let (alpha, beta) = (slice.alpha_max_deg(), slice.beta_max_deg());
        for (x, y) in alpha.iter().zip(&main_alpha).chain(beta.iter().zip(&main_beta)) {
            if x.is_finite() && y.is_finite() {
                largest_difference = largest_difference.max(((x - y).abs() / x.max(*y)) as f64);
            }
        }
        maps.push(ModeMaps { mode, alpha_max_deg: alpha, beta_max_deg: beta });
    }
    let poses = symmetry::poses(params.raster.theta_max);
    let symmetry = symmetry::check(&poses, torsion(sigma_deg), params.eps, params.mode, method);
    ModesSlice { sigma_deg, raster: main.raster, maps, largest_difference, symmetry }
}
