//! Where a torsion slice of T&T space meets a robot's singularities, for any geometry.
//!
//! * **Serial** (`det B = 0`): leg `i`'s two closures meet, where its inverse kinematics'
//!   discriminant `D_i = rho_i^2 - C_i^2` (`crate::robot::ik`) vanishes: the boundary of the
//!   orientations the leg reaches, a curve in a slice.
//! * **Leg points**: `v_i = +-u_i` (`rho_i = 0`), where leg `i` is singular whatever its joint
//!   angle; a point of the slice where it meets such a curve of T&T space (the Agile Eye's
//!   C-curves meet every slice in points, and lie whole in the slice sigma = 120 deg).
//! * **Parallel** (`det A = 0`, `A` rows `w_i x v_i` of the inverse kinematics in the map's
//!   working mode), a curve in a slice.
//!
//! **Curves**: the fields `D_i` and `det A` are sampled on a square grid over the disc finer
//! than the map's raster; across every cell edge where one changes sign, the zero is found by
//! bisection along the edge (to 2^-50 of its length), and each cell's zeros are joined in
//! pairs (marching squares, a saddle cell split by its centre's sign). The segments' ends lie
//! on the zero set, not on the grid. **Points**: grid nodes where `rho_i` is below a few grid
//! steps start a Gauss-Newton descent of `|u_i x v_i|^2` in the slice; those that reach it
//! below [`POINT_TOLERANCE`] are kept, one per distinct point.

use super::Robot;
use crate::robot::WorkingMode;
use crate::tilt_torsion::TiltTorsion;
use nalgebra::{Rotation3, Vector3};
use rayon::prelude::*;

/// What a curve segment is the zero of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `det B = 0` through leg `leg` (0-based): its closures meet.
    Serial { leg: usize },
    /// `det A = 0`.
    Parallel,
}

/// A piece of a singularity curve in a slice: two points `(phi, theta)` on the zero set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub kind: Kind,
    pub ends: [(f64, f64); 2],
}

/// A point of the slice where leg `leg` is singular whatever its joint (`v_leg = +-u_leg`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegPoint {
    pub leg: usize,
    pub at: (f64, f64),
}

/// The singularities of one slice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SliceSingularities {
    pub segments: Vec<Segment>,
    pub points: Vec<LegPoint>,
}

/// `|u_i x v_i|` below this at the end of the descent is a leg point.
pub const POINT_TOLERANCE: f64 = 1e-10;

/// The fields at an orientation: the discriminants `D_i`, `rho_i = |u_i x v_i| sin alpha1_i`,
/// and `det A` in working mode `mode` (`None` where its IK is undefined).
struct Fields {
    discriminant: [f64; 3],
    rho: [f64; 3],
    det_a: Option<f64>,
}

fn fields(robot: &Robot, r: &Rotation3<f64>, mode: WorkingMode) -> Fields {
    let v = robot.platform_axes(r);
    let (mut discriminant, mut rho) = ([0.0; 3], [0.0; 3]);
    for (i, leg) in robot.legs.iter().enumerate() {
        let (a, b, c) = leg.closure_coefficients(&v[i]);
        rho[i] = a.hypot(b);
        discriminant[i] = a * a + b * b - c * c;
    }
    let det_a = crate::robot::ik::inverse_kinematics(robot, r, mode).ok().map(|q| robot.jacobian(&q, r).det_a());
    Fields { discriminant, rho, det_a }
}

/// The slice's point at `(x, y)` of the disc's plane, `(phi, theta) = (atan2(y, x), hypot(x, y))`.
fn polar(x: f64, y: f64) -> (f64, f64) {
    (y.atan2(x), x.hypot(y))
}

/// The singularities of `robot` in the slice of torsion `sigma` within tilt `theta_max`, on a
/// grid of `nodes x nodes` samples of the square around the disc, for the working mode `mode`
/// (which only the parallel ones depend on).
pub fn slice_singularities(
    robot: &Robot,
    mode: WorkingMode,
    sigma: f64,
    theta_max: f64,
    nodes: usize,
) -> SliceSingularities {
    let step = 2.0 * theta_max / (nodes - 1) as f64;
    let coord = |k: usize| -theta_max + step * k as f64;
    let orientation = |x: f64, y: f64| {
        let (phi, theta) = polar(x, y);
        robot.orientation_from_tt(TiltTorsion::new(phi, theta, sigma))
    };
    let grid: Vec<Fields> = (0..nodes * nodes)
        .into_par_iter()
        .map(|k| fields(robot, &orientation(coord(k % nodes), coord(k / nodes)), mode))
        .collect();
    let at = |i: usize, j: usize| &grid[i + j * nodes];
    // The scalar fields: the three discriminants and det A.
    let value = |f: &Fields, which: usize| if which < 3 { Some(f.discriminant[which]) } else { f.det_a };
    let exact = |x: f64, y: f64, which: usize| value(&fields(robot, &orientation(x, y), mode), which);
    let mut segments: Vec<Segment> = (0..(nodes - 1) * (nodes - 1))
        .into_par_iter()
        .flat_map_iter(|cell| {
            let (i, j) = (cell % (nodes - 1), cell / (nodes - 1));
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let corners = corners.map(|(a, b)| ((coord(a), coord(b)), at(a, b)));
            (0..4)
                .flat_map(move |which| cell_segments(&corners, which, &value, &exact))
                .filter(|s| s.ends.iter().all(|&(_, theta)| theta <= theta_max))
        })
        .collect();
    segments.sort_by(|a, b| a.ends[0].partial_cmp(&b.ends[0]).unwrap_or(std::cmp::Ordering::Equal));
    let points = leg_points(robot, sigma, theta_max, nodes, step, &grid, &coord);
    SliceSingularities { segments, points }
}

