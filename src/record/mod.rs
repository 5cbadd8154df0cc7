//! Logging a sweep into a Rerun recording. The entity paths are an interface (documented in
//! the README); each thing logged has one function here. Computation stays in
//! [`crate::sweep`] and [`geometry`]; this module only turns results into archetypes.
//!
//! | path | archetype | when |
//! |---|---|---|
//! | `maps/alpha_max_deg`, `maps/beta_max_deg` | `DepthImage` f32, degrees, NaN outside/singular | per slice |
//! | `maps/alpha_amplification`, `maps/beta_amplification` | `DepthImage` f32, alpha_max/eps | per slice |
//! | `maps/mask` | `Image` RGBA: opaque outside the disc and at singular pixels | per slice |
//! | `maps/alpha_gap`, `maps/beta_gap` | `DepthImage` f32, relative gap (upper − lower)/lower (certified only) | per slice |
//! | `maps/argmax/alpha`, `maps/argmax/beta` | `SegmentationImage` u8 (1 corner, 2 edge, 3 face, 4 inside) | per slice |
//! | `polar/rings`, `polar/spokes`, `polar/labels` | `LineStrips2D`, `Points2D` | static |
//! | `legend/gradient`, `legend/labels` | `LineStrips2D` colour cells, `Points2D` | static |
//! | `singularities/slice/points` | `LineStrips2D` crosses | per slice |
//! | `singularities/slice/curves` | `LineStrips2D` dashed | per slice |
//! | `singularities/tt_space/curves`, `singularities/tt_space/slice` | `LineStrips3D` | static / per slice |
//! | `robot/nominal/*`, `robot/actual/*` | `LineStrips3D`, `Arrows3D` | per slice (worst-alpha pixel) |
//! | `home/robot/*` | `LineStrips3D`, `Arrows3D` | static |
//! | `stats/alpha_max_deg/{max,mean}`, `stats/beta_max_deg/{max,mean}`, `stats/singular_pixels`, `stats/uncertified_pixels` | `Scalars` | per slice |
//! | `compare/euler_{zyx,zyz}/{robot_base,tt_base,difference}/angle{1,2,3}_deg` | `DepthImage` f32, max per-angle Euler error, degrees (`--compare`) | per slice |
//! | `compare/pair/{tt_base/*_max_deg,difference/*_deg}`, `compare/rotation_angle_max_deg`, `compare/tilt_share` | `DepthImage` f32 (`--compare`) | per slice |
//! | `compare/notes` | `TextDocument` markdown with this slice's numbers (`--compare`) | per slice |
//! | `notes/about`, `notes/slice` | `TextDocument` markdown | static / per slice |
//!
//! Timeline: `sigma_deg` (sequence, whole degrees).

pub mod colormap;
pub mod geometry;

use crate::agile_eye::{WorkingMode, orientation_from_tt};
use crate::euler::Convention;
use crate::sweep::compare::CompareSlice;
use crate::sweep::{Pixel, Raster, Slice, SliceStats};
use geometry::RobotDrawing;
use rerun::RecordingStream;
use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};

/// The application id of every recording.
pub const APP_ID: &str = "rotacc";
/// The one timeline.
pub const TIMELINE: &str = "sigma_deg";

/// Class ids of the argmax maps.
pub const CLASS_CORNER: u8 = 1;

/// What every recording of one run shares: the raster and the colour scale.
#[derive(Clone, Debug)]
pub struct Layout {
    pub raster: Raster,
    /// Upper end of the shared alpha/beta colour range, degrees.
    pub color_max_deg: f64,
    /// Upper end of the shared amplification colour range.
    pub amplification_max: f64,
    /// Relative tolerance of a certifying method: the top of the gap maps' colour scale.
    pub tol: Option<f64>,
}

/// The colours of the drawing.
mod colors {
    pub const FRAME: [u8; 4] = [255, 255, 255, 110];
    pub const SINGULAR: [u8; 3] = [255, 60, 60];
    pub const NOMINAL: [u8; 3] = [90, 160, 255];
    pub const ACTUAL: [u8; 3] = [255, 150, 40];
    pub const BASE: [u8; 3] = [170, 170, 170];
}

fn depth_image(values: &[f32], p: usize, range_max: f64) -> rerun::DepthImage {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    rerun::DepthImage::new(bytes, rerun::ImageFormat::depth([p as u32, p as u32], rerun::ChannelDatatype::F32))
        .with_colormap(rerun::components::Colormap::Viridis)
        .with_depth_range([0.0, range_max])
        .with_meter(1.0)
}

