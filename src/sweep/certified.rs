//! The certified method: the largest alpha and beta over the joint-error box, with a proven
//! upper bound beside the attained lower bound.
//!
//! 0. **The Taylor model at the nominal** (`taylor`): a second-order model of the DK over
//!    the whole box with proven remainders on its values and slopes proves both maxima at
//!    vertices for 98.9 % of the default sweep's pixels, with two DK solves and no enclosure.
//!    The rest go through the steps below.
//!
//! A region is a box of joint offsets with center `c` and per-axis half-widths `r_j`
//! (zero on a face), `Delta = delta - c`.
//!
//! 1. **Enclosures of the kinematics on a region.** At `c`, `A` and `J = A^-1 B` are
//!    computed exactly. With `a0 >= |A(c)^-1|_2`, every configuration of the region (on the
//!    branch of the DK continuous from `c`) has `|A^-1| <= a = a0 / (1 - a0 (|r| + Psi + sqrt3 Psi^2))`
//!    (see `a_change`), where `Psi = 2 a0 |B r|` bounds the rotation away from `R(c)`: along
//!    any segment from `c` the rotation moves at most `a |B r| < Psi`, so it never reaches
//!    `Psi` (a continuation argument). The same argument keeps every `B_ii` away from zero,
//!    so the region holds no singularity and the sign-matched closed-form DK is that branch;
//!    the region is also required to stay within 90 deg of the nominal, where `sin alpha`
//!    grows with alpha. The rotation away from `R(c)` is then at most `rot = a |B r|`, which
//!    puts every `w_i`, `v_i`, `A^-1`, `B` and
//!    `omega_j = J e_j` of the region in a ball around its value at `c`; the exact formulas of
//!    the second derivatives of the camera axis `d1` and of the twist angle `tau`
//!    (`beta = |tau|`), evaluated in ball arithmetic, bound them per pair of joints on the
//!    region: `Hd_jk`, `Ht_jk` (see `enclose`). Their centers are exact and their radii
//!    first order in `|r|`: over the poses of two test slices their excess over the true
//!    second derivatives is, at the median, a third (`d1`) and two thirds (`tau`) of the largest
//!    one, against 12 and 24 times it for norm bounds alone (`|omega_j|`, `|A^-1|`). Those
//!    are tried first on every region (`enclose`) and refined only where they settle nothing
//!    (`refine`): they cost 1.6k instructions per enclosure, the refinement 2.4k more
//!    (counted with callgrind).
//! 2. **Linear model plus remainder.** `sin alpha = |P d1|` (`P` projects normal to `d0`) and
//!    `tau` equal their first-order Taylor models up to `sum_jk Hd_jk r_j r_k / 2` (resp.
//!    `Ht`); the model's maximum over the region is at a vertex, which gives the upper bound.
//!    The derivative along axis `j` varies on the region by at most `sum_k H_jk r_k`.
//! 3. **Exactness by monotonicity.** Where `d tau / d delta_j` keeps its sign over the region,
//!    the maximum of `tau` lies on the face where `delta_j` is at that end: the axis is fixed
//!    and the problem loses a dimension; with every axis fixed the maximum is attained at a
//!    vertex, exactly. For alpha, corner cubes at the best vertex (and, around the nominal,
//!    the opposite one, which ties to first order) on which `|P d1|` is monotone along every
//!    axis, and the rest of the region below the vertex value (the model's norm is convex:
//!    it is checked at the vertices of the region with those cubes cut off, `TRUNCATED_BOX`),
//!    give the same; failing that, an axis along which `|P d1|` is monotone on the whole
//!    region is fixed at that face, as for the torsion.
//! 4. **Branch and bound.** Otherwise the region is bisected along its free axes, best upper
//!    bound first, until `upper - lower <= tol * lower` or the budget runs out. Each child
//!    is first bounded by its parent's model (`Model`), which most often shows it below what
//!    is attained before it is enclosed; the enclosures are shared by the pixel's three
//!    searches. A region whose bound is already within `tol` of the value attained elsewhere
//!    keeps that bound, with no sample and no exactness test; a search still at three times
//!    its attained value after a sixteenth of its budget gives up, as does one that could
//!    enclose neither the box nor any of its halves (next to a singularity the rest would be
//!    spent in vain).
//!
//! The inequalities are evaluated in floating point, each with a relative margin of 1e-9:
//! many orders of magnitude above the rounding of the few dozen operations behind them.

use super::method::{
    BoxLocation, Extremum, LeftAssemblyMode, Maximizer, Nominal, PixelMax, PoseMeasures, angle_of_tan2_half,
};
use crate::agile_eye::base_axis;
use nalgebra::{Matrix3, Vector3};
use std::collections::BinaryHeap;
use std::f64::consts::FRAC_PI_2;

mod taylor;

const SQRT3: f64 = 1.732_050_807_568_877_2;
/// Relative margin required of every floating-point inequality of a certificate.
const MARGIN: f64 = 1e-9;
/// See [`search`]: the bound-to-value ratio below which a search keeps its whole budget.
const STALL: f64 = 3.0;
/// See [`search`]: the relative excess of the norm bounds over the attained value beyond
/// which a region is split rather than refined.
const REFINE_WITHIN: f64 = 0.1;

/// `--method certified`: proven maxima to a relative tolerance.
#[derive(Clone, Copy, Debug)]
pub struct Certified {
    /// Relative gap `(upper - lower) / lower` to reach.
    pub tol: f64,
    /// Largest number of regions analysed per measure and pixel.
    pub budget: usize,
}

impl Default for Certified {
    fn default() -> Self {
        Certified { tol: 1e-4, budget: 256 }
    }
}

/// Per-pixel state of the search: the count of direct-kinematics solves, and the corners of
/// the whole box already solved (the measures' searches often ask for the same ones).
struct PixelState {
    eps: f64,
    /// `eps.sin_cos()` and `(-eps).sin_cos()`, as the grid computes them.
    plus: (f64, f64),
    minus: (f64, f64),
    solves: std::cell::Cell<u64>,
    corners: std::cell::RefCell<[Option<Sample>; 8]>,
    /// The enclosures of the regions the pixel's searches have analysed.
    enclosures: std::cell::RefCell<EnclosureCache>,
}

/// The enclosures of a pixel's regions, shared by its three searches (alpha, then the twist
/// up and down), which next to singularities analyse many of the same regions: about 3 in 10
/// enclosures at sigma = 120 were of a region already enclosed. An open-addressing table of
/// indices into the stored enclosures, keyed by the region's bits (the regions are dyadic
/// boxes, so equal regions have equal bits), with `None` stored where the enclosure failed.
/// The buffers are kept per thread from one pixel to the next.
#[derive(Default)]
struct EnclosureCache {
    /// `index + 1` of an entry, 0 for an empty slot; allocated on first use.
    slots: Vec<u32>,
    entries: Vec<CacheEntry>,
}

/// A region, its enclosure (`None` where that failed), whether it has been refined, and its
/// slot (cleared alone when the pixel is done).
struct CacheEntry {
    region: Region,
    enclosure: Option<Enclosure>,
    refined: bool,
    slot: usize,
}

type CacheBuffers = (Vec<u32>, Vec<CacheEntry>);
// The buffers, not the cache: a cache kept here would put itself back while the thread's
// locals are destroyed.
thread_local!(static SPARE_CACHE: std::cell::Cell<Option<CacheBuffers>> = const { std::cell::Cell::new(None) });

impl EnclosureCache {
    const SLOTS: usize = 1024;
    /// Beyond this many entries, regions are enclosed without being kept.
    const CAPACITY: usize = Self::SLOTS / 2;

    /// The region's home slot: the top bits of a multiplicative hash of its bits.
    fn hash(region: &Region) -> usize {
        let mut h = 0u64;
        for x in region.c.iter().chain(&region.r) {
            h = (h ^ x.to_bits()).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(29);
        }
        (h >> (64 - Self::SLOTS.trailing_zeros())) as usize
    }

    /// The slot of `region`: where it is stored, or the empty slot where it would go.
    fn slot(&mut self, region: &Region) -> usize {
        if self.slots.is_empty() {
            (self.slots, self.entries) = SPARE_CACHE.with(|spare| spare.take()).unwrap_or_default();
            self.slots.resize(Self::SLOTS, 0);
        }
        let mut k = Self::hash(region);
        loop {
            match self.slots[k] {
                0 => return k,
                i if self.entries[i as usize - 1].region == *region => return k,
                _ => k = (k + 1) % Self::SLOTS,
            }
        }
    }
}

impl Drop for EnclosureCache {
    fn drop(&mut self) {
        if self.slots.is_empty() {
            return;
        }
        let (mut slots, mut entries) = (std::mem::take(&mut self.slots), std::mem::take(&mut self.entries));
        for entry in entries.drain(..) {
            slots[entry.slot] = 0;
        }
        SPARE_CACHE.with(|cell| cell.set(Some((slots, entries))));
    }
}

impl PixelState {
    fn new(n: &Nominal) -> Self {
        // Every pixel of a sweep has the same eps: its sines are kept per thread.
        type EpsSinCos = (f64, (f64, f64), (f64, f64));
        thread_local!(static EPS_SIN_COS: std::cell::Cell<EpsSinCos> = const { std::cell::Cell::new((f64::NAN, (0.0, 1.0), (0.0, 1.0))) });
        let (eps, plus, minus) = EPS_SIN_COS.with(|cache| {
            let cached = cache.get();
            if cached.0 == n.eps {
                return cached;
            }
            let fresh = (n.eps, n.eps.sin_cos(), (-n.eps).sin_cos());
            cache.set(fresh);
            fresh
        });
        PixelState {
            eps,
            plus,
            minus,
            solves: std::cell::Cell::new(0),
            corners: std::cell::RefCell::new(Default::default()),
            enclosures: Default::default(),
        }
    }

