//! Ball arithmetic: a value known only to lie within a radius of a center, and the
//! operations the certified method's enclosures need, each returning a ball that holds every
//! result of the operation on members of its operands.
//!
//! Radii are Euclidean (for vectors) and follow from the product rule, e.g.
//! `|a b - a0 b0| <= |a0| rb + |b0| ra + ra rb`. They are computed in floating point; the
//! certified method adds its relative margin at the end.

use nalgebra::{Matrix3, Vector3};

/// A real `c +- r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball1 {
    /// Center.
    pub c: f64,
    /// Radius, `>= 0`.
    pub r: f64,
}

/// A vector within Euclidean distance `r` of `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball3 {
    /// Center.
    pub c: Vector3<f64>,
    /// `|c|`, kept because every product needs it.
    pub n: f64,
    /// Radius, `>= 0`.
    pub r: f64,
}

impl Ball1 {
    /// `c +- r`.
    pub fn new(c: f64, r: f64) -> Self {
        Ball1 { c, r }
    }

    /// The largest magnitude in the ball.
    pub fn sup(self) -> f64 {
        self.c.abs() + self.r
    }

    /// The product.
    pub fn mul(self, o: Ball1) -> Ball1 {
        Ball1 { c: self.c * o.c, r: self.c.abs() * o.r + o.c.abs() * self.r + self.r * o.r }
    }

    /// The sum.
    pub fn add(self, o: Ball1) -> Ball1 {
        Ball1 { c: self.c + o.c, r: self.r + o.r }
    }

    /// The difference.
    pub fn sub(self, o: Ball1) -> Ball1 {
        Ball1 { c: self.c - o.c, r: self.r + o.r }
    }
}

impl Ball3 {
    /// `c +- r`.
    pub fn new(c: Vector3<f64>, r: f64) -> Self {
        Ball3 { c, n: c.norm(), r }
    }

    /// The largest norm in the ball.
    pub fn sup(&self) -> f64 {
        self.n + self.r
    }

    /// The dot product.
    ///
    /// ```
    /// use rotacc::sweep::ball::Ball3;
    /// use nalgebra::Vector3;
    /// let (a, b) = (Ball3::new(Vector3::x(), 0.1), Ball3::new(Vector3::y() * 2.0, 0.2));
    /// let d = a.dot(&b);
    /// assert_eq!(d.c, 0.0);
    /// // Any members, e.g. x + 0.1 y and 2 y + 0.2 x, have a dot product inside.
    /// let real = (Vector3::x() + Vector3::y() * 0.1).dot(&(Vector3::y() * 2.0 + Vector3::x() * 0.2));
    /// assert!((real - d.c).abs() <= d.r);
    /// ```
    pub fn dot(&self, o: &Ball3) -> Ball1 {
        Ball1 { c: self.c.dot(&o.c), r: self.n * o.r + o.n * self.r + self.r * o.r }
    }

    /// The cross product.
    pub fn cross(&self, o: &Ball3) -> Ball3 {
        Ball3::new(self.c.cross(&o.c), self.n * o.r + o.n * self.r + self.r * o.r)
    }

    /// The sum.
    pub fn add(&self, o: &Ball3) -> Ball3 {
        Ball3::new(self.c + o.c, self.r + o.r)
    }

    /// Scaled by a real ball.
    pub fn scale(&self, s: Ball1) -> Ball3 {
        Ball3::new(self.c * s.c, self.n * s.r + s.c.abs() * self.r + self.r * s.r)
    }
}

/// A 3x3 matrix within spectral-norm distance `r` of `c`, with `norm >= |c|_2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallMat {
    /// Center.
    pub c: Matrix3<f64>,
    /// An upper bound of `|c|_2`.
    pub norm: f64,
    /// Radius in the spectral norm.
    pub r: f64,
}

impl BallMat {
    /// The product with a vector ball.
    pub fn apply(&self, x: &Ball3) -> Ball3 {
        Ball3::new(self.c * x.c, self.norm * x.r + self.r * (x.n + x.r))
    }
}

/// An upper bound of the spectral norm: `min(|m|_F, sqrt(|m|_1 |m|_inf))`.
pub fn spectral_norm_bound(m: &Matrix3<f64>) -> f64 {
    let col_sum = (0..3).map(|j| m.column(j).abs().sum()).fold(0.0, f64::max);
    let row_sum = (0..3).map(|i| m.row(i).abs().sum()).fold(0.0, f64::max);
    m.norm().min((col_sum * row_sum).sqrt())
}
