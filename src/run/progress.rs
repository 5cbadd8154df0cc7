//! The progress bar of a sweep.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A progress bar on stderr that appears only once a run has lasted a second, and never
/// when stderr is not a terminal or `quiet`.
pub struct Progress {
    bar: Option<ProgressBar>,
    start: Instant,
}

impl Progress {
    /// For `total` pixels.
    pub fn new(total: u64, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40} {percent}% slice {msg} (eta {eta})",
                )
                .expect("valid template"),
            );
            bar
        });
        Progress { bar, start: Instant::now() }
    }

    /// `n` more pixels done (from any thread).
    pub fn inc(&self, n: u64) {
        if let Some(bar) = &self.bar {
            if bar.is_hidden() && self.start.elapsed() > Duration::from_secs(1) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
            }
            bar.inc(n);
        }
    }

    /// The slice in progress.
    pub fn message(&self, m: String) {
        if let Some(bar) = &self.bar {
            bar.set_message(m);
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
