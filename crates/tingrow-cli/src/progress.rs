//! The progress bar: an indicatif bar on stderr, shown only when stderr is a terminal and the
//! work has already taken longer than a threshold (one second by default), so logs and pipes
//! never get control characters. It implements [`tingrow::Control`], so the engine and the
//! readers drive it, and it carries Ctrl-C cancellation to them.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress of one phase; cheap when hidden.
pub struct Progress {
    label: String,
    enabled: bool,
    start: Instant,
    after: Duration,
    bar: Mutex<Option<ProgressBar>>,
    interrupted: Arc<AtomicBool>,
}

impl Progress {
    pub fn new(
        label: &str,
        wanted: bool,
        after: Duration,
        interrupted: Arc<AtomicBool>,
    ) -> Progress {
        Progress {
            label: label.to_string(),
            enabled: wanted && std::io::stderr().is_terminal(),
            start: Instant::now(),
            after,
            bar: Mutex::new(None),
            interrupted,
        }
    }

    /// Removes the bar, if one was drawn.
    pub fn finish(&self) {
        if let Ok(mut bar) = self.bar.lock() {
            if let Some(b) = bar.take() {
                b.finish_and_clear();
            }
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

impl tingrow::Control for Progress {
    fn keep_going(&self, done: u64, total: u64) -> bool {
        if self.interrupted.load(Ordering::Relaxed) {
            return false;
        }
        if !self.enabled || self.start.elapsed() < self.after {
            return true;
        }
        if let Ok(mut slot) = self.bar.lock() {
            let bar = slot.get_or_insert_with(|| {
                let b =
                    ProgressBar::with_draw_target(Some(total.max(1)), ProgressDrawTarget::stderr());
                let style = ProgressStyle::with_template(
                    "{msg:>12} [{bar:32}] {percent:>3}%  {elapsed_precise} (eta {eta})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
                b.set_style(style);
                b.set_message(self.label.clone());
                b
            });
            bar.set_length(total.max(1));
            bar.set_position(done.min(total));
        }
        true
    }
}
