//! The paper's method, a grid of samples of the joint-error box ([`Grid`]), and its eight
//! corners alone ([`Corners`]). Neither proves anything about the box between its samples.

use super::joint_box::BoxLocation;
use super::method::{Extremum, Maximizer, PixelMax};
use super::nominal::{LeftAssemblyMode, Nominal, angle_of_tan2_half};
use nalgebra::Vector3;

/// Running maximum of the two half-tangents over samples, with the sample's indices.
struct Best {
    a2: f64,
    b2: f64,
    at_a: [usize; 3],
    at_b: [usize; 3],
}

impl Best {
    fn new() -> Self {
        Best { a2: -1.0, b2: -1.0, at_a: [0; 3], at_b: [0; 3] }
    }

    #[inline(always)]
    fn update(&mut self, (a2, b2): (f64, f64), at: [usize; 3]) {
        // Strict comparisons: the first maximum in loop order wins, so results are reproducible.
        if a2 > self.a2 {
            self.a2 = a2;
            self.at_a = at;
        }
        if b2 > self.b2 {
            self.b2 = b2;
            self.at_b = at;
        }
    }

    /// Converts to extrema, with offsets `offset(index)` in the box `[-eps, eps]^3`.
    fn finish(&self, offset: impl Fn(usize) -> f64, eps: f64, evaluations: u64) -> PixelMax {
        let extremum = |t2: f64, at: [usize; 3]| {
            let offsets = at.map(&offset);
            Extremum { value: angle_of_tan2_half(t2), offsets, location: BoxLocation::of(&offsets, eps), upper: None }
        };
        PixelMax { alpha: extremum(self.a2, self.at_a), beta: extremum(self.b2, self.at_b), evaluations, status: None }
    }
}

/// The paper's method: `samples` values per joint, both ends included, `samples^3`
/// direct-kinematics solves per pixel. The `3 samples` intermediate axes are computed
/// once per pixel, not per sample.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Values per joint, at least 2.
    pub samples: usize,
}

impl Grid {
    /// The `k`-th of `n` offsets in `[-eps, eps]`, ends exact.
    pub fn offset(eps: f64, k: usize, n: usize) -> f64 {
        if k + 1 == n { eps } else { eps * (2.0 * k as f64 / (n - 1) as f64 - 1.0) }
    }
}

impl Maximizer for Grid {
    fn name(&self) -> &'static str {
        "grid"
    }

    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        let n = self.samples;
        let axes = |i: usize| -> Vec<Vector3<f64>> {
            (0..n).map(|k| nominal.axis(i, Self::offset(nominal.eps, k, n).sin_cos())).collect()
        };
        let (w1, w2, w3) = (axes(0), axes(1), axes(2));
        let mut best = Best::new();
        for (i, a) in w1.iter().enumerate() {
            for (j, b) in w2.iter().enumerate() {
                for (k, c) in w3.iter().enumerate() {
                    best.update(nominal.half_tangents_sq(&[*a, *b, *c])?, [i, j, k]);
                }
            }
        }
        Ok(best.finish(|k| Self::offset(nominal.eps, k, n), nominal.eps, (n * n * n) as u64))
    }
}

/// The 8 corners of the box only: the grid with 2 samples per joint.
#[derive(Clone, Copy, Debug)]
pub struct Corners;

impl Maximizer for Corners {
    fn name(&self) -> &'static str {
        "corners"
    }

    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        Grid { samples: 2 }.maximize(nominal)
    }
}
