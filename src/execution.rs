//! How a fluid or a system runs: on which threads, with which instruction set for the LB kernel,
//! and the stability limits it has worked out. A value owned by the [`crate::system::System`]
//! (and by a [`crate::lattice::Fluid`] stepped on its own) and passed down, as faer's `Par` and
//! rapier's thread pool are: two systems in one process can run with different settings, and the
//! only process-wide state is the one-time detection of the CPU's instruction sets.

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};
use crate::lattice::Simd;
use crate::ranks::Ranks;

/// The threads a run uses.
#[derive(Debug, Clone, Default)]
pub enum Threads {
    /// Rayon's global pool (as many threads as cores unless `RAYON_NUM_THREADS` says otherwise).
    #[default]
    Global,
    /// A pool of the user's (its threads are shared by every system given a clone of it).
    #[cfg(feature = "parallel")]
    Pool(Arc<rayon::ThreadPool>),
}

/// Threads, ranks, kernel variant and memoised limits of a run ([`crate::system::SystemBuilder::execution`],
/// [`crate::lattice::Fluid::set_execution`]).
///
/// Results are bit-identical for any threads and any variant (tests/lbmd/determinism.rs); only
/// their speed differs.
///
/// ```
/// use lbmd::execution::Execution;
/// use lbmd::lattice::Simd;
/// let one_thread = Execution::sequential().unwrap();
/// let baseline = Execution::default().with_simd(Simd::Baseline).unwrap();
/// assert_eq!(baseline.simd(), Simd::Baseline);
/// assert_eq!(one_thread.threads(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct Execution {
    threads: Threads,
    simd: Simd,
    limits: Limits,
    /// The processes sharing the fluid (one unless given).
    ranks: Ranks,
}

/// Threads per core above which a pool is refused: they only take turns, and a count the system
/// can hardly start stalls (100 000 asked for on 2 cores: still starting after 100 s).
const MAX_THREADS_PER_CORE: usize = 8;

/// Refuses a thread count outside 1 to 8 per core this process may use
/// (`std::thread::available_parallelism`), and warns above one per core: each step waits for
/// the slowest of threads that take turns.
pub fn check_threads(n: usize) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let max = MAX_THREADS_PER_CORE * cores;
    if n == 0 || n > max {
        return Err(Error::invalid(
            "threads",
            n,
            format!("1 to {max} ({MAX_THREADS_PER_CORE} per core of the {cores} this process may use)"),
        ));
    }
    if n > cores {
        log::warn!("{n} threads on {cores} cores: they take turns, and each step waits for the slowest");
    }
    Ok(())
}

impl Default for Execution {
    /// Rayon's global pool and the best kernel variant this CPU runs.
    fn default() -> Self {
        Execution { threads: Threads::Global, simd: Simd::best(), limits: Limits::default(), ranks: Ranks::single() }
    }
}

impl Execution {
    /// One thread: every loop runs on a pool of one thread of its own (with the `parallel`
    /// feature; without it everything runs on the caller's thread anyway).
    pub fn sequential() -> Result<Self> {
        Self::with_threads(1)
    }

    /// A pool of `n` threads of its own ([`check_threads`]: 1 to 8 per core).
    pub fn with_threads(n: usize) -> Result<Self> {
        check_threads(n)?;
        #[cfg(feature = "parallel")]
        {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::invalid("threads", n, format!("a pool the system can start ({e})")))?;
            Ok(Execution { threads: Threads::Pool(Arc::new(pool)), ..Execution::default() })
        }
        #[cfg(not(feature = "parallel"))]
        Ok(Execution::default())
    }

    /// The same on the threads of `threads`.
    #[must_use = "builder methods return the changed value"]
    pub fn on(self, threads: Threads) -> Self {
        Execution { threads, ..self }
    }

    /// The same with the LB kernel compiled for `simd`; refuses a variant this CPU cannot run.
    pub fn with_simd(self, simd: Simd) -> Result<Self> {
        if !simd.available() {
            let have: Vec<String> = Simd::ALL.iter().filter(|s| s.available()).map(|s| format!("{s:?}")).collect();
            return Err(Error::invalid(
                "SIMD variant",
                format!("{simd:?}"),
                format!("one this CPU runs: {}", have.join(", ")),
            ));
        }
        Ok(Execution { simd, ..self })
    }

    /// The same shared over `ranks` (a fluid built with it owns one brick per rank; with the
    /// `mpi` feature, `lbmd::ranks::Mpi::world`). Results are bit-identical for any count.
    #[must_use = "builder methods return the changed value"]
    pub fn with_ranks(self, ranks: Ranks) -> Self {
        Execution { ranks, ..self }
    }

    /// The processes sharing the run.
    pub fn ranks(&self) -> &Ranks {
        &self.ranks
    }

    /// The LB kernel's instruction set.
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// How many threads its loops may use.
    pub fn threads(&self) -> usize {
        #[cfg(feature = "parallel")]
        return match &self.threads {
            Threads::Global => rayon::current_num_threads(),
            Threads::Pool(pool) => pool.current_num_threads(),
        };
        #[cfg(not(feature = "parallel"))]
        1
    }

    /// Runs `f` on its threads: the loops inside that are worth it (large enough, docs/performance.md) spread
    /// over them.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.threads {
            Threads::Global => f(),
            #[cfg(feature = "parallel")]
            Threads::Pool(pool) => pool.install(f),
        }
    }

    /// The limits it remembers (shared by its clones).
    pub(crate) fn limits(&self) -> &Limits {
        &self.limits
    }
}

/// Analyses worked out so far (stability and flow limits), keyed by the exact bit patterns of
/// everything they depend on: a sweep that builds systems from clones of one [`Execution`]
/// analyses each scene once.
#[derive(Debug, Clone, Default)]
pub(crate) struct Limits(Arc<Mutex<Vec<Known>>>);

/// One remembered analysis: its key and its values.
type Known = (LimitKey, Vec<f64>);

/// What a remembered analysis depends on, exactly: which analysis, on which lattice, and the
/// bit patterns of all its inputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct LimitKey {
    pub(crate) analysis: &'static str,
    pub(crate) lattice: &'static str,
    pub(crate) inputs: Vec<u64>,
}

/// Analyses kept.
const CAPACITY: usize = 1024;

impl Limits {
    /// The values remembered for `key`, if any.
    pub(crate) fn get(&self, key: &LimitKey) -> Option<Vec<f64>> {
        let known = self.0.lock().unwrap_or_else(|e| e.into_inner());
        known.iter().rev().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    }
    /// Remembers `values` for `key`.
    pub(crate) fn put(&self, key: LimitKey, values: Vec<f64>) {
        let mut known = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if known.len() == CAPACITY {
            known.remove(0);
        }
        known.push((key, values));
    }
}
