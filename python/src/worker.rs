//! Long library calls on a worker thread while the calling thread waits
//! without the GIL and checks for Ctrl-C: a KeyboardInterrupt asks the call
//! to stop cleanly (its outputs are written) instead of killing it.

use crate::errors::internal_error;
use crate::simulation::panic_text;
use cellflow::run::stop::StopRequest;
use pyo3::prelude::*;
use std::sync::mpsc;
use std::time::Duration;

/// How often the waiting thread checks for Ctrl-C.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// Runs `job` on a worker thread and returns its result, and the
/// KeyboardInterrupt if Ctrl-C came meanwhile: `stop` is then requested and
/// the job finishes early (after its current step), as on the command line.
pub fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    stop: &StopRequest,
    job: impl FnOnce() -> T + Send + 'static,
) -> PyResult<(T, Option<PyErr>)> {
    let (sender, results) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        // The caller waits on the channel until this is sent.
        let _ = sender.send(job());
    });
    let mut interrupt = None;
    let mut results = results;
    loop {
        // The receiver moves in and out: it may not be shared across threads.
        let (back, received) = py.detach(move || {
            let received = results.recv_timeout(SIGNAL_CHECK_INTERVAL);
            (results, received)
        });
        results = back;
        match received {
            Ok(result) => return Ok((result, interrupt)),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if interrupt.is_none()
                    && let Err(e) = py.check_signals()
                {
                    stop.request();
                    interrupt = Some(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let what = match worker.join() {
                    Err(panic) => panic_text(&panic),
                    Ok(()) => "the call ended without a result".into(),
                };
                return Err(internal_error(&what));
            }
        }
    }
}
