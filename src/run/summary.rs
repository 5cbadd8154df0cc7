//! What a sweep reports: the summary JSON and the text report, one line per slice.

use crate::euler::Convention;
use crate::sweep::SliceStats;
use crate::sweep::compare::{CompareSummary, FRAMES};
use crate::sweep::description::Parameters;
use crate::sweep::modes::ModesSlice;
use crate::sweep::stats::{Distribution, Worst};
use crate::sweep::symmetry::SymmetryCheck;
use serde::Serialize;
use std::collections::BTreeMap;

/// One slice of the summary.
#[derive(Debug, Serialize)]
pub struct SliceSummary {
    #[serde(flatten)]
    pub stats: SliceStats,
    pub wall_s: f64,
    /// `--compare`: the comparison's figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compare: Option<CompareFigures>,
    /// `--mode all`: how the working modes' maps differ, and the symmetry checks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modes: Option<ModesFigures>,
}

/// The summary JSON: `{"parameters": ..., "slices": [...]}`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub parameters: Parameters,
    /// The slices of the (first) design.
    pub slices: Vec<SliceSummary>,
    /// Several designs side by side: each one's figures per slice over the common disc.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub designs: Vec<DesignSummary>,
}

/// One design of several, its figures per slice (`crate::sweep::designs`).
#[derive(Debug, Serialize)]
pub struct DesignSummary {
    pub robot: String,
    pub robot_hash: String,
    pub slices: Vec<crate::sweep::designs::DesignSlice>,
}

/// One Euler angle's figures in the summary.
#[derive(Debug, Serialize)]
pub struct EulerFigures {
    /// Largest error over the pixels in each base frame (`robot_base`, `tt_base`), degrees.
    pub max_deg: BTreeMap<&'static str, f64>,
    /// Largest relative change of a pixel's error between the frames.
    pub largest_change: f64,
    /// Pixels whose error changes by more than 10 % between the frames.
    pub pixels_changing: usize,
}

/// The comparison of a slice in the summary, degrees (the figures of `compare/notes`).
#[derive(Debug, Serialize)]
pub struct CompareFigures {
    /// Pixels compared.
    pub pixels: usize,
    /// Per convention (`zyx`, `zyz`), its angles 1 to 3.
    pub euler: BTreeMap<&'static str, Vec<EulerFigures>>,
    /// Largest relative difference between the error pair computed in either frame.
    pub pair_change: f64,
    pub rotation_angle_max_deg: f64,
    /// Mean over the pixels of alpha^2 / (alpha^2 + beta^2) at the largest rotation angle.
    pub mean_tilt_share: f64,
}

impl From<&CompareSummary> for CompareFigures {
    fn from(c: &CompareSummary) -> Self {
        let angle = |e: &crate::sweep::compare::EulerAngleSummary| EulerFigures {
            max_deg: FRAMES.iter().zip(e.max).map(|(f, m)| (*f, m.to_degrees())).collect(),
            largest_change: e.largest_change,
            pixels_changing: e.pixels_changing,
        };
        CompareFigures {
            pixels: c.pixels,
            euler: Convention::ALL
                .iter()
                .zip(&c.euler)
                .map(|(conv, a)| (conv.name(), a.iter().map(angle).collect()))
                .collect(),
            pair_change: c.pair_change,
            rotation_angle_max_deg: c.rotation_angle_max.to_degrees(),
            mean_tilt_share: c.mean_tilt_share,
        }
    }
}

/// `--mode all` of a slice in the summary (the figures of `modes/notes`).
#[derive(Debug, Serialize)]
pub struct ModesFigures {
    /// Largest relative difference between a mode's map and the main one, alpha and beta alike.
    pub largest_difference: f64,
    pub symmetry: SymmetryCheck,
}

impl From<&ModesSlice> for ModesFigures {
    fn from(m: &ModesSlice) -> Self {
        ModesFigures { largest_difference: m.largest_difference, symmetry: m.symmetry }
    }
}