    /// The perturbed intermediate axes, through [`Nominal::axis`] as every method computes them.
    fn axes(&self, n: &Nominal, offsets: &[f64; 3]) -> [Vector3<f64>; 3] {
        std::array::from_fn(|i| {
            let d = offsets[i];
            let sc = if d == self.eps {
                self.plus
            } else if d == -self.eps {
                self.minus
            } else {
                small_sin_cos(d)
            };
            n.axis(i, sc)
        })
    }

    /// The index of a corner of the whole box, `None` elsewhere.
    fn corner(&self, offsets: &[f64; 3]) -> Option<usize> {
        let mut index = 0;
        for (j, d) in offsets.iter().enumerate() {
            if *d == self.eps {
                index |= 1 << j;
            } else if *d != -self.eps {
                return None;
            }
        }
        Some(index)
    }
}

/// `d.sin_cos()` for the offsets inside the box, where a few terms of the Taylor series are
/// exact to the last bit or so and cost a tenth of the library's call (most of the search's
/// samples are at such offsets); the library's beyond `|d| = 2^-7`. The truncation is below
/// `d^9 / 9! < 1e-24 |d|` there.
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    if !(d.abs() <= 0.0078125) {
        return d.sin_cos();
    }
    let d2 = d * d;
    let sin = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 / 5040.0));
    let cos = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 / 40320.0)));
    (sin, cos)
}

/// The measures at a joint offset of the box, from the exact DK there.
#[derive(Clone, Copy, Debug)]
struct Sample {
    offsets: [f64; 3],
    m: PoseMeasures,
    /// `|d0 x d1| = sin alpha`.
    sin_alpha: f64,
}

impl Sample {
    fn new(offsets: [f64; 3], m: PoseMeasures) -> Self {
        Sample { offsets, m, sin_alpha: m.sin2.sqrt() }
    }

    /// Alpha, through the same operations as the grid.
    fn alpha(&self) -> f64 {
        angle_of_tan2_half(self.m.tan2_half_alpha())
    }

    /// The signed twist about the axis, `beta = |tau|` (magnitude as the grid computes it).
    fn tau(&self) -> f64 {
        angle_of_tan2_half(self.m.tan2_half_beta()).copysign(self.m.t)
    }
}

/// A region's center: its sample, with the intermediate and platform axes there.
#[derive(Clone, Debug)]
struct Config {
    s: Sample,
    w: [Vector3<f64>; 3],
    v: [Vector3<f64>; 3],
}

/// The sample at `offsets` (the corners of the whole box are solved once per pixel).
fn sample(n: &Nominal, state: &PixelState, offsets: [f64; 3]) -> Result<Sample, LeftAssemblyMode> {
    let corner = state.corner(&offsets);
    if let Some(c) = corner.and_then(|k| state.corners.borrow()[k]) {
        return Ok(c);
    }
    let c = solve(n, state, offsets)?.s;
    if let Some(k) = corner {
        state.corners.borrow_mut()[k] = Some(c);
    }
    Ok(c)
}

/// The configuration at `offsets` (through [`Nominal::solve`], as the grid's samples); at
/// the nominal pose itself its DK is known.
#[inline(always)]
fn solve(n: &Nominal, state: &PixelState, offsets: [f64; 3]) -> Result<Config, LeftAssemblyMode> {
    if offsets == [0.0; 3] {
        let m = n.measures(&n.v0);
        return Ok(Config { s: Sample::new(offsets, m), w: n.w0, v: n.v0 });
    }
    let w = state.axes(n, &offsets);
    state.solves.set(state.solves.get() + 1);
    let (v, m) = n.solve(&w)?;
    Ok(Config { s: Sample::new(offsets, m), w, v })
}

/// A box of joint offsets: center and per-axis half-widths (zero where fixed on a face).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Region {
    c: [f64; 3],
    r: [f64; 3],
}

const SIGNS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, 1.0],
    [1.0, 1.0, 1.0],
];

impl Region {
    /// The whole box `[-eps, eps]^3`.
    fn whole(eps: f64) -> Self {
        Region { c: [0.0; 3], r: [eps; 3] }
    }

    fn vertex(&self, s: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|j| self.c[j] + s[j] * self.r[j])
    }

    fn norm_r(&self) -> f64 {
        self.r.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Halves along every free axis: `2^free` children.
    fn split(&self) -> impl Iterator<Item = Region> + use<> {
        let parent = *self;
        let free: u32 = (0..3).map(|j| ((parent.r[j] > 0.0) as u32) << j).sum();
        // Children are numbered by their sign bits on the free axes only.
        (0..8u32).filter(move |bits| bits & !free == 0).map(move |bits| {
            let mut child = parent;
            for j in 0..3 {
                if free >> j & 1 == 1 {
                    let s = if bits >> j & 1 == 1 { 1.0 } else { -1.0 };
                    child.r[j] = parent.r[j] / 2.0;
                    child.c[j] = parent.c[j] + s * child.r[j];
                }
            }
            child
        })
    }
}

/// The kinematics on a region: the center's configuration and Jacobian, and the bounds.
struct Enclosure {
    center: Config,
    /// `omega_j = J e_j` at the center.
    omega: [Vector3<f64>; 3],
    /// `d tau / d delta_j` at the center.
    grad_tau: [f64; 3],
    /// Bounds on the region of `|P d^2 d1 / d delta_j d delta_k|` and `|d^2 tau / d delta_j d delta_k|`
    /// (left at zero for the fine bounds of a pair with a fixed axis: every bound multiplies
    /// them by its zero width).
    hd: [[f64; 3]; 3],
    ht: [[f64; 3]; 3],
    base: Base,
}

/// The enclosure of a region, with norm bounds of the second derivatives (see `refine` for
/// finer ones); `Err` where it fails (too close to a singularity at this size) or the DK is
/// degenerate. Every configuration of the region has `w_i` within `r_i` of the center's,
/// `v_i`, `d1` and `R` within the rotation bound `a |r|`, `A^-1` within `a a0 |dA|`, and each
/// product within the radius the product rule gives, `|x y - x0 y0| <= sup|x| |y - y0| +
/// sup|y| |x - x0|` (ball arithmetic, with one radius per quantity over all joints).
/// `|d_k omega_j| <= a (|omega_k| + (1 + sqrt3 |omega_k|) |omega_j|)` follows from the
/// formula of `y_jk` in `refine`, and the norm bounds from it with every factor at its sup.
fn enclose(n: &Nominal, state: &PixelState, region: &Region) -> Result<Enclosure, LeftAssemblyMode> {
    let cc = solve(n, state, region.c)?;
    let a_mat = Matrix3::from_rows(&[0, 1, 2].map(|i| cc.w[i].cross(&cc.v[i]).transpose()));
    let b = Vector3::from_fn(|i, _| base_axis(i).cross(&cc.w[i]).dot(&cc.v[i]));
    let inv = a_mat.try_inverse().ok_or(LeftAssemblyMode)?;
    let a0 = spectral_norm_bound(&inv);
    let rn = region.norm_r();
    // The platform turns at |A^-1 B delta'| <= a |B r|, with |B_ii| at most its value at c plus
    // the change of w_i and v_i (below the cruder Psi0 = 2 a0 |r| >= Psi).
    let psi0 = 2.0 * a0 * rn;
    let rb = (0..3).map(|i| ((b[i].abs() + region.r[i] + psi0).min(1.0) * region.r[i]).powi(2)).sum::<f64>().sqrt();
    let psi = 2.0 * a0 * rb;
    let denom = 1.0 - a0 * a_change(rn, psi);
    if !(denom > 0.0) {
        return Err(LeftAssemblyMode);
    }
    let a = a0 / denom * (1.0 + MARGIN);
    if !(a * rb < psi * (1.0 - MARGIN) || rn == 0.0) {
        return Err(LeftAssemblyMode);
    }
    if (0..3).any(|i| !(b[i].abs() > (region.r[i] + psi) * (1.0 + MARGIN))) {
        return Err(LeftAssemblyMode);
    }
    let r = region.r;
    let r_max = r[0].max(r[1]).max(r[2]);
    // How far the region's configurations are from the center's.
    let rot = a * rb;
    let rho_inv = a * a0 * a_change(rn, rot);
    // Every rotation of the region is within 90 deg of the nominal (the center's has cosine
    // (W - 2) / 2, and the region adds at most rot, with sin rot <= rot): there alpha < 90 deg
    // and the bounds on sin alpha are bounds on alpha.
    if !((cc.s.m.one_plus_trace - 2.0) / 2.0 > rot * (1.0 + MARGIN)) {
        return Err(LeftAssemblyMode);
    }
    let omega: [Vector3<f64>; 3] = std::array::from_fn(|j| inv.column(j) * b[j]);
    let mut rho_om: f64 = 0.0;
    let mut om_sup = [0.0; 3];
    for j in 0..3 {
        let db = r[j] + rot;
        let rho = rho_inv * (b[j].abs() + db).min(1.0) + inv.column(j).norm() * db;
        rho_om = rho_om.max(rho);
        om_sup[j] = omega[j].norm();
    }
    let om_sup = om_sup.map(|x| x + rho_om);
    let big_om = om_sup[0].max(om_sup[1]).max(om_sup[2]);
    // Radii of the dot products of w_i, v_i, p_i (unit vectors) with omega_k and of y_jk.
    let rho_p = r_max + rot + r_max * rot;
    let rho_wo = rho_om + big_om * r_max;
    let rho_vo = rho_om + big_om * rot;
    let rho_po = rho_om + big_om * rho_p;
    let rho_y = SQRT3 * (big_om * (rho_vo + rho_wo) + 2.0 * rho_po);
    // Twist.
    let g_sum: f64 = n.g.iter().map(|g| g.norm()).sum();
    let s_c: Vector3<f64> = (0..3).map(|i| cc.v[i].cross(&n.v0[i])).sum();
    let u_c: Vector3<f64> = (0..3).map(|i| cc.v[i].cross(&n.g[i])).sum();
    let (rho_s, rho_u) = (3.0 * rot, g_sum * rot);
    let (s_sup, u_sup) = (s_c.norm() + rho_s, u_c.norm() + rho_u);
    let (w_c, t_c) = (cc.s.m.one_plus_trace, cc.s.m.t);
    let (rho_w, rho_t) = (3.0 * rot, g_sum * rot);
    let w_lo = w_c - rho_w;
    if !(w_lo > 0.0) {
        return Err(LeftAssemblyMode);
    }
    let n_min = w_lo * w_lo + (t_c.abs() - rho_t).max(0.0).powi(2);
    let (w_sup, t_sup) = (w_c.abs() + rho_w, t_c.abs() + rho_t);
    let wj: [f64; 3] = omega.map(|o| o.dot(&s_c));
    let tj: [f64; 3] = omega.map(|o| o.dot(&u_c));
    let q = w_c * w_c + t_c * t_c;
    let grad_tau = std::array::from_fn(|j| 2.0 * (w_c * tj[j] - t_c * wj[j]) / q);
    let wj_sup: [f64; 3] = std::array::from_fn(|j| wj[j].abs() + om_sup[j] * rho_s + s_sup * rho_om);
    let tj_sup: [f64; 3] = std::array::from_fn(|j| tj[j].abs() + om_sup[j] * rho_u + u_sup * rho_om);
    let base = Base {
        inv,
        a0,
        r,
        rot,
        rho_inv,
        rho_om,
        om_sup,
        rho_y,
        s_c,
        u_c,
        rho_s,
        rho_u,
        s_sup,
        u_sup,
        w_c,
        t_c,
        rho_w,
        rho_t,
        n_min,
        w_sup,
        t_sup,
        wj_sup,
        tj_sup,
    };
    let mut hd = [[0.0; 3]; 3];
    let mut ht = [[0.0; 3]; 3];
    // Norm bounds only: |d_k omega_j| <= a (|omega_k| + (1 + sqrt3 |omega_k|) |omega_j|)
    // (from the formula of y_jk), and the same products with every factor at its sup.
    for j in 0..3 {
        for k in j..3 {
            let (oj, ok) = (om_sup[j], om_sup[k]);
            let dw_sup = a * (ok + (1.0 + SQRT3 * ok) * oj).min(oj + (1.0 + SQRT3 * oj) * ok);
            hd[j][k] = (dw_sup + oj * ok) * (1.0 + MARGIN);
            hd[k][j] = hd[j][k];
            ht[j][k] = base.ht_of(j, k, dw_sup * s_sup + 4.0 * oj * ok, dw_sup * u_sup + oj * ok * (1.0 + t_sup));
            ht[k][j] = ht[j][k];
        }
    }
    Ok(Enclosure { center: cc, omega, grad_tau, hd, ht, base })
}

