//! Stages 2 and 3 of the certified method: the joint-error box enclosed by continuation from
//! the nominal (`enclosure.rs`, `refine.rs`), the whole box's analysis (`whole_box.rs`, with the
//! tilt's and the twist's own, `measure.rs`, `tilt.rs`, `twist.rs`, `truncated_box.rs`), and the
//! best-first search of each measure on regions bounded by their parents' linear models
//! (`search.rs`, `model.rs`, `cache.rs`, `recycle.rs`).

pub(crate) mod cache;
pub(crate) mod enclosure;
pub(crate) mod measure;
pub(crate) mod model;
pub(crate) mod recycle;
pub(crate) mod refine;
pub(crate) mod search;
pub(crate) mod tilt;
pub(crate) mod truncated_box;
pub(crate) mod twist;
pub(crate) mod whole_box;
