//! Logging a sweep into a Rerun recording: every Rerun call of the crate is here, from
//! opening the sinks to closing the file. Computation stays in [`crate::sweep`] and
//! [`geometry`]; this module only turns results into archetypes, one function per thing
//! logged. Each log call is sent as its own chunk, in call order (see [`Recording`]), so
//! equal runs write equal chunk sequences.
//!
//! The entity paths are an interface (documented in the README):
//!
//! | path | archetype | when |
//! |---|---|---|
//! | `__properties/parameters` | recording properties (`AnyValues`): `sigma_deg`, `theta_max_deg`, `pixels`, `eps_deg`, `method`, `mode`; `samples` (`grid`) or `tol` and `budget` (`certified`) | static |
//! | `maps/alpha_max_deg`, `maps/beta_max_deg` | `DepthImage` f32, degrees, NaN outside the disc and at singular pixels | per slice |
//! | `maps/alpha_amplification`, `maps/beta_amplification` | `DepthImage` f32, alpha_max/eps and beta_max/eps | per slice |
//! | `maps/mask` | `Image` RGBA: opaque outside the disc and at singular pixels, transparent elsewhere | per slice |
//! | `maps/alpha_gap`, `maps/beta_gap` | `DepthImage` f32, relative gap (upper − lower)/lower (`certified` only) | per slice |
//! | `maps/argmax` | `AnnotationContext`: the classes of the argmax maps | static |
//! | `maps/argmax/alpha`, `maps/argmax/beta` | `SegmentationImage` u8: 1 corner, 2 edge, 3 face, 4 inside, 0 unknown (outside, singular, uncertified) | per slice |
//! | `polar/rings`, `polar/spokes` | `LineStrips2D`: tilt rings every 15°, azimuth spokes every 30° | static |
//! | `polar/labels` | `Points2D` with labels | static |
//! | `legend/gradient` | `LineStrips2D`: the colour scale's cells | static |
//! | `legend/labels` | `Points2D` with labels | static |
//! | `singularities/slice/points` | `LineStrips2D`: crosses where the slice meets C1+, C2+, C3+ | per slice |
//! | `singularities/slice/curves` | `LineStrips2D`: the C− curves, dashed, where they lie in the slice (σ = 120°) | per slice |
//! | `singularities/tt_space/curves` | `LineStrips3D`: the six curves in T&T space | static |
//! | `singularities/tt_space/slice` | `LineStrips3D`: the slice's rim in T&T space | per slice |
//! | `robot/actuators`, `home/robot/actuators` | `Arrows3D`: the actuator axes u1, u2, u3 | static |
//! | `robot/{nominal,actual}/{proximal,distal,platform}` | `LineStrips3D`: the robot at the slice's worst-alpha pixel, nominal and worst actual | per slice (where that pose is regular) |
//! | `robot/{nominal,actual}/camera` | `Arrows3D`: the camera axis, same poses | per slice (same) |
//! | `home/robot/{proximal,distal,platform}`, `home/robot/camera` | `LineStrips3D`, `Arrows3D`: the robot at home (q = 0) | static |
//! | `stats/alpha_max_deg/{max,mean}`, `stats/beta_max_deg/{max,mean}`, `stats/singular_pixels`, `stats/uncertified_pixels` (`certified` only) | `SeriesLines` (the series' names) | static |
//! | the same | `Scalars` (finite values only) | per slice |
//! | `compare/euler_{zyx,zyz}/{robot_base,tt_base,difference}/angle{1,2,3}_deg` | `DepthImage` f32, largest per-angle Euler error in each base frame and their difference, degrees (`--compare`) | per slice |
//! | `compare/pair/tt_base/{alpha,beta}_max_deg`, `compare/pair/difference/{alpha,beta}_deg` | `DepthImage` f32, the error pair in the T&T frame and its difference from the robot frame's (`--compare`) | per slice |
//! | `compare/rotation_angle_max_deg`, `compare/tilt_share` | `DepthImage` f32, largest rotation angle and its tilt share (`--compare`) | per slice |
//! | `compare/notes` | `TextDocument` markdown: this slice's comparison in numbers (`--compare`) | per slice |
//! | `modes/<label>/{alpha,beta}_max_deg` | `DepthImage` f32, each working mode's maps; `+` is escaped in the path's string form, `modes/\+-\+/...` (`--mode all`) | per slice |
//! | `modes/notes` | `TextDocument` markdown: how the modes' maps differ, and the symmetry checks (`--mode all`) | per slice |
//! | `notes/about` | `TextDocument` markdown: what the recording shows | static |
//! | `notes/slice` | `TextDocument` markdown: this slice's figures | per slice |
//!
//! Timeline: `sigma_deg` (sequence, whole degrees). The blueprint (its own store) lays out
//! the views.

