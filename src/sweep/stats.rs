//! Per-slice statistics of the maps: what the summary JSON and the recording report.

use super::{BoxLocation, Extremum, Pixel, Slice};
use serde::Serialize;

/// `max`, `mean` and `median` of one map over the valid pixels, degrees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Distribution {
    pub max: f64,
    pub mean: f64,
    pub median: f64,
}

impl Distribution {
    /// Of `values` (sorted in place); all NaN when empty.
    fn of(values: &mut [f64]) -> Self {
        if values.is_empty() {
            return Distribution { max: f64::NAN, mean: f64::NAN, median: f64::NAN };
        }
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let median = if n % 2 == 1 { values[n / 2] } else { 0.5 * (values[n / 2 - 1] + values[n / 2]) };
        Distribution { max: values[n - 1], mean: values.iter().sum::<f64>() / n as f64, median }
    }
}

/// The worst pixel of one measure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// Nominal T&T angles `[phi, theta, sigma]`, degrees; sigma is the slice's key, whole
    /// degrees exactly, and is written as an integer.
    #[serde(serialize_with = "tt_with_whole_sigma")]
    pub tt_deg: [f64; 3],
    /// Pixel index `row * P + col`.
    pub pixel: usize,
    /// The maximum, degrees: for a certifying method the attained lower bound.
    pub value_deg: f64,
    /// Joint offsets at which it is reached, degrees.
    pub joint_offsets_deg: [f64; 3],
    /// Where in the box those offsets lie. Where the pixel is not certified, the maximum
    /// itself may lie elsewhere.
    pub location: &'static str,
    /// Certifying methods only: whether the pixel's gap was closed, so that `value_deg` is
    /// its maximum to within the tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified: Option<bool>,
    /// Certifying methods only: the proven upper bound of the pixel's maximum, degrees;
    /// infinite (JSON `null`) where the box could not be bounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_deg: Option<f64>,
}

impl Worst {
    /// The maximum `e` at pixel `pixel` of `slice`, a valid pixel.
    fn at(slice: &Slice, pixel: usize, e: &Extremum) -> Self {
        let [phi, theta, _] = slice.tt_at(pixel).expect("valid pixels are inside the disc").to_degrees();
        let certified = match &slice.pixels[pixel] {
            Pixel::Valid(m) => m.certified,
            _ => None,
        };
        Worst {
            // The slice's own key: the radians' round trip would give 29.999999999999996.
            tt_deg: [phi, theta, slice.sigma_deg as f64],
            pixel,
            value_deg: e.value.to_degrees(),
            joint_offsets_deg: e.offsets.map(f64::to_degrees),
            location: e.location.name(),
            certified,
            upper_deg: e.upper.map(f64::to_degrees),
        }
    }
}

/// `[phi, theta, sigma]` with sigma, whole degrees by construction, as an integer.
fn tt_with_whole_sigma<S: serde::Serializer>(tt: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
    (tt[0], tt[1], tt[2] as i64).serialize(s)
}

/// Pixel counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PixelCounts {
    pub valid: usize,
    pub outside: usize,
    pub singular: usize,
}

/// How many pixels had their maximum at a corner, on an edge, on a face, inside the box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct LocationCounts {
    pub corner: usize,
    pub edge: usize,
    pub face: usize,
    pub inside: usize,
}

impl LocationCounts {
    fn add(&mut self, l: BoxLocation) {
        match l {
            BoxLocation::Corner => self.corner += 1,
            BoxLocation::Edge => self.edge += 1,
            BoxLocation::Face => self.face += 1,
            BoxLocation::Inside => self.inside += 1,
        }
    }

    /// Fraction of pixels whose maximum is strictly inside the box.
    pub fn inside_fraction(&self) -> f64 {
        let n = self.corner + self.edge + self.face + self.inside;
        if n == 0 { f64::NAN } else { self.inside as f64 / n as f64 }
    }
}

/// `{"alpha": ..., "beta": ...}`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ByMeasure<T> {
    pub alpha: T,
    pub beta: T,
}

