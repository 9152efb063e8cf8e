//! Progress, cancellation and Ctrl-C for engine runs, which do not hold the GIL.
//!
//! The engine calls [`tingrow::Control::keep_going`] about every 65 536 triangles. Ours first
//! looks at the [`CancelToken`] (an atomic flag, no GIL), then — only when there is something
//! to ask Python — briefly re-acquires the GIL to run `PyErr_CheckSignals` (when the call came
//! from Python's main thread, where signal handlers run) and the progress callback. A Python
//! exception raised there (`KeyboardInterrupt`, or anything the callback raises) stops the run
//! and is re-raised unchanged by `triangulate`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::ThreadId;

use pyo3::prelude::*;
use pyo3::types::PyBool;

/// A flag that cancels the `triangulate` calls it was passed to. `cancel()` may be called from
/// any thread, while the call runs.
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

/// The [`tingrow::Control`] of one `triangulate` call.
pub struct PyControl {
    token: Option<Arc<AtomicBool>>,
    progress: Option<Py<PyAny>>,
    /// The thread that made the call, if it is Python's main thread (signals are seen there only).
    signal_thread: Option<ThreadId>,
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
            signal_thread: on_main.then(|| std::thread::current().id()),
            error: Mutex::new(None),
        })
    }

    /// The Python exception that stopped the run, if one did.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().map(|mut e| e.take()).unwrap_or(None)
    }

    fn token_set(&self) -> bool {
        self.token
            .as_ref()
            .is_some_and(|t| t.load(Ordering::Relaxed))
    }

    fn ask_python(&self, done: u64, total: u64, signals: bool) -> bool {
        let result = Python::attach(|py| -> PyResult<bool> {
            if signals {
                py.check_signals()?;
            }
            if let Some(callback) = &self.progress {
                let answer = callback.call1(py, (done, total))?;
                if answer.bind(py).is(PyBool::new(py, false)) {
                    return Ok(false);
                }
            }
            Ok(true)
        });
        match result {
            Ok(keep_going) => keep_going,
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
                false
            }
        }
    }
}

impl tingrow::Control for PyControl {
    fn keep_going(&self, done: u64, total: u64) -> bool {
        if self.token_set() {
            return false;
        }
        let signals = self.signal_thread == Some(std::thread::current().id());
        if (signals || self.progress.is_some()) && !self.ask_python(done, total, signals) {
            return false;
        }
        // Looked at again: the callback may have had another thread cancel the token.
        !self.token_set()
    }
}
