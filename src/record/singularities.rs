//! The singularities: where each slice meets them over its maps, and the six curves in T&T
//! space (the Agile Eye's closed forms); for another robot, the curves and points of
//! `crate::robot::singularity` over the maps and stacked in T&T space.

use super::overlays::text_labels;
use super::{At, RecordError, Recording, colors, geometry};
use crate::agile_eye::singularity::{Branch, SingularityCurve};
use crate::robot::singularity::{Kind, SliceSingularities};
use crate::sweep::Slice;

/// `singularities/tt_space/curves`: the closed-form curves, C+ red and C− yellow.
pub(super) fn log_tt_space_curves(rec: &Recording, curves: &[SingularityCurve]) -> Result<(), RecordError> {
    let curves = geometry::tt_space_curves(curves);
    rec.log(
        "singularities/tt_space/curves",
        At::Static,
        &rerun::LineStrips3D::new(curves.iter().map(|(_, s)| s.clone()))
            .with_labels(curves.iter().map(|(c, _)| c.name()))
            .with_colors(
                curves.iter().map(|(c, _)| if c.branch == Branch::Plus { colors::SINGULAR } else { [255, 200, 60] }),
            )
            .with_radii([rerun::Radius::new_ui_points(1.5)]),
    )
}

/// Everything of one slice of closed-form `curves`: its crossings, the curves lying in it, its
/// rim in T&T space.
pub(super) fn log_slice(
    rec: &Recording,
    at: At,
    slice: &Slice,
    curves: &[SingularityCurve],
) -> Result<(), RecordError> {
    log_slice_points(rec, at, slice, curves)?;
    log_slice_curves(rec, at, slice, curves)?;
    log_tt_space_slice(rec, at, slice)
}

/// `singularities/slice/points`: a cross where the slice meets C1+, C2+, C3+, and
/// `singularities/slice/labels`: their names, white, toward the disc's centre from each cross,
/// clear of the azimuth labels near the rim and legible over the brightest colours.
fn log_slice_points(rec: &Recording, at: At, slice: &Slice, curves: &[SingularityCurve]) -> Result<(), RecordError> {
    let raster = &slice.raster;
    let crosses = geometry::slice_crosses(curves, raster, slice.sigma());
    let size = raster.pixels as f32 / 45.0;
    let strips: Vec<geometry::Strip2> = crosses.iter().flat_map(|(_, p)| geometry::cross(*p, size)).collect();
    rec.log("singularities/slice/points", at, &singular_lines(strips, 60.0))?;
    let positions: Vec<[f32; 2]> =
        crosses.iter().map(|(_, p)| geometry::toward_centre(raster, *p, 3.0 * size)).collect();
    let names: Vec<String> = crosses.iter().map(|(c, _)| c.name()).collect();
    rec.log("singularities/slice/labels", at, &text_labels(positions, names, colors::LABEL, 61.0))
}

/// `singularities/slice/curves`: the curves lying whole in the slice, dashed.
fn log_slice_curves(rec: &Recording, at: At, slice: &Slice, curves: &[SingularityCurve]) -> Result<(), RecordError> {
    let curves = geometry::slice_curves(curves, &slice.raster, slice.sigma(), 6);
    let dashes: Vec<geometry::Strip2> = curves.into_iter().flat_map(|(_, d)| d).collect();
    rec.log("singularities/slice/curves", at, &singular_lines(dashes, 59.0))
}

/// Singular points' crosses or curves' dashes over the maps, in the singularities' colour.
fn singular_lines(strips: Vec<geometry::Strip2>, draw_order: f32) -> rerun::LineStrips2D {
    rerun::LineStrips2D::new(strips)
        .with_colors([colors::SINGULAR])
        .with_radii([rerun::Radius::new_ui_points(1.5)])
        .with_draw_order(draw_order)
}

/// `singularities/tt_space/slice`: the slice's rim in T&T space.
fn log_tt_space_slice(rec: &Recording, at: At, slice: &Slice) -> Result<(), RecordError> {
    rec.log(
        "singularities/tt_space/slice",
        at,
        &rerun::LineStrips3D::new([geometry::tt_space_slice_ring(slice.raster.theta_max, slice.sigma())])
            .with_colors([[255u8, 255, 255]])
            .with_radii([rerun::Radius::new_ui_points(1.0)]),
    )
}

/// Another robot's singularities in one slice: `singularities/slice/serial` (det B = 0, red),
/// `singularities/slice/parallel` (det A = 0, yellow, thicker), `singularities/slice/points`
/// (crosses where a leg is singular whatever its joint), and the same curves at the slice's
/// height in T&T space, `singularities/tt_space/stack/<sigma>` (static, so that the slices
/// stack), with the slice's rim.
pub(super) fn log_robot_slice(
    rec: &Recording,
    at: At,
    slice: &Slice,
    found: &SliceSingularities,
) -> Result<(), RecordError> {
    let raster = &slice.raster;
    let image = |(phi, theta): (f64, f64)| geometry::label_at(raster, phi, theta);
    let strips =
        |parallel: bool| -> Vec<geometry::Strip2> { of_kind(found, parallel).map(|e| e.map(image).to_vec()).collect() };
    for (path, parallel, color, width) in [
        ("singularities/slice/serial", false, colors::SINGULAR, 1.5),
        ("singularities/slice/parallel", true, PARALLEL, 2.5),
    ] {
        let lines = rerun::LineStrips2D::new(strips(parallel))
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(width)])
            .with_draw_order(59.0);
        rec.log(path, at, &lines)?;
    }
    let size = raster.pixels as f32 / 90.0;
    let crosses: Vec<geometry::Strip2> = found.points.iter().flat_map(|p| geometry::cross(image(p.at), size)).collect();
    rec.log("singularities/slice/points", at, &singular_lines(crosses, 60.0))?;
    let lift = |(phi, theta): (f64, f64)| geometry::tt_space_point(phi, theta, slice.sigma());
    let segments =
        |parallel: bool| -> Vec<geometry::Strip3> { of_kind(found, parallel).map(|e| e.map(lift).to_vec()).collect() };
    let base = format!("singularities/tt_space/stack/{}", slice.sigma_deg);
    for (name, parallel, color) in [("serial", false, colors::SINGULAR), ("parallel", true, PARALLEL)] {
        let lines = rerun::LineStrips3D::new(segments(parallel))
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(1.0)]);
        rec.log(format!("{base}/{name}"), At::Static, &lines)?;
    }
    log_tt_space_slice(rec, at, slice)
}

/// The ends of the segments of the parallel singularities (`parallel`) or of the serial ones.
fn of_kind(found: &SliceSingularities, parallel: bool) -> impl Iterator<Item = [(f64, f64); 2]> + '_ {
    found.segments.iter().filter(move |s| (s.kind == Kind::Parallel) == parallel).map(|s| s.ends)
}

/// Parallel singularities' colour: yellow.
const PARALLEL: [u8; 3] = [255, 200, 60];
