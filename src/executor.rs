//! The one place where requests meet the planner's threads: a fixed pool of blocking workers
//! behind a bounded admission count, shared by REST and gRPC.
//!
//! - The workers are a rayon thread pool: a job that splits its work (a fleet plans its UAVs
//!   alone in parallel) hands the parts to the same threads, so the pool never runs more
//!   planning threads than it has workers. Jobs start in the order they were admitted; a
//!   worker that waits for another worker's part of its job may start the next admitted job
//!   meanwhile.
//! - Admission is counted, not queued without bound: at most `workers + queue` requests are
//!   in the executor at once; the next one is refused at once with [`Error::Overloaded`].
//! - The async runtime never plans: a request's future only waits on a oneshot channel, so
//!   health checks stay fast while every worker is busy.
//! - Dropping the waiting future (the client disconnected, or the deadline passed) sets the
//!   job's cancellation flag: a queued job is skipped, a running one stops at its next GA
//!   generation and frees the worker.
//! - A panic in a job fails that request with [`Error::Internal`]; the worker lives on.
//! - [`Executor::close`] refuses new work with [`Error::ShuttingDown`];
//!   [`Executor::drained`] waits until every admitted request has been answered.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::gauge::Gauge;
use tokio::sync::{oneshot, watch};

use crate::error::Error;
use veer_core::engine::Control;

/// Pool sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoolSize {
    /// Worker threads (≥ 1).
    pub workers: usize,
    /// Requests that may wait for a worker.
    pub queue: usize,
}

/// The executor's gauges and counters; clones share the values.
#[derive(Debug, Clone, Default)]
pub struct ExecutorMetrics {
    /// Workers running a job.
    pub busy: Gauge,
    /// Admitted requests waiting for a worker.
    pub queued: Gauge,
    /// Requests refused because the pool and queue were full.
    pub rejected_overloaded: Counter,
    /// Requests refused because the service is draining.
    pub rejected_shutting_down: Counter,
    /// Jobs that panicked.
    pub panics: Counter,
}

/// Computes the answer and returns how to deliver it, so that the worker counts itself idle
/// and releases the admission slot before the caller sees the answer.
type Work = Box<dyn FnOnce(Control<'_>) -> Deliver + Send>;
type Deliver = Box<dyn FnOnce() + Send>;

struct Job {
    work: Work,
    cancelled: Arc<AtomicBool>,
    deadline: Option<Instant>,
    /// Held until the job is done or skipped; dropping it releases the admission slot.
    _permit: Permit,
}

struct Shared {
    capacity: usize,
    /// Admitted requests (queued + running). A watch channel so that `drained` can wait on it.
    admitted: watch::Sender<usize>,
    busy: AtomicUsize,
    closed: AtomicBool,
    metrics: ExecutorMetrics,
}

struct Permit(Arc<Shared>);

impl Drop for Permit {
    fn drop(&mut self) {
        self.0.admitted.send_modify(|n| *n -= 1);
        self.0.update_queued();
    }
}

impl Shared {
    fn update_queued(&self) {
        let admitted = *self.admitted.borrow();
        let busy = self.busy.load(Ordering::Relaxed);
        self.metrics
            .queued
            .set(i64::try_from(admitted.saturating_sub(busy)).unwrap_or(i64::MAX));
    }
}

/// Sets the flag when the waiting future is dropped.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// The bounded planner pool. Cheap to clone.
#[derive(Clone)]
pub struct Executor {
    shared: Arc<Shared>,
    pool: Arc<rayon::ThreadPool>,
    workers: usize,
}

impl std::fmt::Debug for Executor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Executor")
            .field("workers", &self.workers)
            .field("capacity", &self.shared.capacity)
            .field("admitted", &*self.shared.admitted.borrow())
            .finish()
    }
}

