//! The recording's notes, markdown from computed figures: what the recording shows, each
//! slice's figures, the comparison's and the working modes'.

use super::{At, ColorScales, RecordError, Recording};
use crate::euler::Convention;
use crate::mechanism::Mechanism;
use crate::sweep::compare::CompareSummary;
use crate::sweep::description::Parameters;
use crate::sweep::modes::ModesSlice;
use crate::sweep::stats::Worst;
use crate::sweep::{Raster, SliceStats};

/// `notes/about`, static.
pub(super) fn log_about(rec: &Recording, markdown: &str) -> Result<(), RecordError> {
    rec.log("notes/about", At::Static, &rerun::TextDocument::from_markdown(markdown))
}

/// `notes/slice`.
pub(super) fn log_slice(rec: &Recording, at: At, stats: &SliceStats) -> Result<(), RecordError> {
    rec.log("notes/slice", at, &rerun::TextDocument::from_markdown(slice_markdown(stats)))
}

/// `compare/notes`.
pub(super) fn log_compare(rec: &Recording, at: At, summary: &CompareSummary) -> Result<(), RecordError> {
    rec.log("compare/notes", at, &rerun::TextDocument::from_markdown(compare_markdown(summary)))
}

/// `modes/notes`.
pub(super) fn log_modes(rec: &Recording, at: At, modes: &ModesSlice) -> Result<(), RecordError> {
    rec.log("modes/notes", at, &rerun::TextDocument::from_markdown(modes_markdown(modes)))
}

/// The parameters as a markdown list.
pub fn parameters_markdown(p: &Parameters) -> String {
    let mut samples =
        p.samples.map_or(String::new(), |n| format!(", N = {n} samples per joint ({} solves per pixel)", n * n * n));
    if let (Some(tol), Some(budget)) = (p.tol, p.budget) {
        samples = format!(", relative tolerance {tol:e}, budget {budget} regions per pixel and measure");
    }
    format!(
        "- torsion slices σ: {:?} deg\n- disc: θ ≤ {}°, {} x {} pixels\n- joint errors: ±{}° on each actuated joint\n\
         - method: {}{samples}\n- working mode: {}\n- robot: {} (file hash {})\n",
        p.sigma_deg, p.theta_max_deg, p.pixels, p.pixels, p.eps_deg, p.method, p.mode, p.robot, p.robot_hash
    )
}