/// A bound of `|A(delta) - A(c)|_2` over the configurations within `rn = |r|` of the center in
/// joint offsets and within the angle `rot` of its rotation: `|r| + rot + sqrt3 rot^2`. Row `i`
/// of `A` is `w_i x v_i`. Turning the joints moves the rows by `(w_i(delta) - w_i) x v_i(delta)`,
/// of norms at most `r_i`: `|r|` in all. Turning the platform by `theta <= rot` about `k` moves
/// them by `w_i x (R - I) v_i = -sin theta (w_i . k) v_i + (1 - cos theta) w_i x (k x (k x v_i))`
/// (Rodrigues, with `w_i . v_i = 0` at the center), whose first part is
/// `-sin theta diag(w_i . k) V` with `V` the orthonormal rows `v_i`, of norm at most
/// `sin theta`, and whose second has rows of norm at most `theta^2 / 2`. (The rows' norms
/// alone would give `|r| + sqrt3 rot`: next to a singularity the continuation below then
/// fails on boxes `sqrt3` times smaller.)
fn a_change(rn: f64, rot: f64) -> f64 {
    rn + rot + SQRT3 * rot * rot
}

/// `f` on the enclosure of `region` (and whether it has been refined), from the pixel's
/// cache where another search has already enclosed it; `Err` where the enclosure fails.
fn with_enclosure<T>(
    n: &Nominal,
    state: &PixelState,
    region: &Region,
    f: impl FnOnce(&mut Enclosure, &mut bool) -> Result<T, LeftAssemblyMode>,
) -> Result<T, LeftAssemblyMode> {
    let mut cache = state.enclosures.borrow_mut();
    let slot = cache.slot(region);
    let index = match cache.slots[slot] {
        0 => {
            // Enclosing samples the DK at the center, which does not touch the cache.
            let fresh = enclose(n, state, region).ok();
            if cache.entries.len() >= EnclosureCache::CAPACITY {
                let mut refined = false;
                return fresh.ok_or(LeftAssemblyMode).and_then(|mut e| f(&mut e, &mut refined));
            }
            cache.entries.push(CacheEntry { region: *region, enclosure: fresh, refined: false, slot });
            cache.slots[slot] = cache.entries.len() as u32;
            cache.entries.len() - 1
        }
        i => i as usize - 1,
    };
    let CacheEntry { enclosure, refined, .. } = &mut cache.entries[index];
    match enclosure {
        Some(e) => f(e, refined),
        None => Err(LeftAssemblyMode),
    }
}

