//! The tilt on a region: `sin alpha = |x|`, `x = P d1` the axis's part normal to the nominal
//! axis `d0`, which equals its first-order model `x_c + sum_j m_j Delta_j` with
//! `m_j = P (omega_j x d1)` up to the remainder `sum_jk hd_jk r_j r_k / 2` (`Delta = delta - c`).
//! The model's norm is convex, so its maximum over the region is at a vertex: that is the
//! upper bound.
//!
//! **Exactness.** On a corner cube of side `lambda r` at the candidate vertex where `|x|` is
//! monotone along every axis (its derivative along `j` has the vertex's sign with room for
//! the derivative's error), the maximum over the cube is at the vertex; if the model plus
//! the remainder also stays below the vertex's sampled value on the rest of the region
//! (checked at the vertices of the region with that corner cut off, `truncated_box.rs`), the
//! vertex's value is the maximum, attained. Around the nominal (`x_c = 0` to within the
//! remainder) the opposite vertex ties to first order, and both corners are cut. Failing
//! that, an axis along which `|x|` is monotone on the whole region is fixed on that face.
//! Since every rotation of an enclosed region is within 90 deg of the nominal, bounds on
//! `sin alpha` are bounds on alpha.

use super::enclosure::Enclosure;
use super::measure::{Analysis, Measure, diagonal};
use super::model::{LinearModel, ModelKind, remainder, variation};
use super::truncated_box::{self, Cut};
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::certified::pixel::{Sample, Sampler};
use crate::sweep::certified::region::Region;
use crate::sweep::nominal::LeftAssemblyMode;
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// The tilt, measured by `sin alpha`.
pub(crate) struct Tilt;

/// The relative sides `lambda` of the corner cubes tried, in order. Half the region's width
/// settles almost every region that can be settled this way; a tenth settles a few more
/// next to singularities; smaller cubes settle none.
const CORNER_CUBES: [f64; 2] = [0.5, 0.1];

impl Measure for Tilt {
    fn analyse(&self, px: &Sampler, e: &Enclosure, region: &Region, prune: f64) -> Result<Analysis, LeftAssemblyMode> {
        let model = TiltModel::of(px, e, region);
        let (best, best_s) = model.linear.vertex_max(region);
        let upper = best + model.linear.rem;
        if upper <= prune {
            return Ok(Analysis::bound_only(upper, region));
        }
        let at = region.vertex(best_s);
        let vertex = px.sample(at)?;
        let mut analysis = Analysis { upper, lower: vertex.sin_alpha, at, exact: false, reduced: *region, model: None };
        let model = Exactness::of(&model, e);
        if let Some(top) = model.settled_at_a_vertex(px, region, &vertex, best_s)? {
            (analysis.lower, analysis.at) = (top.sin_alpha, top.offsets);
            analysis.upper = analysis.lower;
            analysis.exact = true;
            return Ok(analysis);
        }
        analysis.reduced = model.monotone_faces(region);
        analysis.model = Some(model.tilt.linear);
        Ok(analysis)
    }

    fn value(&self, s: &Sample) -> f64 {
        s.sin_alpha
    }

    fn radians(&self, x: f64) -> f64 {
        x.min(1.0).asin()
    }

    fn own_units(&self, x: f64) -> f64 {
        x.min(FRAC_PI_2).sin()
    }

    /// `|x|'' <= |x''| + |x'|^2 / |x|`, with `|x'| <= |omega_j|`.
    fn curvature(&self, root: &Enclosure, sin_alpha: f64) -> f64 {
        diagonal(&root.hd) + root.omega_ball.sup.iter().fold(0.0, |m: f64, o| m.max(o * o)) / sin_alpha
    }
}

/// The tilt's model on one region.
struct TiltModel {
    linear: LinearModel,
    /// `x_c` and the columns `m_j`.
    xc: Vector3<f64>,
    mm: [Vector3<f64>; 3],
    /// The region's half-widths, and its free axes as bits.
    r: [f64; 3],
    free: usize,
}

impl TiltModel {
    fn of(px: &Sampler, e: &Enclosure, region: &Region) -> Self {
        let n = px.n;
        let d1 = e.center.sample.m.d1;
        let xc = n.normal_part(&d1);
        let mm: [Vector3<f64>; 3] = e.omega.map(|w| n.normal_part(&w.cross(&d1)));
        let rem = remainder(&e.hd, &region.r);
        let linear = LinearModel { c: region.c, rem, kind: ModelKind::Norm { x: xc, m: mm } };
        TiltModel { linear, xc, mm, r: region.r, free: region.free_bits() }
    }
}

/// What the exactness tests of a tilt model share: the Gram matrix `m_j . m_k`, the
/// projections `x_c . m_j`, and the error of the model's derivative along each axis with the
/// margin it must clear.
struct Exactness<'m> {
    tilt: &'m TiltModel,
    gram: [[f64; 3]; 3],
    xc_mm: [f64; 3],
    need: [f64; 3],
}