/// The markdown note on what the recording shows.
pub fn about_markdown(parameters: &Parameters, raster: &Raster, scales: &ColorScales, robots: &[&Mechanism]) -> String {
    // Several designs: each in its subtree, the text of the first whose singularities are traced.
    let mechanism = robots.iter().find(|m| m.singularity_curves().is_none()).unwrap_or(&robots[0]);
    let p = raster.pixels;
    let certified = match (parameters.tol, scales.gap_max) {
        (Some(tol), Some(gap_max)) => format!(
            "\n## Certified maxima\n\nThe maps show the largest error attained at a joint error in the box (a lower bound); \
             the gap tabs show (upper − lower)/lower, where upper is a proven upper bound, on a scale 0 to {gap_max:e}. \
             Every valid pixel has a status, counted in `stats/*_pixels` and drawn on the mask: certified (gap within \
             {tol:e}); singular in the box (magenta: some joint error of the box drives the robot through a \
             singularity, so there is no finite maximum; the map shows the largest corner or grid value); or \
             unresolved (hatched: the gap stays open next to a singularity; the map shows the largest value proven on the branch, for the Agile Eye at least the 11³ grid's). \
             The argmax class of a pixel not certified is left blank.\n"
        ),
        _ => String::new(),
    };
    let (title, axis, singularities) = if mechanism.singularity_curves().is_some() {
        (
            "the Agile Eye".to_owned(),
            "(1,1,1)/√3".to_owned(),
            "Red crosses are where the slice meets the singularity curves C1+, C2+, C3+; at σ = 120° the slice contains \
             the curves C1−, C2−, C3− whole (dashed). Errors grow without bound toward them."
                .to_owned(),
        )
    } else {
        let a = mechanism.axis_platform();
        let names: Vec<&str> = robots.iter().map(|m| m.name()).collect();
        let (title, axis) = if robots.len() > 1 {
            (format!("designs {} side by side", names.join(", ")), "(each design's own)".to_owned())
        } else {
            (format!("robot {}", mechanism.name()), format!("({:.4}, {:.4}, {:.4}) of the platform", a.x, a.y, a.z))
        };
        (
            title,
            axis,
            "Orientations the robot cannot reach (no joint angle closes some leg) are dark slate on the mask. \
             Red curves are where a leg's two closures meet (det B = 0, the edge of what it reaches), yellow ones \
             where det A = 0 (parallel singularities, in the map's working mode); red crosses are where a leg is \
             singular whatever its joint. Errors grow without bound toward the curves. The 3D view stacks every \
             slice's curves in T&T space."
                .to_owned(),
        )
    };
    format!(
        "# Rotational accuracy of {title}\n\n\
         After Briot & Bonev, *A pair of measures of rotational error for axisymmetric robot end-effectors*. \
         For each torsion slice σ (the timeline `sigma_deg`), each pixel is a nominal orientation with T&T angles \
         (φ, θ, σ); every actuated joint errs within ±ε, and the maps show the largest resulting errors of the camera:\n\n\
         - **α**: tilt of its axis of symmetry {axis}, degrees;\n\
         - **β**: torsion about that axis, degrees.\n\n\
         ## Parameters\n\n{}\n\
         ## Reading the maps\n\n\
         Polar plots: the centre is θ = 0, the rim θ = {:.0}°; azimuth φ is counter-clockwise from the right (φ = 0). \
         Rings every 15° of tilt. Pixel (col, row) of the {p} x {p} image has its centre at \
         x = (col + 0.5 − P/2)·2θmax/P, y = (P/2 − row − 0.5)·2θmax/P, θ = hypot(x, y), φ = atan2(y, x). \
         The colour scale is the same on every slice and for α and β: 0 to {:.4}° (viridis; brighter is worse; values \
         above are clipped). Pixels outside the disc, or where the nominal or a perturbed pose is singular or leaves \
         its assembly mode, are NaN (no value on hover). Hovering a map shows its value as `Val`, in degrees (the \
         viewer also reads it as a distance, `Depth`, in mm or m, which means nothing here); the slice's torsion is \
         written in each map's top left corner.\n\n\
         {singularities}\n\n\
         The amplification tabs show α_max/ε and β_max/ε (shared scale 0 to {:.1}); the argmax tabs show where in the \
         joint-error box the maximum was found: corner, edge, face or inside.\n\n\
         The 3D view poses the robot at the slice's worst-α pixel: blue is nominal, orange the worst actual pose \
         (platform and camera axis). The plots over σ show the largest errors as log10 of degrees (they span \
         decades between slices next to singularities and far from them), and the mean errors in degrees.\n{certified}",
        parameters_markdown(parameters),
        raster.theta_max.to_degrees(),
        scales.color_max_deg,
        scales.amplification_max,
    )
}

