//! Long calls that Ctrl-C can stop: the work runs on a worker thread with the GIL released
//! while the calling thread (Python's main thread, where signal handlers run) checks for
//! signals every [`POLL`]; a `KeyboardInterrupt` (or any exception a signal handler raises)
//! asks the work to stop at its next piece and is raised once it has.

use crate::errors::guarded;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How often the calling thread looks for a signal while the work runs.
pub const POLL: Duration = Duration::from_millis(50);

/// Asked to stop: the work polls it between pieces (a bed of a sweep, a chunk of states) and
/// returns early; what it returns then is discarded.
pub struct Stop(AtomicBool);

impl Stop {
    /// Whether the call was interrupted.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Runs `work` with the GIL released and signals honoured: its result, or the exception a
/// signal raised (checked every [`POLL`]); a panic in `work` is a `SolveError` of kind
/// `internal` (`errors::guarded`). A result that arrives before the first poll costs no wait.
/// Where the system refuses a thread the work runs on the calling thread, without signals.
pub fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&Stop) -> T + Send) -> PyResult<T> {
    let stop = Stop(AtomicBool::new(false));
    // the work, taken by the worker thread or, when no thread can be started, run here
    let work = std::sync::Mutex::new(Some(work));
    let work = &work;
    let take = move || work.lock().ok().and_then(|mut w| w.take());
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel();
            let stop = &stop;
            let spawned = std::thread::Builder::new().spawn_scoped(scope, move || {
                if let Some(work) = take() {
                    // the receiver outlives the scope's threads, so the send cannot fail
                    let _ = done.send(guarded(|| work(stop)));
                }
            });
            if spawned.is_err() {
                let result = match take() {
                    Some(work) => guarded(|| work(stop)),
                    None => Err("the work was lost".into()),
                };
                return (result, None);
            }
            let mut signal = None;
            loop {
                match finished.recv_timeout(POLL) {
                    Ok(result) => return (result, signal),
                    Err(mpsc::RecvTimeoutError::Timeout) if signal.is_none() => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            signal = Some(e);
                            stop.0.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return (
                            Err("the worker thread ended without a result".into()),
                            signal,
                        );
                    }
                }
            }
        })
    });
    match outcome {
        (_, Some(signal)) => Err(signal),
        (result, None) => result.map_err(crate::errors::internal),
    }
}