/// The static part: polar frame, legend, singularity curves in T&T space, home pose, notes.
pub fn log_static_scene(rec: &RecordingStream, layout: &Layout, notes_md: &str) -> rerun::RecordingStreamResult<()> {
    log_polar_frame(rec, &layout.raster)?;
    log_legend(rec, layout)?;
    log_argmax_classes(rec)?;
    log_tt_space_curves(rec)?;
    log_home_robot(rec)?;
    rec.log_static("notes/about", &rerun::TextDocument::from_markdown(notes_md))?;
    log_series_styles(rec, layout.tol.is_some())?;
    Ok(())
}

fn log_polar_frame(rec: &RecordingStream, raster: &Raster) -> rerun::RecordingStreamResult<()> {
    let step = 15f64.to_radians();
    let rings = geometry::rings(raster, step);
    let spokes = geometry::spokes(raster, 30f64.to_radians());
    let radius = rerun::Radius::new_ui_points(0.6);
    for (path, strips) in [("polar/rings", &rings), ("polar/spokes", &spokes)] {
        rec.log_static(
            path,
            &rerun::LineStrips2D::new(strips.iter().map(|(_, s)| s.clone()))
                .with_colors([colors::FRAME])
                .with_radii([radius])
                .with_draw_order(40.0),
        )?;
    }
    let mut positions = Vec::new();
    let mut labels = Vec::new();
    // Every other ring is labelled, along the 105 deg azimuth (between spokes).
    for (theta, _) in rings.iter().skip(1).step_by(2) {
        positions.push(geometry::label_at(raster, 105f64.to_radians(), *theta));
        labels.push(format!("θ {:.0}°", theta.to_degrees()));
    }
    for (phi, _) in spokes.iter().step_by(2) {
        positions.push(geometry::label_at(raster, *phi, raster.theta_max * 0.93));
        labels.push(format!("φ {:.0}°", phi.to_degrees()));
    }
    rec.log_static("polar/labels", &text_labels(positions, labels, colors::FRAME, 41.0))
}

/// Labels alone: points too small to see, with their text shown.
fn text_labels(positions: Vec<[f32; 2]>, labels: Vec<String>, color: [u8; 4], draw_order: f32) -> rerun::Points2D {
    rerun::Points2D::new(positions)
        .with_labels(labels)
        .with_show_labels(true)
        .with_radii([rerun::Radius::new_ui_points(0.5)])
        .with_colors([color])
        .with_draw_order(draw_order)
}

fn log_legend(rec: &RecordingStream, layout: &Layout) -> rerun::RecordingStreamResult<()> {
    // Below the disc, inside the view's bounds: x across [0.1 P, 0.9 P], y at 1.04 P.
    let p = layout.raster.pixels as f32;
    let (left, right) = (p * 0.1, p * 0.9);
    let (y0, h) = (p * 1.03, p * 0.035);
    let n = 64;
    let w = (right - left) / n as f32;
    // Boxes2D draws outlines only: each colour cell is a short, thick line instead.
    let cells: Vec<geometry::Strip2> =
        (0..n).map(|k| vec![[left + k as f32 * w, y0 + h / 2.0], [left + (k + 1) as f32 * w, y0 + h / 2.0]]).collect();
    let colors: Vec<[u8; 3]> = (0..n).map(|k| colormap::viridis((k as f64 + 0.5) / n as f64)).collect();
    rec.log_static(
        "legend/gradient",
        &rerun::LineStrips2D::new(cells)
            .with_colors(colors)
            .with_radii([rerun::Radius::new_scene_units(h / 2.0)])
            .with_draw_order(45.0),
    )?;
    let max = layout.color_max_deg;
    let ticks = [0.0, 0.25, 0.5, 0.75, 1.0];
    let positions: Vec<[f32; 2]> = ticks.iter().map(|t| [left + (right - left) * *t as f32, y0 + h * 2.2]).collect();
    let mut labels: Vec<String> = ticks.iter().map(|t| format!("{:.3}°", max * t)).collect();
    labels[4] = format!("≥{:.3}°", max);
    rec.log_static("legend/labels", &text_labels(positions, labels, [255, 255, 255, 255], 46.0))
}

fn log_argmax_classes(rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        "maps/argmax",
        &rerun::AnnotationContext::new([
            (1u16, "corner", rerun::Rgba32::from_rgb(68, 119, 170)),
            (2, "edge", rerun::Rgba32::from_rgb(102, 204, 238)),
            (3, "face", rerun::Rgba32::from_rgb(228, 200, 60)),
            (4, "inside", rerun::Rgba32::from_rgb(238, 102, 119)),
        ]),
    )
}

