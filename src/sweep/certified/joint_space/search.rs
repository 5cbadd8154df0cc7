//! Best-first branch and bound of one measure over the joint-error box, and the ascent that
//! polishes its attained value.
//!
//! Regions wait in a queue ordered by an upper bound: at first their parent's, or the
//! parent's linear model maximised over them, which most often shows a child below what is
//! attained elsewhere before it is enclosed. The region with the largest bound is analysed
//! (enclosed, bounded, settled or reduced: `Measure::analyse`) and, unless settled, put back
//! reduced or split in halves along its free axes. The search stops once the largest bound
//! is within `tol` of the largest value attained (relative, in radians): then that value is
//! certified. It gives up when its budget of regions is spent, or when it cannot be closing:
//! next to a singularity, where a region's enclosure fails or its bound stays far above what
//! is attained, more regions would be spent in vain.

use super::cache::EnclosureCache;
use super::enclosure::Enclosure;
use super::measure::{Analysis, Measure};
use super::recycle;
use super::refine::refine;
use crate::sweep::certified::margin::{MARGIN, at_least};
use crate::sweep::certified::pixel::Sampler;
use crate::sweep::certified::region::{ByUpper, Region};
use crate::sweep::nominal::LeftAssemblyMode;
use std::cell::Cell;
use std::collections::BinaryHeap;

/// A search that could enclose neither the whole box nor any of its eight halves (the first
/// regions it analyses) gives up.
const BOX_AND_HALVES: usize = 1 + 8;
/// A region whose norm bounds are more than this share of the attained value above it is
/// split rather than refined: the finer bounds rarely settle such a region either.
const REFINE_WITHIN: f64 = 0.1;

/// The result of one measure's search, in the measure's units: `lower` attained at `at`,
/// `upper` proven; `converged` where `upper` is within the tolerance of `lower`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bracket {
    pub lower: f64,
    pub at: [f64; 3],
    pub upper: f64,
    pub converged: bool,
}

/// What a search may spend and must reach.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Goal {
    /// Largest number of regions analysed.
    pub budget: usize,
    /// Relative gap, in radians, at which the attained value is certified.
    pub tol: f64,
    /// A value already attained elsewhere: the search may stop once its bound is below it.
    pub floor: f64,
}

/// Maximises `measure` over the box of `px`, from the whole box's enclosure `root` (`None`
/// where that fails), sharing enclosures through `cache`; it stops, unconverged, once a
/// sample proves the box to hold a singularity ([`Sampler::witness`]).
pub(crate) fn search<M: Measure>(
    px: &Sampler,
    cache: &mut EnclosureCache,
    root: Option<&Enclosure>,
    measure: &M,
    goal: Goal,
) -> Bracket {
    let full = Region::whole(px.eps());
    // Most pixels are settled exactly on the whole box: no queue for them.
    if let Some(Ok(a)) = root.map(|e| measure.analyse(px, e, &full, f64::NEG_INFINITY))
        && a.exact
    {
        return Bracket { lower: a.lower, at: a.at, upper: a.lower, converged: true };
    }
    let mut b = BranchAndBound::new(px, root, measure, goal);
    b.open.push(f64::INFINITY, full);
    while let Some((top_upper, top_index, top_region)) = b.open.pop() {
        // A witness of a singularity in the box ends every search: there is no finite maximum.
        let witnessed = px.witness().is_some();
        if witnessed || b.done(top_upper, b.best.lower) || b.analysed >= goal.budget || b.gave_up() {
            b.open.restore(top_upper, top_index);
            break;
        }
        b.analysed += 1;
        match b.analyse(cache, &top_region, top_upper) {
            Some(Ok(a)) => b.keep(a, top_upper, top_index, &top_region),
            // Too close to a singularity to be bounded at this size: split, keeping the bound.
            _ => top_region.split().for_each(|region| b.open.push(top_upper, region)),
        }
    }
    b.finish()
}

/// The state of one search.
struct BranchAndBound<'a, M> {
    px: &'a Sampler<'a>,
    root: Option<&'a Enclosure>,
    measure: &'a M,
    goal: Goal,
    open: Queue,
    best: Bracket,
    analysed: usize,
    enclosed: usize,
    /// The last attained value, its threshold `radians(attained) (1 + tol)` and that
    /// threshold's image under `own_units`: `radians` (an arcsine for the tilt) is then
    /// evaluated only for bounds within `MARGIN` of the threshold.
    limit: Cell<(f64, f64, f64)>,
}

