//! First-order Taylor models on a region of the joint-error box: what the implicit stage
//! (`implicit.rs`) propagates from the closure's residuals to the platform's axes on an
//! oriented box (its contraction bounds the rest to first order; the goals are then modelled
//! to second order, `quadratic.rs`, as the branch itself is on a ball).
//!
//! An [`Affine`] `f` on the region of center `c` and half-widths `r` states that for every
//! offset `c + delta` with `|delta_j| <= r_j`,
//! `f(c + delta) = value + grad . delta + e` with `|e| <= rem`. Sums and constant multiples
//! are exact in the model; a product `(f0 + a)(g0 + b)` keeps `f0 g0 + (f0 grad_g + g0 grad_f)
//! . delta` and adds `|f0| rem_g + |g0| rem_f + dev_f dev_g` to the remainder, where
//! `dev = sum_j |grad_j| r_j + rem` bounds `|f - value|`.
//!
//! **Rounding.** The values and gradients are computed in floating point; every operation
//! adds `ROUNDING (|value| + dev)` to its remainder, far above the few units of `2^-53` that
//! its handful of roundings can cost, so the model holds for the exact functions.

/// Relative allowance for the roundings of one operation.
const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// The region a model lives on: its half-widths.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    pub r: [f64; 3],
}

/// `f(c + delta) = value + grad . delta + e`, `|e| <= rem`, on the region; `dev` bounds
/// `|f - value|` there, `sum_j |grad_j| r_j + rem`, computed once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Affine {
    pub value: f64,
    pub grad: [f64; 3],
    pub rem: f64,
    pub dev: f64,
}

impl Span {
    /// The smallest and largest values of `f` on the region.
    #[inline(always)]
    pub fn range(&self, f: &Affine) -> (f64, f64) {
        (f.value - f.dev, f.value + f.dev)
    }

    #[inline(always)]
    fn rounded(&self, value: f64, grad: [f64; 3], rem: f64) -> Affine {
        let spread = grad[0].abs() * self.r[0] + grad[1].abs() * self.r[1] + grad[2].abs() * self.r[2];
        let rem = rem + ROUNDING * (value.abs() + spread + rem);
        Affine { value, grad, rem, dev: spread + rem }
    }

    /// The exact linear function `value + grad . delta`.
    pub fn linear(&self, value: f64, grad: [f64; 3]) -> Affine {
        let spread = grad[0].abs() * self.r[0] + grad[1].abs() * self.r[1] + grad[2].abs() * self.r[2];
        Affine { value, grad, rem: 0.0, dev: spread }
    }

    /// The vector `cos(c + delta_j) a + sin(c + delta_j) b` for constant vectors `a`, `b`, a
    /// function of the one offset `j`: each component's linearisation error is at most
    /// `(|a_k| + |b_k|) r_j^2 / 2` (`|sin''|, |cos''| <= 1`), and the roundings of its value
    /// and slope (a few units of `2^-53` of `|a_k| + |b_k|`, the slope's times `r_j`) are
    /// within `ROUNDING (|a_k| + |b_k|) (1 + r_j)`.
    #[inline(always)]
    pub fn rotated(&self, c: f64, j: usize, a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>) -> AffineVec {
        let (s, co) = c.sin_cos();
        let r = self.r[j];
        std::array::from_fn(|k| {
            let size = a[k].abs() + b[k].abs();
            let slope = co * b[k] - s * a[k];
            let mut grad = [0.0; 3];
            grad[j] = slope;
            let rem = size * (0.5 * r * r + ROUNDING * (1.0 + r));
            Affine { value: co * a[k] + s * b[k], grad, rem, dev: slope.abs() * r + rem }
        })
    }

    #[inline(always)]
    pub fn add(&self, a: &Affine, b: &Affine) -> Affine {
        let (x, y) = (&a.grad, &b.grad);
        self.rounded(a.value + b.value, [x[0] + y[0], x[1] + y[1], x[2] + y[2]], a.rem + b.rem)
    }

    #[inline(always)]
    pub fn sub(&self, a: &Affine, b: &Affine) -> Affine {
        let (x, y) = (&a.grad, &b.grad);
        self.rounded(a.value - b.value, [x[0] - y[0], x[1] - y[1], x[2] - y[2]], a.rem + b.rem)
    }

