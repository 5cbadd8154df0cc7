//! The enclosures of a pixel's regions, shared by its three searches (the tilt, then the
//! twist up and down), which next to singularities analyse many of the same regions.
//!
//! An open-addressing table of indices into the stored enclosures, keyed by the region's
//! bits (regions are dyadic boxes, so equal regions have equal bits), with the failure kept
//! where a region could not be enclosed. The buffers are kept per thread from one pixel to
//! the next (`recycle.rs`).

use super::enclosure::{Enclosure, enclose};
use super::recycle;
use crate::sweep::certified::pixel::Sampler;
use crate::sweep::certified::region::Region;
use std::cell::Cell;

/// The enclosures of one pixel's regions.
#[derive(Default)]
pub(crate) struct EnclosureCache {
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

type Buffers = (Vec<u32>, Vec<CacheEntry>);
// The buffers, not the cache: a cache kept here would put itself back while the thread's
// locals are destroyed.
thread_local!(static SPARE: Cell<Option<Buffers>> = const { Cell::new(None) });

impl EnclosureCache {
    /// Slots of the table: a power of two, twice [`Self::CAPACITY`] so that probes stay short.
    const SLOTS: usize = 1024;
    /// Beyond this many entries, regions are enclosed without being kept.
    const CAPACITY: usize = Self::SLOTS / 2;

    /// `f` on the enclosure of `region` and whether it has been refined (`f` may refine it
    /// and say so), from the cache where another search has already enclosed it; `None`
    /// where the region cannot be enclosed.
    pub fn with<T>(
        &mut self,
        px: &Sampler,
        region: &Region,
        f: impl FnOnce(&mut Enclosure, &mut bool) -> T,
    ) -> Option<T> {
        let slot = self.slot(region);
        let index = match self.slots[slot] {
            0 => {
                let fresh = enclose(px, region).ok();
                if self.entries.len() >= Self::CAPACITY {
                    let mut refined = false;
                    return fresh.map(|mut e| f(&mut e, &mut refined));
                }
                self.entries.push(CacheEntry { region: *region, enclosure: fresh, refined: false, slot });
                self.slots[slot] = self.entries.len() as u32;
                self.entries.len() - 1
            }
            i => i as usize - 1,
        };
        let CacheEntry { enclosure, refined, .. } = &mut self.entries[index];
        enclosure.as_mut().map(|e| f(e, refined))
    }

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
            (self.slots, self.entries) = recycle::take(&SPARE);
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
        recycle::give_back(&SPARE, (slots, entries));
    }
}
