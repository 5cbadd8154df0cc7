//! The pixel settled on the whole box from its one enclosure, where both measures' maxima
//! are proven at vertices: the tilt by its corner-cube test (`tilt.rs`), the twist by
//! monotonicity along every axis, which puts its largest and smallest values at the vertex
//! its gradient points to and at the opposite one. Norm bounds first, the finer ones
//! (`refine.rs`) where those do not do.

use super::enclosure::{Enclosure, enclose};
use super::measure::Measure;
use super::refine::refine;
use super::tilt::Tilt;
use super::twist;
use crate::sweep::certified::pixel::Sampler;
use crate::sweep::certified::region::Region;
use crate::sweep::method::{PixelMax, Status};

/// What the whole box gives: the pixel, or the enclosure the search starts from (`None`
/// where it fails). Built once per pixel and moved once: boxing the enclosure would cost an
/// allocation per pixel.
#[allow(clippy::large_enum_variant)]
pub(crate) enum WholeBox {
    Settled(PixelMax),
    Open(Option<Enclosure>),
}

/// The whole box of `px`, settled or open.
pub(crate) fn settle_whole_box(px: &Sampler) -> WholeBox {
    let Ok(mut root) = enclose(px, &Region::whole(px.eps())) else {
        return WholeBox::Open(None);
    };
    if let Some(pixel) = settle(px, &root) {
        return WholeBox::Settled(pixel);
    }
    refine(px.n, &mut root);
    match settle(px, &root) {
        Some(pixel) => WholeBox::Settled(pixel),
        None => WholeBox::Open(Some(root)),
    }
}

/// The pixel settled with the whole box's enclosure `e`; `None` where a maximum is not
/// proven at a vertex.
fn settle(px: &Sampler, e: &Enclosure) -> Option<PixelMax> {
    let eps = px.eps();
    let full = Region::whole(eps);
    let at = match Tilt.analyse(px, e, &full, f64::NEG_INFINITY) {
        Ok(a) if a.exact => a.at,
        _ => return None,
    };
    // The twist both ways at once: monotone along every axis, it is largest at the vertex its
    // gradient points to and smallest at the opposite one.
    if !twist::monotone_axes(e, &full).iter().all(|&m| m) {
        return None;
    }
    let up: [f64; 3] = e.grad_tau.map(|g| g.signum() * eps);
    let down = up.map(|d| -d);
    let (plus, minus) = (px.sample(up).ok()?.tau(), -px.sample(down).ok()?.tau());
    let beta = if minus > plus { (minus, down) } else { (plus, up) };
    let alpha = px.sample(at).ok()?.alpha();
    Some(px.result((alpha, at, alpha), (beta.0, beta.1, beta.0), Status::Certified))
}