/// Everything the summary reports of one slice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SliceStats {
    /// The slice's torsion, whole degrees (a JSON integer).
    pub sigma_deg: i64,
    pub alpha_max_deg: Distribution,
    pub beta_max_deg: Distribution,
    /// `None` when no pixel is valid.
    pub worst_alpha: Option<Worst>,
    pub worst_beta: Option<Worst>,
    /// Certifying methods only: per measure, the worst of the certified pixels, whose values
    /// are proven (`None` where no pixel is certified).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_certified: Option<ByMeasure<Option<Worst>>>,
    pub pixels: PixelCounts,
    pub argmax: ByMeasure<LocationCounts>,
    /// Direct-kinematics evaluations spent on the slice.
    pub evaluations: u64,
    /// Certifying methods only: valid pixels whose gap could not be closed to the tolerance
    /// within the budget (their maps hold the attained lower bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uncertified: Option<usize>,
    /// Certifying methods only: the relative gaps `(upper - lower) / lower` over the valid pixels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<ByMeasure<Distribution>>,
}

/// The running counts and values of a slice's pixels, in index order.
#[derive(Default)]
struct Tally {
    counts: PixelCounts,
    argmax: ByMeasure<LocationCounts>,
    alphas_deg: Vec<f64>,
    betas_deg: Vec<f64>,
    worst: ByMeasure<Option<(usize, Extremum)>>,
    /// The worst among the pixels a certifying method certified.
    worst_certified: ByMeasure<Option<(usize, Extremum)>>,
    evaluations: u64,
    /// `Some` once a certifying method's pixel is seen.
    uncertified: Option<usize>,
    gaps: ByMeasure<Vec<f64>>,
}

impl Tally {
    fn add(&mut self, index: usize, p: &Pixel) {
        let m = match p {
            Pixel::Outside => return self.counts.outside += 1,
            Pixel::Singular => return self.counts.singular += 1,
            Pixel::Valid(m) => m,
        };
        self.counts.valid += 1;
        self.evaluations += m.evaluations;
        if let Some(certified) = m.certified {
            *self.uncertified.get_or_insert(0) += usize::from(!certified);
            self.gaps.alpha.extend(m.alpha.relative_gap());
            self.gaps.beta.extend(m.beta.relative_gap());
        }
        // Where a certifying method could not certify a pixel, where its maximum lies is not
        // known: such pixels are left out of the location counts.
        if m.certified != Some(false) {
            self.argmax.alpha.add(m.alpha.location);
            self.argmax.beta.add(m.beta.location);
        }
        self.alphas_deg.push(m.alpha.value.to_degrees());
        self.betas_deg.push(m.beta.value.to_degrees());
        let keep = |w: &mut Option<(usize, Extremum)>, e: &Extremum| {
            if w.is_none_or(|(_, b)| e.value > b.value) {
                *w = Some((index, *e));
            }
        };
        keep(&mut self.worst.alpha, &m.alpha);
        keep(&mut self.worst.beta, &m.beta);
        if m.certified == Some(true) {
            keep(&mut self.worst_certified.alpha, &m.alpha);
            keep(&mut self.worst_certified.beta, &m.beta);
        }
    }
}

impl SliceStats {
    /// Of a computed slice.
    pub fn of(slice: &Slice) -> Self {
        let mut t = Tally::default();
        for (index, p) in slice.pixels.iter().enumerate() {
            t.add(index, p);
        }
        let describe = |w: Option<(usize, Extremum)>| w.map(|(pixel, e)| Worst::at(slice, pixel, &e));
        let gaps = &mut t.gaps;
        SliceStats {
            sigma_deg: slice.sigma_deg,
            alpha_max_deg: Distribution::of(&mut t.alphas_deg),
            beta_max_deg: Distribution::of(&mut t.betas_deg),
            worst_alpha: describe(t.worst.alpha),
            worst_beta: describe(t.worst.beta),
            worst_certified: t.uncertified.map(|_| ByMeasure {
                alpha: describe(t.worst_certified.alpha),
                beta: describe(t.worst_certified.beta),
            }),
            pixels: t.counts,
            argmax: t.argmax,
            evaluations: t.evaluations,
            gap: t.uncertified.map(|_| ByMeasure {
                alpha: Distribution::of(&mut gaps.alpha),
                beta: Distribution::of(&mut gaps.beta),
            }),
            uncertified: t.uncertified,
        }
    }
}
