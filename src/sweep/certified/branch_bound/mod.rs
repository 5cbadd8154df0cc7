//! Best-first branch and bound over regions of the joint-error box: the driver of stage 4, for
//! the Agile Eye (`closed_form.rs`, models of the closed-form DK) and for any other robot
//! (`implicit/`, models of the branch proven by a contraction).
//!
//! Regions wait in a queue ordered by an upper bound of the goal over them (their parent's at
//! first). The region with the largest bound is analysed by the stage ([`Stage::analyse`]):
//! closed where its model's bound is at most the limit (the attained value raised by the
//! tolerance), else split into parts queued under their own bounds. The search closes once the
//! largest bound left is at most the limit, with the largest bound of the regions closed on the
//! way: that bounds the goal over the whole box. It gives up when its budget of regions is
//! spent or when the stage does (a region that can be neither modelled nor split further).

pub(crate) mod goal;

use super::region::{ByUpper, Region};
use std::collections::BinaryHeap;

/// A region narrower than this share of `eps` on every axis that still cannot be modelled ends
/// the search.
pub(super) const SMALLEST: f64 = 1.0 / 4096.0;

/// A queued region with what its stage keeps of where it came from.
pub(super) struct Queued<T> {
    pub region: Region,
    pub item: T,
}

/// The regions waiting, largest bound first.
pub(super) struct Open<T>(BinaryHeap<ByUpper<Queued<T>>>);

impl<T> Open<T> {
    /// Queues `region` under `upper`.
    pub fn push(&mut self, upper: f64, region: Region, item: T) {
        self.0.push(ByUpper { upper, item: Queued { region, item } });
    }

    /// Queues the halves of `region` under its own bound `upper`, each with `item()`.
    pub fn split(&mut self, region: &Region, upper: f64, item: impl Fn() -> T) {
        self.0.extend(region.split().map(|region| ByUpper { upper, item: Queued { region, item: item() } }));
    }
}

/// A stage that bounds a goal over regions.
pub(super) trait Stage {
    /// What a queued region keeps of where it came from.
    type Item;

    /// The value at or below which a region's bound closes it: the attained value raised by the
    /// tolerance.
    fn limit(&self) -> f64;

    /// Analyses `region` (queued under `upper`): the largest bound of what it closes (negative
    /// infinity for none), its open parts queued on `open`; `None` where the search gives up.
    fn analyse(&mut self, region: Region, item: Self::Item, upper: f64, open: &mut Open<Self::Item>) -> Option<f64>;
}

/// Maximises the goal of `stage` over `whole`, best first, within `budget` regions: the largest
/// bound left where the search closes, `None` where it does not.
pub(super) fn maximize<S: Stage>(stage: &mut S, whole: Region, item: S::Item, budget: usize) -> Option<f64> {
    let mut open = Open(BinaryHeap::from([ByUpper { upper: f64::INFINITY, item: Queued { region: whole, item } }]));
    let mut left = f64::NEG_INFINITY;
    for _ in 0..budget {
        let Some(ByUpper { upper, item: Queued { region, item } }) = open.0.pop() else { return Some(left) };
        if upper <= stage.limit() {
            return Some(left.max(upper));
        }
        left = left.max(stage.analyse(region, item, upper, &mut open)?);
    }
    None
}
