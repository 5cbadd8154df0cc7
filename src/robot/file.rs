//! Robot files: the TOML description of a spherical 3-RRR robot, in one of two forms
//! (README, "Describing your own robot"; docs/conventions.md):
//!
//! * **explicit**: three `[[legs]]` with the unit directions `u`, `w0` and `v_platform` (any
//!   nonzero length: they are normalised), optionally their link angles `alpha1_deg` and
//!   `alpha2_deg`, checked against the vectors;
//! * **symmetric**: one `[symmetric]` table with the link angles, the base and platform cone
//!   angles, the leg azimuths and the working mode at home, from which the vectors are built
//!   in the T&T frame.
//!
//! Every error names the place in the file (line and column, and the key) and what is wrong.

use super::{Leg, Robot, angle_between};
use crate::robot::WorkingMode;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;
use std::ops::Range;
use thiserror::Error;
use toml::Spanned;

/// A robot file that cannot be used: where (line, column and key) and what is wrong.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{origin}:{line}:{column}: {what}")]
pub struct RobotFileError {
    /// The file's name (or the preset's).
    pub origin: String,
    pub line: usize,
    pub column: usize,
    pub what: String,
}

type Vec3 = Spanned<Triple>;

/// Three numbers, given as an array of exactly three (serde reads a fixed-size array from a
/// longer one and ignores the rest).
#[derive(Clone, Copy, Debug)]
struct Triple([f64; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        <[f64; 3]>::try_from(v.as_slice())
            .map(Triple)
            .map_err(|_| serde::de::Error::invalid_length(v.len(), &"three numbers, one per axis or per leg"))
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotToml {
    name: Option<Spanned<String>>,
    /// Free text: where the design comes from.
    source: Option<String>,
    sigma0_deg: Option<Spanned<f64>>,
    axis_platform: Option<Vec3>,
    tt_x: Option<Vec3>,
    legs: Option<Spanned<Vec<LegToml>>>,
    symmetric: Option<Spanned<SymmetricToml>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegToml {
    u: Vec3,
    w0: Vec3,
    v_platform: Vec3,
    alpha1_deg: Option<Spanned<f64>>,
    alpha2_deg: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SymmetricToml {
    alpha1_deg: Spanned<f64>,
    alpha2_deg: Spanned<f64>,
    /// Angle between each `u_i` and `z_B`.
    base_cone_deg: Spanned<f64>,
    /// Angle between each `v_i'` and the platform's `z`.
    platform_cone_deg: Spanned<f64>,
    azimuths_deg: Option<Spanned<Triple>>,
    /// Azimuth of `v_i'` minus that of `u_i`, at home.
    platform_offset_deg: Option<Spanned<f64>>,
    home_mode: Option<Spanned<String>>,
}

/// Angles within this of those the vectors make count as equal (degrees).
const ANGLE_TOLERANCE_DEG: f64 = 1e-6;
/// Directions closer than this (radians) count as parallel.
const PARALLEL: f64 = 1e-9;

/// Parses and checks a robot file's text; `origin` names it in errors and gives the robot
/// its name where the file has none (the file name's stem).
pub fn parse(text: &str, origin: &str) -> Result<Robot, RobotFileError> {
    let at = |span: Option<Range<usize>>, what: String| {
        let (line, column) = line_column(text, span.map_or(0, |s| s.start));
        RobotFileError { origin: origin.to_owned(), line, column, what }
    };
    let file: RobotToml = toml::from_str(text).map_err(|e| {
        let what = e.message().trim().to_owned();
        let what = match e.span().and_then(|s| key_at(text, s.start)) {
            Some(key) => format!("{key}: {what}"),
            // The span is the key itself (a key given twice, an unknown one): the key of its line.
            None => match e.span().and_then(|s| key_at(text, line_end(text, s.start))) {
                Some(key) if what == "duplicate key" => format!("{key}: given twice"),
                Some(key) => format!("{key}: {what}{}", top_level_hint(&key, &what)),
                None => what,
            },
        };
        at(e.span(), what)
    })?;
    let fail = |span: Range<usize>, what: String| at(Some(span), what);
    let name = match &file.name {
        Some(n) if n.get_ref().trim().is_empty() => return Err(fail(n.span(), "name: empty".into())),
        Some(n) => n.get_ref().clone(),
        None => stem(origin),
    };
    let sigma0 = match &file.sigma0_deg {
        Some(s) => finite(s, "sigma0_deg").map_err(|w| fail(s.span(), w))?.to_radians(),
        None => 0.0,
    };
    let legs = match (&file.legs, &file.symmetric) {
        (Some(_), Some(s)) => return Err(fail(s.span(), "give either [[legs]] or [symmetric], not both".into())),
        (None, None) => return Err(at(None, "no legs: give three [[legs]] or one [symmetric] table".into())),
        (Some(legs), None) => explicit_legs(legs).map_err(|(s, w)| fail(s, w))?,
        (None, Some(sym)) => symmetric_legs(sym.get_ref()).map_err(|(s, w)| fail(s, w))?,
    };
    let axis = match &file.axis_platform {
        Some(a) => direction(a, "axis_platform").map_err(|w| fail(a.span(), w))?,
        None if file.symmetric.is_some() => Vector3::z(),
        None => {
            let sum: Vector3<f64> = legs.iter().map(|l| l.v_platform).sum();
            sum.try_normalize(1e-9)
                .ok_or_else(|| at(None, "axis_platform: needed, the platform axes v_platform sum to zero".into()))?
        }
    };
    // The symmetric form builds the robot in its T&T frame.
    let tt_frame = match (&file.symmetric, &file.tt_x, &file.axis_platform) {
        (Some(_), None, None) => Rotation3::identity(),
        _ => tt_frame(&axis, file.tt_x.as_ref(), &legs).map_err(|(s, w)| at(s, w))?,
    };
    let fingerprint = crate::fnv::fnv1a(text.as_bytes());
    let robot = Robot { name, source: file.source.clone(), legs, axis_platform: axis, tt_frame, sigma0, fingerprint };
    check_home(&robot).map_err(|w| at(None, w))?;
    Ok(robot)
}

/// The offset of the end of the line holding byte `offset`.
fn line_end(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text[offset..].find('\n').map_or(text.len(), |i| offset + i)
}

/// Where a key of the file's top level was written inside a table: the hint that it belongs at
/// the top (`sigma0_deg` under `[symmetric]`).
fn top_level_hint(key: &str, what: &str) -> String {
    const TOP: [&str; 5] = ["name", "source", "sigma0_deg", "axis_platform", "tt_x"];
    match TOP.iter().find(|k| what.starts_with(&format!("unknown field `{k}`"))) {
        Some(k) if key.contains('.') || key.starts_with("leg ") => {
            format!(" ({k} belongs at the top of the file, before any [table])")
        }
        _ => String::new(),
    }
}

/// 1-based line and column (in characters) of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The key whose value holds byte `offset`, with its table (`leg 2, w0` for the second
/// `[[legs]]`, `symmetric.alpha1_deg`), where the line is `key = value`.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?;
    let eq = line.find('=').filter(|&eq| start + eq < offset)?;
    let key = line[..eq].trim();
    if key.is_empty() || key.starts_with('#') || key.starts_with('[') {
        return None;
    }
    let headers = text[..start].lines().map(str::trim).filter(|l| l.starts_with('['));
    let (table, legs) = headers.fold((None, 0), |(_, legs), h| {
        if h.starts_with("[[legs]]") {
            (Some("legs"), legs + 1)
        } else {
            (Some(h.trim_matches(|c| c == '[' || c == ']')), legs)
        }
    });
    Some(match table {
        Some("legs") => format!("leg {legs}, {key}"),
        Some(t) => format!("{t}.{key}"),
        None => key.to_owned(),
    })
}

/// A path's file name without its extension.
fn stem(origin: &str) -> String {
    std::path::Path::new(origin).file_stem().map_or_else(|| origin.to_owned(), |s| s.to_string_lossy().into_owned())
}

fn finite(x: &Spanned<f64>, key: &str) -> Result<f64, String> {
    let v = *x.get_ref();
    if v.is_finite() { Ok(v) } else { Err(format!("{key}: {v} is not a finite number")) }
}

/// A link or cone angle in degrees, within `(0, 180)`.
fn link_angle(x: &Spanned<f64>, key: &str) -> Result<f64, String> {
    let v = finite(x, key)?;
    if v > 0.0 && v < 180.0 { Ok(v) } else { Err(format!("{key}: {v} deg is outside (0, 180) deg")) }
}

/// The unit vector along a vector of the file; an error for a zero or non-finite one. A vector
/// whose squared norm leaves the normal range (components of 1e155, or of 1e-160) is scaled by
/// its largest component first: every nonzero finite vector has a direction.
fn direction(v: &Vec3, key: &str) -> Result<Vector3<f64>, String> {
    let x = Vector3::from(v.get_ref().0);
    if !x.iter().all(|c| c.is_finite()) {
        return Err(format!("{key}: {x:?} has a non-finite component", x = v.get_ref().0));
    }
    let largest = x.amax();
    if !(largest > 0.0) {
        return Err(format!("{key}: zero vector, it has no direction"));
    }
    let x = if x.norm_squared().is_normal() { x } else { x / largest };
    Ok(x.normalize())
}

type Located<T> = Result<T, (Range<usize>, String)>;

fn explicit_legs(legs: &Spanned<Vec<LegToml>>) -> Located<[Leg; 3]> {
    let list = legs.get_ref();
    if list.len() != 3 {
        return Err((legs.span(), format!("legs: expected 3 legs, found {}", list.len())));
    }
    let mut out = [Leg::from_axes(Vector3::x(), Vector3::y(), Vector3::z()); 3];
    for (i, leg) in list.iter().enumerate() {
        let key = |k: &str| format!("leg {}, {k}", i + 1);
        let vector = |v: &Vec3, k: &str| direction(v, &key(k)).map_err(|w| (v.span(), w));
        let built =
            Leg::from_axes(vector(&leg.u, "u")?, vector(&leg.w0, "w0")?, vector(&leg.v_platform, "v_platform")?);
        for (given, actual, k, what) in [
            (&leg.alpha1_deg, built.alpha1, "alpha1_deg", "angle(u, w0)"),
            (&leg.alpha2_deg, built.alpha2, "alpha2_deg", "angle(w0, v_platform)"),
        ] {
            if let Some(g) = given {
                let v = finite(g, &key(k)).map_err(|w| (g.span(), w))?;
                if !((v - actual.to_degrees()).abs() <= ANGLE_TOLERANCE_DEG) {
                    let what = format!(
                        "{}: {v} deg, but {what} is {:.9} deg: the vectors do not close the leg with that link",
                        key(k),
                        actual.to_degrees()
                    );
                    return Err((g.span(), what));
                }
            }
        }
        check_links(&built).map_err(|w| (leg.w0.span(), format!("leg {}: {w}", i + 1)))?;
        out[i] = built;
    }
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let same = |x: &Vector3<f64>, y: &Vector3<f64>| angle_between(x, y) <= PARALLEL;
        let (p, q) = (&out[a], &out[b]);
        if same(&p.u, &q.u) && same(&p.w0, &q.w0) && same(&p.v_platform, &q.v_platform) {
            return Err((legs.span(), format!("legs {} and {} are the same leg", a + 1, b + 1)));
        }
        if same(&p.v_platform, &q.v_platform) {
            let what = format!("legs {} and {}: the same platform axis v_platform", a + 1, b + 1);
            return Err((legs.span(), what));
        }
    }
    Ok(out)
}

/// Links that move: the intermediate axis along neither neighbour.
fn check_links(leg: &Leg) -> Result<(), String> {
    if leg.alpha1 <= PARALLEL || leg.alpha1 >= std::f64::consts::PI - PARALLEL {
        return Err("w0 is along u: the proximal link has no length".into());
    }
    if leg.alpha2 <= PARALLEL || leg.alpha2 >= std::f64::consts::PI - PARALLEL {
        return Err("w0 is along v_platform: the distal link has no length".into());
    }
    Ok(())
}

fn symmetric_legs(s: &SymmetricToml) -> Located<[Leg; 3]> {
    let angle = |x: &Spanned<f64>, k: &str| link_angle(x, k).map(f64::to_radians).map_err(|w| (x.span(), w));
    let (a1, a2) = (angle(&s.alpha1_deg, "symmetric.alpha1_deg")?, angle(&s.alpha2_deg, "symmetric.alpha2_deg")?);
    // Zero is a coaxial design: every actuated axis along z.
    let base = match finite(&s.base_cone_deg, "symmetric.base_cone_deg") {
        Ok(v) if (0.0..180.0).contains(&v) => v.to_radians(),
        Ok(v) => {
            return Err((s.base_cone_deg.span(), format!("symmetric.base_cone_deg: {v} deg is outside [0, 180) deg")));
        }
        Err(w) => return Err((s.base_cone_deg.span(), w)),
    };
    let platform = angle(&s.platform_cone_deg, "symmetric.platform_cone_deg")?;
    let azimuths = match &s.azimuths_deg {
        Some(a) if a.get_ref().0.iter().all(|x| x.is_finite()) => a.get_ref().0.map(f64::to_radians),
        Some(a) => return Err((a.span(), "symmetric.azimuths_deg: a non-finite azimuth".into())),
        None => [0.0f64, 120.0, 240.0].map(f64::to_radians),
    };
    let offset = match &s.platform_offset_deg {
        Some(o) => finite(o, "symmetric.platform_offset_deg").map_err(|w| (o.span(), w))?.to_radians(),
        None => 0.0,
    };
    let mode = match &s.home_mode {
        Some(m) => m.get_ref().parse::<WorkingMode>().map_err(|e| (m.span(), format!("symmetric.home_mode: {e}")))?,
        None => WorkingMode::HOME,
    };
    let cone =
        |cone: f64, azimuth: f64| Vector3::new(cone.sin() * azimuth.cos(), cone.sin() * azimuth.sin(), cone.cos());
    let mut out = [Leg::from_axes(Vector3::x(), Vector3::y(), Vector3::z()); 3];
    for i in 0..3 {
        let (u, v) = (cone(base, azimuths[i]), cone(platform, azimuths[i] + offset));
        let w0 = closing_axis(&u, a1, &v, a2, mode.sign(i)).ok_or_else(|| {
            let what = format!(
                "symmetric: leg {} cannot close at home: no axis at alpha1 from u and alpha2 from v_platform \
                 (angle(u, v_platform) = {:.6} deg)",
                i + 1,
                angle_between(&u, &v).to_degrees()
            );
            (s.alpha2_deg.span(), what)
        })?;
        out[i] = Leg { u, w0, v_platform: v, alpha1: a1, alpha2: a2 };
    }
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        if angle_between(&out[a].v_platform, &out[b].v_platform) <= PARALLEL {
            let span = s.azimuths_deg.as_ref().map_or(s.platform_cone_deg.span(), |z| z.span());
            return Err((span, format!("symmetric: legs {} and {} have the same platform axis", a + 1, b + 1)));
        }
    }
    Ok(out)
}

/// The unit `w` with `angle(u, w) = a1`, `angle(w, v) = a2` and `sign(w . (u x v)) = sign`:
/// `w = x u + y v + z (u x v)` with `x + y (u.v) = cos a1`, `x (u.v) + y = cos a2`; `None`
/// where the two cones do not meet in two distinct axes (or `u`, `v` are parallel).
pub fn closing_axis(u: &Vector3<f64>, a1: f64, v: &Vector3<f64>, a2: f64, sign: f64) -> Option<Vector3<f64>> {
    let g = u.dot(v);
    let n = u.cross(v);
    let d = n.norm_squared();
    if !(d > 1e-18) {
        return None;
    }
    let (c1, c2) = (a1.cos(), a2.cos());
    let (x, y) = ((c1 - g * c2) / d, (c2 - g * c1) / d);
    let in_plane = u * x + v * y;
    let rest = 1.0 - in_plane.norm_squared();
    if !(rest > 1e-18) {
        return None;
    }
    Some(in_plane + n * (sign * (rest / d).sqrt()))
}

/// The T&T frame: `z_B` the axis at home, `x_B` along `tt_x` (or `u1`, or where `u1` is
/// along the axis `w0_1`) made normal to it, `y_B = z_B x x_B`. (A symmetric robot with its
/// own axis and no `tt_x` has the frame it is built in, `Q = I`.)
fn tt_frame(
    axis: &Vector3<f64>,
    tt_x: Option<&Vec3>,
    legs: &[Leg; 3],
) -> Result<Rotation3<f64>, (Option<Range<usize>>, String)> {
    let normal = |x: &Vector3<f64>| (x - axis * axis.dot(x)).try_normalize(1e-9);
    let x = match tt_x {
        Some(t) => {
            let d = direction(t, "tt_x").map_err(|w| (Some(t.span()), w))?;
            normal(&d).ok_or_else(|| (Some(t.span()), "tt_x: along the axis of symmetry, it gives no x axis".into()))?
        }
        None => normal(&legs[0].u)
            .or_else(|| normal(&legs[0].w0))
            .ok_or((None, "tt_x: needed, u1 and w0 of leg 1 are along the axis".to_owned()))?,
    };
    let y = axis.cross(&x);
    Ok(Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, *axis])))
}

/// Home must lie in a working mode and away from the parallel singularity.
fn check_home(robot: &Robot) -> Result<(), String> {
    let products =
        robot.mode_products(&robot.intermediate_axes(&[0.0; 3]), &robot.platform_axes(&Rotation3::identity()));
    if let Some(i) = products.iter().position(|p| !(p.abs() > 1e-9)) {
        return Err(format!("leg {} is singular at home: w0, u and v_platform lie in one plane", i + 1));
    }
    let det = robot.jacobian(&[0.0; 3], &Rotation3::identity()).det_a();
    if !(det.abs() > 1e-9) {
        return Err(format!("home is a parallel singularity: det A = {det:.3e}"));
    }
    Ok(())
}