fn log_tt_space_curves(rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
    let curves = geometry::tt_space_curves();
    rec.log_static(
        "singularities/tt_space/curves",
        &rerun::LineStrips3D::new(curves.iter().map(|(_, s)| s.clone()))
            .with_labels(curves.iter().map(|(c, _)| c.name()))
            .with_colors(curves.iter().map(|(c, _)| {
                if c.branch == crate::agile_eye::singularity::Branch::Plus { colors::SINGULAR } else { [255, 200, 60] }
            }))
            .with_radii([rerun::Radius::new_ui_points(1.5)]),
    )
}

fn log_series_styles(rec: &RecordingStream, certified: bool) -> rerun::RecordingStreamResult<()> {
    for (path, name) in [
        ("stats/alpha_max_deg/max", "max α_max (deg)"),
        ("stats/alpha_max_deg/mean", "mean α_max (deg)"),
        ("stats/beta_max_deg/max", "max β_max (deg)"),
        ("stats/beta_max_deg/mean", "mean β_max (deg)"),
        ("stats/singular_pixels", "singular pixels"),
        ("stats/uncertified_pixels", "uncertified pixels"),
    ] {
        if path == "stats/uncertified_pixels" && !certified {
            continue;
        }
        rec.log_static(path, &rerun::SeriesLines::new().with_names([name]))?;
    }
    Ok(())
}

fn log_robot(
    rec: &RecordingStream,
    base: &str,
    drawing: &RobotDrawing,
    color: [u8; 3],
    static_: bool,
) -> rerun::RecordingStreamResult<()> {
    let log = |path: String, a: &dyn rerun::AsComponents| {
        if static_ { rec.log_static(path, a) } else { rec.log(path, a) }
    };
    let thin = rerun::Radius::new_ui_points(2.0);
    log(
        format!("{base}/proximal"),
        &rerun::LineStrips3D::new(drawing.proximal.clone()).with_colors([colors::BASE]).with_radii([thin]),
    )?;
    log(
        format!("{base}/distal"),
        &rerun::LineStrips3D::new(drawing.distal.clone()).with_colors([color]).with_radii([thin]),
    )?;
    log(
        format!("{base}/platform"),
        &rerun::LineStrips3D::new([drawing.platform.clone()]).with_colors([color]).with_radii([thin]),
    )?;
    log(
        format!("{base}/camera"),
        &rerun::Arrows3D::from_vectors([drawing.camera])
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(3.0)]),
    )?;
    Ok(())
}

fn log_actuators(rec: &RecordingStream, base: &str, drawing: &RobotDrawing) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        format!("{base}/actuators"),
        &rerun::Arrows3D::from_vectors(drawing.actuators.iter().map(|s| s[1]))
            .with_labels(["u1", "u2", "u3"])
            .with_colors([colors::BASE])
            .with_radii([rerun::Radius::new_ui_points(2.5)]),
    )
}

fn log_home_robot(rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
    let home = RobotDrawing::new(&[0.0; 3], &nalgebra::Rotation3::identity());
    log_actuators(rec, "home/robot", &home)?;
    log_actuators(rec, "robot", &home)?;
    log_robot(rec, "home/robot", &home, colors::NOMINAL, true)
}

/// Everything of one slice, at time `sigma_deg`.
pub fn log_slice(
    rec: &RecordingStream,
    layout: &Layout,
    slice: &Slice,
    stats: &SliceStats,
    mode: WorkingMode,
) -> rerun::RecordingStreamResult<()> {
    rec.set_time_sequence(TIMELINE, slice.sigma_deg);
    log_maps(rec, layout, slice)?;
    log_slice_singularities(rec, layout, slice)?;
    log_worst_pose(rec, slice, stats, mode)?;
    log_stats(rec, stats)?;
    rec.log("notes/slice", &rerun::TextDocument::from_markdown(slice_markdown(stats)))?;
    Ok(())
}

