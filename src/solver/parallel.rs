//! Two-way fork-join for the step's large systems: in parallel on a rayon
//! worker thread, one after the other elsewhere. Joining from outside a pool
//! would queue the job through rayon's injector, which allocates a block every
//! few dozen calls; on a worker the job goes to its own preallocated deque, so
//! a steady step stays allocation-free. Both halves compute exactly what they
//! would on one thread, so the results are the same bits either way.

/// Runs `a` and `b`, in parallel when called on a rayon worker thread.
pub fn join<RA: Send, RB: Send>(
    a: impl FnOnce() -> RA + Send,
    b: impl FnOnce() -> RB + Send,
) -> (RA, RB) {
    if rayon::current_thread_index().is_some() {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}
