//! The twist on a region, taken either way: `sign tau` with `tau` the signed torsion about
//! the axis (`beta = |tau|`), so that maximising it for `sign = 1` and `-1` gives the
//! largest and minus the smallest `tau`. Its first-order model `tau_c + g . Delta`
//! (`g = d tau / d delta` at the center) holds up to the remainder
//! `sum_jk ht_jk r_j r_k / 2`, and its maximum over the region is at the vertex the
//! gradient points to.
//!
//! **Exactness.** Where `d tau / d delta_j` keeps its sign over the region (it is farther
//! from zero at the center than it varies there), the maximum lies on the face where
//! `delta_j` is at that end: the axis is fixed and the problem loses a dimension; with every
//! axis fixed the maximum is attained at a vertex, exactly.

use super::enclosure::Enclosure;
use super::measure::{Analysis, Measure, diagonal};
use super::model::{LinearModel, ModelKind, remainder, variation};
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::certified::pixel::{Sample, Sampler};
use crate::sweep::certified::region::Region;
use crate::sweep::nominal::LeftAssemblyMode;

/// `sign tau`, `sign = +-1`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Twist {
    sign: f64,
}

impl Twist {
    /// `tau`, for its maximum.
    pub const UP: Twist = Twist { sign: 1.0 };
    /// `-tau`, for minus its minimum.
    pub const DOWN: Twist = Twist { sign: -1.0 };
}

impl Measure for Twist {
    fn analyse(&self, px: &Sampler, e: &Enclosure, region: &Region, prune: f64) -> Result<Analysis, LeftAssemblyMode> {
        let grad = e.grad_tau.map(|g| self.sign * g);
        let t = self.sign * e.center.sample.tau();
        let model =
            LinearModel { c: region.c, rem: remainder(&e.ht, &region.r), kind: ModelKind::Linear { t, g: grad } };
        let (best, toward) = model.vertex_max(region);
        let upper = best + model.rem;
        if upper <= prune {
            return Ok(Analysis::bound_only(upper, region));
        }
        // Axes along which the function is monotone on the region: the maximum is on that face.
        let mut reduced = *region;
        for (j, monotone) in monotone_axes(e, region).into_iter().enumerate() {
            if monotone {
                reduced = reduced.fixed(j, grad[j].signum());
            }
        }
        let at = reduced.vertex(toward);
        let value = self.value(&px.sample(at)?);
        let exact = reduced.is_point();
        Ok(Analysis {
            upper: if exact { value } else { upper },
            lower: value,
            at,
            exact,
            reduced,
            model: (!exact).then_some(model),
        })
    }

    fn value(&self, s: &Sample) -> f64 {
        self.sign * s.tau()
    }

    fn radians(&self, x: f64) -> f64 {
        x
    }

    fn own_units(&self, x: f64) -> f64 {
        x
    }

    fn curvature(&self, root: &Enclosure, _: f64) -> f64 {
        diagonal(&root.ht)
    }
}

/// The free axes of `region` along which the twist is monotone: where `d tau / d delta_j`
/// is farther from zero at the center than it varies on the region.
pub(crate) fn monotone_axes(e: &Enclosure, region: &Region) -> [bool; 3] {
    std::array::from_fn(|j| region.r[j] > 0.0 && e.grad_tau[j].abs() > variation(&e.ht, &region.r, j) * (1.0 + MARGIN))
}
