//! What a sweep reports: the summary JSON and the text report, one line per slice.

use crate::options::Parameters;
use crate::sweep::SliceStats;
use serde::Serialize;

/// One slice of the summary.
#[derive(Debug, Serialize)]
pub struct SliceSummary {
    #[serde(flatten)]
    pub stats: SliceStats,
    pub wall_s: f64,
}

/// The summary JSON: `{"parameters": ..., "slices": [...]}`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub parameters: Parameters,
    pub slices: Vec<SliceSummary>,
}

impl SliceSummary {
    /// The slice's line of the text report.
    pub fn report_line(&self) -> String {
        let s = &self.stats;
        // Certified sweeps also count the pixels whose gap could not be closed.
        let uncertified = s.uncertified.map_or(String::new(), |u| format!("  uncertified {u:>5}"));
        format!(
            "σ = {:>4}°  α_max: max {:.4}° mean {:.4}°  β_max: max {:.4}° mean {:.4}°  singular {:>5}{uncertified}  argmax inside α {:.1}% β {:.1}%  {:.2} s\n",
            s.sigma_deg,
            s.alpha_max_deg.max,
            s.alpha_max_deg.mean,
            s.beta_max_deg.max,
            s.beta_max_deg.mean,
            s.pixels.singular,
            100.0 * s.argmax.alpha.inside_fraction(),
            100.0 * s.argmax.beta.inside_fraction(),
            self.wall_s
        )
    }
}
