//! The VecEnv's worker threads: started once, they wait for each step by spinning for a while
//! before they sleep, and the calling thread takes part as worker 0.
//!
//! Kept by hand rather than a rayon pool or `std::thread::scope`, which put idle threads to sleep
//! at once: on a virtual machine an idle vCPU halts, and waking it costs a fraction of a
//! millisecond, several per cent of a 24-instance step (docs/environment.md). Between two steps
//! of a rollout the caller runs the policy for a few milliseconds, so a worker that spins for
//! [`SPIN`] catches the next step awake; in the learning phase it falls asleep after that and
//! costs nothing.

use std::any::Any;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The cores this process may use (1 if the system cannot tell).
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// How long an idle worker spins before it sleeps.
pub const SPIN: Duration = Duration::from_millis(5);

/// Busy-wait iterations before a waiting thread yields its core at each turn (about 0.1 ms): a
/// waiter yields, so another thread that is ready on the core (a rayon task, libtorch) runs.
const PURE_SPINS: u32 = 1 << 11;

/// One turn of a wait loop: the CPU's spin hint at first, then a yield to the scheduler.
#[inline]
fn relax(spins: &mut u32) {
    *spins = spins.saturating_add(1);
    if *spins < PURE_SPINS {
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

/// A job for every worker: `job(w)` for w in 0..workers. The pointer's lifetime is erased; it is
/// only dereferenced between [`Workers::run`] publishing it and all workers reporting back.
#[derive(Clone, Copy)]
struct JobPtr(*const (dyn Fn(usize) + Sync));
// SAFETY: the pointee is `Sync`, and `run` keeps it alive until every worker is done with it.
unsafe impl Send for JobPtr {}

struct Pool {
    /// Incremented for each job; a worker runs the job when it sees a new value.
    generation: AtomicU64,
    job: Mutex<Option<JobPtr>>,
    /// Workers (other than the caller) still running the current job.
    remaining: AtomicUsize,
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    shutdown: AtomicBool,
    sleep: Mutex<()>,
    wake: Condvar,
}

/// `workers − 1` threads plus the calling thread.
pub struct Workers {
    pool: Arc<Pool>,
    threads: Vec<JoinHandle<()>>,
}

/// Locks `m`, ignoring poison: a worker that panicked poisons nothing the callers rely on (its
/// panic is raised again in [`Workers::run`]).
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Workers {
    /// Starts `workers − 1` threads named `{name}-1`, `{name}-2`, …
    pub fn new(workers: usize, name: &str) -> std::io::Result<Self> {
        let pool = Arc::new(Pool {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            remaining: AtomicUsize::new(0),
            panic: Mutex::new(None),
            shutdown: AtomicBool::new(false),
            sleep: Mutex::new(()),
            wake: Condvar::new(),
        });
        let mut threads = Vec::new();
        for w in 1..workers.max(1) {
            let s = pool.clone();
            threads.push(
                std::thread::Builder::new()
                    .name(format!("{name}-{w}"))
                    .spawn(move || worker_loop(&s, w))?,
            );
        }
        Ok(Self { pool, threads })
    }

    pub fn len(&self) -> usize {
        self.threads.len() + 1
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    /// Runs `job(w)` on every worker (w = 0 on the calling thread) and returns when all are done.
    /// A panic in any worker is raised here, after all have finished. (`&mut`: one job at a time.)
    pub fn run(&mut self, job: &(dyn Fn(usize) + Sync)) {
        let s = &*self.pool;
        if !self.threads.is_empty() {
            // SAFETY: the lifetime is erased only for the workers' copy of the pointer, which they
            // use before decrementing `remaining`; this function does not return (or unwind)
            // before `remaining` is zero.
            let ptr: *const (dyn Fn(usize) + Sync) = job;
            let ptr: *const (dyn Fn(usize) + Sync + 'static) = unsafe { std::mem::transmute(ptr) };
            *lock(&s.job) = Some(JobPtr(ptr));
            s.remaining.store(self.threads.len(), Ordering::Release);
            s.generation.fetch_add(1, Ordering::AcqRel);
            let _g = lock(&s.sleep);
            s.wake.notify_all();
        }
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0)));
        let mut spins = 0u32;
        while s.remaining.load(Ordering::Acquire) != 0 {
            relax(&mut spins);
        }
        *lock(&s.job) = None;
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if let Some(p) = lock(&s.panic).take() {
            std::panic::resume_unwind(p);
        }
    }
}

fn worker_loop(s: &Pool, w: usize) {
    let mut seen = 0u64;
    loop {
        // wait for a new job: spin, then sleep
        let mut since = Instant::now();
        let (mut spins, mut turns) = (0u32, 0u32);
        loop {
            if s.shutdown.load(Ordering::Acquire) {
                return;
            }
            let g = s.generation.load(Ordering::Acquire);
            if g != seen {
                seen = g;
                break;
            }
            turns = turns.wrapping_add(1);
            if turns % 64 == 0 && since.elapsed() > SPIN {
                let guard = lock(&s.sleep);
                if s.generation.load(Ordering::Acquire) == seen
                    && !s.shutdown.load(Ordering::Acquire)
                {
                    drop(s.wake.wait(guard).unwrap_or_else(|e| e.into_inner()));
                }
                since = Instant::now();
                spins = 0;
            } else {
                relax(&mut spins);
            }
        }
        let job = lock(&s.job).expect("a job is published before its generation");
        // SAFETY: `run` keeps the job alive until `remaining` reaches zero (below).
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job.0)(w) }));
        if let Err(p) = r {
            lock(&s.panic).get_or_insert(p);
        }
        s.remaining.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        self.pool.shutdown.store(true, Ordering::Release);
        {
            let _g = lock(&self.pool.sleep);
            self.pool.wake.notify_all();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// A barrier for the workers of one job, which all run at once: the last to arrive releases the
/// others, who spin (then yield) meanwhile instead of sleeping.
pub struct SpinBarrier {
    n: usize,
    arrived: AtomicUsize,
    released: AtomicBool,
}

impl SpinBarrier {
    pub fn new(n: usize) -> Self {
        Self { n, arrived: AtomicUsize::new(0), released: AtomicBool::new(false) }
    }

    /// Waits until all `n` workers have called `wait` (once each).
    pub fn wait(&self) {
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.released.store(true, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while !self.released.load(Ordering::Acquire) {
            relax(&mut spins);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_worker_runs_each_job_and_panics_reach_the_caller() {
        let mut pool = Workers::new(3, "test-worker").unwrap();
        assert_eq!(pool.len(), 3);
        for round in 0..50u64 {
            let hits: Vec<AtomicU64> = (0..3).map(|_| AtomicU64::new(0)).collect();
            let barrier = SpinBarrier::new(3);
            let before = AtomicUsize::new(0);
            pool.run(&|w| {
                hits[w].fetch_add(round + 1, Ordering::Relaxed);
                before.fetch_add(1, Ordering::AcqRel);
                barrier.wait();
                // nobody passes the barrier before all have arrived
                assert_eq!(before.load(Ordering::Acquire), 3);
            });
            assert!(hits.iter().all(|h| h.load(Ordering::Relaxed) == round + 1));
            if round == 10 {
                // a worker that sleeps (past the spin time) is woken for the next job
                std::thread::sleep(SPIN + Duration::from_millis(10));
            }
        }
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.run(&|w| {
                if w == 2 {
                    panic!("worker 2 fails");
                }
            })
        }));
        assert!(r.is_err(), "the worker's panic reaches the caller");
        // and the pool still works afterwards
        let n = AtomicUsize::new(0);
        pool.run(&|_| {
            n.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(n.load(Ordering::Relaxed), 3);
    }
}