/// Replaces the norm bounds of an enclosure by bounds from the exact formulas of the second
/// derivatives at the center plus the radius that holds every configuration of the region
/// (the balls of `enclose`), which keeps it to a few dozen operations per pair of joints.
///
/// On the closure manifold (`w_i . v_i = 0`) differentiating `A omega_j = B e_j` gives
/// `A d omega_j / d delta_k = y_jk`, `(y_jk)_i = delta_ij p_j . omega_k + delta_ik p_i . omega_j
/// + (w_i . omega_k)(v_i . omega_j)` with `p_i = v_i x (u_i x w_i)`; then
/// `d_jk d1 = (d_k omega_j) x d1 + omega_j x (omega_k x d1)`. The twist is
/// `tau = 2 atan2(T, W)` with `W = 1 + tr C`, `T = tr D`, `C = sum_i v0_i v_i^T = R0 R^T`,
/// `D = [d0]x C`, whose derivatives follow from those of `v_i`:
/// `W_j = omega_j . S`, `W_jk = (d_k omega_j) . S + omega_k . C omega_j - (omega_j . omega_k)(W - 1)`
/// with `S = sum_i v_i x v0_i`, and likewise `T` with `U = sum_i v_i x (d0 x v0_i)` and `D`.
fn refine(n: &Nominal, e: &mut Enclosure) {
    let Base {
        inv,
        a0,
        r,
        rot,
        rho_inv,
        rho_om,
        om_sup,
        rho_y,
        s_c,
        u_c,
        rho_s,
        rho_u,
        s_sup,
        u_sup,
        w_c,
        t_c,
        rho_w,
        rho_t,
        t_sup,
        ..
    } = e.base;
    let (cc, omega) = (&e.center, e.omega);
    let (mut hd, mut ht) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    // Dot products of w_i, v_i, p_i = v_i x (u_i x w_i), v0_i and g_i with omega_k.
    let (mut wo, mut vo, mut po, mut v0o, mut go) =
        ([[0.0; 3]; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [[0.0; 3]; 3]);
    for i in 0..3 {
        let p = cc.v[i].cross(&base_axis(i).cross(&cc.w[i]));
        for k in 0..3 {
            wo[i][k] = cc.w[i].dot(&omega[k]);
            vo[i][k] = cc.v[i].dot(&omega[k]);
            po[i][k] = p.dot(&omega[k]);
            v0o[i][k] = n.v0[i].dot(&omega[k]);
            go[i][k] = n.g[i].dot(&omega[k]);
        }
    }
    let d1 = cc.s.m.d1;
    let oxd = omega.map(|o| o.cross(&d1));
    let d0 = n.d0;
    for j in 0..3 {
        for k in j..3 {
            // A pair with a fixed axis enters every bound multiplied by its zero width.
            if r[j] == 0.0 || r[k] == 0.0 {
                continue;
            }
            let mut y = Vector3::from_fn(|i, _| wo[i][k] * vo[i][j]);
            y[j] += po[j][k];
            y[k] += po[k][j];
            let dw = inv * y;
            let rho_dw = a0 * rho_y + rho_inv * (y.norm() + rho_y);
            let dw_sup = dw.norm() + rho_dw;
            let (oj, ok) = (om_sup[j], om_sup[k]);
            // d_jk d1 = (d_k omega_j) x d1 + omega_j x (omega_k x d1).
            let h = dw.cross(&d1) + omega[j].cross(&oxd[k]);
            let rho_h = dw_sup * rot + rho_dw + oj * ok * rot + 2.0 * oj * rho_om + ok * rho_om;
            let ph = h - d0 * d0.dot(&h);
            // omega_k . C omega_j (|C|, |D| <= 1, moving by at most rot) and omega_j . omega_k.
            let rho_quad = (oj + ok) * rho_om + oj * ok * rot;
            let rho_oo = (oj + ok) * rho_om;
            let oo = omega[j].dot(&omega[k]);
            // omega_k . C omega_j = sum_i (v0_i . omega_k)(v_i . omega_j), likewise D with g_i.
            let (mut quad_c, mut quad_d) = (0.0, 0.0);
            for i in 0..3 {
                quad_c += v0o[i][k] * vo[i][j];
                quad_d += go[i][k] * vo[i][j];
            }
            let wjk = dw.dot(&s_c) + quad_c - oo * (w_c - 1.0);
            let tjk = dw.dot(&u_c) + quad_d - oo * t_c;
            let wjk_sup = wjk.abs() + dw_sup * rho_s + s_sup * rho_dw + rho_quad + oj * ok * rho_w + 3.0 * rho_oo;
            let tjk_sup = tjk.abs() + dw_sup * rho_u + u_sup * rho_dw + rho_quad + oj * ok * rho_t + t_sup * rho_oo;
            hd[j][k] = (ph.norm() + rho_h) * (1.0 + MARGIN);
            hd[k][j] = hd[j][k];
            ht[j][k] = e.base.ht_of(j, k, wjk_sup, tjk_sup);
            ht[k][j] = ht[j][k];
        }
    }
    e.hd = hd;
    e.ht = ht;
}

/// What [`refine`] needs of an enclosure: the center's inverse of `A` and the balls.
#[derive(Clone, Copy, Debug)]
struct Base {
    inv: Matrix3<f64>,
    a0: f64,
    r: [f64; 3],
    rot: f64,
    rho_inv: f64,
    rho_om: f64,
    om_sup: [f64; 3],
    rho_y: f64,
    s_c: Vector3<f64>,
    u_c: Vector3<f64>,
    rho_s: f64,
    rho_u: f64,
    s_sup: f64,
    u_sup: f64,
    w_c: f64,
    t_c: f64,
    rho_w: f64,
    rho_t: f64,
    n_min: f64,
    w_sup: f64,
    t_sup: f64,
    wj_sup: [f64; 3],
    tj_sup: [f64; 3],
}

impl Base {
    /// `|tau_jk|` from bounds of `|W_jk|` and `|T_jk|`:
    /// `tau_jk = 2 [(W_k T_j + W T_jk - T_k W_j - T W_jk) / N - (W T_j - T W_j) N_k / N^2]`.
    fn ht_of(&self, j: usize, k: usize, wjk_sup: f64, tjk_sup: f64) -> f64 {
        let (wj, tj, w, t, nm) = (&self.wj_sup, &self.tj_sup, self.w_sup, self.t_sup, self.n_min);
        let num = wj[k] * tj[j] + w * tjk_sup + tj[k] * wj[j] + t * wjk_sup;
        let cross_term = (w * tj[j] + t * wj[j]) * 2.0 * (w * wj[k] + t * tj[k]);
        2.0 * (num / nm + cross_term / (nm * nm)) * (1.0 + MARGIN)
    }
}

/// An upper bound of the spectral norm: `min(|m|_F, sqrt(|m|_1 |m|_inf))`.
fn spectral_norm_bound(m: &Matrix3<f64>) -> f64 {
    let col_sum = (0..3).map(|j| m.column(j).abs().sum()).fold(0.0, f64::max);
    let row_sum = (0..3).map(|i| m.row(i).abs().sum()).fold(0.0, f64::max);
    m.norm().min((col_sum * row_sum).sqrt())
}

/// `sum_jk m_jk r_j r_k / 2`, the remainder of a first-order model on a region.
fn remainder(m: &[[f64; 3]; 3], r: &[f64; 3]) -> f64 {
    0.5 * (0..3).map(|j| r[j] * (0..3).map(|k| m[j][k] * r[k]).sum::<f64>()).sum::<f64>()
}

/// `sum_k m_jk r_k`: how much the derivative along axis `j` varies on a region.
fn variation(m: &[[f64; 3]; 3], r: &[f64; 3], j: usize) -> f64 {
    (0..3).map(|k| m[j][k] * r[k]).sum()
}

/// What one analysis of a region gives for one measure.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// Proven upper bound on the region, in the measure's own units.
    upper: f64,
    /// The measure at `at`, a point of the region, and that point.
    lower: f64,
    at: [f64; 3],
    /// The maximum over the region is `lower`, attained.
    exact: bool,
    /// A smaller region known to hold the maximum (faces fixed by monotonicity).
    reduced: Region,
    /// The model behind `upper`, which also bounds every subregion (`None` where the region
    /// was only bounded against `prune`).
    model: Option<Model>,
}

/// A measure's first-order model at a region's center `c` and the remainder that holds on
/// the whole region: `|x + sum_j m_j (delta_j - c_j)| + rem` bounds `sin alpha`, and
/// `t + g . (delta - c) + rem` bounds the (signed) twist. Maximised over a subregion it bounds
/// the measure there, with no enclosure of the subregion: most children of a split region
/// are shown this way to lie below what is attained elsewhere.
#[derive(Clone, Copy, Debug)]
struct Model {
    c: [f64; 3],
    rem: f64,
    kind: ModelKind,
}

#[derive(Clone, Copy, Debug)]
enum ModelKind {
    Norm { x: Vector3<f64>, m: [Vector3<f64>; 3] },
    Linear { t: f64, g: [f64; 3] },
}

impl Model {
    /// The linear model's largest value on a subregion of its region, and the signs of the
    /// vertex where it is reached (the first in `SIGNS` order among equals; for the twist,
    /// toward the gradient, up where it is zero).
    #[inline(always)]
    fn vertex_max(&self, sub: &Region) -> (f64, [f64; 3]) {
        let d: [f64; 3] = std::array::from_fn(|j| sub.c[j] - self.c[j]);
        match self.kind {
            ModelKind::Norm { x, m } => {
                let center = x + m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
                let half = [m[0] * sub.r[0], m[1] * sub.r[1], m[2] * sub.r[2]];
                // Squared norms: comparisons need no square roots.
                let (mut best2, mut best_s) = (-1.0, SIGNS[0]);
                for s in SIGNS {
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
    fn bound(&self, sub: &Region) -> f64 {
        self.vertex_max(sub).0 + self.rem
    }
}

/// The points, as per-axis indices into `u = [-1, -keep, keep, 1]`, at which a convex
/// function is largest over a region minus its corner cube `u_j > keep` (all `j`) at the
/// candidate vertex `u = 1`, and with both corners also minus `u_j < -keep` at the opposite
/// one. Coordinates `u_j = s_j Delta_j / r_j` are oriented toward the best vertex `s`; fixed
/// axes (`free` clear) take index 0 and contribute nothing (their `r_j = 0`). The convex hull
/// of what is left is the box with those corners cut off flat, so its vertices are the box's
/// other vertices and, at each cut corner, the points one axis in from it (`u_j = keep`, the
/// others at 1): at most 12 points for three free axes, against the 64 of the grid of boxes
/// covering the rest. Where the function is even (both corners cut) one point of each pair
/// `u`, `-u` will do. Tabled by `[mode][free]`: mode 0 for one corner, 1 for both, 2 for
/// both and even.
const TRUNCATED_BOX: [[([[u8; 3]; 12], usize); 8]; 3] = {
    let mut table = [[([[0u8; 3]; 12], 0usize); 8]; 3];
    let mut mode = 0;
    while mode < 3 {
        let (both, half) = (mode >= 1, mode == 2);
        let mut free = 0u32;
        while free < 8 {
            let (mut points, mut count) = ([[0u8; 3]; 12], 0);
            let mut bits = 0u32;
            while bits < 8 {
                if bits & !free == 0 && bits != free && !(both && bits == 0) && !(half && bits > free ^ bits) {
                    let mut j = 0;
                    while j < 3 {
                        points[count][j] = if bits >> j & 1 == 1 { 3 } else { 0 };
                        j += 1;
                    }
                    count += 1;
                }
                bits += 1;
            }
            // Cut corners: one axis in from the candidate vertex (and from the opposite one).
            let mut side = 0;
            while side < 2 {
                if side == 0 || (both && !half) {
                    let (outer, inner) = if side == 0 { (3, 2) } else { (0, 1) };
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
                                    0
                                };
                                k += 1;
                            }
                            count += 1;
                        }
                        j += 1;
                    }
                }
                side += 1;
            }
            table[mode][free as usize] = (points, count);
            free += 1;
        }
        mode += 1;
    }
    table
};