/// The report's legend, printed above its lines.
const REPORT_HEADER: &str = "\
α_max, β_max: the largest tilt and torsion of the camera axis over the joint-error box at each pixel; \
max and mean over the valid pixels, degrees.
  max certified: proven to within --tol; max singular in the box: attained at a pixel whose box holds a \
singularity (no finite maximum there); max unresolved: attained at a pixel whose gap stays open (a lower bound \
there); either followed by the largest over the certified pixels; max sampled: the largest sampled value (grid, corners).
  singular: pixels without a value (the nominal pose singular); then the certified, singular-in-the-box and \
unresolved pixels; argmax inside: share of the pixels whose maximum lies strictly inside the box; last, the \
slice's sweep time.
";

/// The text report: the legend, then one line per slice.
pub fn report(slices: &[SliceSummary]) -> String {
    std::iter::once(REPORT_HEADER.to_owned()).chain(slices.iter().map(SliceSummary::report_line)).collect()
}

/// The designs' table of the text report: per design and slice, the largest and mean errors
/// over the common disc, and the design's reachable and singular pixels.
pub fn designs_report(designs: &[DesignSummary]) -> String {
    let f = |x: Option<f64>| x.map_or("-".to_owned(), |x| format!("{x:.4}°"));
    let mut out = String::from("designs side by side, over the pixels valid for every design (common), per slice:\n");
    for d in designs {
        out += &format!("  {}\n", d.robot);
        for s in &d.slices {
            out += &format!(
                "    σ = {:>4}°  common {:>6}  α_max: max {} mean {}  β_max: max {} mean {}  reachable {:>6} singular {:>6}\n",
                s.sigma_deg,
                s.common_pixels,
                f(s.alpha_max_deg.max),
                f(s.alpha_max_deg.mean),
                f(s.beta_max_deg.max),
                f(s.beta_max_deg.mean),
                s.reachable,
                s.singular
            );
        }
    }
    out
}

/// A slice's largest value of one measure, with its status: `max` over the valid pixels,
/// `worst` its pixel, `certified` the worst certified pixel (certifying methods).
fn headline(max: &Distribution, worst: &Option<Worst>, certified: Option<&Option<Worst>>) -> String {
    let what = |s: &str| if s == "singular_in_box" { "singular in the box" } else { "unresolved" };
    let status = match worst.map(|w| (w.status, certified)) {
        None => String::new(),
        Some((None, _)) => " sampled".to_owned(),
        Some((Some("certified"), _)) => " certified".to_owned(),
        Some((Some(s), Some(Some(c)))) => format!(" {} (certified max {:.4}°)", what(s), c.value_deg),
        Some((Some(s), _)) => format!(" {} (no pixel certified)", what(s)),
    };
    format!("max {:.4}°{status}", max.max)
}

impl SliceSummary {
    /// The slice's line of the text report.
    pub fn report_line(&self) -> String {
        let s = &self.stats;
        // Certified sweeps also count the valid pixels by status.
        let statuses = s.pixels.status.map_or(String::new(), |c| {
            format!(
                "  certified {:>5} singular in box {:>5} unresolved {:>5}",
                c.certified, c.singular_in_box, c.unresolved
            )
        });
        let certified = s.worst_certified.as_ref();
        let unreachable = match s.pixels.unreachable {
            0 => String::new(),
            n => format!(" unreachable {n:>5}"),
        };
        format!(
            "σ = {:>4}°  α_max: {} mean {:.4}°  β_max: {} mean {:.4}°  singular {:>5}{unreachable}{statuses}  argmax inside α {:.1}% β {:.1}%  {:.2} s\n",
            s.sigma_deg,
            headline(&s.alpha_max_deg, &s.worst_alpha, certified.map(|c| &c.alpha)),
            s.alpha_max_deg.mean,
            headline(&s.beta_max_deg, &s.worst_beta, certified.map(|c| &c.beta)),
            s.beta_max_deg.mean,
            s.pixels.singular,
            100.0 * s.argmax.alpha.inside_fraction(),
            100.0 * s.argmax.beta.inside_fraction(),
            self.wall_s
        )
    }
}
