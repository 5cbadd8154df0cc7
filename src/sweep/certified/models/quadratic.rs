//! Second-order Taylor models on a region of the joint-error box: what the closed-form stage
//! (`closed_form.rs`) propagates through the Agile Eye's DK, and what every goal is bounded by.
//!
//! A [`Quad`] `f` on the region of center `c` and half-widths `r` states that for every offset
//! `c + delta` with `|delta_j| <= r_j`,
//! `f(c + delta) = value + grad . delta + delta^T H delta / 2 + e` with `|e| <= rem`.
//! Write `L = grad . delta`, `Q = delta^T H delta / 2`, bounded on the region by
//! `lin = sum_j |grad_j| r_j` and `quad = sum_jk |H_jk| r_j r_k / 2`, and `dev = lin + quad + rem`
//! (a bound of `|f - value|`). Sums and constant multiples are exact in the model.
//!
//! **Products.** Of `(f0 + L_f + Q_f + e_f)(g0 + L_g + Q_g + e_g)` the model keeps `f0 g0`,
//! `f0 L_g + g0 L_f` and `f0 Q_g + g0 Q_f + L_f L_g` (the last a Hessian
//! `grad_f grad_g^T + grad_g grad_f^T`); the remainder gains the third and fourth order terms,
//! at most `lin_f quad_g + quad_f lin_g + quad_f quad_g`, and those of `e`, at most
//! `rem_f (|g0| + lin_g + quad_g + rem_g) + rem_g (|f0| + lin_f + quad_f)`.
//!
//! **Functions.** Of a smooth `phi` of `f = f0 + D`, `|D| <= dev`, the model keeps
//! `phi(f0) + phi'(f0) (L + Q) + phi''(f0) L^2 / 2`; the remainder gains `|phi'(f0)| rem`,
//! `|phi''(f0)| (quad + rem) (dev + lin) / 2` (from `|D^2 - L^2|`) and `sup |phi'''| dev^3 / 6`
//! over the range `value +- dev` (Taylor's theorem with the Lagrange remainder).
//!
//! Against first-order models the second-order part is exact: the cancellations of the
//! closed form's second derivatives (a normalised vector turns, its length stays) are kept
//! instead of bounded one product at a time, and a region's remainder falls as the cube of its
//! size.
//!
//! **Bounds on the region** ([`Span::max_of`]): the largest value of `L + Q` is at most the
//! sum over each axis of the largest of `grad_j d + H_jj d^2 / 2` on `[-r_j, r_j]` (exact in
//! one variable: at an end, or at `-grad_j / H_jj` where `H_jj < 0` puts it inside) plus
//! `sum_{j<k} |H_jk| r_j r_k`; the argument of those one-variable maxima is where the model
//! points (interior maxima included).
//!
//! **Rounding.** The values, gradients and Hessians are computed in floating point; every
//! operation adds `ROUNDING (|value| + dev)` to its remainder, far above the few units of
//! `2^-53` that its handful of roundings can cost, so the model holds for the exact functions.

use super::affine::Affine;
use crate::sweep::certified::pixel::small_sin_cos;

/// Relative allowance for the roundings of one operation.
const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// The symmetric Hessian's entries `[H00, H11, H22, H01, H02, H12]`.
pub(crate) type Hessian = [f64; 6];

/// `f(c + delta) = value + grad . delta + delta^T H delta / 2 + e`, `|e| <= rem`, on the
/// region, with `lin` and `quad` the bounds of the linear and quadratic parts there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Quad {
    pub value: f64,
    pub grad: [f64; 3],
    pub hess: Hessian,
    pub rem: f64,
    pub lin: f64,
    pub quad: f64,
}

impl Quad {
    /// A bound of `|f - value|` on the region.
    #[inline(always)]
    pub fn dev(&self) -> f64 {
        self.lin + self.quad + self.rem
    }
}

/// A vector of models.
pub(crate) type QuadVec = [Quad; 3];

/// The region a model lives on: its half-widths, and the weights of the Hessian's entries in
/// the bound of a quadratic part, `[r0^2 / 2, r1^2 / 2, r2^2 / 2, r0 r1, r0 r2, r1 r2]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    pub r: [f64; 3],
    rr: Hessian,
}

/// `grad . delta` bounded on the region.
#[inline(always)]
fn linear_bound(grad: &[f64; 3], r: &[f64; 3]) -> f64 {
    grad[0].abs() * r[0] + grad[1].abs() * r[1] + grad[2].abs() * r[2]
}