/// `sin alpha` on a region; where its bound is at most `prune` (the region cannot hold a
/// maximum the search still needs) only that bound is returned.
fn alpha_step(
    n: &Nominal,
    state: &PixelState,
    e: &Enclosure,
    region: &Region,
    prune: f64,
) -> Result<Step, LeftAssemblyMode> {
    let d0 = n.d0;
    let project = |x: Vector3<f64>| x - d0 * d0.dot(&x);
    let xc = project(e.center.s.m.d1);
    let mm: [Vector3<f64>; 3] = e.omega.map(|w| project(w.cross(&e.center.s.m.d1)));
    let r = region.r;
    let rem = remainder(&e.hd, &r);
    let model = Model { c: region.c, rem, kind: ModelKind::Norm { x: xc, m: mm } };
    let (best, best_s) = model.vertex_max(region);
    if best + rem <= prune {
        return Ok(Step {
            upper: best + rem,
            lower: f64::NEG_INFINITY,
            at: region.c,
            exact: false,
            reduced: *region,
            model: None,
        });
    }
    let at = region.vertex(best_s);
    let vc = sample(n, state, at)?;
    let mut step = Step { upper: best + rem, lower: vc.sin_alpha, at, exact: false, reduced: *region, model: None };
    // Exactness: corner cubes of side lambda r at candidate vertices, on each of which |x| is
    // monotone along every axis, and the rest of the region below the best vertex value.
    let mm_norm = mm.map(|m| m.norm());
    let x_max = xc.norm() + r[0] * mm_norm[0] + r[1] * mm_norm[1] + r[2] * mm_norm[2];
    let mut gram = [[0.0; 3]; 3];
    for j in 0..3 {
        for k in 0..3 {
            gram[j][k] = mm[j].dot(&mm[k]);
        }
    }
    let xc_mm = mm.map(|m| xc.dot(&m));
    let free_bits = (0..3).filter(|&j| r[j] > 0.0).fold(0usize, |bits, j| bits | 1 << j);
    // The error of the model's derivative along each axis, and the margin it must clear.
    let need: [f64; 3] = std::array::from_fn(|j| {
        let de = variation(&e.hd, &r, j);
        x_max * de + rem * (mm_norm[j] + de) + MARGIN * mm_norm[j] * x_max
    });
    let monotone_at = |sv: [f64; 3], lambda: f64| {
        (0..3).filter(|&j| r[j] > 0.0).all(|j| {
            let sj = sv[j];
            let mut xi = sj * xc_mm[j];
            for k in 0..3 {
                let ck = sv[k] * sj * gram[k][j];
                xi += r[k] * if ck >= 0.0 { (1.0 - lambda) * ck } else { ck };
            }
            xi > need[j]
        })
    };
    // Whether the linear model plus the remainder stays below `value` on the region minus its
    // corner cubes (see `TRUNCATED_BOX`), with `center` the model's value at the
    // region's center and `slack` added to the remainder.
    let below = |keep: f64, both: bool, half: bool, value: f64, center: Vector3<f64>, slack: f64| {
        let room = value * (1.0 - MARGIN) - rem - slack;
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
        let (points, count) = &TRUNCATED_BOX[both as usize + half as usize][free_bits];
        points[..*count]
            .iter()
            .all(|t| (center + a[0][t[0] as usize] + a[1][t[1] as usize] + a[2][t[2] as usize]).norm_squared() < room2)
    };
    let opposite = best_s.map(|x| -x);
    // Around the nominal (x_c = 0 to rounding) the opposite vertex ties: one candidate cannot do.
    let symmetric = xc.norm() <= rem;
    let mut other: Option<Sample> = None;
    // Corner cubes of half the region's width settle almost every such test; a tenth settled
    // about a hundred more on the slices sigma = 0, 90 and 120, and a hundredth none of the
    // 40,000 it was tried on, so it is not tried.
    for lambda in [0.5, 0.1] {
        if !monotone_at(best_s, lambda) {
            continue;
        }
        let keep = 1.0 - lambda;
        if !symmetric && below(keep, false, false, step.lower, xc, 0.0) {
            step.upper = step.lower;
            step.exact = true;
            return Ok(step);
        }
        if !monotone_at(opposite, lambda) {
            continue;
        }
        if other.is_none() {
            other = Some(sample(n, state, region.vertex(opposite))?);
        }
        let o = other.as_ref().expect("just set");
        // Around the nominal the model is odd up to x_c: half the vertices do.
        let top = step.lower.max(o.sin_alpha);
        let rest = if symmetric {
            below(keep, true, true, top, Vector3::zeros(), xc.norm())
        } else {
            below(keep, true, false, top, xc, 0.0)
        };
        if rest {
            if o.sin_alpha > step.lower {
                step.lower = o.sin_alpha;
                step.at = o.offsets;
            }
            step.upper = step.lower;
            step.exact = true;
            return Ok(step);
        }
    }
    // Axes along which |x| is monotone on the whole region: the maximum is on that face.
    for j in (0..3).filter(|&j| r[j] > 0.0) {
        let spread: f64 = (0..3).map(|k| r[k] * gram[k][j].abs()).sum();
        for s in [1.0, -1.0] {
            if s * xc_mm[j] - spread > need[j] {
                step.reduced.c[j] += s * r[j];
                step.reduced.r[j] = 0.0;
            }
        }
    }
    step.model = Some(model);
    Ok(step)
}

/// `sign * tau` on a region (its maximum for `sign = 1`, minus its minimum for `-1`).
fn twist_step(
    n: &Nominal,
    state: &PixelState,
    e: &Enclosure,
    region: &Region,
    sign: f64,
    prune: f64,
) -> Result<Step, LeftAssemblyMode> {
    let cc = &e.center;
    let grad = e.grad_tau.map(|g| sign * g);
    let r = region.r;
    let model =
        Model { c: region.c, rem: remainder(&e.ht, &r), kind: ModelKind::Linear { t: sign * cc.s.tau(), g: grad } };
    let (best, toward) = model.vertex_max(region);
    let upper = best + model.rem;
    if upper <= prune {
        return Ok(Step { upper, lower: f64::NEG_INFINITY, at: region.c, exact: false, reduced: *region, model: None });
    }
    // Axes along which the function is monotone on the region: the maximum is on that face.
    let mut reduced = *region;
    for (j, monotone) in twist_monotone(e, region).into_iter().enumerate() {
        if monotone {
            reduced.c[j] += grad[j].signum() * region.r[j];
            reduced.r[j] = 0.0;
        }
    }
    let at = reduced.vertex(toward);
    let value = sign * sample(n, state, at)?.tau();
    let exact = reduced.r == [0.0; 3];
    Ok(Step {
        upper: if exact { value } else { upper },
        lower: value,
        at,
        exact,
        reduced,
        model: (!exact).then_some(model),
    })
}

/// The free axes of `region` along which the twist is monotone: where `d tau / d delta_j`
/// is farther from zero at the center than it varies on the region.
fn twist_monotone(e: &Enclosure, region: &Region) -> [bool; 3] {
    std::array::from_fn(|j| region.r[j] > 0.0 && e.grad_tau[j].abs() > variation(&e.ht, &region.r, j) * (1.0 + MARGIN))
}

/// A region waiting in the branch and bound, ordered by its parent's upper bound: the
/// bound and the region's index in [`Queue::regions`].
struct Open {
    upper: f64,
    index: u32,
}

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.upper == o.upper
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

/// The open regions of a search, best bound first. The heap moves only bounds and indices;
/// the regions stay where they were stored. Both buffers are kept per thread from one search
/// to the next, so that a search allocates nothing once its thread has warmed up.
struct Queue {
    heap: BinaryHeap<Open>,
    regions: Vec<Region>,
}

thread_local!(static SPARE_QUEUE: std::cell::Cell<Option<(BinaryHeap<Open>, Vec<Region>)>> = const { std::cell::Cell::new(None) });

impl Queue {
    /// An empty queue, on this thread's spare buffers if it has them.
    fn new() -> Self {
        let (heap, regions) = SPARE_QUEUE.with(|spare| spare.take()).unwrap_or_default();
        Queue { heap, regions }
    }

    fn push(&mut self, upper: f64, region: Region) {
        self.regions.push(region);
        self.heap.push(Open { upper, index: (self.regions.len() - 1) as u32 });
    }

    /// Puts back a region just popped, under the same bound.
    fn restore(&mut self, upper: f64, index: u32) {
        self.heap.push(Open { upper, index });
    }

    fn pop(&mut self) -> Option<(f64, u32, Region)> {
        self.heap.pop().map(|o| (o.upper, o.index, self.regions[o.index as usize]))
    }

    /// The best bound still open.
    fn peek_upper(&self) -> Option<f64> {
        self.heap.peek().map(|o| o.upper)
    }
}

impl Drop for Queue {
    fn drop(&mut self) {
        let (mut heap, mut regions) = (std::mem::take(&mut self.heap), std::mem::take(&mut self.regions));
        heap.clear();
        regions.clear();
        SPARE_QUEUE.with(|spare| spare.set(Some((heap, regions))));
    }
}

/// The result of one measure's search, in the measure's units.
#[derive(Clone, Copy, Debug)]
struct Search {
    lower: f64,
    at: [f64; 3],
    upper: f64,
    converged: bool,
}

