//! Progress reporting and cancellation: the one callback every long run calls.

/// Progress reporting and cancellation for long runs.
///
/// The engines call [`Control::keep_going`] every 65 536 triangles or so, from the thread that
/// runs them. Returning `false` stops the run with [`Error::Cancelled`](crate::Error::Cancelled).
pub trait Control: Sync {
    /// `done` of about `total` units of work are finished; return `false` to cancel.
    fn keep_going(&self, done: u64, total: u64) -> bool;
}

/// A [`Control`] that never cancels and reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoControl;

impl Control for NoControl {
    fn keep_going(&self, _done: u64, _total: u64) -> bool {
        true
    }
}

/// Cancels when the flag is set (for example from a signal handler or another thread).
impl Control for std::sync::atomic::AtomicBool {
    fn keep_going(&self, _done: u64, _total: u64) -> bool {
        !self.load(std::sync::atomic::Ordering::Relaxed)
    }
}
