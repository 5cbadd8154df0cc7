//! Logging a sweep into a Rerun recording: every Rerun call of the crate is here, from
//! opening the sinks to closing the file. Computation stays in [`crate::sweep`] and
//! [`geometry`]; this module only turns results into archetypes, one function per thing
//! logged. Each log call is sent as its own chunk, in call order (see [`Recording`]), so
//! equal runs write equal chunk sequences.
//!
//! The entity paths are an interface, documented once, in the README's table of the
//! recording (section "The recording"); a change of a path, an archetype or of what is
//! static goes there too.
//!
//! Timeline: `sigma_deg` (sequence, whole degrees). The blueprint (its own store) lays out
//! the views.

mod blueprint;
pub mod colormap;
mod compare;
mod encoded;
pub mod geometry;
mod maps;
pub mod measure;
mod notes;
mod overlays;
mod properties;
mod robot;
mod singularities;
mod sinks;
mod stats;
mod viewer;

pub use blueprint::Contents;
pub use maps::mode_path;
pub use notes::{about_markdown, compare_markdown, modes_markdown, slice_markdown};
pub use sinks::{Closed, RecordError, Recording, Sinks};

use sinks::At;

use crate::mechanism::Mechanism;
use crate::sweep::compare::{CompareSlice, CompareSummary};
pub use crate::sweep::description::ColorScales;
use crate::sweep::description::Parameters;
use crate::sweep::modes::ModesSlice;
use crate::sweep::worst_pose::WorstPose;
use crate::sweep::{Raster, Slice, SliceStats};

/// The application id of every recording.
pub const APP_ID: &str = "rotacc";
/// The sweep's timeline.
pub const TIMELINE: &str = "sigma_deg";
/// A measurement's timeline: the samples in the file's order.
pub const SAMPLE_TIMELINE: &str = "sample";

/// Class ids of the argmax maps.
pub const CLASS_CORNER: u8 = 1;

/// The colours of the drawing.
mod colors {
    pub const FRAME: [u8; 4] = [255, 255, 255, 110];
    pub const SINGULAR: [u8; 3] = [255, 60, 60];
    pub const NOMINAL: [u8; 3] = [90, 160, 255];
    pub const ACTUAL: [u8; 3] = [255, 150, 40];
    pub const BASE: [u8; 3] = [170, 170, 170];
    pub const LABEL: [u8; 4] = [255, 255, 255, 255];
    /// The mask's classes (`maps/mask`), named by the legend.
    pub const OUTSIDE: [u8; 4] = [18, 18, 18, 255];
    pub const NOMINAL_SINGULAR: [u8; 4] = [128, 128, 128, 255];
    /// Orientations the robot cannot reach: dark slate, apart from both.
    pub const UNREACHABLE: [u8; 4] = [52, 62, 92, 255];
    pub const SINGULAR_IN_BOX: [u8; 4] = [170, 40, 120, 255];
    pub const UNRESOLVED: [u8; 4] = [255, 255, 255, 150];
}

/// The static part: the parameters as properties, the polar frame, the legend, the argmax
/// classes, the singularity curves in T&T space, the home pose, the series' names, the note.
pub fn log_static_scene(
    rec: &Recording,
    parameters: &Parameters,
    raster: &Raster,
    scales: &ColorScales,
    robots: &[&Mechanism],
) -> Result<(), RecordError> {
    properties::log_properties(rec, parameters)?;
    overlays::log_polar_frame(rec, raster)?;
    overlays::log_legend(rec, raster, scales, robots.iter().any(|m| !m.reaches_every_orientation()))?;
    for robot in robots {
        rec.in_scope(design_scope(robots, robot).as_deref(), || {
            // The argmax maps' classes, beside them (an annotation context holds below its path).
            maps::log_argmax_classes(rec)?;
            // Singularity curves known in closed form (docs/conventions.md), whole in T&T space.
            if let Some(curves) = robot.singularity_curves() {
                singularities::log_tt_space_curves(rec, &curves)?;
            }
            robot::log_home(rec, robot)
        })?;
    }
    notes::log_about(rec, &about_markdown(parameters, raster, scales, robots))?;
    for robot in robots {
        rec.in_scope(design_scope(robots, robot).as_deref(), || {
            let design = (robots.len() > 1).then_some(robot.name());
            stats::log_series_names(rec, scales.gap_max.is_some(), !robot.reaches_every_orientation(), design)
        })?;
    }
    Ok(())
}

/// The subtree of `robot`'s entities where `robots` are several designs side by side,
/// `designs/<name>` ([`design_path`]); `None` (the root) for a single robot.
pub fn design_scope(robots: &[&Mechanism], robot: &Mechanism) -> Option<String> {
    (robots.len() > 1).then(|| design_path(robot.name()))
}

/// `designs/<key>`, the design's key ([`crate::sweep::designs::design_key`]).
pub fn design_path(name: &str) -> String {
    format!("designs/{}", crate::sweep::designs::design_key(name))
}

/// Everything of one slice, at its time: maps, singularities, the worst pose (if any),
/// statistics and the note.
pub fn log_slice(
    rec: &Recording,
    scales: &ColorScales,
    slice: &Slice,
    stats: &SliceStats,
    worst: Option<&WorstPose>,
    robot: &Mechanism,
    found: Option<&crate::robot::singularity::SliceSingularities>,
) -> Result<(), RecordError> {
    let at = At::Slice(slice.sigma_deg);
    maps::log_maps(rec, at, scales, slice)?;
    overlays::log_slice_title(rec, at, &slice.raster, slice.sigma_deg)?;
    match (found, robot.singularity_curves()) {
        (Some(found), _) => singularities::log_robot_slice(rec, at, slice, found)?,
        (None, Some(curves)) => singularities::log_slice(rec, at, slice, &curves)?,
        (None, None) => {}
    }
    if let Some(pose) = worst {
        robot::log_worst_pose(rec, at, pose, robot)?;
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
