//! A measure's first-order model on a region, with the remainder that holds on the whole
//! region. Maximised over a subregion it bounds the measure there with no enclosure of the
//! subregion: most children of a split region are shown this way to lie below what is
//! attained elsewhere.

use crate::sweep::certified::region::Region;
use crate::sweep::joint_box::VERTEX_SIGNS;
use nalgebra::Vector3;

/// `|x + sum_j m_j (delta_j - c_j)| + rem` bounds `sin alpha` ([`ModelKind::Norm`]), and
/// `t + g . (delta - c) + rem` bounds the signed twist ([`ModelKind::Linear`]), on the region
/// whose center is `c`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LinearModel {
    pub c: [f64; 3],
    pub rem: f64,
    pub kind: ModelKind,
}

/// The model's linear part.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ModelKind {
    /// The norm of an affine map to the plane normal to `d0`.
    Norm { x: Vector3<f64>, m: [Vector3<f64>; 3] },
    /// An affine function.
    Linear { t: f64, g: [f64; 3] },
}

impl LinearModel {
    /// The linear part's largest value on a subregion of its region, and the signs of the
    /// vertex where it is reached (the first in [`VERTEX_SIGNS`] order among equals; for an
    /// affine function, toward the gradient, up where it is zero).
    #[inline(always)]
    pub fn vertex_max(&self, sub: &Region) -> (f64, [f64; 3]) {
        let d: [f64; 3] = std::array::from_fn(|j| sub.c[j] - self.c[j]);
        match self.kind {
            ModelKind::Norm { x, m } => {
                let center = x + m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
                let half = [m[0] * sub.r[0], m[1] * sub.r[1], m[2] * sub.r[2]];
                // Squared norms: comparisons need no square roots.
                let (mut best2, mut best_s) = (-1.0, VERTEX_SIGNS[0]);
                for s in VERTEX_SIGNS {
                    let value = (center + half[0] * s[0] + half[1] * s[1] + half[2] * s[2]).norm_squared();
                    if value > best2 {
                        (best2, best_s) = (value, s);
                    }
                }
                (best2.sqrt(), best_s)
            }
            ModelKind::Linear { t, g } => {
                let shift = (0..3).map(|j| g[j] * d[j]).sum::<f64>();
                let spread = (0..3).map(|j| g[j].abs() * sub.r[j]).sum::<f64>();
                (t + shift + spread, g.map(|g| if g >= 0.0 { 1.0 } else { -1.0 }))
            }
        }
    }

    /// The model's bound on a subregion of its region.
    pub fn bound(&self, sub: &Region) -> f64 {
        self.vertex_max(sub).0 + self.rem
    }
}

/// `sum_jk m_jk r_j r_k / 2`: the remainder of a first-order model on a region of
/// half-widths `r`, for `m` bounding the second derivatives there.
pub(crate) fn remainder(m: &[[f64; 3]; 3], r: &[f64; 3]) -> f64 {
    0.5 * (0..3).map(|j| r[j] * (0..3).map(|k| m[j][k] * r[k]).sum::<f64>()).sum::<f64>()
}

/// `sum_k m_jk r_k`: how much the derivative along axis `j` varies on the region.
pub(crate) fn variation(m: &[[f64; 3]; 3], r: &[f64; 3], j: usize) -> f64 {
    (0..3).map(|k| m[j][k] * r[k]).sum()
}
