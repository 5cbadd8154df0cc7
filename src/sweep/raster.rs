//! The polar disc of nominal orientations `(phi, theta)` sampled as a square image.
//!
//! Pixel `(col, row)`, 0-based, of a `P x P` raster (`P` odd) has its center at
//! `x = (col + 0.5 - P/2) * 2 theta_max / P`, `y = (P/2 - row - 0.5) * 2 theta_max / P`
//! (y up, so row 0 is the top), `theta = hypot(x, y)`, `phi = atan2(y, x)`; pixels with
//! `theta > theta_max` are outside the disc. The center pixel is `theta = 0`.
//! In image coordinates (Rerun's 2D space, pixel `(col, row)` spans `[col, col+1] x
//! [row, row+1]`) the point `(phi, theta)` is at `u = P/2 + x P / (2 theta_max)`,
//! `v = P/2 - y P / (2 theta_max)`.

/// A `P x P` raster of the disc `theta <= theta_max` (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Raster {
    /// `P`, odd.
    pub pixels: usize,
    /// Radius of the disc, radians.
    pub theta_max: f64,
}

impl Raster {
    /// Pixel size, radians of tilt.
    pub fn pitch(&self) -> f64 {
        2.0 * self.theta_max / self.pixels as f64
    }

    /// `(x, y)` of the pixel's center, radians.
    pub fn center_xy(&self, col: usize, row: usize) -> (f64, f64) {
        let half = self.pixels as f64 / 2.0;
        let x = (col as f64 + 0.5 - half) * self.pitch();
        let y = (half - row as f64 - 0.5) * self.pitch();
        (x, y)
    }

    /// `(phi, theta)` of the pixel's center, or `None` outside the disc.
    ///
    /// ```
    /// use rotacc::sweep::Raster;
    /// let r = Raster { pixels: 5, theta_max: 1.0 };
    /// assert_eq!(r.phi_theta(2, 2), Some((0.0, 0.0)));
    /// assert!(r.phi_theta(0, 0).is_none()); // corner: outside the disc
    /// ```
    pub fn phi_theta(&self, col: usize, row: usize) -> Option<(f64, f64)> {
        let (x, y) = self.center_xy(col, row);
        let theta = x.hypot(y);
        (theta <= self.theta_max).then(|| (y.atan2(x), theta))
    }

    /// `(phi, theta)` of pixel index `col + row * P`.
    pub fn phi_theta_at(&self, index: usize) -> Option<(f64, f64)> {
        self.phi_theta(index % self.pixels, index / self.pixels)
    }

    /// Continuous image coordinates `(u, v)` of the point `(phi, theta)`.
    pub fn image_coords(&self, phi: f64, theta: f64) -> (f64, f64) {
        let half = self.pixels as f64 / 2.0;
        let (s, c) = phi.sin_cos();
        (half + theta * c / self.pitch(), half - theta * s / self.pitch())
    }

    /// The pixel `(col, row)` containing `(phi, theta)`, if on the raster.
    pub fn pixel_of(&self, phi: f64, theta: f64) -> Option<(usize, usize)> {
        let (u, v) = self.image_coords(phi, theta);
        let p = self.pixels as f64;
        (u >= 0.0 && v >= 0.0 && u < p && v < p).then_some((u as usize, v as usize))
    }

    /// Number of pixels, `P^2`.
    pub fn len(&self) -> usize {
        self.pixels * self.pixels
    }

    /// Always false (`P >= 1`); for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        self.pixels == 0
    }
}