impl<'m> Exactness<'m> {
    fn of(tilt: &'m TiltModel, e: &Enclosure) -> Self {
        let (xc, mm, r, rem) = (tilt.xc, &tilt.mm, tilt.r, tilt.linear.rem);
        let mm_norm = mm.map(|m| m.norm());
        let x_max = xc.norm() + r[0] * mm_norm[0] + r[1] * mm_norm[1] + r[2] * mm_norm[2];
        let mut gram = [[0.0; 3]; 3];
        for j in 0..3 {
            for k in 0..3 {
                gram[j][k] = mm[j].dot(&mm[k]);
            }
        }
        let need: [f64; 3] = std::array::from_fn(|j| {
            let de = variation(&e.hd, &r, j);
            x_max * de + rem * (mm_norm[j] + de) + MARGIN * mm_norm[j] * x_max
        });
        Exactness { tilt, gram, xc_mm: mm.map(|m| xc.dot(&m)), need }
    }

    /// The sample where the maximum over the region is proven attained, at the best vertex
    /// `best_s` (sampled: `vertex`) or, around the nominal, at the opposite one; `None` where
    /// the corner cubes settle nothing.
    fn settled_at_a_vertex(
        &self,
        px: &Sampler,
        region: &Region,
        vertex: &Sample,
        best_s: [f64; 3],
    ) -> Result<Option<Sample>, LeftAssemblyMode> {
        let xc = self.tilt.xc;
        let opposite = best_s.map(|x| -x);
        // Around the nominal (x_c = 0 to rounding) the opposite vertex ties: one candidate cannot do.
        let symmetric = xc.norm() <= self.tilt.linear.rem;
        let mut other: Option<Sample> = None;
        for lambda in CORNER_CUBES {
            if !self.monotone_at(best_s, lambda) {
                continue;
            }
            let keep = 1.0 - lambda;
            if !symmetric && self.below(Cut::Best, keep, best_s, vertex.sin_alpha, xc, 0.0) {
                return Ok(Some(*vertex));
            }
            if !self.monotone_at(opposite, lambda) {
                continue;
            }
            if other.is_none() {
                other = Some(px.sample(region.vertex(opposite))?);
            }
            let o = other.as_ref().expect("just set");
            let top = vertex.sin_alpha.max(o.sin_alpha);
            // Around the nominal the model is odd up to x_c: half the vertices do.
            let rest = if symmetric {
                self.below(Cut::BothEndsEven, keep, best_s, top, Vector3::zeros(), xc.norm())
            } else {
                self.below(Cut::BothEnds, keep, best_s, top, xc, 0.0)
            };
            if rest {
                return Ok(Some(if o.sin_alpha > vertex.sin_alpha { *o } else { *vertex }));
            }
        }
        Ok(None)
    }

    /// Whether `|x|` is monotone along every free axis on the corner cube of relative side
    /// `lambda` at the vertex of signs `sv`, increasing toward it.
    fn monotone_at(&self, sv: [f64; 3], lambda: f64) -> bool {
        let r = self.tilt.r;
        (0..3).filter(|&j| r[j] > 0.0).all(|j| {
            let sj = sv[j];
            let mut xi = sj * self.xc_mm[j];
            for k in 0..3 {
                let ck = sv[k] * sj * self.gram[k][j];
                xi += r[k] * if ck >= 0.0 { (1.0 - lambda) * ck } else { ck };
            }
            xi > self.need[j]
        })
    }

    /// Whether the model plus the remainder stays below `value` on the region minus its
    /// corner cubes `cut` (`keep = 1 - lambda`, coordinates oriented toward `best_s`), with
    /// `center` the model's value at the region's center and `slack` added to the remainder.
    fn below(&self, cut: Cut, keep: f64, best_s: [f64; 3], value: f64, center: Vector3<f64>, slack: f64) -> bool {
        let (mm, r) = (&self.tilt.mm, self.tilt.r);
        let room = value * (1.0 - MARGIN) - self.tilt.linear.rem - slack;
        if !(room > 0.0) {
            return false;
        }
        let room2 = room * room;
        let u = [-1.0, -keep, keep, 1.0];
        let mut a = [[Vector3::zeros(); 4]; 3];
        for j in 0..3 {
            for t in 0..4 {
                a[j][t] = mm[j] * (best_s[j] * r[j] * u[t]);
            }
        }
        truncated_box::points(cut, self.tilt.free)
            .iter()
            .all(|t| (center + a[0][t[0] as usize] + a[1][t[1] as usize] + a[2][t[2] as usize]).norm_squared() < room2)
    }

    /// The region with every axis along which `|x|` is monotone on the whole region fixed on
    /// the face where it is largest.
    fn monotone_faces(&self, region: &Region) -> Region {
        let r = self.tilt.r;
        let mut reduced = *region;
        for j in (0..3).filter(|&j| r[j] > 0.0) {
            let spread: f64 = (0..3).map(|k| r[k] * self.gram[k][j].abs()).sum();
            for s in [1.0, -1.0] {
                if s * self.xc_mm[j] - spread > self.need[j] {
                    reduced = reduced.fixed(j, s);
                }
            }
        }
        reduced
    }
}
