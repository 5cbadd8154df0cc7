//! The comparison's maps: `compare/*` (its note is in [`super::notes`]).

use super::maps::depth_image;
use super::{At, ColorScales, RecordError, Recording};
use crate::euler::Convention;
use crate::sweep::compare::{CompareSlice, FRAMES};

/// Every map of one slice's comparison; all but the tilt share on the shared degree scale.
pub(super) fn log_compare_maps(
    rec: &Recording,
    at: At,
    scales: &ColorScales,
    cmp: &CompareSlice,
) -> Result<(), RecordError> {
    log_euler_maps(rec, at, scales, cmp)?;
    log_pair_maps(rec, at, scales, cmp)?;
    let p = cmp.raster.pixels;
    rec.log("compare/rotation_angle_max_deg", at, &depth_image(&cmp.rotation_angle_deg(), p, scales.color_max_deg))?;
    rec.log("compare/tilt_share", at, &depth_image(&cmp.tilt_share(), p, 1.0))
}

/// `compare/euler_{zyx,zyz}/{robot_base,tt_base,difference}/angle{1,2,3}_deg`.
fn log_euler_maps(rec: &Recording, at: At, scales: &ColorScales, cmp: &CompareSlice) -> Result<(), RecordError> {
    let image = |map: Vec<f32>| depth_image(&map, cmp.raster.pixels, scales.color_max_deg);
    for (ci, conv) in Convention::ALL.iter().enumerate() {
        for a in 0..3 {
            for (fi, frame) in FRAMES.iter().enumerate() {
                let path = format!("compare/euler_{}/{frame}/angle{}_deg", conv.name(), a + 1);
                rec.log(path, at, &image(cmp.euler_deg(ci, fi, a)))?;
            }
            let path = format!("compare/euler_{}/difference/angle{}_deg", conv.name(), a + 1);
            rec.log(path, at, &image(cmp.euler_difference_deg(ci, a)))?;
        }
    }
    Ok(())
}

/// `compare/pair/tt_base/{alpha,beta}_max_deg` and `compare/pair/difference/{alpha,beta}_deg`.
fn log_pair_maps(rec: &Recording, at: At, scales: &ColorScales, cmp: &CompareSlice) -> Result<(), RecordError> {
    let image = |map: Vec<f32>| depth_image(&map, cmp.raster.pixels, scales.color_max_deg);
    for (k, m) in ["alpha", "beta"].iter().enumerate() {
        rec.log(format!("compare/pair/tt_base/{m}_max_deg"), at, &image(cmp.pair_deg(1, k)))?;
        rec.log(format!("compare/pair/difference/{m}_deg"), at, &image(cmp.pair_difference_deg(k)))?;
    }
    Ok(())
}