/// Best-first branch and bound of one measure. `step` analyses a region given its
/// enclosure (`root` for the whole box, `None` where that enclosure fails) and a value at or
/// below which the region's bound alone will do; `value` is the measure at a configuration;
/// `floor` is a value already attained elsewhere (the search may stop once its bound is
/// below it); `to_rad` maps values to radians, where `tol` applies, and `from_rad` back.
#[allow(clippy::too_many_arguments)]
fn search(
    n: &Nominal,
    state: &PixelState,
    root: Option<&Enclosure>,
    budget: usize,
    tol: f64,
    floor: f64,
    step: impl Fn(&Enclosure, &Region, f64) -> Result<Step, LeftAssemblyMode>,
    value: impl Fn(&Sample) -> f64,
    to_rad: impl Fn(f64) -> f64,
    from_rad: impl Fn(f64) -> f64,
) -> Result<Search, LeftAssemblyMode> {
    let full = Region::whole(n.eps);
    // Most pixels are settled exactly on the whole box: no queue for them.
    if let Some(Ok(s)) = root.map(|e| step(e, &full, f64::NEG_INFINITY))
        && s.exact
    {
        return Ok(Search { lower: s.lower, at: s.at, upper: s.lower, converged: true });
    }
    let mut best = Search { lower: f64::NEG_INFINITY, at: [0.0; 3], upper: f64::INFINITY, converged: false };
    let mut open = Queue::new();
    open.push(f64::INFINITY, full);
    let (mut analysed, mut enclosed) = (0, 0);
    // `to_rad(upper) <= to_rad(attained) (1 + tol)`, with the threshold and its image under
    // `from_rad` kept for the last attained value: `to_rad` (an arcsine for alpha) is then
    // evaluated only for bounds within MARGIN of the threshold.
    let limit = std::cell::Cell::new((f64::NAN, f64::NAN, f64::NAN));
    let threshold = |attained: f64| {
        let (key, rad, value) = limit.get();
        if key == attained {
            return (rad, value);
        }
        let rad = to_rad(attained) * (1.0 + tol);
        let value = from_rad(rad);
        limit.set((attained, rad, value));
        (rad, value)
    };
    let done = |upper: f64, lower: f64| {
        let (rad, value) = threshold(lower.max(floor));
        if value.is_finite() {
            let slack = MARGIN * value.abs();
            if upper <= value - slack {
                return true;
            }
            if upper > value + slack {
                return false;
            }
        }
        to_rad(upper) <= rad
    };
    while let Some((top_upper, top_index, top_region)) = open.pop() {
        // A search that has not brought its bound within a factor STALL of what it attained
        // after a sixteenth of its budget (one region at least: below a budget of 16 the check
        // would come before any) is next to a singularity: the rest would be spent in vain,
        // so it stops there; so does one that could enclose neither the box nor any of its
        // eight halves.
        let stalled = (analysed == (budget / 16).max(1)
            && !(to_rad(top_upper) <= STALL * to_rad(best.lower.max(floor))))
            || (analysed == 9 && enclosed == 0);
        if done(top_upper, best.lower) || analysed >= budget || stalled {
            open.restore(top_upper, top_index);
            break;
        }
        analysed += 1;
        // A region whose bound is within tol of what is attained needs no more than its bound.
        // (Slightly inside, so that rounding through to_rad cannot undo `done` for it.)
        let attained = best.lower.max(floor);
        let prune = if attained.is_finite() && attained > 0.0 {
            threshold(attained).1 * (1.0 - MARGIN)
        } else {
            f64::NEG_INFINITY
        };
        let analyse = |e: &Enclosure| step(e, &top_region, prune);
        let result = match (analysed, root) {
            (1, Some(e)) => analyse(e),
            (1, None) => Err(LeftAssemblyMode),
            // Norm bounds first: they settle a region, or show it cannot hold the maximum,
            // at less than half the cost of the finer ones. Where they are more than a tenth
            // above what is attained, the finer ones rarely settle it either (at sigma = 120,
            // 155 of 7,063 such regions), and the region is split.
            _ => with_enclosure(n, state, &top_region, |e, refined| match analyse(e)? {
                s if *refined || s.exact || done(s.upper.min(top_upper), best.lower.max(s.lower)) => Ok(s),
                s if {
                    let attained = best.lower.max(s.lower).max(floor);
                    s.upper.min(top_upper) - attained > REFINE_WITHIN * attained.abs()
                } =>
                {
                    Ok(s)
                }
                _ => {
                    refine(n, e);
                    *refined = true;
                    analyse(e)
                }
            }),
        };
        match result {
            Ok(s) => {
                enclosed += 1;
                if s.lower > best.lower {
                    best.lower = s.lower;
                    best.at = s.at;
                }
                if !s.exact {
                    let upper = s.upper.min(top_upper);
                    if done(upper, best.lower) {
                        // Kept whole: its bound stays part of the answer.
                        open.restore(upper, top_index);
                    } else if s.reduced != top_region {
                        open.push(upper, s.reduced);
                    } else {
                        // Each child under its parent's model: most are below what is attained.
                        for child in top_region.split() {
                            let bound = s.model.map_or(upper, |m| m.bound(&child).min(upper));
                            open.push(bound, child);
                        }
                    }
                }
            }
            // Too close to a singularity to be bounded at this size: split, keeping the bound.
            Err(_) => top_region.split().for_each(|region| open.push(top_upper, region)),
        }
    }
    if let Some(top_upper) = open.peek_upper() {
        if !done(top_upper, best.lower) {
            // Not certified: the attained value is at least the corners' (the grid's ends).
            let upper = top_upper;
            for s in SIGNS {
                let at = full.vertex(s);
                let v = value(&sample(n, state, at)?);
                if v > best.lower {
                    best.lower = v;
                    best.at = at;
                }
            }
            return Ok(Search { upper: upper.max(best.lower), converged: false, ..best });
        }
        return Ok(Search { upper: top_upper.max(best.lower), converged: true, ..best });
    }
    Ok(Search { upper: best.lower, converged: true, ..best })
}

/// Follows `value` uphill from `start` inside the box `[-eps, eps]^3` (pattern search along
/// the axes, clamped to the faces, halving the step): the attained lower bound of a search
/// whose maximum was not proven at a vertex. With `curvature` bounding the second derivative
/// along the axes, a point no lower than its two neighbours `h` away along an axis is within
/// `curvature h^2` of the largest value between them, so the search stops once that is below
/// `1e-13` of the value (and at `1e-7 eps` at the latest).
fn ascend(n: &Nominal, state: &PixelState, start: Search, value: impl Fn(&Sample) -> f64, curvature: f64) -> Search {
    let (mut at, mut best) = (start.at, start.lower);
    let mut h = n.eps / 8.0;
    while h > n.eps * 1e-7 && curvature * h * h > 1e-13 * best.abs() {
        let mut moved = false;
        for j in 0..3 {
            for dir in [1.0, -1.0] {
                let mut p = at;
                p[j] = (p[j] + dir * h).clamp(-n.eps, n.eps);
                if p[j] == at[j] {
                    continue;
                }
                if let Ok(c) = sample(n, state, p) {
                    let v = value(&c);
                    if v > best {
                        (at, best, moved) = (p, v, true);
                        break;
                    }
                }
            }
        }
        if !moved {
            h /= 2.0;
        }
    }
    Search { lower: best, at, upper: start.upper.max(best), ..start }
}

/// Whether the Taylor model of the kinematics at the nominal settles the pixel of `n`
/// alone (see `taylor`): for diagnostics and tests.
pub fn settled_by_model(n: &Nominal) -> bool {
    taylor::settle(n, &PixelState::new(n)).is_some()
}

/// Whether the certified method settles the pixel of `n` on the whole box, both measures'
/// maxima proven at vertices without bisection (by the Taylor model or the whole box's
/// enclosure): for diagnostics and tests.
pub fn settled_on_whole_box(n: &Nominal) -> bool {
    let state = PixelState::new(n);
    taylor::settle(n, &state).is_some() || matches!(settle_whole_box(n, &state), WholeBox::Settled(_))
}

/// What the whole box gives: the pixel, or the enclosure the search starts from (`None`
/// where it fails). Built once per pixel and moved once: boxing the enclosure would cost an
/// allocation per pixel.
#[allow(clippy::large_enum_variant)]
enum WholeBox {
    Settled(PixelMax),
    Open(Option<Enclosure>),
}

/// The pixel settled on the whole box, with norm bounds first and the finer ones where those
/// do not do.
fn settle_whole_box(n: &Nominal, state: &PixelState) -> WholeBox {
    let Ok(mut root) = enclose(n, state, &Region::whole(n.eps)) else {
        return WholeBox::Open(None);
    };
    if let Some(pixel) = settle(n, state, &root) {
        return WholeBox::Settled(pixel);
    }
    refine(n, &mut root);
    match settle(n, state, &root) {
        Some(pixel) => WholeBox::Settled(pixel),
        None => WholeBox::Open(Some(root)),
    }
}

impl Maximizer for Certified {
    fn name(&self) -> &'static str {
        "certified"
    }

    fn maximize(&self, n: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        let state = PixelState::new(n);
        // Most pixels are settled by the Taylor model, most others on the whole box; the
        // rest are searched.
        if let Some(pixel) = taylor::settle(n, &state) {
            return Ok(pixel);
        }
        match settle_whole_box(n, &state) {
            WholeBox::Settled(pixel) => Ok(pixel),
            WholeBox::Open(root) => self.search_pixel(n, &state, root.as_ref()),
        }
    }
}

/// The pixel settled on the whole box with its enclosure `e`, where every measure's
/// maximum is proven at a vertex.
fn settle(n: &Nominal, state: &PixelState, e: &Enclosure) -> Option<PixelMax> {
    let full = Region::whole(n.eps);
    let at = match alpha_step(n, state, e, &full, f64::NEG_INFINITY) {
        Ok(s) if s.exact => s.at,
        _ => return None,
    };
    // The twist both ways at once: monotone along every axis, it is largest at the vertex its
    // gradient points to and smallest at the opposite one.
    if !twist_monotone(e, &full).iter().all(|&m| m) {
        return None;
    }
    let up: [f64; 3] = e.grad_tau.map(|g| g.signum() * n.eps);
    let down = up.map(|d| -d);
    let (plus, minus) = (sample(n, state, up).ok()?.tau(), -sample(n, state, down).ok()?.tau());
    let beta = if minus > plus { (minus, down) } else { (plus, up) };
    let alpha = sample(n, state, at).ok()?.alpha();
    Some(pixel_max(n, state, (alpha, at, alpha), (beta.0, beta.1, beta.0), true))
}

