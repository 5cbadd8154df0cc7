//! A measure being maximised over the joint-error box: the tilt (`sin alpha`), or the
//! twist taken either way (`tau` for its maximum, `-tau` for its minimum, `beta = |tau|`).
//! The branch and bound (`search.rs`) and the ascent serve every measure through this trait.

use super::enclosure::Enclosure;
use super::model::LinearModel;
use crate::sweep::certified::pixel::{Sample, Sampler};
use crate::sweep::certified::region::Region;
use crate::sweep::nominal::LeftAssemblyMode;

/// What one analysis of a region gives for one measure, in the measure's own units.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Analysis {
    /// Proven upper bound on the region.
    pub upper: f64,
    /// The measure at `at`, a point of the region, and that point.
    pub lower: f64,
    pub at: [f64; 3],
    /// The maximum over the region is `lower`, attained.
    pub exact: bool,
    /// A smaller region known to hold the maximum (faces fixed by monotonicity).
    pub reduced: Region,
    /// The model behind `upper`, which also bounds every subregion (`None` where the region
    /// was only bounded against `prune`, or settled).
    pub model: Option<LinearModel>,
}

impl Analysis {
    /// A region whose bound `upper` is all that was asked of it: nothing attained.
    pub fn bound_only(upper: f64, region: &Region) -> Self {
        Analysis { upper, lower: f64::NEG_INFINITY, at: region.c, exact: false, reduced: *region, model: None }
    }
}

/// A measure being maximised over the box.
pub(crate) trait Measure {
    /// Bounds the measure on `region` from its enclosure `e`, attains a value there, and
    /// settles or reduces the region where it can; where the bound is at most `prune` (the
    /// region cannot hold a maximum the search still needs), only the bound. `Err` where a
    /// sample it needs is singular.
    fn analyse(&self, px: &Sampler, e: &Enclosure, region: &Region, prune: f64) -> Result<Analysis, LeftAssemblyMode>;

    /// The measure at a sample, in its own units.
    fn value(&self, s: &Sample) -> f64;

    /// Its own units to radians, where the tolerance applies; monotone.
    fn radians(&self, x: f64) -> f64;

    /// Radians to its own units, the inverse of [`Measure::radians`].
    fn own_units(&self, x: f64) -> f64;

    /// A bound of its second derivatives along the axes over the whole box with enclosure
    /// `root`, near a point where it takes `value`.
    fn curvature(&self, root: &Enclosure, value: f64) -> f64;
}

/// The largest diagonal entry of a bound of second derivatives.
pub(crate) fn diagonal(h: &[[f64; 3]; 3]) -> f64 {
    h[0][0].max(h[1][1]).max(h[2][2])
}
