//! When a loop is worth handing to the thread pool (the `parallel` feature, rayon).

/// Whether `items` pieces of work should run on the thread pool: only with the `parallel`
/// feature, more than one pool thread, and at least `min_items` of them.
/// Otherwise the calling thread runs them: handing a loop to the pool wakes its threads (tens of
/// microseconds on the project's machine), and with one pool thread the caller would only wait
/// (a 20-bead chain in a 16^3 fluid on one thread spent a quarter of its time in those wake-ups).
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
