//! What every command shares: quiet mode, the interrupt flag, progress settings, and the
//! stderr summary line. Commands print their product to stdout and nothing else there.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::progress::Progress;

/// Shared run settings.
pub struct Context {
    /// `--quiet`: no summary and no progress.
    pub quiet: bool,
    /// Set by the first Ctrl-C; long work stops at its next check and cleans up.
    pub interrupted: Arc<AtomicBool>,
    /// Work shorter than this shows no progress bar.
    pub progress_after: Duration,
}

impl Context {
    pub fn new(quiet: bool) -> Context {
        let interrupted = Arc::new(AtomicBool::new(false));
        let flag = interrupted.clone();
        // First Ctrl-C: stop cleanly (temporary files removed); second: exit at once.
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
        // Hidden knob for tests of the progress bar (a pseudo-terminal and a zero threshold).
        let progress_after = std::env::var("TINGROW_PROGRESS_AFTER_MS")
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
            .map(Duration::from_millis)
            .unwrap_or(Duration::from_millis(1000));
        Context {
            quiet,
            interrupted,
            progress_after,
        }
    }

    /// A progress reporter for one phase of work.
    pub fn progress(&self, label: &str) -> Progress {
        Progress::new(
            label,
            !self.quiet,
            self.progress_after,
            self.interrupted.clone(),
        )
    }

    /// The one-line summary on stderr (unless `--quiet`).
    pub fn summary(&self, line: &str) {
        if !self.quiet {
            eprintln!("tingrow: {line}");
        }
    }

    /// True once Ctrl-C was pressed.
    pub fn is_interrupted(&self) -> bool {
        self.interrupted.load(Ordering::Relaxed)
    }
}

/// `1234567` -> `1,234,567`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Seconds, human-sized: `0.034 s`, `1.2 s`.
pub fn seconds(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.3} s")
    } else {
        format!("{s:.1} s")
    }
}
