//! When a loop is worth handing to the thread pool (the `parallel` feature, rayon).

/// Whether `items` pieces of work should run on the thread pool: only with the `parallel`
/// feature, more than one pool thread, and at least `min_items` of them.
/// Otherwise the calling thread runs them: handing a loop to the pool wakes its threads, and with
/// one pool thread the caller would only wait (docs/performance.md, "Thresholds and constants,
/// measured"). The pool is the one the caller runs on: the system's [`crate::execution::Execution`].
#[inline]
pub(crate) fn worth_it(items: usize, min_items: usize) -> bool {
    #[cfg(feature = "parallel")]
    return items >= min_items && rayon::current_num_threads() > 1;
    #[cfg(not(feature = "parallel"))]
    {
        let _ = (items, min_items);
        false
    }
}