impl Executor {
    /// Starts `size.workers` named threads. They exit when the last clone is dropped and
    /// their jobs are done.
    pub fn start(size: PoolSize, metrics: ExecutorMetrics) -> std::io::Result<Self> {
        let workers = size.workers.max(1);
        let shared = Arc::new(Shared {
            capacity: workers + size.queue,
            admitted: watch::Sender::new(0),
            busy: AtomicUsize::new(0),
            closed: AtomicBool::new(false),
            metrics,
        });
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers)
            .thread_name(|i| format!("veer-planner-{i}"))
            .build()
            .map_err(std::io::Error::other)?;
        Ok(Executor {
            shared,
            pool: Arc::new(pool),
            workers,
        })
    }

    /// Worker threads.
    #[must_use]
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Requests admitted and not yet answered (queued + running).
    #[must_use]
    pub fn admitted(&self) -> usize {
        *self.shared.admitted.borrow()
    }

    /// Workers running a job now.
    #[must_use]
    pub fn busy(&self) -> usize {
        self.shared.busy.load(Ordering::Relaxed)
    }

    /// Whether [`close`](Self::close) was called.
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.shared.closed.load(Ordering::Relaxed)
    }

    /// Refuses new work from now on; admitted work still runs.
    pub fn close(&self) {
        self.shared.closed.store(true, Ordering::Relaxed);
    }

    /// Resolves once every admitted request has been answered (or skipped).
    pub async fn drained(&self) {
        let mut rx = self.shared.admitted.subscribe();
        // The sender lives in `self.shared`, so the channel cannot close while we wait.
        let _ = rx.wait_for(|n| *n == 0).await;
    }

    fn admit(&self) -> Result<Permit, Error> {
        if self.is_closed() {
            self.shared.metrics.rejected_shutting_down.inc();
            return Err(Error::ShuttingDown);
        }
        let capacity = self.shared.capacity;
        let admitted = self.shared.admitted.send_if_modified(|n| {
            if *n < capacity {
                *n += 1;
                true
            } else {
                false
            }
        });
        if !admitted {
            self.shared.metrics.rejected_overloaded.inc();
            return Err(Error::Overloaded);
        }
        self.shared.update_queued();
        Ok(Permit(self.shared.clone()))
    }

    /// Runs `work` on a worker and waits for its answer, at most until `deadline`.
    ///
    /// Refuses at once when full or closed. If this future is dropped, the job is
    /// cancelled. The job sees the deadline and the cancellation flag through its
    /// [`Control`].
    pub async fn run<T, F>(&self, deadline: Option<Instant>, work: F) -> Result<T, Error>
    where
        T: Send + 'static,
        F: FnOnce(Control<'_>) -> Result<T, Error> + Send + 'static,
    {
        let permit = self.admit()?;
        let (tx, rx) = oneshot::channel();
        let cancelled = Arc::new(AtomicBool::new(false));
        let _cancel_on_drop = CancelOnDrop(cancelled.clone());
        let panics = self.shared.metrics.panics.clone();
        let job = Job {
            work: Box::new(move |control| {
                let answer =
                    catch_unwind(AssertUnwindSafe(|| work(control))).unwrap_or_else(|payload| {
                        panics.inc();
                        let message = panic_message(payload.as_ref());
                        tracing::error!(panic = %message, "planner job panicked");
                        Err(Error::Internal(message))
                    });
                Box::new(move || {
                    // The receiver is gone if the caller stopped waiting; nothing to do then.
                    let _ = tx.send(answer);
                })
            }),
            cancelled,
            deadline,
            _permit: permit,
        };
        // FIFO from outside the pool: jobs start in admission order. The admission count
        // bounds how many ever wait.
        let shared = self.shared.clone();
        self.pool.spawn_fifo(move || execute(job, &shared));
        let answer = match deadline {
            Some(d) => match tokio::time::timeout_at(d.into(), rx).await {
                Ok(a) => a,
                Err(_elapsed) => return Err(Error::DeadlineExceeded),
            },
            None => rx.await,
        };
        answer.unwrap_or_else(|_| Err(Error::Internal("planner job was dropped".into())))
    }
}

fn execute(job: Job, shared: &Shared) {
    let Job {
        work,
        cancelled,
        deadline,
        _permit,
    } = job;
    // Nobody waits for it any more: skip it (dropping `work` drops its sender).
    if cancelled.load(Ordering::Relaxed) {
        return;
    }
    shared.busy.fetch_add(1, Ordering::Relaxed);
    shared.metrics.busy.inc();
    shared.update_queued();
    let deliver = work(Control {
        deadline,
        cancelled: Some(&cancelled),
    });
    shared.busy.fetch_sub(1, Ordering::Relaxed);
    shared.metrics.busy.dec();
    drop(_permit);
    deliver();
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(workers: usize, queue: usize) -> Executor {
        Executor::start(PoolSize { workers, queue }, ExecutorMetrics::default()).unwrap()
    }

    #[tokio::test]
    async fn a_panicking_job_fails_alone_and_the_pool_keeps_its_workers() {
        let ex = pool(1, 0);
        let err = ex
            .run(None, |_| -> Result<(), Error> { panic!("boom") })
            .await
            .unwrap_err();
        assert_eq!(err, Error::Internal("boom".into()));
        // The only worker survived: the next job runs on it.
        assert_eq!(ex.run(None, |_| Ok(7)).await, Ok(7));
        assert_eq!(ex.admitted(), 0);
        assert_eq!(ex.shared.metrics.panics.get(), 1);
    }

    #[tokio::test]
    async fn a_job_that_splits_its_work_runs_every_part_on_the_pool() {
        use rayon::prelude::*;
        let ex = pool(2, 0);
        let names = ex
            .run(None, |_| {
                Ok((0..64)
                    .into_par_iter()
                    .map(|_| {
                        std::thread::sleep(std::time::Duration::from_millis(1));
                        std::thread::current().name().map(str::to_owned)
                    })
                    .collect::<Vec<_>>())
            })
            .await
            .unwrap();
        let threads: std::collections::BTreeSet<_> = names.into_iter().collect();
        // Both workers took part, and no thread outside the pool did.
        let expected = ["veer-planner-0", "veer-planner-1"].map(|n| Some(n.to_owned()));
        assert_eq!(threads, expected.into_iter().collect());
    }

    #[tokio::test]
    async fn admission_is_bounded_and_closing_refuses() {
        let ex = pool(1, 1);
        let (release, wait) = std::sync::mpsc::channel::<()>();
        let wait = std::sync::Mutex::new(wait);
        let running = {
            let ex = ex.clone();
            tokio::spawn(async move {
                ex.run(None, move |_| {
                    let _ = wait.lock().map(|w| w.recv());
                    Ok(1)
                })
                .await
            })
        };
        while ex.busy() == 0 {
            tokio::task::yield_now().await;
        }
        let queued = {
            let ex = ex.clone();
            tokio::spawn(async move { ex.run(None, |_| Ok(2)).await })
        };
        while ex.admitted() < 2 {
            tokio::task::yield_now().await;
        }
        assert_eq!(ex.run(None, |_| Ok(3)).await, Err(Error::Overloaded));
        ex.close();
        assert_eq!(ex.run(None, |_| Ok(4)).await, Err(Error::ShuttingDown));
        release.send(()).unwrap();
        assert_eq!(running.await.unwrap(), Ok(1));
        assert_eq!(queued.await.unwrap(), Ok(2));
        ex.drained().await;
        assert_eq!(ex.admitted(), 0);
    }
}
