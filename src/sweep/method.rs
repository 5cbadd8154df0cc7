//! Maximising alpha and beta over the joint-error box of one nominal pose: the swappable
//! piece of the sweep ([`Maximizer`]) and what every method returns. The methods are
//! [`super::Grid`] and [`super::Corners`] (`grid.rs`) and [`super::Certified`] (`certified/`).

use super::joint_box::BoxLocation;
use super::nominal::{LeftAssemblyMode, Nominal};

/// The largest value of one measure over the box, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// The maximum, radians.
    pub value: f64,
    /// Joint offsets where it was reached, radians.
    pub offsets: [f64; 3],
    /// Where in the box that is.
    pub location: BoxLocation,
    /// A proven upper bound of the maximum over the box, radians; `None` for methods that
    /// only sample the box.
    pub upper: Option<f64>,
}

impl Extremum {
    /// `(upper - value) / value`, the relative gap, for methods with an upper bound.
    pub fn relative_gap(&self) -> Option<f64> {
        self.upper.map(|u| (u - self.value) / self.value)
    }
}

/// The maxima of alpha and beta over the box of one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelMax {
    /// Largest alpha.
    pub alpha: Extremum,
    /// Largest beta.
    pub beta: Extremum,
    /// Direct-kinematics evaluations spent.
    pub evaluations: u64,
    /// For certifying methods: whether both gaps were closed to the tolerance. `None` for
    /// methods that only sample the box.
    pub certified: Option<bool>,
}

/// A way of maximising alpha and beta over the joint-error box of a nominal pose.
pub trait Maximizer: Sync {
    /// Short name, as given to `--method`.
    fn name(&self) -> &'static str;
    /// The maxima, or [`LeftAssemblyMode`] if any evaluated pose is singular.
    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode>;
}
