//! The certified method: the largest alpha and beta over the joint-error box, each with a
//! proven upper bound beside the value attained. A pixel is certified where both gaps
//! `upper - lower` are at most `tol * lower`. `docs/method.md` explains the method whole.
//!
//! A pixel of the Agile Eye goes through four stages, each settling what it can:
//!
//! 1. `taylor/`: a second-order Taylor model of the DK at the nominal pose, over the whole
//!    box, with proven remainders: where both maxima are proven at vertices, two DK solves.
//! 2. `joint_space/whole_box.rs`: the whole box's enclosure by continuation (`enclosure.rs`,
//!    `refine.rs`) and the per-measure analyses (`tilt.rs`, `twist.rs`), which settle most of
//!    the rest.
//! 3. `joint_space/search.rs`: best-first branch and bound of each measure (the tilt, then the
//!    twist up and down) on regions of the box (`region.rs`), bounded by their parents' linear
//!    models (`model.rs`) and by their own enclosures, shared through `cache.rs`.
//! 4. `branch_bound/`: where those searches stop short, next to the singular curves, the
//!    best-first branch and bound of the goals (`goal.rs`) on second-order Taylor models
//!    (`models/`) of the closed-form DK (`closed_form.rs`), which need no continuation and
//!    hold however near a leg is to its singularity.
//!
//! A pixel of any other robot goes through stage 1, then stage 4 on models of the DK's branch
//! followed from the nominal, each region's branch proven by a contraction (`implicit/`: balls,
//! and boxes oriented by the Jacobian's near-null direction; witnesses of singularities in the
//! box, `implicit/crossing.rs`).
//!
//! Every stage samples the DK through `pixel.rs` (the sweep's own solve, so that every
//! method sees the same bits and calls the same pixels singular) and proves its inequalities
//! with the margin of `margin.rs`. Dependencies run one way: this module uses the stages,
//! the stages use the analyses, and those the enclosures, regions and samples.

mod branch_bound;
mod closed_form;
mod implicit;
mod joint_space;
mod margin;
mod models;
mod pixel;
mod region;
mod taylor;

use super::grid::Grid;
use super::method::{Maximizer, PixelMax, Status};
use super::nominal::{LeftAssemblyMode, Nominal};
use crate::sweep::joint_box::vertex_index;
use branch_bound::goal::Attained;
use joint_space::cache::EnclosureCache;
use joint_space::enclosure::Enclosure;
use joint_space::measure::Measure;
use joint_space::search::{Bracket, Goal, ascend, search};
use joint_space::tilt::Tilt;
use joint_space::twist::Twist;
use joint_space::whole_box::{WholeBox, settle_whole_box};
use margin::at_least;
pub use margin::contradictions;
use pixel::Sampler;
use region::Region;

/// `--method certified`: proven maxima to a relative tolerance.
#[derive(Clone, Copy, Debug)]
pub struct Certified {
    /// Relative gap `(upper - lower) / lower` to reach.
    pub tol: f64,
    /// Largest number of regions analysed per measure and pixel.
    pub budget: usize,
}

impl Certified {
    /// The default relative gap, `--tol`.
    pub const DEFAULT_TOL: f64 = 1e-4;
    /// The default limit on regions per measure and pixel, `--budget`: far above what the
    /// closed-form stage's hardest goal takes in the default sweeps at eps = 0.01 and 0.1 deg
    /// (docs/benchmarks.md).
    pub const DEFAULT_BUDGET: u32 = 65536;
}

impl Default for Certified {
    fn default() -> Self {
        Certified { tol: Self::DEFAULT_TOL, budget: Self::DEFAULT_BUDGET as usize }
    }
}

impl Maximizer for Certified {
    fn name(&self) -> &'static str {
        "certified"
    }

    fn maximize(&self, n: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        let px = Sampler::new(n);
        let mut pixel = match &n.general {
            Some(g) => general_pixel(&px, g, self.tol, self.budget),
            None => self.closed_form_pixel(&px),
        };
        margin::add_rounding(&mut pixel, n.eps, n.leg_product);
        Ok(pixel)
    }
}

