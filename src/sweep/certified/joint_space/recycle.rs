//! Buffers kept per thread from one pixel to the next, so that a search allocates nothing
//! once its thread has warmed up. A buffer is taken from its thread-local slot when a pixel
//! needs it and given back, emptied, when the pixel is done.

use std::cell::Cell;
use std::thread::LocalKey;

/// A thread-local slot of spare buffers of type `T`.
pub(crate) type Spare<T> = LocalKey<Cell<Option<T>>>;

/// This thread's spare buffers, or new ones.
pub(crate) fn take<T: Default>(spare: &'static Spare<T>) -> T {
    spare.with(Cell::take).unwrap_or_default()
}

/// Keeps `buffers`, already emptied by the caller, for this thread's next pixel.
pub(crate) fn give_back<T>(spare: &'static Spare<T>, buffers: T) {
    spare.with(|cell| cell.set(Some(buffers)));
}
