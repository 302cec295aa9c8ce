//! A request to stop a run early and cleanly: set from another thread or by
//! a signal (Ctrl-C, SIGTERM), read by the run after every step, which then
//! finishes its outputs (the time series so far, `summary.json` marked as
//! interrupted, and `final.ron` to continue from).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared stop flag; clones share it.
#[derive(Clone, Debug, Default)]
pub struct StopRequest(Arc<AtomicBool>);

/// The exit code of a process that stopped on request (128 + SIGINT).
pub const INTERRUPTED_EXIT_CODE: u8 = 130;

impl StopRequest {
    /// A request that is set when the process receives SIGINT or SIGTERM.
    /// A second signal, while the run is finishing its outputs, ends the
    /// process at once with [`INTERRUPTED_EXIT_CODE`]. It also makes a
    /// file-size limit (`ulimit -f`) a write error the run reports, instead
    /// of a signal that kills it.
    pub fn on_signals() -> std::io::Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let request = Self::default();
        for signal in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag before this signal sets it.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                i32::from(INTERRUPTED_EXIT_CODE),
                Arc::clone(&request.0),
            )?;
            signal_hook::flag::register(signal, Arc::clone(&request.0))?;
        }
        #[cfg(unix)]
        signal_hook::flag::register(
            signal_hook::consts::SIGXFSZ,
            Arc::new(AtomicBool::new(false)),
        )?;
        Ok(request)
    }

    /// Asks the runs that share this request to stop after their current step.
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether a stop was asked for.
    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