fn log_maps(rec: &RecordingStream, layout: &Layout, slice: &Slice) -> rerun::RecordingStreamResult<()> {
    let p = layout.raster.pixels;
    rec.log("maps/alpha_max_deg", &depth_image(&slice.alpha_max_deg(), p, layout.color_max_deg))?;
    rec.log("maps/beta_max_deg", &depth_image(&slice.beta_max_deg(), p, layout.color_max_deg))?;
    rec.log("maps/alpha_amplification", &depth_image(&slice.alpha_amplification(), p, layout.amplification_max))?;
    rec.log("maps/beta_amplification", &depth_image(&slice.beta_amplification(), p, layout.amplification_max))?;
    if let Some(tol) = layout.tol {
        rec.log("maps/alpha_gap", &depth_image(&slice.alpha_gap(), p, tol))?;
        rec.log("maps/beta_gap", &depth_image(&slice.beta_gap(), p, tol))?;
    }
    let class = |alpha: bool| -> Vec<u8> {
        slice
            .pixels
            .iter()
            .map(|px| match px {
                // An uncertified pixel's argmax is not known: no class.
                Pixel::Valid(m) if m.certified != Some(false) => {
                    CLASS_CORNER + (if alpha { m.alpha.location } else { m.beta.location }) as u8
                }
                _ => 0,
            })
            .collect()
    };
    // The viewer paints NaN depth with the colour map's first colour: cover it with an
    // opaque mask (dark outside the disc, grey at singular pixels), transparent elsewhere.
    let mask: Vec<u8> = slice
        .pixels
        .iter()
        .flat_map(|px| match px {
            Pixel::Outside => [18, 18, 18, 255],
            Pixel::Singular => [128, 128, 128, 255],
            Pixel::Valid(_) => [0, 0, 0, 0],
        })
        .collect();
    rec.log(
        "maps/mask",
        &rerun::Image::from_rgba32(mask, [p as u32, p as u32]).with_opacity(0.99).with_draw_order(-5.0),
    )?;
    let fmt = rerun::ImageFormat::segmentation([p as u32, p as u32], rerun::ChannelDatatype::U8);
    rec.log("maps/argmax/alpha", &rerun::SegmentationImage::new(class(true), fmt).with_opacity(1.0))?;
    rec.log("maps/argmax/beta", &rerun::SegmentationImage::new(class(false), fmt).with_opacity(1.0))?;
    Ok(())
}

fn log_slice_singularities(rec: &RecordingStream, layout: &Layout, slice: &Slice) -> rerun::RecordingStreamResult<()> {
    let raster = &layout.raster;
    let crosses = geometry::slice_crosses(raster, slice.sigma());
    let size = raster.pixels as f32 / 45.0;
    let strips: Vec<geometry::Strip2> = crosses.iter().flat_map(|(_, p)| geometry::cross(*p, size)).collect();
    let labels: Vec<String> = crosses.iter().flat_map(|(c, _)| [c.name(), String::new()]).collect();
    rec.log(
        "singularities/slice/points",
        &rerun::LineStrips2D::new(strips)
            .with_labels(labels)
            .with_colors([colors::SINGULAR])
            .with_radii([rerun::Radius::new_ui_points(1.5)])
            .with_draw_order(60.0),
    )?;
    let curves = geometry::slice_curves(raster, slice.sigma(), 6);
    let dashes: Vec<geometry::Strip2> = curves.into_iter().flat_map(|(_, d)| d).collect();
    rec.log(
        "singularities/slice/curves",
        &rerun::LineStrips2D::new(dashes)
            .with_colors([colors::SINGULAR])
            .with_radii([rerun::Radius::new_ui_points(1.5)])
            .with_draw_order(59.0),
    )?;
    rec.log(
        "singularities/tt_space/slice",
        &rerun::LineStrips3D::new([geometry::tt_space_slice_ring(raster.theta_max, slice.sigma())])
            .with_colors([[255u8, 255, 255]])
            .with_radii([rerun::Radius::new_ui_points(1.0)]),
    )?;
    Ok(())
}

fn log_worst_pose(
    rec: &RecordingStream,
    slice: &Slice,
    stats: &SliceStats,
    mode: WorkingMode,
) -> rerun::RecordingStreamResult<()> {
    let Some(worst) = stats.worst_alpha else { return Ok(()) };
    let tt = slice.tt_at(worst.pixel).expect("worst pixel is inside the disc");
    let r0 = orientation_from_tt(tt);
    let Ok(q0) = crate::agile_eye::inverse_kinematics(&r0, mode) else { return Ok(()) };
    let dq = worst.joint_offsets_deg.map(f64::to_radians);
    let q1 = [q0[0] + dq[0], q0[1] + dq[1], q0[2] + dq[2]];
    let Ok(r1) = crate::agile_eye::direct_kinematics_in_mode(&q1, mode) else { return Ok(()) };
    log_robot(rec, "robot/nominal", &RobotDrawing::new(&q0, &r0), colors::NOMINAL, false)?;
    log_robot(rec, "robot/actual", &RobotDrawing::new(&q1, &r1), colors::ACTUAL, false)?;
    Ok(())
}