/// `delta^T H delta / 2` bounded on the region of weights `rr` ([`Span`]).
#[inline(always)]
fn quadratic_bound(h: &Hessian, rr: &Hessian) -> f64 {
    (h[0].abs() * rr[0] + h[1].abs() * rr[1] + h[2].abs() * rr[2])
        + (h[3].abs() * rr[3] + h[4].abs() * rr[4] + h[5].abs() * rr[5])
}

/// `a b^T + b a^T`.
#[inline(always)]
fn outer(a: &[f64; 3], b: &[f64; 3]) -> Hessian {
    [
        2.0 * a[0] * b[0],
        2.0 * a[1] * b[1],
        2.0 * a[2] * b[2],
        a[0] * b[1] + a[1] * b[0],
        a[0] * b[2] + a[2] * b[0],
        a[1] * b[2] + a[2] * b[1],
    ]
}

/// The largest value of `g d + h d^2 / 2` on `[-r, r]` and where it is.
#[inline(always)]
fn one_variable_max(g: f64, h: f64, r: f64) -> (f64, f64) {
    if h < 0.0 && g.abs() < -h * r {
        let d = -g / h;
        return (0.5 * g * d, d);
    }
    let d = r.copysign(g);
    (g * d + 0.5 * h * r * r, d)
}

impl Span {
    /// The region of half-widths `r`.
    pub fn new(r: [f64; 3]) -> Self {
        Span { r, rr: [0.5 * r[0] * r[0], 0.5 * r[1] * r[1], 0.5 * r[2] * r[2], r[0] * r[1], r[0] * r[2], r[1] * r[2]] }
    }

    #[inline(always)]
    fn rounded(&self, value: f64, grad: [f64; 3], hess: Hessian, rem: f64) -> Quad {
        let (lin, quad) = (linear_bound(&grad, &self.r), quadratic_bound(&hess, &self.rr));
        let rem = rem + ROUNDING * (value.abs() + lin + quad + rem);
        Quad { value, grad, hess, rem, lin, quad }
    }

    /// The smallest and largest values of `f` on the region (through `dev`).
    #[inline(always)]
    pub fn range(&self, f: &Quad) -> (f64, f64) {
        let dev = f.dev();
        (f.value - dev, f.value + dev)
    }

    /// The smallest and largest values of `f` on the region, through [`Span::max_of`] and
    /// [`Span::min_of`] (tighter than [`Span::range`]).
    #[inline(always)]
    pub fn bounds(&self, f: &Quad) -> (f64, f64) {
        let (lo, hi) = (self.min_of(f.value, &f.grad, &f.hess).0, self.max_of(f.value, &f.grad, &f.hess).0);
        (lo - f.rem, hi + f.rem)
    }

    /// The largest value of `value + grad . delta + delta^T H delta / 2` on the region (see
    /// the module's comment) and the offset from the center where its one-variable parts are
    /// largest; the remainder is not included.
    pub fn max_of(&self, value: f64, grad: &[f64; 3], h: &Hessian) -> (f64, [f64; 3]) {
        let mut top = value;
        let mut at = [0.0; 3];
        for j in 0..3 {
            let (m, d) = one_variable_max(grad[j], h[j], self.r[j]);
            top += m;
            at[j] = d;
        }
        let cross = h[3].abs() * self.rr[3] + h[4].abs() * self.rr[4] + h[5].abs() * self.rr[5];
        let size = value.abs() + linear_bound(grad, &self.r) + quadratic_bound(h, &self.rr);
        (top + cross + ROUNDING * size, at)
    }

    /// The smallest value of the quadratic part (as [`Span::max_of`], from below).
    pub fn min_of(&self, value: f64, grad: &[f64; 3], h: &Hessian) -> (f64, [f64; 3]) {
        let (top, at) = self.max_of(-value, &grad.map(|g| -g), &h.map(|x| -x));
        (-top, at)
    }

    /// A model of the exact linear function `value + grad . delta` (the Hessian zero).
    pub fn linear(&self, value: f64, grad: [f64; 3]) -> Quad {
        Quad { value, grad, hess: [0.0; 6], rem: 0.0, lin: linear_bound(&grad, &self.r), quad: 0.0 }
    }

    /// A constant.
    pub fn constant(&self, x: f64) -> Quad {
        self.linear(x, [0.0; 3])
    }