    /// `k a` for a constant `k`.
    #[inline(always)]
    pub fn scale(&self, a: &Affine, k: f64) -> Affine {
        let x = &a.grad;
        self.rounded(k * a.value, [k * x[0], k * x[1], k * x[2]], k.abs() * a.rem)
    }

    #[inline(always)]
    pub fn mul(&self, a: &Affine, b: &Affine) -> Affine {
        let (x, y, p, q) = (&a.grad, &b.grad, a.value, b.value);
        let grad = [p * y[0] + q * x[0], p * y[1] + q * x[1], p * y[2] + q * x[2]];
        let rem = p.abs() * b.rem + q.abs() * a.rem + a.dev * b.dev;
        self.rounded(p * q, grad, rem)
    }

    /// A constant.
    pub fn constant(&self, x: f64) -> Affine {
        self.linear(x, [0.0; 3])
    }
}

/// A vector of models.
pub(crate) type AffineVec = [Affine; 3];

impl Span {
    #[inline(always)]
    pub fn dot(&self, a: &AffineVec, b: &AffineVec) -> Affine {
        let s = self.add(&self.mul(&a[0], &b[0]), &self.mul(&a[1], &b[1]));
        self.add(&s, &self.mul(&a[2], &b[2]))
    }

    /// `k . a` for a constant vector `k`.
    #[inline(always)]
    pub fn dot_const(&self, k: &nalgebra::Vector3<f64>, a: &AffineVec) -> Affine {
        let (x, y, z) = (&a[0].grad, &a[1].grad, &a[2].grad);
        let grad = [
            k.x * x[0] + k.y * y[0] + k.z * z[0],
            k.x * x[1] + k.y * y[1] + k.z * z[1],
            k.x * x[2] + k.y * y[2] + k.z * z[2],
        ];
        let rem = k.x.abs() * a[0].rem + k.y.abs() * a[1].rem + k.z.abs() * a[2].rem;
        self.rounded(k.x * a[0].value + k.y * a[1].value + k.z * a[2].value, grad, rem)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_hold_at_sampled_points_and_are_second_order() {
        // f = (sin x, cos y x, 1 + x y) . (1, 2, 3) + (sin x)(1 + x y): at points of the
        // region, the value lies within the remainder of the linear part, and halving the
        // region divides the remainder by about four.
        let eval = |x: f64, y: f64| {
            let v = [x.sin(), y.cos() * x, 1.0 + x * y];
            v[0] + 2.0 * v[1] + 3.0 * v[2] + v[0] * v[2]
        };
        let (c, mut rems) = ([0.3, -0.2], vec![]);
        for h in [0.1, 0.05, 0.025] {
            let span = Span { r: [h, h, 0.0] };
            use nalgebra::Vector3;
            let [sx, ..] = span.rotated(c[0], 0, &Vector3::zeros(), &Vector3::x());
            let [cy, ..] = span.rotated(c[1], 1, &Vector3::x(), &Vector3::zeros());
            let (x, y) = (span.linear(c[0], [1.0, 0.0, 0.0]), span.linear(c[1], [0.0, 1.0, 0.0]));
            let v = [sx, span.mul(&cy, &x), span.add(&span.constant(1.0), &span.mul(&x, &y))];
            let f = span.add(&span.dot_const(&Vector3::new(1.0, 2.0, 3.0), &v), &span.mul(&v[0], &v[2]));
            for k in 0..=40 {
                let (dx, dy) = (h * ((k % 9) as f64 / 4.0 - 1.0), h * ((k % 5) as f64 / 2.0 - 1.0));
                let linear = f.value + f.grad[0] * dx + f.grad[1] * dy;
                let e = (eval(c[0] + dx, c[1] + dy) - linear).abs();
                assert!(e <= f.rem, "h {h}: |e| = {e:e} above {:e}", f.rem);
            }
            rems.push(f.rem);
        }
        assert!(rems[0] / rems[1] > 3.0 && rems[1] / rems[2] > 3.0, "{rems:?}");
    }
}