fn log_stats(rec: &RecordingStream, stats: &SliceStats) -> rerun::RecordingStreamResult<()> {
    for (path, v) in [
        ("stats/alpha_max_deg/max", stats.alpha_max_deg.max),
        ("stats/alpha_max_deg/mean", stats.alpha_max_deg.mean),
        ("stats/beta_max_deg/max", stats.beta_max_deg.max),
        ("stats/beta_max_deg/mean", stats.beta_max_deg.mean),
        ("stats/singular_pixels", stats.pixels.singular as f64),
        ("stats/uncertified_pixels", stats.uncertified.map_or(f64::NAN, |u| u as f64)),
    ] {
        if v.is_finite() {
            rec.log(path, &rerun::Scalars::single(v))?;
        }
    }
    Ok(())
}

/// The per-slice note.
pub fn slice_markdown(s: &SliceStats) -> String {
    let worst = |w: &Option<crate::sweep::stats::Worst>| match w {
        Some(w) => format!(
            "{:.4}° at (φ, θ) = ({:.1}°, {:.1}°), joint offsets ({:+.4}°, {:+.4}°, {:+.4}°), {}",
            w.value_deg,
            w.tt_deg[0],
            w.tt_deg[1],
            w.joint_offsets_deg[0],
            w.joint_offsets_deg[1],
            w.joint_offsets_deg[2],
            w.location
        ),
        None => "no valid pixel".to_owned(),
    };
    let a = &s.argmax;
    format!(
        "## Slice σ = {}°\n\n\
         | | max | mean | median |\n|---|---|---|---|\n\
         | α_max (deg) | {:.4} | {:.4} | {:.4} |\n| β_max (deg) | {:.4} | {:.4} | {:.4} |\n\n\
         Worst α: {}.\n\nWorst β: {}.\n\n\
         Pixels: {} valid, {} singular (NaN), {} outside the disc.\n\n\
         Where the maximum lies in the joint-error box (pixels): α: {} corner, {} edge, {} face, {} inside; \
         β: {} corner, {} edge, {} face, {} inside.\n",
        s.sigma_deg,
        s.alpha_max_deg.max,
        s.alpha_max_deg.mean,
        s.alpha_max_deg.median,
        s.beta_max_deg.max,
        s.beta_max_deg.mean,
        s.beta_max_deg.median,
        worst(&s.worst_alpha),
        worst(&s.worst_beta),
        s.pixels.valid,
        s.pixels.singular,
        s.pixels.outside,
        a.alpha.corner,
        a.alpha.edge,
        a.alpha.face,
        a.alpha.inside,
        a.beta.corner,
        a.beta.edge,
        a.beta.face,
        a.beta.inside,
    )
}

fn map_view(name: &str, map: &str) -> Spatial2DView {
    overlay_view(name, &format!("/maps/{map}"), true)
}

/// A 2D view of one map with the polar frame, the mask and the singularities over it, and
/// the colour legend where the map uses the shared degree scale.
fn overlay_view(name: &str, entity: &str, legend: bool) -> Spatial2DView {
    let mut contents = vec![
        format!("+ {entity}"),
        "+ /maps/mask".to_owned(),
        "+ /polar/**".to_owned(),
        "+ /singularities/slice/**".to_owned(),
    ];
    if legend {
        contents.push("+ /legend/**".to_owned());
    }
    Spatial2DView::new(name).with_origin("/").with_contents(contents)
}

/// The entity path of one working mode's map: `modes/<label>/<name>` (the label's `+` is
/// escaped in the path's string form, `modes/\+-\+/...`).
pub fn mode_path(mode: WorkingMode, name: &str) -> rerun::EntityPath {
    rerun::EntityPath::new(vec!["modes".into(), mode.to_string().into(), name.into()])
}

/// One tab with the alpha and beta maps of the eight working modes, and the note.
fn modes_tab() -> rerun::blueprint::ContainerLike {
    let mut views: Vec<rerun::blueprint::ContainerLike> = Vec::new();
    for (m, greek) in [("alpha_max_deg", "α"), ("beta_max_deg", "β")] {
        for mode in WorkingMode::all() {
            views
                .push(overlay_view(&format!("{greek} max, mode {mode}"), &mode_path(mode, m).to_string(), true).into());
        }
    }
    views.push(TextDocumentView::new("What the working modes show").with_origin("/modes/notes").into());
    rerun::blueprint::Grid::new(views).with_grid_columns(4).with_name("Working modes").into()
}

