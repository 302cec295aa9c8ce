//! The step's parallelism: work is split into pieces fixed by the problem
//! (never by the number of threads), and the pieces run in parallel only on
//! the workers of a thread pool (the one a multi-threaded
//! [`Simulation`](crate::simulation::Simulation) runs its step in); anywhere
//! else they run one after the other. Each piece does the same arithmetic
//! either way, so results are bit-identical whatever the thread count.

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