/// Whether the certified method settles the pixel of `n` on the whole box, both measures'
/// maxima proven at vertices without bisection (by the Taylor model or the whole box's
/// enclosure).
pub fn settled_on_whole_box(n: &Nominal) -> bool {
    let px = Sampler::new(n);
    taylor::settle(&px).is_some() || matches!(settle_whole_box(&px), WholeBox::Settled(_))
}

impl Certified {
    /// A pixel of the Agile Eye: stage 1, else stage 2, else stages 3 and 4.
    fn closed_form_pixel(&self, px: &Sampler) -> PixelMax {
        if let Some(pixel) = taylor::settle(px) {
            return pixel;
        }
        match settle_whole_box(px) {
            WholeBox::Settled(pixel) => pixel,
            WholeBox::Open(root) => self.search_pixel(px, root.as_ref()),
        }
    }

    /// The branch and bound of each measure, from the whole box's enclosure `root`. The box's
    /// corners are solved first: one that proves a singularity in the box settles the status,
    /// as does a sample of the searches that does. Where the joint-space searches do not
    /// close within [`JOINT_BUDGET`] regions (or not even an eighth of the box can be enclosed,
    /// where they do not start), the closed-form stage settles the pixel from what they
    /// attained.
    fn search_pixel(&self, px: &Sampler, root: Option<&Enclosure>) -> PixelMax {
        // Solved for the witness they may be; the searches and the statuses reuse them.
        px.solved_corners().for_each(drop);
        if let Some(witness) = px.witness() {
            return singular_in_box(px, witness);
        }
        let mut cache = EnclosureCache::default();
        let goal = |budget: usize, floor: f64| Goal { budget, tol: self.tol, floor };
        // Where not even an eighth of the box can be enclosed, the closed-form stage takes the
        // pixel whole: the joint-space searches would not get far.
        // (Through the cache, where the searches find it again among the box's halves.)
        let eighth = Region { c: [px.eps() / 2.0; 3], r: [px.eps() / 2.0; 3] };
        let searchable = root.is_some() || cache.with(px, &eighth, |_, _| ()).is_some();
        let joint_budget = if searchable { self.budget.min(JOINT_BUDGET) } else { 0 };
        let budget_after = |b: &Bracket| if b.converged { joint_budget } else { 1 };
        let a = polish(px, root, search(px, &mut cache, root, &Tilt, goal(joint_budget, f64::NEG_INFINITY)), &Tilt);
        let budget = budget_after(&a);
        let plus =
            polish(px, root, search(px, &mut cache, root, &Twist::UP, goal(budget, f64::NEG_INFINITY)), &Twist::UP);
        let minus = search(px, &mut cache, root, &Twist::DOWN, goal(budget.min(budget_after(&plus)), plus.lower));
        if let Some(witness) = px.witness() {
            return singular_in_box(px, witness);
        }
        // Twisting the other way matters only if it can beat the first way.
        let minus = if minus.upper > plus.lower { polish(px, root, minus, &Twist::DOWN) } else { minus };
        let beta = if minus.lower > plus.lower { minus } else { plus };
        let beta_upper = at_least(plus.upper.max(minus.upper), beta.lower);
        let beta_converged = beta_upper <= beta.lower * (1.0 + self.tol);
        // Where nothing was attained (every sample failed), the nominal's zero.
        let alpha_at = if a.lower.is_finite() { a.at } else { [0.0; 3] };
        let alpha_lower = px.sample(alpha_at).map_or(0.0, |s| s.alpha());
        let alpha_upper = if a.upper <= a.lower { alpha_lower } else { at_least(Tilt.radians(a.upper), alpha_lower) };
        let (alpha, beta) = ((alpha_lower, alpha_at, alpha_upper), (beta.lower.max(0.0), beta.at, beta_upper));
        if a.converged && beta_converged {
            return px.result(alpha, beta, Status::Certified);
        }
        let attained = |(value, at, _): (f64, [f64; 3], f64)| Attained { value, at };
        if let Some(s) = closed_form::settle(px, attained(alpha), attained(beta), self.tol, self.budget) {
            return px.result(uphill(px, root, s.alpha, true), uphill(px, root, s.beta, false), Status::Certified);
        }
        if let Some(witness) = px.witness() {
            return singular_in_box(px, witness);
        }
        unresolved(px, alpha, beta)
    }
}