/// The comparison's tabs: one grid per Euler convention (angles by row; robot frame, T&T
/// frame and their difference by column), and one for the pair and the single angle.
fn compare_tabs() -> Vec<rerun::blueprint::ContainerLike> {
    let mut tabs: Vec<rerun::blueprint::ContainerLike> = Vec::new();
    for conv in Convention::ALL {
        let mut views: Vec<rerun::blueprint::ContainerLike> = Vec::new();
        for a in 1..=3 {
            for (frame, label) in
                [("robot_base", "robot base frame"), ("tt_base", "T&T base frame"), ("difference", "|difference|")]
            {
                let path = format!("/compare/euler_{}/{frame}/angle{a}_deg", conv.name());
                views.push(
                    overlay_view(&format!("{} angle {a} error, {label}", conv.name().to_uppercase()), &path, true)
                        .into(),
                );
            }
        }
        tabs.push(
            rerun::blueprint::Grid::new(views)
                .with_grid_columns(3)
                .with_name(format!("{} Euler errors in two frames", conv.name().to_uppercase()))
                .into(),
        );
    }
    let mut views: Vec<rerun::blueprint::ContainerLike> = Vec::new();
    for (m, greek) in [("alpha", "α"), ("beta", "β")] {
        views.push(map_view(&format!("{greek} max, robot base frame"), &format!("{m}_max_deg")).into());
        views.push(
            overlay_view(&format!("{greek} max, T&T base frame"), &format!("/compare/pair/tt_base/{m}_max_deg"), true)
                .into(),
        );
        views.push(
            overlay_view(&format!("{greek} |difference| (zero)"), &format!("/compare/pair/difference/{m}_deg"), true)
                .into(),
        );
    }
    views.push(overlay_view("single rotation angle max (deg)", "/compare/rotation_angle_max_deg", true).into());
    views.push(overlay_view("tilt share α²/(α²+β²) (0 to 1)", "/compare/tilt_share", false).into());
    views.push(TextDocumentView::new("What the comparison shows").with_origin("/compare/notes").into());
    tabs.push(
        rerun::blueprint::Grid::new(views).with_grid_columns(3).with_name("Error pair vs frames, single angle").into(),
    );
    tabs
}

/// The layout: alpha and beta maps (with tabs for amplification and argmax), the robot,
/// the T&T singularity space, the statistics and the notes.
pub fn blueprint(with_gaps: bool, with_compare: bool, with_modes: bool) -> Blueprint {
    let argmax_view = |name: &str, m: &str| {
        Spatial2DView::new(name).with_origin("/").with_contents([
            format!("+ /maps/argmax/{m}"),
            "+ /polar/**".to_owned(),
            "+ /singularities/slice/**".to_owned(),
        ])
    };
    let tabs = |m: &str, greek: &str| {
        let mut views = vec![
            map_view(&format!("{greek} max (deg)"), &format!("{m}_max_deg")).into(),
            map_view(&format!("{greek} amplification ({greek} max / ε)"), &format!("{m}_amplification")).into(),
            argmax_view(&format!("{greek} argmax in the box"), m).into(),
        ];
        if with_gaps {
            views.push(map_view(&format!("{greek} certified gap (upper − lower) / lower"), &format!("{m}_gap")).into());
        }
        Tabs::new(views)
    };
    let (alpha, beta) = (tabs("alpha", "α"), tabs("beta", "β"));
    let robot = Tabs::new([
        Spatial3DView::new("Agile Eye at the slice's worst α").with_origin("/robot").into(),
        Spatial3DView::new("Agile Eye at home").with_origin("/home").into(),
    ]);
    let right = Vertical::new([
        robot.into(),
        Spatial3DView::new("Singularities in T&T space (θcosφ, θsinφ, σ) deg")
            .with_origin("/singularities/tt_space")
            .into(),
        Tabs::new([
            TimeSeriesView::new("Errors over σ (deg)")
                .with_origin("/stats")
                .with_contents(["+ /stats/alpha_max_deg/**", "+ /stats/beta_max_deg/**"])
                .into(),
            TimeSeriesView::new("Pixel counts over σ")
                .with_origin("/stats")
                .with_contents(["+ /stats/singular_pixels", "+ /stats/uncertified_pixels"])
                .into(),
        ])
        .into(),
        Tabs::new([
            TextDocumentView::new("This slice").with_origin("/notes/slice").into(),
            TextDocumentView::new("About").with_origin("/notes/about").into(),
        ])
        .into(),
    ]);
    let main = Horizontal::new([alpha.into(), beta.into(), right.into()]).with_column_shares([1.0f32, 1.0, 0.8]);
    let root: rerun::blueprint::ContainerLike = if with_compare || with_modes {
        let mut tabs = vec![main.with_name("Accuracy maps").into()];
        if with_compare {
            tabs.extend(compare_tabs());
        }
        if with_modes {
            tabs.push(modes_tab());
        }
        Tabs::new(tabs).into()
    } else {
        main.into()
    };
    Blueprint::new(root).with_auto_views(false).with_time_panel(TimePanel::new().with_timeline(TIMELINE))
}

