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
    /// For certifying methods: what was proven of the pixel. `None` for methods that only
    /// sample the box.
    pub status: Option<Status>,
}

impl PixelMax {
    /// Both maxima proven to within the tolerance.
    pub fn is_certified(&self) -> bool {
        self.status == Some(Status::Certified)
    }
}

/// What a certifying method proved about a pixel's box of joint errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Status {
    /// Both gaps closed to the tolerance: `upper - value <= tol value` for alpha and beta.
    Certified,
    /// Some joint error of the box drives the robot from the nominal pose into a
    /// singularity: at `witness` (joint offsets, radians) the direct kinematics has no
    /// solution in the nominal's working mode, so the branch continuous from the nominal must
    /// meet a singularity on the way there. The errors have no finite worst case; the values
    /// are those attained elsewhere in the box.
    SingularInBox { witness: [f64; 3] },
    /// Neither: the gap stays open; the values are attained, the bounds proven.
    Unresolved,
}

impl Status {
    /// The witness of a singular-in-box pixel.
    pub fn witness(&self) -> Option<[f64; 3]> {
        match self {
            Status::SingularInBox { witness } => Some(*witness),
            _ => None,
        }
    }

    /// `"certified"`, `"singular_in_box"` or `"unresolved"`.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Certified => "certified",
            Status::SingularInBox { .. } => "singular_in_box",
            Status::Unresolved => "unresolved",
        }
    }
}

/// A way of maximising alpha and beta over the joint-error box of a nominal pose.
pub trait Maximizer: Sync {
    /// Short name, as given to `--method`.
    fn name(&self) -> &'static str;
    /// The maxima, or [`LeftAssemblyMode`] if any evaluated pose is singular.
    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode>;
}