/// A pixel of a robot other than the Agile Eye (`implicit/`): certified; singular in the box
/// where a witness proves it (no finite maximum); unresolved otherwise. Its values are the
/// largest the implicit stage attained, every one a sample proven on the branch followed from
/// the nominal (the nominal's zero where the stage could not start), never a sample solved
/// alone, which may land on another assembly mode of the working mode.
fn general_pixel(px: &Sampler, g: &crate::sweep::nominal::GeneralLegs, tol: f64, budget: usize) -> PixelMax {
    if let Some(pixel) = taylor::settle(px) {
        return pixel;
    }
    let settled = implicit::settle(px, g, tol, budget);
    if let Some(pixel) = settled.filter(PixelMax::is_certified) {
        return pixel;
    }
    let attained = |e: &crate::sweep::Extremum| (e.value, e.offsets, e.upper.unwrap_or(f64::INFINITY));
    let nominal = (0.0, [0.0; 3], f64::INFINITY);
    let (alpha, beta) = settled.map_or((nominal, nominal), |p| (attained(&p.alpha), attained(&p.beta)));
    match implicit::crossing::witness(px, g) {
        Some(witness) => {
            let unbounded = |(value, at, _): (f64, [f64; 3], f64)| (value, at, f64::INFINITY);
            px.result(unbounded(alpha), unbounded(beta), Status::SingularInBox { witness })
        }
        None => px.result(alpha, beta, Status::Unresolved),
    }
}

/// A pixel whose box holds a singularity: no finite maximum (upper bounds infinite); the
/// values are the largest over the box's corners that could be solved (the nominal's zero
/// where none could), raised to the grid's.
fn singular_in_box(px: &Sampler, witness: [f64; 3]) -> PixelMax {
    let (mut alpha, mut beta) = ((0.0, [0.0; 3], f64::INFINITY), (0.0, [0.0; 3], f64::INFINITY));
    for sample in px.solved_corners() {
        if sample.alpha() > alpha.0 {
            alpha = (sample.alpha(), sample.offsets, f64::INFINITY);
        }
        if sample.tau().abs() > beta.0 {
            beta = (sample.tau().abs(), sample.offsets, f64::INFINITY);
        }
    }
    raised_to_grid(px, px.result(alpha, beta, Status::SingularInBox { witness }))
}

/// A pixel whose gaps stay open, its values raised to the grid's.
fn unresolved(px: &Sampler, alpha: (f64, [f64; 3], f64), beta: (f64, [f64; 3], f64)) -> PixelMax {
    raised_to_grid(px, px.result(alpha, beta, Status::Unresolved))
}

/// A pixel of the Agile Eye not certified, its values raised where the paper's grid
/// (`GRID_FLOOR` samples per joint) solves every sample to the grid's maxima: so that no map is
/// below the paper's method. (Where some sample fails, the grid has no value for the pixel.)
/// The closed form's sample in the working mode is the branch wherever it solves.
fn raised_to_grid(px: &Sampler, mut pixel: PixelMax) -> PixelMax {
    if let Ok(grid) = (Grid { samples: GRID_FLOOR }).maximize(px.n) {
        for (own, grid) in [(&mut pixel.alpha, grid.alpha), (&mut pixel.beta, grid.beta)] {
            if grid.value > own.value {
                (own.value, own.offsets, own.location) = (grid.value, grid.offsets, grid.location);
            }
        }
        pixel.evaluations += grid.evaluations;
    }
    pixel
}