/// The markdown note on what the recording shows.
pub fn about_markdown(params_md: &str, layout: &Layout) -> String {
    let p = layout.raster.pixels;
    format!(
        "# Rotational accuracy of the Agile Eye\n\n\
         After Briot & Bonev, *A pair of measures of rotational error for axisymmetric robot end-effectors*. \
         For each torsion slice σ (the timeline `sigma_deg`), each pixel is a nominal orientation with T&T angles \
         (φ, θ, σ); every actuated joint errs within ±ε, and the maps show the largest resulting errors of the camera:\n\n\
         - **α**: tilt of its axis of symmetry (1,1,1)/√3, degrees;\n\
         - **β**: torsion about that axis, degrees.\n\n\
         ## Parameters\n\n{params_md}\n\
         ## Reading the maps\n\n\
         Polar plots: the centre is θ = 0, the rim θ = {:.0}°; azimuth φ is counter-clockwise from the right (φ = 0). \
         Rings every 15° of tilt. Pixel (col, row) of the {p} x {p} image has its centre at \
         x = (col + 0.5 − P/2)·2θmax/P, y = (P/2 − row − 0.5)·2θmax/P, θ = hypot(x, y), φ = atan2(y, x). \
         The colour scale is the same on every slice and for α and β: 0 to {:.4}° (viridis; brighter is worse; values \
         above are clipped). Pixels outside the disc, or where the nominal or a perturbed pose is singular or leaves \
         its assembly mode, are NaN (no value on hover).\n\n\
         Red crosses are where the slice meets the singularity curves C1+, C2+, C3+; at σ = 120° the slice contains \
         the curves C1−, C2−, C3− whole (dashed). Errors grow without bound toward them.\n\n\
         The amplification tabs show α_max/ε and β_max/ε (shared scale 0 to {:.1}); the argmax tabs show where in the \
         joint-error box the maximum was found: corner, edge, face or inside.\n\n\
         The 3D view poses the robot at the slice's worst-α pixel: blue is nominal, orange the worst actual pose \
         (platform and camera axis).\n{}",
        layout.raster.theta_max.to_degrees(),
        layout.color_max_deg,
        layout.amplification_max,
        layout.tol.map_or(String::new(), |tol| format!(
            "\n## Certified maxima\n\nThe maps show the largest error attained at a joint error in the box (a lower bound); \
             the gap tabs show (upper − lower)/lower, where upper is a proven upper bound, on a scale 0 to {tol:e}. \
             Pixels whose gap could not be closed to {tol:e} within the budget (next to singularities) are counted as \
             uncertified (`stats/uncertified_pixels`) and show a gap above the scale; their argmax class is left blank.\n"
        )),
    )
}

/// The comparison of one slice, at the current time.
pub fn log_compare(rec: &RecordingStream, layout: &Layout, cmp: &CompareSlice) -> rerun::RecordingStreamResult<()> {
    let p = layout.raster.pixels;
    let deg = |x: f64| x.to_degrees();
    for (ci, conv) in Convention::ALL.iter().enumerate() {
        for a in 0..3 {
            for (fi, frame) in crate::sweep::compare::FRAMES.iter().enumerate() {
                let map = cmp.map(|m| deg(m.euler[ci][fi][a]));
                rec.log(
                    format!("compare/euler_{}/{frame}/angle{}_deg", conv.name(), a + 1),
                    &depth_image(&map, p, layout.color_max_deg),
                )?;
            }
            let diff = cmp.map(|m| deg((m.euler[ci][0][a] - m.euler[ci][1][a]).abs()));
            rec.log(
                format!("compare/euler_{}/difference/angle{}_deg", conv.name(), a + 1),
                &depth_image(&diff, p, layout.color_max_deg),
            )?;
        }
    }
    for (k, m) in ["alpha", "beta"].iter().enumerate() {
        rec.log(
            format!("compare/pair/tt_base/{m}_max_deg"),
            &depth_image(&cmp.map(|c| deg(c.pair[1][k])), p, layout.color_max_deg),
        )?;
        let diff = cmp.map(|c| deg((c.pair[0][k] - c.pair[1][k]).abs()));
        rec.log(format!("compare/pair/difference/{m}_deg"), &depth_image(&diff, p, layout.color_max_deg))?;
    }
    rec.log(
        "compare/rotation_angle_max_deg",
        &depth_image(&cmp.map(|c| deg(c.rotation_angle)), p, layout.color_max_deg),
    )?;
    rec.log("compare/tilt_share", &depth_image(&cmp.map(|c| c.tilt_share), p, 1.0))?;
    rec.log("compare/notes", &rerun::TextDocument::from_markdown(compare_markdown(cmp)))?;
    Ok(())
}