impl<'a, M: Measure> BranchAndBound<'a, M> {
    fn new(px: &'a Sampler<'a>, root: Option<&'a Enclosure>, measure: &'a M, goal: Goal) -> Self {
        BranchAndBound {
            px,
            root,
            measure,
            goal,
            open: Queue::new(),
            best: Bracket { lower: f64::NEG_INFINITY, at: [0.0; 3], upper: f64::INFINITY, converged: false },
            analysed: 0,
            enclosed: 0,
            limit: Cell::new((f64::NAN, f64::NAN, f64::NAN)),
        }
    }

    /// `(radians(attained) (1 + tol), its image in the measure's units)`.
    fn threshold(&self, attained: f64) -> (f64, f64) {
        let (key, rad, value) = self.limit.get();
        if key == attained {
            return (rad, value);
        }
        let rad = self.measure.radians(attained) * (1.0 + self.goal.tol);
        let value = self.measure.own_units(rad);
        self.limit.set((attained, rad, value));
        (rad, value)
    }

    /// Whether a bound `upper` is within the tolerance of the attained `lower` (or the floor).
    fn done(&self, upper: f64, lower: f64) -> bool {
        let (rad, value) = self.threshold(lower.max(self.goal.floor));
        if value.is_finite() {
            let slack = MARGIN * value.abs();
            if upper <= value - slack {
                return true;
            }
            if upper > value + slack {
                return false;
            }
        }
        self.measure.radians(upper) <= rad
    }

    /// Whether the search cannot be closing: none of the box and its eight halves could be
    /// enclosed (the box is too large for its distance to a singularity).
    fn gave_up(&self) -> bool {
        self.analysed == BOX_AND_HALVES && self.enclosed == 0
    }

