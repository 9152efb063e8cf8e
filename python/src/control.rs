//! Progress, cancellation and Ctrl-C for engine runs, which do not hold the GIL.
//!
//! The engine calls [`tingrow::Control::keep_going`] about every 65 536 triangles, from
//! whichever of its threads is working. Ours latches: once any call has said stop, every later
//! call says stop at once. Each call looks at the [`CancelToken`] (an atomic flag, no GIL),
//! then at pending signals, then runs the progress callback (briefly re-acquiring the GIL).
//!
//! Signals (Ctrl-C) can only be seen on Python's main thread. When the call comes from there,
//! [`PyControl::run`] runs the engine on a helper thread and keeps the main thread as a
//! watchdog that runs `PyErr_CheckSignals` every 50 ms, and also whenever `keep_going` asks
//! for it (so a signal that arrived before a `keep_going` call is always seen by that call).
//! A Python exception raised there (`KeyboardInterrupt`, or anything the callback raises)
//! stops the run and is re-raised unchanged by the caller.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyBool;

/// How often the watchdog looks for signals while the engine runs.
const SIGNAL_PERIOD: Duration = Duration::from_millis(50);

/// A flag that cancels the calls it was passed to. `cancel()` may be called from any thread,
/// while the call runs.
#[pyclass(frozen, module = "tingrow")]
pub struct CancelToken {
    flag: Arc<AtomicBool>,
}

#[pymethods]
impl CancelToken {
    #[new]
    fn new() -> Self {
        CancelToken {
            flag: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Asks every run that uses this token to stop; they raise `CancelledError`.
    fn cancel(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }

    /// True once `cancel()` was called.
    #[getter]
    fn cancelled(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    fn __repr__(&self) -> String {
        format!(
            "CancelToken(cancelled={})",
            if self.cancelled() { "True" } else { "False" }
        )
    }
}

/// Requests from engine threads to the main-thread watchdog.
#[derive(Default)]
struct WatchState {
    requested: u64,
    served: u64,
    finished: bool,
}

#[derive(Default)]
struct SignalWatch {
    state: Mutex<WatchState>,
    changed: Condvar,
}

/// The [`tingrow::Control`] of one call.
pub struct PyControl {
    token: Option<Arc<AtomicBool>>,
    progress: Option<Py<PyAny>>,
    /// Present when the call came from Python's main thread.
    watch: Option<SignalWatch>,
    stopped: AtomicBool,
    /// The Python exception that stopped the run, if one did.
    error: Mutex<Option<PyErr>>,
}

impl PyControl {
    /// A control for a call made now, on the current thread.
    pub fn new(
        py: Python<'_>,
        token: Option<&CancelToken>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let threading = py.import("threading")?;
        let on_main = threading
            .call_method0("current_thread")?
            .is(&threading.call_method0("main_thread")?);
        Ok(PyControl {
            token: token.map(|t| Arc::clone(&t.flag)),
            progress,
            watch: on_main.then(SignalWatch::default),
            stopped: AtomicBool::new(false),
            error: Mutex::new(None),
        })
    }

    /// Runs `work` without the GIL; on the main thread, with the signal watchdog.
    pub fn run<T: Send>(&self, py: Python<'_>, work: impl FnOnce() -> T + Send) -> T {
        py.detach(|| match &self.watch {
            None => work(),
            Some(watch) => std::thread::scope(|scope| {
                let worker = scope.spawn(|| {
                    let result = work();
                    let mut state = watch.state.lock().unwrap_or_else(|e| e.into_inner());
                    state.finished = true;
                    watch.changed.notify_all();
                    result
                });
                self.serve_signals(watch);
                worker
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            }),
        })
    }

    /// The watchdog loop on the main thread: check signals periodically and on request.
    fn serve_signals(&self, watch: &SignalWatch) {
        let mut state = watch.state.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if state.finished {
                return;
            }
            if state.requested == state.served {
                state = watch
                    .changed
                    .wait_timeout(state, SIGNAL_PERIOD)
                    .unwrap_or_else(|e| e.into_inner())
                    .0;
                if state.finished {
                    return;
                }
            }
            let target = state.requested;
            drop(state);
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.stop_with(e);
            }
            state = watch.state.lock().unwrap_or_else(|e| e.into_inner());
            state.served = state.served.max(target);
            watch.changed.notify_all();
        }
    }

    /// Asks the watchdog for a signal check and waits for it.
    fn check_signals_now(&self, watch: &SignalWatch) {
        let mut state = watch.state.lock().unwrap_or_else(|e| e.into_inner());
        state.requested += 1;
        let mine = state.requested;
        watch.changed.notify_all();
        while state.served < mine && !state.finished {
            state = watch.changed.wait(state).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// The Python exception that stopped the run, if one did.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().map(|mut e| e.take()).unwrap_or(None)
    }

    fn stop_with(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
        self.stopped.store(true, Ordering::Relaxed);
    }

    fn should_stop(&self) -> bool {
        if self.stopped.load(Ordering::Relaxed) {
            return true;
        }
        if self
            .token
            .as_ref()
            .is_some_and(|t| t.load(Ordering::Relaxed))
        {
            self.stopped.store(true, Ordering::Relaxed);
            return true;
        }
        false
    }

    fn call_progress(&self, callback: &Py<PyAny>, done: u64, total: u64) {
        let answer = Python::attach(|py| -> PyResult<bool> {
            let answer = callback.call1(py, (done, total))?;
            Ok(!answer.bind(py).is(PyBool::new(py, false)))
        });
        match answer {
            Ok(true) => {}
            Ok(false) => self.stopped.store(true, Ordering::Relaxed),
            Err(e) => self.stop_with(e),
        }
    }
}

impl tingrow::Control for PyControl {
    fn keep_going(&self, done: u64, total: u64) -> bool {
        if self.should_stop() {
            return false;
        }
        if let Some(watch) = &self.watch {
            self.check_signals_now(watch);
            if self.should_stop() {
                return false;
            }
        }
        if let Some(callback) = &self.progress {
            self.call_progress(callback, done, total);
        }
        // Looked at again: the callback may have had another thread cancel the token.
        !self.should_stop()
    }
}