/// The segments of field `which` in one grid cell (`corners`: their points of the disc's plane
/// and fields, counter-clockwise): the zeros on the edges across which it changes sign, joined
/// in pairs (a saddle by the sign at the cell's centre).
fn cell_segments(
    corners: &[((f64, f64), &Fields); 4],
    which: usize,
    value: &dyn Fn(&Fields, usize) -> Option<f64>,
    exact: &dyn Fn(f64, f64, usize) -> Option<f64>,
) -> Vec<Segment> {
    let Some(vals) = corners.iter().map(|(_, f)| value(f, which)).collect::<Option<Vec<f64>>>() else {
        return Vec::new();
    };
    let mut zeros = Vec::new();
    for e in 0..4 {
        let (p, q) = (corners[e].0, corners[(e + 1) % 4].0);
        if (vals[e] < 0.0) != (vals[(e + 1) % 4] < 0.0) {
            zeros.extend(bisect(p, q, vals[e], |x, y| exact(x, y, which)));
        }
    }
    let pairs = match zeros.len() {
        2 => vec![[zeros[0], zeros[1]]],
        4 => {
            let (a, c) = (corners[0].0, corners[2].0);
            let centre = exact((a.0 + c.0) / 2.0, (a.1 + c.1) / 2.0, which);
            if centre.is_some_and(|c| (c < 0.0) == (vals[0] < 0.0)) {
                vec![[zeros[0], zeros[3]], [zeros[1], zeros[2]]]
            } else {
                vec![[zeros[0], zeros[1]], [zeros[2], zeros[3]]]
            }
        }
        _ => Vec::new(),
    };
    let kind = if which < 3 { Kind::Serial { leg: which } } else { Kind::Parallel };
    pairs.into_iter().map(|[a, b]| Segment { kind, ends: [polar(a.0, a.1), polar(b.0, b.1)] }).collect()
}

/// The zero of `f` on the segment `p q`, where `f(p) = fp` and `f(q)` have opposite signs.
fn bisect(p: (f64, f64), q: (f64, f64), fp: f64, f: impl Fn(f64, f64) -> Option<f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi, mut f_lo) = (0.0f64, 1.0f64, fp);
    let point = |t: f64| (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        let (x, y) = point(mid);
        let f_mid = f(x, y)?;
        if (f_mid < 0.0) == (f_lo < 0.0) {
            (lo, f_lo) = (mid, f_mid);
        } else {
            hi = mid;
        }
    }
    Some(point(0.5 * (lo + hi)))
}

/// The leg points of the slice: Gauss-Newton on `e(x, y) = u_i x v_i(x, y)` from every node
/// whose `rho_i` is within a few grid steps of zero.
fn leg_points(
    robot: &Robot,
    sigma: f64,
    theta_max: f64,
    nodes: usize,
    step: f64,
    grid: &[Fields],
    coord: &(dyn Fn(usize) -> f64 + Sync),
) -> Vec<LegPoint> {
    let residual = |leg: usize, x: f64, y: f64| -> Vector3<f64> {
        let (phi, theta) = polar(x, y);
        let r = robot.orientation_from_tt(TiltTorsion::new(phi, theta, sigma));
        robot.legs[leg].u.cross(&(r * robot.legs[leg].v_platform))
    };
    let mut found: Vec<LegPoint> = (0..nodes * nodes)
        .into_par_iter()
        .flat_map_iter(|k| {
            let (x0, y0) = (coord(k % nodes), coord(k / nodes));
            (0..3)
                .filter(|&leg| grid[k].rho[leg] < 3.0 * step * robot.legs[leg].alpha1.sin())
                .filter_map(move |leg| {
                    let (mut x, mut y) = (x0, y0);
                    for _ in 0..30 {
                        let e = residual(leg, x, y);
                        if e.norm() < POINT_TOLERANCE * 1e-3 {
                            break;
                        }
                        let h = 1e-7;
                        let jx = (residual(leg, x + h, y) - residual(leg, x - h, y)) / (2.0 * h);
                        let jy = (residual(leg, x, y + h) - residual(leg, x, y - h)) / (2.0 * h);
                        // Normal equations of the 3 x 2 least-squares step.
                        let (a, b, c) = (jx.dot(&jx), jx.dot(&jy), jy.dot(&jy));
                        let (gx, gy) = (jx.dot(&e), jy.dot(&e));
                        let det = a * c - b * b;
                        if !(det.abs() > 1e-30) {
                            return None;
                        }
                        x -= (c * gx - b * gy) / det;
                        y -= (a * gy - b * gx) / det;
                    }
                    let (phi, theta) = polar(x, y);
                    (residual(leg, x, y).norm() < POINT_TOLERANCE && theta <= theta_max)
                        .then_some(LegPoint { leg, at: (phi, theta) })
                })
                .collect::<Vec<_>>()
        })
        .collect();
    found.sort_by(|a, b| {
        (a.leg, a.at.0, a.at.1).partial_cmp(&(b.leg, b.at.0, b.at.1)).unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut kept: Vec<LegPoint> = Vec::new();
    for p in found {
        let near = |q: &LegPoint| {
            q.leg == p.leg && {
                let (ax, ay) = (q.at.1 * q.at.0.cos(), q.at.1 * q.at.0.sin());
                let (bx, by) = (p.at.1 * p.at.0.cos(), p.at.1 * p.at.0.sin());
                (ax - bx).hypot(ay - by) < step / 4.0
            }
        };
        if !kept.iter().any(near) {
            kept.push(p);
        }
    }
    kept
}
