//! The points at which a convex function is largest over a region with one or two corner
//! cubes cut off: the tilt's exactness test (see `tilt.rs`) checks its model there.
//!
//! Coordinates are `u_j = s_j Delta_j / r_j` in `[-1, 1]`, oriented toward the candidate
//! vertex `s` (`u = 1`); a point is given by per-axis indices into
//! `u = [-1, -keep, keep, 1]`. The corner cube at the candidate vertex is `u_j > keep` for all
//! free `j`, the one at the opposite vertex `u_j < -keep`. The convex hull of what is left is
//! the box with those corners cut off flat, so a convex function's maximum over it is at one
//! of its vertices: the box's other vertices and, at each cut corner, the points one axis in
//! from it (`u_j = keep`, the others at the corner). That is at most 12 points for three free
//! axes. Fixed axes (`r_j = 0`) take index 0 and contribute nothing.

/// Which corner cubes are cut off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cut {
    /// The cube at the candidate vertex only.
    Best,
    /// The cubes at the candidate vertex and at the opposite one.
    BothEnds,
    /// Both, for an even function (`f(u) = f(-u)`): one point of each pair `u`, `-u` is kept.
    BothEndsEven,
}

/// A per-axis index into `[-1, -keep, keep, 1]`.
pub(crate) type Point = [u8; 3];

/// The points to check for a cut and the free axes `free` (bit `j` set where axis `j` is free).
pub(crate) fn points(cut: Cut, free: usize) -> &'static [Point] {
    let (points, count) = &TABLE[cut as usize][free];
    &points[..*count]
}

/// Indices into `[-1, -keep, keep, 1]`.
const LOW: u8 = 0;
const INNER_LOW: u8 = 1;
const INNER_HIGH: u8 = 2;
const HIGH: u8 = 3;

/// `(points, count)` by `[cut][free]`, computed once at compile time.
const TABLE: [[([Point; 12], usize); 8]; 3] = {
    let mut table = [[([[0u8; 3]; 12], 0usize); 8]; 3];
    let mut cut = 0;
    while cut < 3 {
        let mut free = 0;
        while free < 8 {
            table[cut][free] = points_of(cut, free as u32);
            free += 1;
        }
        cut += 1;
    }
    table
};

/// The points for cut number `cut` (as [`Cut`]'s discriminants) and the free axes `free`.
const fn points_of(cut: usize, free: u32) -> ([Point; 12], usize) {
    let (both, even) = (cut >= Cut::BothEnds as usize, cut == Cut::BothEndsEven as usize);
    let (mut points, mut count) = ([[0u8; 3]; 12], 0);
    // The box's vertices but the cut ones; for an even function, one of each opposite pair.
    let mut bits = 0u32;
    while bits < 8 {
        if bits & !free == 0 && bits != free && !(both && bits == 0) && !(even && bits > free ^ bits) {
            let mut j = 0;
            while j < 3 {
                points[count][j] = if bits >> j & 1 == 1 { HIGH } else { LOW };
                j += 1;
            }
            count += 1;
        }
        bits += 1;
    }
    count = push_one_axis_in(&mut points, count, free, HIGH, INNER_HIGH);
    if both && !even {
        count = push_one_axis_in(&mut points, count, free, LOW, INNER_LOW);
    }
    (points, count)
}

/// Appends the points one free axis in from the corner where every free axis is at `outer`:
/// that axis at `inner`, the other free axes at `outer`.
const fn push_one_axis_in(points: &mut [Point; 12], mut count: usize, free: u32, outer: u8, inner: u8) -> usize {
    let mut j = 0;
    while j < 3 {
        if free >> j & 1 == 1 {
            let mut k = 0;
            while k < 3 {
                points[count][k] = if k == j {
                    inner
                } else if free >> k & 1 == 1 {
                    outer
                } else {
                    LOW
                };
                k += 1;
            }
            count += 1;
        }
        j += 1;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    #[test]
    fn the_points_bound_convex_functions_on_the_rest_of_the_box() {
        let mut rng = StdRng::seed_from_u64(0x2545_f491_4f6c_dd1d);
        let keep = 0.6;
        let u = [-1.0, -keep, keep, 1.0];
        for cut in [Cut::Best, Cut::BothEnds, Cut::BothEndsEven] {
            // With no free axis the region is its vertex, and nothing is left.
            for free in 1..8 {
                let points = points(cut, free);
                for _ in 0..20 {
                    // |c + M u|^2, convex; even for BothEndsEven.
                    let m: [[f64; 3]; 3] =
                        std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
                    let c: [f64; 3] = match cut {
                        Cut::BothEndsEven => [0.0; 3],
                        _ => std::array::from_fn(|_| rng.random_range(-1.0..1.0)),
                    };
                    let f = |p: [f64; 3]| {
                        (0..3).map(|i| (c[i] + (0..3).map(|j| m[i][j] * p[j]).sum::<f64>()).powi(2)).sum::<f64>()
                    };
                    let at =
                        |t: &Point| std::array::from_fn(|j| if free >> j & 1 == 1 { u[t[j] as usize] } else { 0.0 });
                    let top = points.iter().map(|t| f(at(t))).fold(0.0, f64::max);
                    let mut checked = 0;
                    while checked < 200 {
                        let p: [f64; 3] =
                            std::array::from_fn(|j| if free >> j & 1 == 1 { rng.random_range(-1.0..1.0) } else { 0.0 });
                        let in_cut = |sign: f64| (0..3).filter(|j| free >> j & 1 == 1).all(|j| sign * p[j] > keep);
                        if in_cut(1.0) || (cut != Cut::Best && in_cut(-1.0)) {
                            continue;
                        }
                        assert!(f(p) <= top * (1.0 + 1e-12), "{cut:?} free {free:03b}: {p:?}");
                        checked += 1;
                    }
                    // Every listed point lies in the region that is left.
                    for t in points {
                        let at_corner = |outer: u8| (0..3).filter(|j| free >> j & 1 == 1).all(|j| t[j] == outer);
                        assert!(
                            !(at_corner(HIGH) || cut != Cut::Best && at_corner(LOW)),
                            "{cut:?} free {free:03b}: {t:?} is a cut corner"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn three_free_axes_need_at_most_twelve_points() {
        assert_eq!(points(Cut::Best, 0b111).len(), 7 + 3);
        assert_eq!(points(Cut::BothEnds, 0b111).len(), 6 + 6);
        assert_eq!(points(Cut::BothEndsEven, 0b111).len(), 3 + 3);
    }
}
