//! The paper's method, a grid of samples of the joint-error box ([`Grid`]), and its eight
//! corners alone ([`Corners`]). Neither proves anything about the box between its samples.

use super::joint_box::BoxLocation;
use super::method::{Extremum, Maximizer, PixelMax};
use super::nominal::{GeneralLegs, LeftAssemblyMode, Nominal, angle_of_tan2_half};
use nalgebra::{Rotation3, Vector3};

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
/// once per pixel, not per sample. For a robot other than the Agile Eye, each sample is solved
/// by continuation from the last ([`Nominal::solve_near`]), the first from the nominal: on the
/// branch followed from the nominal, or the pixel has no value (as where a sample fails).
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
        if let Some(g) = &nominal.general {
            let offsets: Vec<f64> = (0..n).map(|k| Self::offset(nominal.eps, k, n)).collect();
            return continued(nominal, g, [&w1, &w2, &w3], &offsets, best)
                .map(|best| best.finish(|k| Self::offset(nominal.eps, k, n), nominal.eps, (n * n * n) as u64));
        }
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

/// The grid's samples of a robot other than the Agile Eye (intermediate axes `w` at joint
/// offsets `offsets`), each solved by continuation from the last: in the order of the loops,
/// but reversing the inner two on alternate passes (boustrophedon), so that every sample
/// follows one a grid step away, the first the nominal.
fn continued(
    nominal: &Nominal,
    g: &GeneralLegs,
    w: [&[Vector3<f64>]; 3],
    offsets: &[f64],
    mut best: Best,
) -> Result<Best, LeftAssemblyMode> {
    let n = w[0].len();
    let snake = |pass: usize, k: usize| if pass.is_multiple_of(2) { k } else { n - 1 - k };
    let (mut last, mut from) = (g.r0, [0.0; 3]);
    for i in 0..n {
        for jj in 0..n {
            let j = snake(i, jj);
            // Along a pass, the last solutions extrapolated (the matrices, made orthonormal):
            // within the cube of the grid's step of the next sample where the branch is smooth.
            let mut previous: [Option<Rotation3<f64>>; 2] = [None, None];
            for kk in 0..n {
                let k = snake(i * n + jj, kk);
                let sample = [w[0][i], w[1][j], w[2][k]];
                let (a, b) = (last.matrix(), previous.map(|p| p.map(|p| *p.matrix())));
                let predicted = match b {
                    [Some(b), Some(c)] => Some(a * 3.0 - b * 3.0 + c),
                    [Some(b), None] => Some(a * 2.0 - b),
                    _ => None,
                };
                let starts = predicted.map(|p| [orthonormalized(&p), last]);
                let starts = starts.as_ref().map_or(std::slice::from_ref(&last), |s| &s[..]);
                let to = [offsets[i], offsets[j], offsets[k]];
                let (r, m) = nominal.solve_near(g, (from, &last), (to, &sample), starts)?;
                best.update((m.tan2_half_alpha(), m.tan2_half_beta()), [i, j, k]);
                (previous, last, from) = ([Some(last), previous[0]], r, to);
            }
        }
    }
    Ok(best)
}

/// `m` made orthonormal by Gram-Schmidt on its columns (an extrapolation of rotations is not).
#[inline(always)]
fn orthonormalized(m: &nalgebra::Matrix3<f64>) -> Rotation3<f64> {
    let x = m.column(0).normalize();
    let y = (m.column(1) - x * x.dot(&m.column(1))).normalize();
    Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)]))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WorkingMode;
    use crate::tilt_torsion::TiltTorsion;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    #[test]
    fn the_continued_grid_finds_the_samples_each_solved_from_the_nominal() {
        // Robots other than the Agile Eye: the grid solves each sample from its neighbours'
        // orientations; solved alone from the nominal's, every sample gives the same maxima, at
        // the same offsets: on the Agile Eye's file next to the serial singularities of sigma =
        // 120 deg (the first pixel, the slice's worst) as elsewhere, and on two presets at
        // eps = 1 deg.
        let aes =
            crate::robot::file::parse(include_str!("../../tests/common/agile-eye-symmetric.toml"), "aes").unwrap();
        let presets = ["orbita3d", "bai-2009"].map(|name| crate::robot::presets::preset(name).unwrap());
        let mut rng = StdRng::seed_from_u64(3);
        let mut cases = vec![(&aes, 0.01f64, -25.312883801874136f64, 81.40737278091507f64, 120.0f64)];
        for k in 0..80 {
            let (robot, eps) = if k < 40 { (&aes, 0.01) } else { (&presets[k % 2], 1.0) };
            let sigma = [120.0, 0.0, 60.0, 90.0, 30.0][k % 5];
            cases.push((robot, eps, rng.random_range(-180.0..180.0), rng.random_range(5.0..89.0), sigma));
        }
        let (mut compared, mut worst, mut ties) = (0, 0.0f64, 0);
        for (n, (robot, eps, phi, theta, sigma)) in cases.into_iter().enumerate() {
            let tt = TiltTorsion::new(phi.to_radians(), theta.to_radians(), sigma.to_radians());
            let r0 = robot.orientation_from_tt(tt);
            let nominal = Nominal::of_robot(robot, &r0, eps.to_radians(), WorkingMode::HOME.signs());
            let continued = nominal.as_ref().ok().and_then(|nominal| Grid { samples: 11 }.maximize(nominal).ok());
            let (Ok(nominal), Some(continued)) = (nominal, continued) else {
                assert!(n > 0, "the worst pixel has a grid");
                continue;
            };
            let mut alone = Best::new();
            for i in 0..11 {
                for j in 0..11 {
                    for k in 0..11 {
                        let dq = [i, j, k].map(|n| Grid::offset(nominal.eps, n, 11));
                        let w = nominal.axes(&dq);
                        alone.update(nominal.half_tangents_sq(&w).expect("solved alone"), [i, j, k]);
                    }
                }
            }
            let alone = alone.finish(|k| Grid::offset(nominal.eps, k, 11), nominal.eps, 1331);
            if n == 0 {
                assert!(continued.alpha.value > 27.8f64.to_radians(), "{}", continued.alpha.value.to_degrees());
            }
            let at = |offsets: &[f64; 3]| nominal.error_at(offsets).expect("solved alone");
            for (m, c, a) in [(0, continued.alpha, alone.alpha), (1, continued.beta, alone.beta)] {
                let gap = (c.value - a.value).abs() / a.value.max(1e-12);
                worst = worst.max(gap);
                assert!(gap <= 1e-9, "{} ({phi}, {theta}, {sigma}): {} against {}", robot.name, c.value, a.value);
                // At the same offsets, or at others where the sample solved alone ties with them
                // to rounding (opposite vertices next to the box's symmetry).
                let tie = |o: &[f64; 3]| (if m == 0 { at(o).0 } else { at(o).1 } - a.value).abs() <= 1e-9 * a.value;
                assert!(c.offsets == a.offsets || tie(&c.offsets), "{} ({phi}, {theta}, {sigma})", robot.name);
                ties += usize::from(c.offsets != a.offsets);
            }
            compared += 1;
        }
        assert!(compared >= 50, "{compared} pixels compared");
        assert!(ties * 10 <= compared, "{ties} maxima at other offsets, of {compared} pixels");
        assert!(worst > 0.0, "the two solves differ by rounding at least somewhere");
    }
}
