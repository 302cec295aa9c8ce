//! The step's parallelism: work is split into pieces fixed by the problem
//! (never by the number of threads), and the pieces run in parallel only on
//! the workers of a thread pool (the one a multi-threaded
//! [`Simulation`](crate::simulation::Simulation) runs its step in); anywhere
//! else they run one after the other. Each piece does the same arithmetic
//! either way, so results are bit-identical whatever the thread count.

mod window;

pub use window::Window;

/// Whether the caller runs on a worker of a thread pool, where [`join`]
/// runs its two halves in parallel.
pub fn in_pool() -> bool {
    rayon::current_thread_index().is_some()
}

/// Runs `a` and `b`, in parallel on a thread pool's worker, else `a` first.
pub fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA + Send,
    B: FnOnce() -> RB + Send,
    RA: Send,
    RB: Send,
{
    if in_pool() {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

use std::num::NonZeroUsize;
use std::sync::Arc;

/// Fewest nodes for which a step runs on a simulation's thread pool. Handing
/// a step to the pool and back costs tens of microseconds on a virtual
/// machine, and the step of a 1000-cell tissue (19 251 nodes) came out 10 %
/// slower on two threads than on one, that of a 10 000-cell tissue
/// (187 343 nodes) 17 % faster (`cargo bench --bench step -- --threads`).
pub const PARALLEL_MIN_NODES: usize = 65_536;

/// Why a thread setting cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ThreadsError {
    /// Zero threads were asked for.
    #[error(
        "threads: 0 is not a number of threads\n  help: give 1 (the calling thread only) or more, e.g. --threads 2"
    )]
    Zero,
    /// The operating system would not start the threads.
    #[error(
        "cannot start {threads} threads: {source}\n  help: ask for fewer threads (--threads 1 runs on the calling thread)"
    )]
    Start {
        /// How many were asked for.
        threads: usize,
        /// The cause.
        source: rayon::ThreadPoolBuildError,
    },
}

/// The threads a simulation's step runs on: the calling thread, or a pool
/// of `count` threads (built when a step first needs it) for steps of at
/// least [`PARALLEL_MIN_NODES`] nodes. A step called from a worker of
/// another pool (a sweep's) runs there and splits its pieces on that pool.
#[derive(Clone, Debug)]
pub struct StepThreads {
    count: NonZeroUsize,
    pool: Pool,
}

/// Where a [`StepThreads`]' pool stands.
#[derive(Clone, Debug)]
enum Pool {
    /// Not needed yet (one thread, or no step large enough so far).
    NotStarted,
    /// Started.
    Running(Arc<rayon::ThreadPool>),
    /// Failed to start when a step first needed it: steps stay on the
    /// calling thread instead of trying again at every step.
    Failed,
}

impl Default for StepThreads {
    /// One thread per core.
    fn default() -> Self {
        Self {
            count: std::thread::available_parallelism().unwrap_or(NonZeroUsize::MIN),
            pool: Pool::NotStarted,
        }
    }
}

impl StepThreads {
    /// `count` threads, started now (so that a failure to start them is
    /// reported here, not at a step).
    pub fn new(count: usize) -> Result<Self, ThreadsError> {
        let count = NonZeroUsize::new(count).ok_or(ThreadsError::Zero)?;
        let pool = match count.get() {
            1 => Pool::NotStarted,
            threads => Pool::Running(build_pool(threads)?),
        };
        Ok(Self { count, pool })
    }

    /// The number of threads.
    pub fn count(&self) -> usize {
        self.count.get()
    }

    /// Runs `step` (a step of `nodes` nodes) on these threads.
    pub fn run<R: Send>(&mut self, nodes: usize, step: impl FnOnce() -> R + Send) -> R {
        if self.count.get() == 1 || nodes < PARALLEL_MIN_NODES || in_pool() {
            return step();
        }
        if let Pool::NotStarted = self.pool {
            // A pool that does not start leaves the steps on the calling thread.
            self.pool = build_pool(self.count.get()).map_or(Pool::Failed, Pool::Running);
        }
        match &self.pool {
            Pool::Running(pool) => pool.install(step),
            Pool::NotStarted | Pool::Failed => step(),
        }
    }
}

/// A pool of `threads` threads.
fn build_pool(threads: usize) -> Result<Arc<rayon::ThreadPool>, ThreadsError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("cellflow-step-{i}"))
        .build()
        .map(Arc::new)
        .map_err(|source| ThreadsError::Start { threads, source })
}