/// What the comparison of one slice shows, with its numbers.
pub fn compare_markdown(cmp: &CompareSlice) -> String {
    let valid: Vec<&crate::sweep::compare::CompareMax> = cmp.pixels.iter().flatten().collect();
    let max_of = |f: &dyn Fn(&crate::sweep::compare::CompareMax) -> f64| valid.iter().map(|m| f(m)).fold(0.0, f64::max);
    let mut rows = String::new();
    for (ci, conv) in Convention::ALL.iter().enumerate() {
        for a in 0..3 {
            let change = max_of(&|m| {
                let (x, y) = (m.euler[ci][0][a], m.euler[ci][1][a]);
                (x - y).abs() / x.max(y)
            });
            let pixels_10 = valid
                .iter()
                .filter(|m| {
                    let (x, y) = (m.euler[ci][0][a], m.euler[ci][1][a]);
                    (x - y).abs() > 0.1 * x.max(y)
                })
                .count();
            rows += &format!(
                "| {} angle {} | {:.4} | {:.4} | {:.0} % | {} |\n",
                conv.name().to_uppercase(),
                a + 1,
                max_of(&|m| m.euler[ci][0][a]).to_degrees(),
                max_of(&|m| m.euler[ci][1][a]).to_degrees(),
                100.0 * change,
                pixels_10
            );
        }
    }
    let pair_change = max_of(&|m| {
        (0..2).map(|k| (m.pair[0][k] - m.pair[1][k]).abs() / m.pair[0][k].max(m.pair[1][k])).fold(0.0, f64::max)
    });
    let mean_share = valid.iter().map(|m| m.tilt_share).sum::<f64>() / valid.len().max(1) as f64;
    format!(
        "## Euler angles against the error pair, σ = {}°\n\n\
         The same joint errors, the same poses: only the base frame in which the orientations are written changes \
         (the robot's own base frame, or the T&T frame whose z axis is the camera's rest axis).\n\n\
         | Euler angle | max error, robot frame (deg) | max error, T&T frame (deg) | largest change between frames | pixels changing > 10 % |\n\
         |---|---|---|---|---|\n{rows}\n\
         The error pair computed from the orientations written in either frame: largest relative difference \
         {pair_change:.1e} over {} pixels (rounding). Euler-angle errors are not a property of the robot; α and β are.\n\n\
         The single bi-invariant rotation angle reaches {:.4}° at most; on average {:.0} % of its square is tilt of the \
         camera axis (α²/(α²+β²) at its worst corner), the rest torsion about it, which an axisymmetric tool may not care about.\n",
        cmp.sigma_deg,
        valid.len(),
        max_of(&|m| m.rotation_angle).to_degrees(),
        100.0 * mean_share,
    )
}

/// One working mode's maps of a slice, at the current time.
pub fn log_mode_maps(
    rec: &RecordingStream,
    layout: &Layout,
    mode: WorkingMode,
    slice: &Slice,
) -> rerun::RecordingStreamResult<()> {
    let p = layout.raster.pixels;
    rec.log(mode_path(mode, "alpha_max_deg"), &depth_image(&slice.alpha_max_deg(), p, layout.color_max_deg))?;
    rec.log(mode_path(mode, "beta_max_deg"), &depth_image(&slice.beta_max_deg(), p, layout.color_max_deg))
}

/// The note on the working modes of one slice, from measured figures.
pub fn modes_markdown(sigma_deg: i64, across_modes: f64, check: &crate::sweep::symmetry::SymmetryCheck) -> String {
    format!(
        "## Working modes and symmetry, σ = {sigma_deg}°\n\n\
         - Largest relative difference between the maps of the eight working modes, over all pixels: **{across_modes:.1e}** \
         (rounding). Changing the sign of leg i turns its intermediate axis w_i into −w_i (q_i + 180°), which leaves the \
         closure equations, the direct kinematics and the Jacobian unchanged: on the Agile Eye the maps do not depend on \
         the working mode.\n\
         - Three-fold symmetry, φ → φ + 120° (the robot turned about its axis (1,1,1), legs permuted): largest relative \
         difference {:.1e} over {} poses. Every map shares it.\n\
         - Mirror φ → −φ in the same slice: {:.1e}; between this slice and σ' = 240° − σ: {:.1e}. The maps are periodic \
         but not symmetric, except the slice σ = 120°, which is its own mirror.\n",
        check.turned, check.poses, check.mirror, check.mirror_slice
    )
}
