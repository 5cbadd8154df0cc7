//! Designs side by side: the figures of several robots swept on the same slices, each over the
//! common disc (the pixels valid for every design), so that they compare like with like.

use super::{Pixel, Slice};
use serde::Serialize;

/// The largest and the mean of a measure over the common disc, degrees (`null` where it is
/// empty).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Figures {
    pub max: Option<f64>,
    pub mean: Option<f64>,
}

/// One design's figures on one slice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSlice {
    pub sigma_deg: i64,
    /// Pixels valid for every design of the sweep: those the figures are over.
    pub common_pixels: usize,
    pub alpha_max_deg: Figures,
    pub beta_max_deg: Figures,
    /// This design's own pixels: reachable ones (every pixel of the disc it reaches), valid,
    /// singular and unreachable.
    pub reachable: usize,
    pub valid: usize,
    pub singular: usize,
    pub unreachable: usize,
}

/// What the comparison of designs keeps of a slice: each pixel's outcome and, where valid, its
/// two maxima (radians), a sixth of the slice's size or less.
#[derive(Clone, Debug, PartialEq)]
pub struct KeptSlice {
    pub sigma_deg: i64,
    pub pixels: Vec<Kept>,
}

/// One pixel of a [`KeptSlice`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kept {
    Outside,
    Singular,
    Unreachable,
    /// `(alpha, beta)`, radians.
    Valid(f64, f64),
}

impl KeptSlice {
    pub fn of(slice: &Slice) -> Self {
        let pixels = slice
            .pixels
            .iter()
            .map(|p| match p {
                Pixel::Outside => Kept::Outside,
                Pixel::Singular => Kept::Singular,
                Pixel::Unreachable => Kept::Unreachable,
                Pixel::Valid(m) => Kept::Valid(m.alpha.value, m.beta.value),
            })
            .collect();
        KeptSlice { sigma_deg: slice.sigma_deg, pixels }
    }
}

/// The figures of each design (`slices[d][k]`: design `d`, slice `k`, the same slices in the
/// same order for every design) over each slice's common disc.
pub fn compare_designs(slices: &[Vec<KeptSlice>]) -> Vec<Vec<DesignSlice>> {
    let Some(first) = slices.first() else { return Vec::new() };
    (0..first.len())
        .map(|k| {
            let n = first[k].pixels.len();
            let common: Vec<bool> =
                (0..n).map(|i| slices.iter().all(|d| matches!(d[k].pixels[i], Kept::Valid(..)))).collect();
            slices.iter().map(|d| design_slice(&d[k], &common)).collect::<Vec<_>>()
        })
        .fold(vec![Vec::new(); slices.len()], |mut by_design, per_slice| {
            for (d, s) in per_slice.into_iter().enumerate() {
                by_design[d].push(s);
            }
            by_design
        })
}

fn design_slice(slice: &KeptSlice, common: &[bool]) -> DesignSlice {
    let count = |f: fn(&Kept) -> bool| slice.pixels.iter().filter(|p| f(p)).count();
    let figures = |f: fn((f64, f64)) -> f64| {
        let values: Vec<f64> = slice
            .pixels
            .iter()
            .zip(common)
            .filter_map(|(p, &c)| match *p {
                Kept::Valid(a, b) if c => Some(f((a, b)).to_degrees()),
                _ => None,
            })
            .collect();
        let max = values.iter().copied().fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        let mean = (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64);
        Figures { max, mean }
    };
    let valid = count(|p| matches!(p, Kept::Valid(..)));
    let singular = count(|p| matches!(p, Kept::Singular));
    DesignSlice {
        sigma_deg: slice.sigma_deg,
        common_pixels: common.iter().filter(|&&c| c).count(),
        alpha_max_deg: figures(|(alpha, _)| alpha),
        beta_max_deg: figures(|(_, beta)| beta),
        reachable: valid + singular,
        valid,
        singular,
        unreachable: count(|p| matches!(p, Kept::Unreachable)),
    }
}

/// A design's key, as the recording's subtrees and the check that designs are distinct name
/// it: its name with every character other than a letter, a digit, `-` and `_` replaced by `_`.
pub fn design_key(name: &str) -> String {
    name.chars().map(|c| if c.is_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}