/// The pixel's result from each measure's `(value, offsets, upper)`, radians.
fn pixel_max(
    n: &Nominal,
    state: &PixelState,
    alpha: (f64, [f64; 3], f64),
    beta: (f64, [f64; 3], f64),
    certified: bool,
) -> PixelMax {
    let extremum = |(value, offsets, upper): (f64, [f64; 3], f64)| Extremum {
        value,
        offsets,
        location: BoxLocation::from_ends(offsets.iter().filter(|d| d.abs() == n.eps).count()),
        upper: Some(upper),
    };
    PixelMax {
        alpha: extremum(alpha),
        beta: extremum(beta),
        evaluations: state.solves.get(),
        certified: Some(certified),
    }
}

impl Certified {
    /// The branch and bound of each measure, from the whole box's enclosure `root`.
    fn search_pixel(
        &self,
        n: &Nominal,
        state: &PixelState,
        root: Option<&Enclosure>,
    ) -> Result<PixelMax, LeftAssemblyMode> {
        // Where the root cannot be enclosed, the budget is spent on one measure only: once
        // that fails the pixel is uncertified, and the others take their corners' values.
        let budget_after = |s: &Search| if s.converged { self.budget } else { 1 };
        let asin = |s: f64| s.min(1.0).asin();
        let (budget, tol) = (self.budget, self.tol);
        // Where the maximum was bounded but not proven at a point, the lower bound is improved
        // uphill, so that it is never below any sample of the box near it (the grid's, say).
        // The curvatures along the axes, from the whole box's enclosure (where there is none,
        // the ascent runs to its finest step): `|x|'' <= |x''| + |x'|^2 / |x|` for `x = P d1`.
        let diagonal = |h: &[[f64; 3]; 3]| h[0][0].max(h[1][1]).max(h[2][2]);
        let alpha_curvature = |sin_alpha: f64| {
            root.map_or(f64::INFINITY, |e| {
                diagonal(&e.hd) + e.base.om_sup.iter().fold(0.0, |m: f64, o| m.max(o * o)) / sin_alpha
            })
        };
        let twist_curvature = root.map_or(f64::INFINITY, |e| diagonal(&e.ht));
        let polish = |s: Search, value: &dyn Fn(&Sample) -> f64, curvature: f64| {
            if s.converged && s.upper > s.lower { ascend(n, state, s, value, curvature) } else { s }
        };
        let sin_alpha = |c: &Sample| c.sin_alpha;
        let a = search(
            n,
            state,
            root,
            budget,
            tol,
            f64::NEG_INFINITY,
            |e, r, p| alpha_step(n, state, e, r, p),
            sin_alpha,
            asin,
            |x: f64| x.min(FRAC_PI_2).sin(),
        )?;
        let a = polish(a, &sin_alpha, alpha_curvature(a.lower));
        let budget = budget_after(&a);
        let (up, down) = (|c: &Sample| c.tau(), |c: &Sample| -c.tau());
        let twist = |sign: f64, floor: f64, budget: usize, value: &dyn Fn(&Sample) -> f64| {
            search(
                n,
                state,
                root,
                budget,
                tol,
                floor,
                |e, r, p| twist_step(n, state, e, r, sign, p),
                value,
                |x| x,
                |x| x,
            )
        };
        let plus = polish(twist(1.0, f64::NEG_INFINITY, budget, &up)?, &up, twist_curvature);
        let minus = twist(-1.0, plus.lower, budget.min(budget_after(&plus)), &down)?;
        // Twisting the other way matters only if it can beat the first way.
        let minus = if minus.upper > plus.lower { polish(minus, &down, twist_curvature) } else { minus };
        let beta = if minus.lower > plus.lower { minus } else { plus };
        let beta_upper = plus.upper.max(minus.upper).max(beta.lower);
        let beta_converged = beta_upper <= beta.lower * (1.0 + tol);
        let alpha_lower = sample(n, state, a.at)?.alpha();
        let alpha_upper = if a.upper <= a.lower { alpha_lower } else { asin(a.upper).max(alpha_lower) };
        Ok(pixel_max(
            n,
            state,
            (alpha_lower, a.at, alpha_upper),
            (beta.lower, beta.at, beta_upper),
            a.converged && beta_converged,
        ))
    }
}

#[cfg(test)]
mod tests {
    //! The enclosures against finite differences of the DK itself: every bound must hold at
    //! every point of its region, and the fine bounds must stay close to the truth.
    use super::*;
    use crate::agile_eye::WorkingMode;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;

    /// `P d1` and `tau` at joint offsets `d`, from the DK.
    fn at(n: &Nominal, state: &PixelState, d: [f64; 3]) -> (Vector3<f64>, f64) {
        let c = solve(n, state, d).expect("a regular pose");
        (c.s.m.d1 - n.d0 * n.d0.dot(&c.s.m.d1), c.s.tau())
    }

    fn shifted(d: [f64; 3], j: usize, x: f64) -> [f64; 3] {
        let mut d = d;
        d[j] += x;
        d
    }

    /// Central second differences of `P d1` and `tau` at `d`, step `h`.
    fn second_differences(
        n: &Nominal,
        state: &PixelState,
        d: [f64; 3],
        h: f64,
    ) -> ([[Vector3<f64>; 3]; 3], [[f64; 3]; 3]) {
        let mut hd = [[Vector3::zeros(); 3]; 3];
        let mut ht = [[0.0; 3]; 3];
        for j in 0..3 {
            for k in 0..3 {
                let corner = |sj: f64, sk: f64| at(n, state, shifted(shifted(d, j, sj * h), k, sk * h));
                let ((a, ta), (b, tb), (c, tc), (e, te)) =
                    (corner(1.0, 1.0), corner(1.0, -1.0), corner(-1.0, 1.0), corner(-1.0, -1.0));
                hd[j][k] = (a - b - c + e) / (4.0 * h * h);
                ht[j][k] = (ta - tb - tc + te) / (4.0 * h * h);
            }
        }
        (hd, ht)
    }

    /// A reproducible sampler of `[-1, 1)` (xorshift64 from `seed`).
    pub(super) fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// Nominal poses of two slices, the second crossed by the C- singularity curves.
    fn nominals() -> Vec<Nominal> {
        let raster = Raster { pixels: 15, theta_max: 90f64.to_radians() };
        let eps = 0.01f64.to_radians();
        [0.0, 120.0f64]
            .iter()
            .flat_map(|s| {
                (0..raster.len())
                    .filter_map(move |i| raster.phi_theta_at(i).map(|(p, t)| TiltTorsion::new(p, t, s.to_radians())))
            })
            .filter_map(|tt| nominal_at(tt, eps, WorkingMode::HOME))
            .collect()
    }

    #[test]
    fn the_taylor_model_and_the_enclosures_agree_where_both_certify() {
        // Two independent proofs: where the model settles a pixel, the enclosures and the
        // search (run without it) must find the same vertices and values where they settle
        // it exactly, and bounds that contain the model's value where they only close the gap.
        let raster = Raster { pixels: 41, theta_max: 90f64.to_radians() };
        let m = Certified::default();
        let (mut exact, mut bracketed) = (0, 0);
        for (sigma, eps_deg) in [(0.0, 0.01), (120.0, 0.01f64), (60.0, 0.1), (120.0, 0.1)] {
            for i in 0..raster.len() {
                let Some((phi, theta)) = raster.phi_theta_at(i) else { continue };
                let Some(n) = nominal_at(
                    TiltTorsion::new(phi, theta, f64::to_radians(sigma)),
                    eps_deg.to_radians(),
                    WorkingMode::HOME,
                ) else {
                    continue;
                };
                let Some(model) = taylor::settle(&n, &PixelState::new(&n)) else { continue };
                let state = PixelState::new(&n);
                let other = match settle_whole_box(&n, &state) {
                    WholeBox::Settled(p) => p,
                    WholeBox::Open(root) => match m.search_pixel(&n, &state, root.as_ref()) {
                        Ok(p) => p,
                        Err(_) => continue,
                    },
                };
                if other.certified != Some(true) {
                    continue;
                }
                for (t, o) in [(model.alpha, other.alpha), (model.beta, other.beta)] {
                    assert_eq!(t.upper, Some(t.value), "the model proves its maxima exactly");
                    let upper = o.upper.unwrap();
                    if upper == o.value {
                        // The same value; where two vertices tie exactly, perhaps at the other.
                        assert!(
                            t.value == o.value || (t.value - o.value).abs() <= 1e-15 * o.value,
                            "pixel {i} at sigma {sigma}: {t:?} against {o:?}"
                        );
                        exact += 1;
                    } else {
                        assert!(
                            o.value <= t.value * (1.0 + 1e-12) && t.value <= upper * (1.0 + 1e-12),
                            "pixel {i} at sigma {sigma}: {t:?} against {o:?}"
                        );
                        bracketed += 1;
                    }
                }
            }
        }
        assert!(exact > 3000 && bracketed > 0, "{exact} exact, {bracketed} bracketed");
    }