    /// A first-order model as a second-order one (the Hessian zero, the same remainder).
    pub fn lift(&self, a: &Affine) -> Quad {
        Quad {
            value: a.value,
            grad: a.grad,
            hess: [0.0; 6],
            rem: a.rem,
            lin: linear_bound(&a.grad, &self.r),
            quad: 0.0,
        }
    }

    /// The vector `cos(c + delta_j) a + sin(c + delta_j) b` for constant vectors `a`, `b`, a
    /// function of the one offset `j`: value, slope `cos b - sin a`, curvature the value's
    /// opposite; each component's truncation is at most `(|a_k| + |b_k|) r_j^3 / 6`
    /// (`|sin'''|, |cos'''| <= 1`), and the roundings of its value, slope and curvature are
    /// within `ROUNDING (|a_k| + |b_k|) (1 + r_j + r_j^2)`.
    #[inline(always)]
    pub fn rotated(&self, c: f64, j: usize, a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>) -> QuadVec {
        let (s, co) = small_sin_cos(c);
        let r = self.r[j];
        std::array::from_fn(|k| {
            let size = a[k].abs() + b[k].abs();
            let value = co * a[k] + s * b[k];
            let slope = co * b[k] - s * a[k];
            let mut grad = [0.0; 3];
            grad[j] = slope;
            let mut hess = [0.0; 6];
            hess[j] = -value;
            let rem = size * (r * r * r / 6.0 + ROUNDING * (1.0 + r + r * r));
            Quad { value, grad, hess, rem, lin: slope.abs() * r, quad: 0.5 * value.abs() * r * r }
        })
    }

    #[inline(always)]
    pub fn add(&self, a: &Quad, b: &Quad) -> Quad {
        let grad = std::array::from_fn(|j| a.grad[j] + b.grad[j]);
        let hess = std::array::from_fn(|k| a.hess[k] + b.hess[k]);
        self.rounded(a.value + b.value, grad, hess, a.rem + b.rem)
    }

    #[inline(always)]
    pub fn sub(&self, a: &Quad, b: &Quad) -> Quad {
        let grad = std::array::from_fn(|j| a.grad[j] - b.grad[j]);
        let hess = std::array::from_fn(|k| a.hess[k] - b.hess[k]);
        self.rounded(a.value - b.value, grad, hess, a.rem + b.rem)
    }

    /// `k a` for a constant `k`.
    #[inline(always)]
    pub fn scale(&self, a: &Quad, k: f64) -> Quad {
        self.rounded(k * a.value, a.grad.map(|g| k * g), a.hess.map(|h| k * h), k.abs() * a.rem)
    }

    #[inline(always)]
    pub fn mul(&self, a: &Quad, b: &Quad) -> Quad {
        let (p, q) = (a.value, b.value);
        let grad = std::array::from_fn(|j| p * b.grad[j] + q * a.grad[j]);
        let cross = outer(&a.grad, &b.grad);
        let hess = std::array::from_fn(|k| p * b.hess[k] + q * a.hess[k] + cross[k]);
        let rem = a.lin * b.quad
            + a.quad * b.lin
            + a.quad * b.quad
            + a.rem * (q.abs() + b.lin + b.quad + b.rem)
            + b.rem * (p.abs() + a.lin + a.quad);
        self.rounded(p * q, grad, hess, rem)
    }

    /// `phi(a)` from `phi(value)`, `phi'(value)`, `phi''(value)` and a bound of `|phi'''|`
    /// on the range.
    #[inline(always)]
    fn unary(&self, a: &Quad, phi: f64, d1: f64, d2: f64, d3_sup: f64) -> Quad {
        let grad = a.grad.map(|g| d1 * g);
        let square = outer(&a.grad, &a.grad);
        let hess = std::array::from_fn(|k| d1 * a.hess[k] + 0.5 * d2 * square[k]);
        let dev = a.dev();
        let rem = d1.abs() * a.rem + 0.5 * d2.abs() * (a.quad + a.rem) * (dev + a.lin) + d3_sup * dev * dev * dev / 6.0;
        self.rounded(phi, grad, hess, rem)
    }

