//! The maps of a slice as images: `maps/*` and `modes/*`.

use super::{At, CLASS_CORNER, ColorScales, RecordError, Recording, colors};
use crate::robot::WorkingMode;
use crate::sweep::modes::ModeMaps;
use crate::sweep::{Pixel, Slice, Status};

/// A `p x p` map as a depth image, viridis over `[0, range_max]`.
pub(super) fn depth_image(values: &[f32], p: usize, range_max: f64) -> rerun::DepthImage {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    rerun::DepthImage::new(bytes, rerun::ImageFormat::depth([p as u32, p as u32], rerun::ChannelDatatype::F32))
        .with_colormap(rerun::components::Colormap::Viridis)
        .with_depth_range([0.0, range_max])
        .with_meter(1.0)
}

/// Every map of one slice.
pub(super) fn log_maps(rec: &Recording, at: At, scales: &ColorScales, slice: &Slice) -> Result<(), RecordError> {
    log_value_maps(rec, at, scales, slice)?;
    if let Some(gap_max) = scales.gap_max {
        log_gap_maps(rec, at, gap_max, slice)?;
    }
    log_mask(rec, at, slice)?;
    log_argmax_maps(rec, at, slice)
}

/// `maps/{alpha,beta}_max_deg` and `maps/{alpha,beta}_amplification`.
fn log_value_maps(rec: &Recording, at: At, scales: &ColorScales, slice: &Slice) -> Result<(), RecordError> {
    let p = slice.raster.pixels;
    rec.log("maps/alpha_max_deg", at, &depth_image(&slice.alpha_max_deg(), p, scales.color_max_deg))?;
    rec.log("maps/beta_max_deg", at, &depth_image(&slice.beta_max_deg(), p, scales.color_max_deg))?;
    rec.log("maps/alpha_amplification", at, &depth_image(&slice.alpha_amplification(), p, scales.amplification_max))?;
    rec.log("maps/beta_amplification", at, &depth_image(&slice.beta_amplification(), p, scales.amplification_max))
}

/// `maps/{alpha,beta}_gap`, on the scale `[0, gap_max]`.
fn log_gap_maps(rec: &Recording, at: At, gap_max: f64, slice: &Slice) -> Result<(), RecordError> {
    let p = slice.raster.pixels;
    rec.log("maps/alpha_gap", at, &depth_image(&slice.alpha_gap(), p, gap_max))?;
    rec.log("maps/beta_gap", at, &depth_image(&slice.beta_gap(), p, gap_max))
}

/// `maps/mask`. The viewer paints NaN depth with the colour map's first colour: an opaque
/// mask covers it (dark outside the disc, grey at singular pixels). It also marks a certifying
/// method's pixels that are not certified: opaque at those whose box holds a singularity (no
/// finite maximum to show), hatched over the values attained at the unresolved ones;
/// transparent elsewhere.
fn log_mask(rec: &Recording, at: At, slice: &Slice) -> Result<(), RecordError> {
    let p = slice.raster.pixels;
    let mask: Vec<u8> = slice.pixels.iter().enumerate().flat_map(|(i, px)| mask_color(px, i % p + i / p)).collect();
    let size = [p as u32, p as u32];
    rec.log("maps/mask", at, &rerun::Image::from_rgba32(mask, size).with_opacity(0.99).with_draw_order(-5.0))
}

/// The mask's colour of a pixel, `parity` its column plus row (every other pixel hatched).
fn mask_color(px: &Pixel, parity: usize) -> [u8; 4] {
    match px {
        Pixel::Outside => colors::OUTSIDE,
        Pixel::Singular => colors::NOMINAL_SINGULAR,
        Pixel::Unreachable => colors::UNREACHABLE,
        Pixel::Valid(m) => match m.status {
            Some(Status::SingularInBox { .. }) => colors::SINGULAR_IN_BOX,
            Some(Status::Unresolved) if parity.is_multiple_of(2) => colors::UNRESOLVED,
            _ => [0, 0, 0, 0],
        },
    }
}

/// `maps/argmax/{alpha,beta}`: where in the box each maximum lies, as class ids.
fn log_argmax_maps(rec: &Recording, at: At, slice: &Slice) -> Result<(), RecordError> {
    let class = |alpha: bool| -> Vec<u8> {
        slice
            .pixels
            .iter()
            .map(|px| match px {
                // A pixel not certified has no known argmax: no class.
                Pixel::Valid(m) if m.status.is_none() || m.is_certified() => {
                    CLASS_CORNER + (if alpha { m.alpha.location } else { m.beta.location }) as u8
                }
                _ => 0,
            })
            .collect()
    };
    let p = slice.raster.pixels as u32;
    let fmt = rerun::ImageFormat::segmentation([p, p], rerun::ChannelDatatype::U8);
    rec.log("maps/argmax/alpha", at, &rerun::SegmentationImage::new(class(true), fmt).with_opacity(1.0))?;
    rec.log("maps/argmax/beta", at, &rerun::SegmentationImage::new(class(false), fmt).with_opacity(1.0))
}

/// `maps/argmax`: the classes of the argmax maps.
pub(super) fn log_argmax_classes(rec: &Recording) -> Result<(), RecordError> {
    rec.log(
        "maps/argmax",
        At::Static,
        &rerun::AnnotationContext::new([
            (1u16, "corner", rerun::Rgba32::from_rgb(68, 119, 170)),
            (2, "edge", rerun::Rgba32::from_rgb(102, 204, 238)),
            (3, "face", rerun::Rgba32::from_rgb(228, 200, 60)),
            (4, "inside", rerun::Rgba32::from_rgb(238, 102, 119)),
        ]),
    )
}

/// The entity path of one working mode's map: `modes/<label>/<name>` (the label's `+` is
/// escaped in the path's string form, `modes/\+-\+/...`).
pub fn mode_path(mode: WorkingMode, name: &str) -> rerun::EntityPath {
    rerun::EntityPath::new(vec!["modes".into(), mode.to_string().into(), name.into()])
}

/// `modes/<label>/{alpha,beta}_max_deg` of one working mode, `p x p`.
pub(super) fn log_mode_maps(
    rec: &Recording,
    at: At,
    scales: &ColorScales,
    p: usize,
    maps: &ModeMaps,
) -> Result<(), RecordError> {
    rec.log(mode_path(maps.mode, "alpha_max_deg"), at, &depth_image(&maps.alpha_max_deg, p, scales.color_max_deg))?;
    rec.log(mode_path(maps.mode, "beta_max_deg"), at, &depth_image(&maps.beta_max_deg, p, scales.color_max_deg))
}