    #[test]
    fn the_continuation_bounds_hold_on_regions_near_their_limit() {
        // Regions up to 64 times the box, where the continuation is tight: every sampled
        // configuration must stay within the rotation bound of the center's, keep its B_ii
        // signs, and have an inverse of A within its radius of the center's.
        let mut random = uniform(0x0123_4567_89ab_cdefu64);
        let (mut checked, mut tight) = (0, 0);
        for n in nominals() {
            let state = PixelState::new(&n);
            for scale in [1.0, 4.0, 16.0, 64.0] {
                let region = Region { c: [0.0; 3], r: [scale * n.eps; 3] };
                let Ok(e) = enclose(&n, &state, &region) else { continue };
                let a_of = |c: &Config| Matrix3::from_rows(&[0, 1, 2].map(|i| c.w[i].cross(&c.v[i]).transpose()));
                let b_of = |c: &Config| Vector3::from_fn(|i, _| base_axis(i).cross(&c.w[i]).dot(&c.v[i]));
                let b0 = b_of(&e.center);
                let mut worst: f64 = 0.0;
                for _ in 0..20 {
                    let d: [f64; 3] = std::array::from_fn(|j| region.c[j] + random() * region.r[j]);
                    let c = solve(&n, &state, d).expect("no singularity in an enclosed region");
                    let trace: f64 = (0..3).map(|i| c.v[i].dot(&e.center.v[i])).sum();
                    let angle = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
                    assert!(angle <= e.base.rot * (1.0 + 1e-9) + 1e-12, "rotation {angle:e} above {:e}", e.base.rot);
                    let b = b_of(&c);
                    assert!((0..3).all(|i| b[i] * b0[i] > 0.0), "B changed sign");
                    let inv = a_of(&c).try_inverse().expect("regular");
                    let change = (inv - e.base.inv).singular_values().max();
                    assert!(
                        change <= e.base.rho_inv * (1.0 + 1e-9),
                        "|A^-1 - A(c)^-1| = {change:e} above {:e}",
                        e.base.rho_inv
                    );
                    worst = worst.max(change / e.base.rho_inv);
                    checked += 1;
                }
                if worst > 0.1 {
                    tight += 1;
                }
            }
        }
        assert!(checked > 2000, "only {checked} points checked");
        // The bounds are not vacuous: some regions come within a tenth of them.
        assert!(tight > 0, "no region came within a tenth of its bound");
    }

    #[test]
    fn second_derivative_bounds_hold_on_their_regions() {
        let mut checked = 0;
        let mut random = uniform(0x9e37_79b9_7f4a_7c15u64);
        for n in nominals() {
            let state = PixelState::new(&n);
            let eps = n.eps;
            // The whole box and one of its octants.
            for region in [
                Region { c: [0.0; 3], r: [eps; 3] },
                Region { c: [eps / 2.0, -eps / 2.0, eps / 2.0], r: [eps / 2.0; 3] },
            ] {
                for fine in [false, true] {
                    let Ok(mut e) = enclose(&n, &state, &region) else { continue };
                    if fine {
                        refine(&n, &mut e);
                    }
                    let h = 1e-3 * eps;
                    for _ in 0..3 {
                        let d: [f64; 3] = std::array::from_fn(|j| region.c[j] + random() * (region.r[j] - h));
                        let (hd, ht) = second_differences(&n, &state, d, h);
                        for j in 0..3 {
                            for k in 0..3 {
                                let (fd, bound) = (hd[j][k].norm(), e.hd[j][k]);
                                assert!(
                                    fd <= bound * (1.0 + 1e-4) + 1e-6,
                                    "fine {fine}: |P d1_{j}{k}| = {fd:e} above {bound:e}"
                                );
                                let (fd, bound) = (ht[j][k].abs(), e.ht[j][k]);
                                assert!(
                                    fd <= bound * (1.0 + 1e-4) + 1e-6,
                                    "fine {fine}: |tau_{j}{k}| = {fd:e} above {bound:e}"
                                );
                            }
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 600, "only {checked} points checked");
    }

    #[test]
    fn fine_bounds_are_far_closer_to_the_second_derivatives_than_norm_bounds() {
        // Excess of a bound over the second derivative at the center, relative to the
        // largest second derivative, over the poses of two slices (medians; measured 0.33 and
        // 0.65 for the fine bounds of d1 and tau, 12 and 24 for the crude ones).
        let excess = |bound: &[[f64; 3]; 3], truth: &[[f64; 3]; 3]| {
            let scale = truth.iter().flatten().fold(0.0, |m: f64, x| m.max(*x));
            (0..9).map(|i| bound[i / 3][i % 3] - truth[i / 3][i % 3]).fold(0.0, f64::max) / scale
        };
        let (mut fine_excess, mut ratio) = (vec![], vec![]);
        for n in &nominals() {
            let state = PixelState::new(n);
            let full = Region::whole(n.eps);
            let Ok(crude) = enclose(n, &state, &full) else { continue };
            let mut fine = enclose(n, &state, &full).expect("as the crude one");
            refine(n, &mut fine);
            let (hd, ht) = second_differences(n, &state, [0.0; 3], 1e-3 * n.eps);
            let hd = hd.map(|row| row.map(|h| h.norm()));
            let ht = ht.map(|row| row.map(f64::abs));
            let fine = excess(&fine.hd, &hd).max(excess(&fine.ht, &ht));
            fine_excess.push(fine);
            ratio.push(excess(&crude.hd, &hd).min(excess(&crude.ht, &ht)) / fine);
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        assert!(fine_excess.len() > 300, "only {} poses enclosed", fine_excess.len());
        let (fine, ratio) = (median(&mut fine_excess), median(&mut ratio));
        assert!(fine <= 1.0, "median excess of the fine bounds {fine}");
        assert!(ratio >= 10.0, "median ratio of crude to fine excess {ratio}");
    }

    #[test]
    fn truncated_box_vertices_bound_convex_functions_on_the_rest_of_the_box() {
        let mut random = uniform(0x2545_f491_4f6c_dd1du64);
        let keep = 0.6;
        let u = [-1.0, -keep, keep, 1.0];
        for (mode, by_free) in TRUNCATED_BOX.iter().enumerate() {
            // With no free axis the region is its vertex, and nothing is left.
            for (free, (points, count)) in by_free.iter().enumerate().skip(1) {
                for _ in 0..20 {
                    // |c + M u|, convex; even for mode 2.
                    let m: [[f64; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| random()));
                    let c: [f64; 3] = if mode == 2 { [0.0; 3] } else { std::array::from_fn(|_| random()) };
                    let f = |p: [f64; 3]| {
                        (0..3).map(|i| (c[i] + (0..3).map(|j| m[i][j] * p[j]).sum::<f64>()).powi(2)).sum::<f64>()
                    };
                    // Fixed axes contribute nothing: their coordinate is 0.
                    let at =
                        |t: &[u8; 3]| std::array::from_fn(|j| if free >> j & 1 == 1 { u[t[j] as usize] } else { 0.0 });
                    let top = points[..*count].iter().map(|t| f(at(t))).fold(0.0, f64::max);
                    let mut checked = 0;
                    while checked < 200 {
                        let p: [f64; 3] = std::array::from_fn(|j| if free >> j & 1 == 1 { random() } else { 0.0 });
                        let in_cut = |sign: f64| (0..3).filter(|j| free >> j & 1 == 1).all(|j| sign * p[j] > keep);
                        if in_cut(1.0) || (mode >= 1 && in_cut(-1.0)) {
                            continue;
                        }
                        assert!(f(p) <= top * (1.0 + 1e-12), "mode {mode} free {free:03b}: {p:?}");
                        checked += 1;
                    }
                    // Every listed point lies in the region that is left.
                    for t in &points[..*count] {
                        let cut = |outer: u8| (0..3).filter(|j| free >> j & 1 == 1).all(|j| t[j] == outer);
                        assert!(!(cut(3) || mode >= 1 && cut(0)), "mode {mode} free {free:03b}: {t:?} is a cut corner");
                    }
                }
            }
        }
    }

    #[test]
    fn small_sin_cos_matches_the_library_to_an_ulp() {
        let mut worst: f64 = 0.0;
        for k in -2000..=2000 {
            let d = k as f64 * 0.0078125 / 2000.0 * (1.0 + 1e-3 * (k as f64).sin());
            let ((s, c), (ls, lc)) = (small_sin_cos(d), d.sin_cos());
            worst = worst
                .max((s - ls).abs() / (f64::EPSILON * ls.abs().max(f64::MIN_POSITIVE)))
                .max((c - lc).abs() / f64::EPSILON);
        }
        assert!(worst <= 1.0, "{worst} ulp");
        assert_eq!(small_sin_cos(0.5), 0.5f64.sin_cos());
    }

    #[test]
    fn first_derivatives_match_finite_differences() {
        for n in nominals().iter().step_by(7) {
            let state = PixelState::new(n);
            let full = Region::whole(n.eps);
            let Ok(e) = enclose(n, &state, &full) else { continue };
            let h = 1e-3 * n.eps;
            for j in 0..3 {
                let ((dp, tp), (dm, tm)) =
                    (at(n, &state, shifted([0.0; 3], j, h)), at(n, &state, shifted([0.0; 3], j, -h)));
                let grad = (tp - tm) / (2.0 * h);
                assert!(
                    (grad - e.grad_tau[j]).abs() <= 1e-6 * (1.0 + grad.abs()),
                    "d tau / d delta_{j}: {grad:e} vs {:e}",
                    e.grad_tau[j]
                );
                // d (P d1) / d delta_j = P (omega_j x d0) at the nominal.
                let fd = (dp - dm) / (2.0 * h);
                let model = e.omega[j].cross(&n.d0);
                assert!((fd - model).norm() <= 1e-6 * (1.0 + fd.norm()), "d d1 / d delta_{j}");
            }
        }
    }
}