    /// The bound at or below which a region needs no more than its bound: just inside the
    /// threshold, so that rounding through `radians` cannot undo `done` for it.
    fn prune(&self) -> f64 {
        let attained = self.best.lower.max(self.goal.floor);
        if attained.is_finite() && attained > 0.0 {
            self.threshold(attained).1 * (1.0 - MARGIN)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// The analysis of `region` (the root's enclosure for the whole box), with norm bounds
    /// first and the finer ones where those settle nothing but come close; `None` where it
    /// cannot be enclosed.
    fn analyse(
        &self,
        cache: &mut EnclosureCache,
        region: &Region,
        top_upper: f64,
    ) -> Option<Result<Analysis, LeftAssemblyMode>> {
        let prune = self.prune();
        let analyse = |e: &Enclosure| self.measure.analyse(self.px, e, region, prune);
        if self.analysed == 1 {
            return self.root.map(analyse);
        }
        cache.with(self.px, region, |e, refined| match analyse(e)? {
            a if *refined || a.exact || self.done(a.upper.min(top_upper), self.best.lower.max(a.lower)) => Ok(a),
            a if {
                let attained = self.best.lower.max(a.lower).max(self.goal.floor);
                a.upper.min(top_upper) - attained > REFINE_WITHIN * attained.abs()
            } =>
            {
                Ok(a)
            }
            _ => {
                refine(self.px.n, e);
                *refined = true;
                analyse(e)
            }
        })
    }

    /// Takes what the analysis of the region popped as `top_index` attained, and puts the
    /// region back unless settled: whole where its bound is within the tolerance, reduced,
    /// or split with each child under its parent's model.
    fn keep(&mut self, a: Analysis, top_upper: f64, top_index: u32, region: &Region) {
        self.enclosed += 1;
        if a.lower > self.best.lower {
            self.best.lower = a.lower;
            self.best.at = a.at;
        }
        if a.exact {
            return;
        }
        let upper = a.upper.min(top_upper);
        if self.done(upper, self.best.lower) {
            // Kept whole: its bound stays part of the answer.
            self.open.restore(upper, top_index);
        } else if a.reduced != *region {
            self.open.push(upper, a.reduced);
        } else {
            for child in region.split() {
                let bound = a.model.map_or(upper, |m| m.bound(&child).min(upper));
                self.open.push(bound, child);
            }
        }
    }

    /// The bracket: the largest bound still open (if any) against the attained value (the
    /// regions settled exactly attain at most that value). Where the gap is not closed, the
    /// attained value is raised to the corners' (the grid's ends), which the bound holds.
    fn finish(mut self) -> Bracket {
        let best = self.best;
        let Some(top_upper) = self.open.peek_upper() else {
            return Bracket { upper: best.lower, converged: true, ..best };
        };
        if self.done(top_upper, best.lower) {
            return Bracket { upper: top_upper.max(best.lower), converged: true, ..best };
        }
        for sample in self.px.solved_corners() {
            let v = self.measure.value(&sample);
            if v > self.best.lower {
                self.best.lower = v;
                self.best.at = sample.offsets;
            }
        }
        Bracket { upper: at_least(top_upper.max(best.lower), self.best.lower), converged: false, ..self.best }
    }
}

/// Follows the measure uphill from `start` inside the box `[-eps, eps]^3` (pattern search
/// along the axes, clamped to the faces, halving the step): the attained lower bound of a
/// search whose maximum was not proven at a vertex. With `curvature` bounding the second
/// derivative along the axes, a point no lower than its two neighbours `h` away along an
/// axis is within `curvature h^2` of the largest value between them, so the ascent stops
/// once that is below `ASCENT_GAIN` of the value (and at `ASCENT_LAST_STEP eps` at the latest).
pub(crate) fn ascend<M: Measure>(px: &Sampler, start: Bracket, measure: &M, curvature: f64) -> Bracket {
    let eps = px.eps();
    let (mut at, mut best) = (start.at, start.lower);
    let mut h = eps * ASCENT_FIRST_STEP;
    while h > eps * ASCENT_LAST_STEP && curvature * h * h > ASCENT_GAIN * best.abs() {
        let mut moved = false;
        for j in 0..3 {
            for dir in [1.0, -1.0] {
                let mut p = at;
                p[j] = (p[j] + dir * h).clamp(-eps, eps);
                if p[j] == at[j] {
                    continue;
                }
                if let Ok(c) = px.sample(p) {
                    let v = measure.value(&c);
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
    Bracket { lower: best, at, upper: at_least(start.upper, best), ..start }
}

/// The ascent's first step, its last, and the relative gain below which it stops, as
/// fractions of `eps` and of the value: the gain far below any tolerance the CLI takes.
const ASCENT_FIRST_STEP: f64 = 1.0 / 8.0;
const ASCENT_LAST_STEP: f64 = 1e-7;
const ASCENT_GAIN: f64 = 1e-13;

/// The regions of a search waiting to be analysed, largest bound first. The heap moves only
/// bounds and indices into [`Queue::regions`]; the regions stay where they were stored. Both buffers are kept per
/// thread from one search to the next (`recycle.rs`).
struct Queue {
    heap: BinaryHeap<ByUpper<u32>>,
    regions: Vec<Region>,
}

type Buffers = (BinaryHeap<ByUpper<u32>>, Vec<Region>);
thread_local!(static SPARE: Cell<Option<Buffers>> = const { Cell::new(None) });

impl Queue {
    /// An empty queue, on this thread's spare buffers if it has them.
    fn new() -> Self {
        let (heap, regions) = recycle::take(&SPARE);
        Queue { heap, regions }
    }

    fn push(&mut self, upper: f64, region: Region) {
        self.regions.push(region);
        self.heap.push(ByUpper { upper, item: (self.regions.len() - 1) as u32 });
    }

    /// Puts back a region just popped, under the bound `upper`.
    fn restore(&mut self, upper: f64, index: u32) {
        self.heap.push(ByUpper { upper, item: index });
    }

    fn pop(&mut self) -> Option<(f64, u32, Region)> {
        self.heap.pop().map(|o| (o.upper, o.item, self.regions[o.item as usize]))
    }

    /// The largest bound still waiting.
    fn peek_upper(&self) -> Option<f64> {
        self.heap.peek().map(|o| o.upper)
    }
}

impl Drop for Queue {
    fn drop(&mut self) {
        let (mut heap, mut regions) = (std::mem::take(&mut self.heap), std::mem::take(&mut self.regions));
        heap.clear();
        regions.clear();
        recycle::give_back(&SPARE, (heap, regions));
    }
}
