//! One execution model for sweeps: batches of independent tasks with stable ids.
//!
//! Whatever a script runs through `par_map` (and the generations of `optimize_de`) is a
//! batch of tasks. A task's id is the SHA-256 of its call site (`file:line:column` of the
//! `par_map`), the function's curried values and the item: it does not depend on timing or
//! on the order tasks finish in. How a batch is executed depends on the run:
//!
//! - **local** (`musclesim run`): on rayon worker threads in this process;
//! - **driver** pass (a batch job): every task's result must be in the [`store::Store`]; if
//!   some are missing the pass stops at that `par_map` and reports them as the next
//!   *stage* (the caller submits them as a Slurm job array, see [`slurm`]); when every stage
//!   is stored, the pass runs to the end and its outputs are the job's outputs;
//! - **worker** pass (one array element): runs the script up to the `par_map` that holds its
//!   task (earlier stages come from the store), evaluates that one item, stores the result
//!   and stops.
//!
//! Scripts need no change, but a script must make the same tasks on every pass: the batch
//! items may depend on parameters and on earlier results, not on the clock. The serial part
//! of a script before a stage runs again in every pass; keep expensive work inside tasks.

pub mod codec;
pub mod drive;
pub mod slurm;
pub mod store;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

pub use store::Store;

/// What a batch pass does.
#[derive(Debug, Clone, PartialEq)]
pub enum Role {
    /// Use stored results; stop at the first batch with missing ones.
    Driver,
    /// Compute the task with this id, store it, stop.
    Worker {
        /// The task id.
        task: String,
    },
}

/// How one worker pass ended.
#[derive(Debug, Clone, PartialEq)]
pub enum WorkerEnd {
    /// The task is stored (now, or by an earlier attempt).
    Done,
    /// The task failed with this reason.
    Failed(String),
}

#[derive(Debug, Default)]
struct State {
    stopped: bool,
    pending: Vec<String>,
    worker: Option<WorkerEnd>,
}

/// Shared state of one batch pass (every nested script of the pass sees the same).
#[derive(Debug)]
pub struct BatchRun {
    /// The results store.
    pub store: Store,
    /// Driver or worker.
    pub role: Role,
    /// Hash of what every task's inputs include besides the task itself: parameters and
    /// `--quick`.
    pub salt: String,
    state: Mutex<State>,
    in_task: AtomicBool,
}

impl BatchRun {
    /// A pass over `store` in `role`.
    pub fn new(store: Store, role: Role, salt: String) -> BatchRun {
        BatchRun {
            store,
            role,
            salt,
            state: Mutex::new(State::default()),
            in_task: AtomicBool::new(false),
        }
    }

    /// Whether this thread of the pass is evaluating a task (a batch inside a task runs
    /// locally).
    pub fn in_task(&self) -> bool {
        self.in_task.load(Ordering::SeqCst)
    }

    pub(crate) fn set_in_task(&self, on: bool) {
        self.in_task.store(on, Ordering::SeqCst);
    }

    /// Whether the pass has stopped (a stage is missing, or the worker's task is done).
    pub fn stopped(&self) -> bool {
        self.state.lock().map(|s| s.stopped).unwrap_or(true)
    }

    pub(crate) fn stop_pending(&self, missing: Vec<String>) {
        if let Ok(mut s) = self.state.lock() {
            if !s.stopped {
                s.stopped = true;
                s.pending = missing;
            }
        }
    }

    pub(crate) fn stop_worker(&self, end: WorkerEnd) {
        if let Ok(mut s) = self.state.lock() {
            if !s.stopped {
                s.stopped = true;
                s.worker = Some(end);
            }
        }
    }

    /// The missing tasks of the stage the pass stopped at (array order).
    pub fn pending(&self) -> Vec<String> {
        self.state
            .lock()
            .map(|s| s.pending.clone())
            .unwrap_or_default()
    }

    /// How the worker pass ended (None: it never reached its task).
    pub fn worker_end(&self) -> Option<WorkerEnd> {
        self.state.lock().ok().and_then(|s| s.worker.clone())
    }
}