    /// `1 / a`: `phi' = -1/x^2`, `phi'' = 2/x^3`, `|phi'''| = 6/|x|^4`; `None` where the
    /// range may hold zero.
    pub fn recip(&self, a: &Quad) -> Option<Quad> {
        let (lo, hi) = self.range(a);
        let nearest = if lo > 0.0 {
            lo
        } else if hi < 0.0 {
            -hi
        } else {
            return None;
        };
        let inv = 1.0 / a.value;
        let n2 = nearest * nearest;
        Some(self.unary(a, inv, -inv * inv, 2.0 * inv * inv * inv, 6.0 / (n2 * n2)))
    }

    /// `1 / sqrt a`: `phi' = -x^(-3/2) / 2`, `phi'' = 3 x^(-5/2) / 4`,
    /// `|phi'''| = 15 x^(-7/2) / 8`; `None` unless the range is positive.
    pub fn rsqrt(&self, a: &Quad) -> Option<Quad> {
        let (lo, _) = self.range(a);
        if !(lo > 0.0) {
            return None;
        }
        let s = 1.0 / a.value.sqrt();
        let s3 = s * s * s;
        let lo3 = lo * lo * lo;
        Some(self.unary(a, s, -0.5 * s3, 0.75 * s3 * s * s, 1.875 / (lo3 * lo.sqrt())))
    }

    #[inline(always)]
    pub fn dot(&self, a: &QuadVec, b: &QuadVec) -> Quad {
        let s = self.add(&self.mul(&a[0], &b[0]), &self.mul(&a[1], &b[1]));
        self.add(&s, &self.mul(&a[2], &b[2]))
    }

    /// `k . a` for a constant vector `k`.
    #[inline(always)]
    pub fn dot_const(&self, k: &nalgebra::Vector3<f64>, a: &QuadVec) -> Quad {
        let grad = std::array::from_fn(|j| k.x * a[0].grad[j] + k.y * a[1].grad[j] + k.z * a[2].grad[j]);
        let hess = std::array::from_fn(|m| k.x * a[0].hess[m] + k.y * a[1].hess[m] + k.z * a[2].hess[m]);
        let rem = k.x.abs() * a[0].rem + k.y.abs() * a[1].rem + k.z.abs() * a[2].rem;
        self.rounded(k.x * a[0].value + k.y * a[1].value + k.z * a[2].value, grad, hess, rem)
    }

    #[inline(always)]
    pub fn cross(&self, a: &QuadVec, b: &QuadVec) -> QuadVec {
        let term = |i: usize, j: usize| self.sub(&self.mul(&a[i], &b[j]), &self.mul(&a[j], &b[i]));
        [term(1, 2), term(2, 0), term(0, 1)]
    }

    /// `k0 + sum_j k_j f_j` for constants `k`, with one rounding allowance for the whole sum:
    /// each coefficient's sum of `N + 1 <= 16` terms errs by at most `(N + 1) 2^-53` times the
    /// sum of its terms' magnitudes, within `ROUNDING` of the terms' sizes.
    #[inline(always)]
    pub fn combine<const N: usize>(&self, constant: f64, terms: [(f64, &Quad); N]) -> Quad {
        const { assert!(N < 16) };
        let (mut value, mut grad, mut hess) = (constant, [0.0; 3], [0.0; 6]);
        let (mut rem, mut size) = (0.0, constant.abs());
        for (k, f) in terms {
            value += k * f.value;
            grad.iter_mut().zip(&f.grad).for_each(|(sum, g)| *sum += k * g);
            hess.iter_mut().zip(&f.hess).for_each(|(sum, h)| *sum += k * h);
            rem += k.abs() * f.rem;
            size += k.abs() * (f.value.abs() + f.lin + f.quad + f.rem);
        }
        let (lin, quad) = (linear_bound(&grad, &self.r), quadratic_bound(&hess, &self.rr));
        Quad { value, grad, hess, rem: rem + ROUNDING * size, lin, quad }
    }

    /// `a x k` for a constant vector `k`.
    #[inline(always)]
    pub fn cross_const(&self, a: &QuadVec, k: &nalgebra::Vector3<f64>) -> QuadVec {
        let term = |i: usize, j: usize| self.sub(&self.scale(&a[i], k[j]), &self.scale(&a[j], k[i]));
        [term(1, 2), term(2, 0), term(0, 1)]
    }

    /// `s a` for a model `s`.
    #[inline(always)]
    pub fn times(&self, a: &QuadVec, s: &Quad) -> QuadVec {
        [self.mul(&a[0], s), self.mul(&a[1], s), self.mul(&a[2], s)]
    }