/// The per-slice note.
pub fn slice_markdown(s: &SliceStats) -> String {
    let a = &s.argmax;
    let certified = s.worst_certified.as_ref().map_or(String::new(), |w| {
        format!(
            "Worst certified α: {}.\n\nWorst certified β: {}.\n\n",
            worst_markdown(w.alpha.as_ref()),
            worst_markdown(w.beta.as_ref())
        )
    });
    let unreachable = match s.pixels.unreachable {
        0 => String::new(),
        n => format!(", {n} unreachable (NaN)"),
    };
    format!(
        "## Slice σ = {}°\n\n\
         | | max | mean | median |\n|---|---|---|---|\n\
         | α_max (deg) | {:.4} | {:.4} | {:.4} |\n| β_max (deg) | {:.4} | {:.4} | {:.4} |\n\n\
         Worst α: {}.\n\nWorst β: {}.\n\n{certified}\
         Pixels: {} valid, {} singular (NaN){unreachable}, {} outside the disc.\n\n\
         Where the maximum lies in the joint-error box (pixels): α: {} corner, {} edge, {} face, {} inside; \
         β: {} corner, {} edge, {} face, {} inside.\n",
        s.sigma_deg,
        s.alpha_max_deg.max,
        s.alpha_max_deg.mean,
        s.alpha_max_deg.median,
        s.beta_max_deg.max,
        s.beta_max_deg.mean,
        s.beta_max_deg.median,
        worst_markdown(s.worst_alpha.as_ref()),
        worst_markdown(s.worst_beta.as_ref()),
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

/// A worst pixel in words, with its status: certified, or only a lower bound with the
/// proven upper one (the location of a pixel not certified is that of the attained point only).
fn worst_markdown(w: Option<&Worst>) -> String {
    let Some(w) = w else { return "no valid pixel".to_owned() };
    let status = match (w.status, w.upper_deg, w.witness_deg) {
        (Some("certified"), ..) => format!(", {}, certified", w.location),
        (Some("singular_in_box"), _, Some(q)) => format!(
            ", singular in the box: no finite maximum (the joint offsets ({:+.4}°, {:+.4}°, {:+.4}°) lead to a singularity)",
            q[0], q[1], q[2]
        ),
        (_, Some(u), _) if u.is_finite() => format!(", unresolved: a lower bound, the maximum is at most {u:.4}°"),
        (Some(_), ..) => ", unresolved: a lower bound, the box could not be bounded".to_owned(),
        (None, ..) => format!(", {} (sampled)", w.location),
    };
    format!(
        "{:.4}° at (φ, θ) = ({:.1}°, {:.1}°), joint offsets ({:+.4}°, {:+.4}°, {:+.4}°){status}",
        w.value_deg, w.tt_deg[0], w.tt_deg[1], w.joint_offsets_deg[0], w.joint_offsets_deg[1], w.joint_offsets_deg[2],
    )
}

/// What the comparison of one slice shows, with its numbers.
pub fn compare_markdown(summary: &CompareSummary) -> String {
    let mut rows = String::new();
    for (conv, angles) in Convention::ALL.iter().zip(&summary.euler) {
        for (a, e) in angles.iter().enumerate() {
            rows += &format!(
                "| {} angle {} | {:.4} | {:.4} | {:.0} % | {} |\n",
                conv.name().to_uppercase(),
                a + 1,
                e.max[0].to_degrees(),
                e.max[1].to_degrees(),
                100.0 * e.largest_change,
                e.pixels_changing
            );
        }
    }
    format!(
        "## Euler angles against the error pair, σ = {}°\n\n\
         The same joint errors, the same poses: only the base frame in which the orientations are written changes \
         (the robot's own base frame, or the T&T frame whose z axis is the camera's rest axis).\n\n\
         | Euler angle | max error, robot frame (deg) | max error, T&T frame (deg) | largest change between frames | pixels changing > 10 % |\n\
         |---|---|---|---|---|\n{rows}\n\
         The error pair computed from the orientations written in either frame: largest relative difference \
         {:.1e} over {} pixels (rounding). Euler-angle errors are not a property of the robot; α and β are.\n\n\
         The single bi-invariant rotation angle reaches {:.4}° at most; on average {:.0} % of its square is tilt of the \
         camera axis (α²/(α²+β²) at its worst corner), the rest torsion about it, which an axisymmetric tool may not care about.\n",
        summary.sigma_deg,
        summary.pair_change,
        summary.pixels,
        summary.rotation_angle_max.to_degrees(),
        100.0 * summary.mean_tilt_share,
    )
}

/// The note on the working modes of one slice, from measured figures.
pub fn modes_markdown(modes: &ModesSlice) -> String {
    let (sigma_deg, across_modes, check) = (modes.sigma_deg, modes.largest_difference, &modes.symmetry);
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
