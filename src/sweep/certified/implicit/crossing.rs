//! The witness of a singularity in the box for a robot other than the Agile Eye, whose DK has
//! no closed form to show that a joint error has no solution in the nominal's working mode: a
//! corner of the box whose sample failed, along whose segment from the nominal the branch of
//! the DK is followed, each step proven by the implicit stage's contraction (`implicit.rs`),
//! until a leg product `eps_i w_i . (u_i x v_i)` is negative: the robot went through a leg
//! (serial) singularity. A box whose branch meets a parallel singularity instead (where two
//! assembly modes merge) is not told apart this way: its pixel stays unresolved (or counts as
//! singular where a sample of the paper's grid fails).
//!
//! **What it proves.** Step `k` encloses a region centred at the last point `t_k d` reached
//! (where the branch is known) that covers the segment up to `t_{k+1} d`: on it the closure
//! has one solution in the ball, continuous in the offsets, so Newton's solution at
//! `t_{k+1} d`, accepted only inside the ball, is the branch there. By induction from the
//! nominal (where every product is at least [`WITNESS_SINE`]) the points reached are the
//! branch's, and the products are continuous along the segment: where one is at most
//! `-WITNESS_SINE` at a point reached, it crossed zero on the way, so that joint error drives
//! the robot through a leg singularity. (`WITNESS_SINE` is some ten orders of magnitude above
//! the rounding of the products of a solution exact to rounding.)

use super::Path;
use crate::sweep::certified::pixel::Sampler;
use crate::sweep::joint_box::VERTEX_SIGNS;
use crate::sweep::nominal::{GeneralLegs, WITNESS_SINE};

/// A corner of the box whose sample fails and that is proven to drive the robot into a
/// singularity (see the module), if there is one.
pub(crate) fn witness(px: &Sampler, g: &GeneralLegs) -> Option<[f64; 3]> {
    if !(g.min_product(&px.n.signs, &px.axes(&[0.0; 3]), &g.r0) >= WITNESS_SINE) {
        return None;
    }
    VERTEX_SIGNS
        .iter()
        .map(|s| s.map(|x| x * px.eps()))
        .filter(|corner| px.sample(*corner).is_err())
        .find(|corner| crosses(px, g, *corner))
}

/// Whether the branch, followed from the nominal toward `d` ([`Path`]), is proven to reach a
/// point with a leg product at most `-WITNESS_SINE`.
fn crosses(px: &Sampler, g: &GeneralLegs, d: [f64; 3]) -> bool {
    Path::new(px, g, [0.0; 3], g.r0, d)
        .any(|(_, at, here, _)| g.min_product(&px.n.signs, &px.axes(&at), &here) <= -WITNESS_SINE)
}