/// Samples per joint of the grid an unresolved pixel is never below: the paper's.
const GRID_FLOOR: usize = 11;

/// Regions per measure the joint-space searches may spend before the closed-form stage takes
/// over (at most `--budget`): enough for nearly every pixel whose box (or an eighth of it) can
/// be enclosed, where those searches prove their maxima at vertices exactly and cheaply; the
/// closed form settles the rest, next to the singular curves, in fewer regions than they would.
const JOINT_BUDGET: usize = 256;

/// A measure settled by the closed-form stage, `(value, offsets, upper)` in radians, its
/// value raised uphill by [`polish`] where it was attained off the box's corners (where it is
/// a corner's, no sample of the box beats it by more than the tolerance): alpha in its own
/// units, `sin alpha`; beta as the twist the way its sign points.
fn uphill(px: &Sampler, root: Option<&Enclosure>, m: (f64, [f64; 3], f64), is_tilt: bool) -> (f64, [f64; 3], f64) {
    let (value, at, upper) = m;
    let Ok(s) = px.sample(at) else { return m };
    if vertex_index(px.eps(), &at).is_some() || !(upper > value) {
        return m;
    }
    let (value, at) = if is_tilt {
        let b = polish(
            px,
            root,
            Bracket { lower: Tilt.value(&s), at, upper: Tilt.own_units(upper), converged: true },
            &Tilt,
        );
        (px.sample(b.at).map_or(value, |s| s.alpha()), b.at)
    } else {
        let way = if s.tau() >= 0.0 { Twist::UP } else { Twist::DOWN };
        let b = polish(px, root, Bracket { lower: way.value(&s), at, upper, converged: true }, &way);
        (b.lower, b.at)
    };
    (value, at, at_least(upper, value))
}

/// Where a search closed its gap but did not prove its maximum at a point, its attained
/// value is raised uphill, so that it is never below any sample of the box near it (the
/// grid's, say); the ascent's steps follow the curvature bound of the whole box's enclosure
/// (where there is none, it runs to its finest step).
fn polish<M: Measure>(px: &Sampler, root: Option<&Enclosure>, b: Bracket, measure: &M) -> Bracket {
    let curvature = root.map_or(f64::INFINITY, |e| measure.curvature(e, b.lower));
    if b.converged && b.upper > b.lower { ascend(px, b, measure, curvature) } else { b }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WorkingMode;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;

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
                let tt = TiltTorsion::new(phi, theta, f64::to_radians(sigma));
                let Some(n) = nominal_at(tt, eps_deg.to_radians(), WorkingMode::HOME) else { continue };
                let Some(model) = taylor::settle(&Sampler::new(&n)) else { continue };
                let px = Sampler::new(&n);
                let other = match settle_whole_box(&px) {
                    WholeBox::Settled(p) => p,
                    WholeBox::Open(root) => m.search_pixel(&px, root.as_ref()),
                };
                if !other.is_certified() {
                    continue;
                }
                for (t, o) in [(model.alpha, other.alpha), (model.beta, other.beta)] {
                    assert_eq!(t.upper, Some(t.value), "the model proves its maxima exactly");
                    let upper = o.upper.unwrap();
                    if upper == o.value {
                        // The same value; where two vertices tie exactly, perhaps at the other.
                        let same = t.value == o.value || (t.value - o.value).abs() <= 1e-15 * o.value;
                        assert!(same, "pixel {i} at sigma {sigma}: {t:?} against {o:?}");
                        exact += 1;
                    } else {
                        let inside = o.value <= t.value * (1.0 + 1e-12) && t.value <= upper * (1.0 + 1e-12);
                        assert!(inside, "pixel {i} at sigma {sigma}: {t:?} against {o:?}");
                        bracketed += 1;
                    }
                }
            }
        }
        assert!(exact > 3000 && bracketed > 0, "{exact} exact, {bracketed} bracketed");
    }
}