    /// `a / |a|`; `None` where `a` may vanish on the region.
    pub fn normalized(&self, a: &QuadVec) -> Option<QuadVec> {
        Some(self.times(a, &self.rsqrt(&self.dot(a, a))?))
    }
}

/// The value of the quadratic part at `delta`: `grad . delta + delta^T H delta / 2`.
pub(crate) fn quadratic_at(grad: &[f64; 3], h: &Hessian, d: &[f64; 3]) -> f64 {
    let square = 0.5 * (h[0] * d[0] * d[0] + h[1] * d[1] * d[1] + h[2] * d[2] * d[2]);
    grad[0] * d[0]
        + grad[1] * d[1]
        + grad[2] * d[2]
        + square
        + h[3] * d[0] * d[1]
        + h[4] * d[0] * d[2]
        + h[5] * d[1] * d[2]
}

/// `H d`.
pub(crate) fn hessian_times(h: &Hessian, d: &[f64; 3]) -> [f64; 3] {
    [
        h[0] * d[0] + h[3] * d[1] + h[4] * d[2],
        h[3] * d[0] + h[1] * d[1] + h[5] * d[2],
        h[4] * d[0] + h[5] * d[1] + h[2] * d[2],
    ]
}

/// Row `j` of `|H|` times `r`: the most the slope along `j` moves on the region.
pub(crate) fn slope_spread(h: &Hessian, r: &[f64; 3], j: usize) -> f64 {
    let row = match j {
        0 => [h[0], h[3], h[4]],
        1 => [h[3], h[1], h[5]],
        _ => [h[4], h[5], h[2]],
    };
    row[0].abs() * r[0] + row[1].abs() * r[1] + row[2].abs() * r[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// `f = normalised (sin x, cos y x, 1 + x y z) . (1, 2, 3) / (1 + x^2)`, and its model on
    /// the cube of half-width `h` about `c`.
    fn model(c: [f64; 3], h: f64) -> Quad {
        let span = Span::new([h; 3]);
        let [sx, ..] = span.rotated(c[0], 0, &Vector3::zeros(), &Vector3::x());
        let [cy, ..] = span.rotated(c[1], 1, &Vector3::x(), &Vector3::zeros());
        let unit = |j: usize| {
            let mut g = [0.0; 3];
            g[j] = 1.0;
            span.linear(c[j], g)
        };
        let (x, y, z) = (unit(0), unit(1), unit(2));
        let v = [sx, span.mul(&cy, &x), span.add(&span.constant(1.0), &span.mul(&span.mul(&x, &y), &z))];
        let u = span.normalized(&v).unwrap();
        let num = span.dot_const(&Vector3::new(1.0, 2.0, 3.0), &u);
        let den = span.recip(&span.add(&span.constant(1.0), &span.mul(&x, &x))).unwrap();
        span.mul(&num, &den)
    }

    fn eval(p: [f64; 3]) -> f64 {
        let (x, y, z) = (p[0], p[1], p[2]);
        let v = [x.sin(), y.cos() * x, 1.0 + x * y * z];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (v[0] + 2.0 * v[1] + 3.0 * v[2]) / n / (1.0 + x * x)
    }

    #[test]
    fn models_hold_at_sampled_points_and_are_third_order() {
        // At points of the region the value lies within the remainder of the quadratic part,
        // which comes within a factor 20 of the largest error seen (not vacuous); halving the
        // region divides the remainder by about eight.
        let c = [0.3, -0.2, 0.4];
        let mut rems = vec![];
        for h in [0.1, 0.05, 0.025] {
            let f = model(c, h);
            let mut worst: f64 = 0.0;
            for k in 0..729 {
                let d = [k % 9, k / 9 % 9, k / 81].map(|t| h * (t as f64 / 4.0 - 1.0));
                let p = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
                let e = (eval(p) - f.value - quadratic_at(&f.grad, &f.hess, &d)).abs();
                assert!(e <= f.rem, "h {h}: |e| = {e:e} above {:e}", f.rem);
                worst = worst.max(e);
            }
            assert!(worst * 20.0 > f.rem, "h {h}: the remainder {:e} is far above {worst:e}", f.rem);
            rems.push(f.rem);
        }
        assert!(rems[0] / rems[1] > 6.0 && rems[1] / rems[2] > 6.0, "{rems:?}");
        let span = Span::new([1.0; 3]);
        assert!(span.recip(&span.linear(0.5, [1.0, 0.0, 0.0])).is_none());
    }

    #[test]
    fn combinations_and_constant_cross_products_hold_as_the_operations_they_fuse() {
        // `combine` and `cross_const` against the same sums through `scale`, `add` and `mul`:
        // the same polynomial to rounding, the same remainder but for the roundings'
        // allowances, and the function within it at sampled points.
        let (c, h) = ([0.3, -0.2, 0.4], 0.05);
        let span = Span::new([h; 3]);
        let shifted = |t: f64| [c[0] + t, c[1] - t, c[2] + 0.5 * t];
        let f = [model(c, h), model(shifted(0.1), h), model(shifted(-0.2), h)];
        let k = Vector3::new(0.7, -1.3, 2.1);
        let fused = span.combine(0.25, [(k.x, &f[0]), (k.y, &f[1]), (k.z, &f[2])]);
        let chained = span.add(
            &span.add(&span.add(&span.constant(0.25), &span.scale(&f[0], k.x)), &span.scale(&f[1], k.y)),
            &span.scale(&f[2], k.z),
        );
        let crossed = span.cross_const(&f, &k);
        let constant: QuadVec = std::array::from_fn(|j| span.constant(k[j]));
        let reference = span.cross(&f, &constant);
        for (a, b) in std::iter::once((&fused, &chained)).chain(crossed.iter().zip(&reference)) {
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * (1.0 + y.abs());
            assert!(close(a.value, b.value) && a.grad.iter().zip(&b.grad).all(|(x, y)| close(*x, *y)));
            assert!(a.hess.iter().zip(&b.hess).all(|(x, y)| close(*x, *y)));
            // Only the roundings' allowances differ: the remainders carried are the same.
            assert!(a.rem <= b.rem * (1.0 + 1e-12) && a.rem >= b.rem * (1.0 - 1e-6), "{:e} against {:e}", a.rem, b.rem);
        }
        let at = |p: [f64; 3], t: f64| {
            eval([p[0] - c[0] + shifted(t)[0], p[1] - c[1] + shifted(t)[1], p[2] - c[2] + shifted(t)[2]])
        };
        for n in 0..343 {
            let d = [n % 7, n / 7 % 7, n / 49].map(|t| h * (t as f64 / 3.0 - 1.0));
            let p = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
            let values = Vector3::new(at(p, 0.0), at(p, 0.1), at(p, -0.2));
            let exact = [0.25 + k.dot(&values), values.cross(&k).x, values.cross(&k).y, values.cross(&k).z];
            for (m, e) in [&fused, &crossed[0], &crossed[1], &crossed[2]].iter().zip(exact) {
                let off = (e - m.value - quadratic_at(&m.grad, &m.hess, &d)).abs();
                assert!(off <= m.rem, "{off:e} above {:e} at {d:?}", m.rem);
            }
        }
    }

    #[test]
    fn the_bounds_hold_and_point_to_the_largest_value() {
        // Over a fine grid of the region, no value of the model's quadratic part is above
        // `max_of` or below `min_of`; where the Hessian is diagonal and negative the bound is
        // attained at the interior point it names.
        let span = Span::new([0.5, 1.0, 2.0]);
        let cases: [([f64; 3], Hessian); 3] = [
            ([1.0, -0.5, 0.2], [-3.0, 2.0, -1.0, 0.7, -0.4, 0.3]),
            ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0, -2.0, 0.0, 0.5]),
            ([0.3, 0.1, -0.2], [-2.0, -1.0, -0.5, 0.0, 0.0, 0.0]),
        ];
        for (g, h) in cases {
            let (top, at) = span.max_of(0.25, &g, &h);
            let (bottom, _) = span.min_of(0.25, &g, &h);
            for k in 0..9261 {
                let d = [k % 21, k / 21 % 21, k / 441].map(|t| t as f64 / 10.0 - 1.0);
                let d = [d[0] * span.r[0], d[1] * span.r[1], d[2] * span.r[2]];
                let v = 0.25 + quadratic_at(&g, &h, &d);
                assert!(v <= top && v >= bottom, "{v} outside [{bottom}, {top}] at {d:?}");
            }
            if h[3..].iter().all(|&x| x == 0.0) {
                let v = 0.25 + quadratic_at(&g, &h, &at);
                assert!((top - v).abs() <= 1e-12, "{top} against {v} at {at:?}");
                assert!(at.iter().zip(&span.r).all(|(d, r)| d.abs() < *r), "{at:?} on the boundary");
            }
        }
    }
}