mod blueprint;
pub mod colormap;
mod compare;
pub mod geometry;
mod maps;
mod notes;
mod overlays;
mod properties;
mod robot;
mod singularities;
mod sinks;
mod stats;

pub use blueprint::Contents;
pub use maps::mode_path;
pub use notes::{about_markdown, compare_markdown, modes_markdown, slice_markdown};
pub use sinks::{RecordError, Recording, Sinks};

use sinks::At;

use crate::options::Parameters;
use crate::sweep::compare::{CompareSlice, CompareSummary};
use crate::sweep::modes::ModesSlice;
use crate::sweep::worst_pose::WorstPose;
use crate::sweep::{Raster, Slice, SliceStats};

/// The application id of every recording.
pub const APP_ID: &str = "rotacc";
/// The one timeline.
pub const TIMELINE: &str = "sigma_deg";

/// Class ids of the argmax maps.
pub const CLASS_CORNER: u8 = 1;

/// The colour scales of the maps, the same on every slice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorScales {
    /// Upper end of the range shared by the maps in degrees (alpha, beta, the comparison's).
    pub color_max_deg: f64,
    /// Upper end of the shared amplification range.
    pub amplification_max: f64,
    /// Upper end of the gap maps' range (the certifying method's tolerance); `None`: no gap maps.
    pub gap_max: Option<f64>,
}

/// The colours of the drawing.
mod colors {
    pub const FRAME: [u8; 4] = [255, 255, 255, 110];
    pub const SINGULAR: [u8; 3] = [255, 60, 60];
    pub const NOMINAL: [u8; 3] = [90, 160, 255];
    pub const ACTUAL: [u8; 3] = [255, 150, 40];
    pub const BASE: [u8; 3] = [170, 170, 170];
}

/// The static part: the parameters as properties, the polar frame, the legend, the argmax
/// classes, the singularity curves in T&T space, the home pose, the series' names, the note.
pub fn log_static_scene(
    rec: &Recording,
    parameters: &Parameters,
    raster: &Raster,
    scales: &ColorScales,
) -> Result<(), RecordError> {
    properties::log_properties(rec, parameters)?;
    overlays::log_polar_frame(rec, raster)?;
    overlays::log_legend(rec, raster, scales)?;
    maps::log_argmax_classes(rec)?;
    singularities::log_tt_space_curves(rec)?;
    robot::log_home(rec)?;
    notes::log_about(rec, &about_markdown(parameters, raster, scales))?;
    stats::log_series_names(rec, scales.gap_max.is_some())
}

/// Everything of one slice, at its time: maps, singularities, the worst pose (if any),
/// statistics and the note.
pub fn log_slice(
    rec: &Recording,
    scales: &ColorScales,
    slice: &Slice,
    stats: &SliceStats,
    worst: Option<&WorstPose>,
) -> Result<(), RecordError> {
    let at = At::Slice(slice.sigma_deg);
    maps::log_maps(rec, at, scales, slice)?;
    singularities::log_slice(rec, at, slice)?;
    if let Some(pose) = worst {
        robot::log_worst_pose(rec, at, pose)?;
    }
    stats::log_stats(rec, at, stats)?;
    notes::log_slice(rec, at, stats)
}

/// The comparison of one slice, at its time: its maps and its note.
pub fn log_compare(
    rec: &Recording,
    scales: &ColorScales,
    cmp: &CompareSlice,
    summary: &CompareSummary,
) -> Result<(), RecordError> {
    let at = At::Slice(cmp.sigma_deg);
    compare::log_compare_maps(rec, at, scales, cmp)?;
    notes::log_compare(rec, at, summary)
}

/// `--mode all` for one slice, at its time: each mode's maps and the note.
pub fn log_modes(rec: &Recording, scales: &ColorScales, modes: &ModesSlice) -> Result<(), RecordError> {
    let at = At::Slice(modes.sigma_deg);
    for maps in &modes.maps {
        maps::log_mode_maps(rec, at, scales, modes.raster.pixels, maps)?;
    }
    notes::log_modes(rec, at, modes)
}
