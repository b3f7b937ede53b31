//! The batch commands: submit a stage, drive a job on, run one task, report the status.
//!
//! - [`submit`] (`musclesim submit`, and every driver job): run a driver pass; if it stops
//!   at a stage, write the stage's array and driver scripts and submit them; if it finishes,
//!   copy its outputs to the job's output directory.
//! - [`run_task`] (`musclesim task`, one array element): a worker pass for one task.
//! - [`status`] (`musclesim status`): done / running / pending / failed per stage.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::slurm;
use super::store::{sha256_hex, write_atomic, Job, Stage, Store};
use super::{BatchRun, Role, WorkerEnd};
use crate::script::{self, ScriptOptions};

/// How a driver pass ended.
enum PassEnd {
    Finished(usize),
    Stage(Vec<String>),
}

fn salt(job: &Job) -> String {
    let mut s = format!("quick {}\n", job.quick);
    for (k, v) in &job.params {
        s.push_str(&format!("set {k}={v}\n"));
    }
    sha256_hex(s.as_bytes())
}

fn options(job: &Job, out_dir: PathBuf, batch: Arc<BatchRun>) -> ScriptOptions {
    ScriptOptions {
        out_dir,
        base_dir: job.base_dir.clone(),
        quick: job.quick,
        jobs: job.jobs.max(1),
        progress: false,
        params: job.params.clone(),
        batch: Some(batch),
        ..ScriptOptions::default()
    }
}

fn script_text(store: &Store) -> Result<String, String> {
    let p = store.script_path();
    std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
}

/// Copy every file below `from` to the same place below `to` (temporary name + rename).
fn copy_tree(from: &Path, to: &Path, count: &mut usize) -> Result<(), String> {
    let rd = std::fs::read_dir(from).map_err(|e| format!("{}: {e}", from.display()))?;
    for entry in rd {
        let entry = entry.map_err(|e| format!("{}: {e}", from.display()))?;
        let p = entry.path();
        let dest = to.join(entry.file_name());
        if p.is_dir() {
            copy_tree(&p, &dest, count)?;
        } else {
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            write_atomic(&dest, &bytes).map_err(|e| format!("{}: {e}", dest.display()))?;
            *count += 1;
        }
    }
    Ok(())
}

fn driver_pass(store: &Store, job: &Job) -> Result<PassEnd, String> {
    let src = script_text(store)?;
    let scratch = store.dir.join("work").join("driver");
    let _ = std::fs::remove_dir_all(&scratch);
    let b = Arc::new(BatchRun::new(
        Store::open(&store.dir),
        Role::Driver,
        salt(job),
    ));
    let opts = options(job, scratch.clone(), b.clone());
    match script::run_source(&job.script_name, &src, &opts) {
        Ok(_) => {
            let mut n = 0;
            copy_tree(&scratch, &job.out_dir, &mut n)?;
            let _ = std::fs::remove_dir_all(&scratch);
            Ok(PassEnd::Finished(n))
        }
        Err(crate::Error::Stopped) => Ok(PassEnd::Stage(b.pending())),
        Err(e) => Err(e.to_string()),
    }
}

/// What [`submit`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Submitted {
    /// The script ran to the end: every task was stored; `files` outputs were written.
    Finished {
        /// Output files copied to the job's output directory.
        files: usize,
    },
    /// A stage was submitted (or, for a dry run, written).
    Stage {
        /// Stage number.
        number: usize,
        /// Number of tasks (array elements).
        tasks: usize,
        /// The array's and the driver's job ids (empty for a dry run).
        jobs: Vec<String>,
    },
}

/// Why a submission stopped: the failed tasks of the last stage, or another error.
pub fn failure_report(store: &Store, failed: &[String]) -> String {
    let stages = store.stages();
    let mut s = format!("{} task(s) failed:\n", failed.len());
    for id in failed {
        s.push_str(&describe_failure(store, &stages, id));
    }
    s
}

/// Where task `id` was last submitted: (stage, index, array job id).
fn last_place(stages: &[Stage], id: &str) -> Option<(usize, usize, Option<String>)> {
    stages.iter().rev().find_map(|st| {
        st.tasks
            .iter()
            .position(|t| t == id)
            .map(|i| (st.number, i, st.jobs.first().cloned()))
    })
}

fn tail(path: &Path, n: usize) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..]
        .iter()
        .map(|l| l.to_string())
        .collect()
}

fn describe_failure(store: &Store, stages: &[Stage], id: &str) -> String {
    let place = last_place(stages, id);
    let reason = store.failure(id).unwrap_or_else(|| {
        let acct = place
            .as_ref()
            .and_then(|(_, i, a)| a.as_ref().and_then(|a| slurm::accounting_state(a, *i)));
        let what = if store.started(id) {
            "it started but ended without a result (killed: scancel, time limit, memory or node failure)"
        } else {
            "it never started (cancelled while pending?)"
        };
        match acct {
            Some(a) => format!("{what}; Slurm: {a}"),
            None => what.to_owned(),
        }
    });
    let mut s = match &place {
        Some((st, i, a)) => format!(
            "  task {id} (stage {st}, array element {}_{i}): {}\n",
            a.as_deref().unwrap_or("?"),
            reason.trim()
        ),
        None => format!("  task {id}: {}\n", reason.trim()),
    };
    if let Some((st, i, _)) = place {
        let log = store.task_log(st, i);
        let lines = tail(&log, 5);
        if !lines.is_empty() {
            s.push_str(&format!("    last lines of {}:\n", log.display()));
            for l in lines {
                s.push_str(&format!("    | {l}\n"));
            }
        }
    }
    s
}

/// Run a driver pass and submit the stage it stops at. With `resume`, tasks of earlier
/// stages that have no result are submitted again; without it, they are failures (the
/// driver after a stage: report them and fail). With `dry_run`, the batch scripts are
/// written and printed but nothing is submitted.
pub fn submit(store: &Store, resume: bool, dry_run: bool) -> Result<Submitted, String> {
    submit_job(store, &store.job()?, resume, dry_run)
}

/// [`submit`] with `job` in place of the stored job description (a resume's new Slurm
/// options, shown by a dry run before they are stored).
pub fn submit_job(
    store: &Store,
    job: &Job,
    resume: bool,
    dry_run: bool,
) -> Result<Submitted, String> {
    let job = job.clone();
    let stages = store.stages();
    if resume {
        if let Some(last) = stages.last() {
            for j in &last.jobs {
                if slurm::job_active(j) == Some(true) {
                    return Err(format!(
                        "stage {} is still queued or running (Slurm job {j}); wait for it or scancel it before --resume",
                        last.number
                    ));
                }
            }
        }
    }
    store.set_state("driver pass running");
    let missing = match driver_pass(store, &job) {
        Ok(PassEnd::Finished(files)) => {
            store.set_state(&format!(
                "finished: {files} output file(s) in {}",
                job.out_dir.display()
            ));
            return Ok(Submitted::Finished { files });
        }
        Ok(PassEnd::Stage(m)) => m,
        Err(e) => {
            store.set_state(&format!("failed: {}", e.lines().next().unwrap_or("")));
            return Err(e);
        }
    };
    let submitted: BTreeSet<&String> = stages.iter().flat_map(|s| s.tasks.iter()).collect();
    if !resume {
        let failed: Vec<String> = missing
            .iter()
            .filter(|id| submitted.contains(id))
            .cloned()
            .collect();
        if !failed.is_empty() {
            let report = failure_report(store, &failed);
            store.set_state(&format!(
                "failed: {} task(s) of the last stage have no result; `musclesim status {}` shows why, `musclesim submit --resume {}` runs them again",
                failed.len(),
                store.dir.display(),
                store.dir.display()
            ));
            return Err(report);
        }
    }
    let number = stages.len() + 1;
    let array = slurm::array_script(store, &job, number, missing.len());
    let array_file = store
        .dir
        .join("slurm")
        .join(format!("stage{number}.sbatch"));
    write_atomic(&array_file, array.as_bytes()).map_err(|e| e.to_string())?;
    if dry_run {
        let driver = slurm::driver_script(store, &job, number, "<array job id>");
        println!(
            "dry run: would submit stage {number}: {} task(s)\n--- sbatch {}\n{array}--- sbatch (after it)\n{driver}",
            missing.len(),
            array_file.display()
        );
        // The stage is not recorded: a real submit plans it again.
        let _ = std::fs::remove_file(&array_file);
        store.set_state(&format!(
            "dry run: stage {number} of {} task(s) not submitted",
            missing.len()
        ));
        return Ok(Submitted::Stage {
            number,
            tasks: missing.len(),
            jobs: Vec::new(),
        });
    }
    for id in &missing {
        store.clear_failure(id);
    }
    // Record the stage before its elements can start (they read the task list).
    let mut stage = Stage {
        number,
        tasks: missing.clone(),
        jobs: Vec::new(),
    };
    store.put_stage(&stage).map_err(|e| e.to_string())?;
    let array_id = slurm::sbatch(&array_file).inspect_err(|e| {
        store.set_state(&format!("failed: stage {number} not submitted: {e}"));
    })?;
    let driver = slurm::driver_script(store, &job, number, &array_id);
    let driver_file = store
        .dir
        .join("slurm")
        .join(format!("driver{number}.sbatch"));
    write_atomic(&driver_file, driver.as_bytes()).map_err(|e| e.to_string())?;
    stage.jobs.push(array_id.clone());
    store.put_stage(&stage).map_err(|e| e.to_string())?;
    let driver_id = slurm::sbatch(&driver_file).inspect_err(|e| {
        store.set_state(&format!(
            "failed: the driver after stage {number} (array job {array_id}) not submitted: {e}"
        ));
    })?;
    stage.jobs.push(driver_id.clone());
    store.put_stage(&stage).map_err(|e| e.to_string())?;
    store.set_state(&format!(
        "stage {number}: {} task(s) in array job {array_id}, then driver job {driver_id}",
        missing.len()
    ));
    Ok(Submitted::Stage {
        number,
        tasks: missing.len(),
        jobs: vec![array_id, driver_id],
    })
}

/// Run task `index` of stage `stage` (one array element): a worker pass.
pub fn run_task(store: &Store, stage: usize, index: usize) -> Result<(), String> {
    let job = store.job()?;
    let st = store
        .stages()
        .into_iter()
        .find(|s| s.number == stage)
        .ok_or_else(|| format!("{}: no stage {stage}", store.dir.display()))?;
    let id = st.tasks.get(index).cloned().ok_or_else(|| {
        format!(
            "stage {stage} has {} task(s), no index {index}",
            st.tasks.len()
        )
    })?;
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_owned())
        .unwrap_or_default();
    let slurm_job = std::env::var("SLURM_JOB_ID").unwrap_or_default();
    store.put_started(
        &id,
        &format!("host {host}\nslurm job {slurm_job}\nstage {stage} index {index}\n"),
    );
    eprintln!("musclesim: task {id} (stage {stage}, index {index}) on {host}");
    let fail = |why: String| {
        store.put_failure(&id, &why);
        Err(format!("task {id} failed: {why}"))
    };
    let src = match script_text(store) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let scratch = store.dir.join("work").join(format!("task-{id}"));
    let b = Arc::new(BatchRun::new(
        Store::open(&store.dir),
        Role::Worker { task: id.clone() },
        salt(&job),
    ));
    let opts = options(&job, scratch.clone(), b.clone());
    let t = std::time::Instant::now();
    let ran = script::run_source(&job.script_name, &src, &opts);
    let _ = std::fs::remove_dir_all(&scratch);
    match (ran, b.worker_end()) {
        (_, Some(WorkerEnd::Done)) => {
            eprintln!(
                "musclesim: task {id} stored in {:.1} s",
                t.elapsed().as_secs_f64()
            );
            Ok(())
        }
        (_, Some(WorkerEnd::Failed(why))) => fail(why),
        (Err(e), None) => fail(e.to_string()),
        (Ok(_), None) => fail(format!(
            "the script finished without reaching task {id} (did the script or its inputs change since it was submitted?)"
        )),
    }
}

/// The status report of a store: per stage and in total, done / running / pending / failed
/// tasks, and the failed tasks' reasons with their last log lines.
pub fn status(store: &Store) -> Result<String, String> {
    let job = store.job()?;
    let stages = store.stages();
    let mut s = format!(
        "store {}: {}{}{}\nstate: {}\n",
        store.dir.display(),
        job.script_name,
        if job.quick { " --quick" } else { "" },
        job.params
            .iter()
            .map(|(k, v)| format!(" --set {k}={v}"))
            .collect::<String>(),
        store.state()
    );
    // Each task counts once, in the last stage that holds it.
    let mut last: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for st in &stages {
        for t in &st.tasks {
            last.insert(t, st.number);
        }
    }
    let (mut done, mut running, mut pending, mut failed) = (0, 0, 0, Vec::new());
    for st in &stages {
        let active = st.jobs.first().and_then(|a| slurm::active_elements(a));
        let (mut d, mut r, mut p, mut f) = (0, 0, 0, 0);
        for (i, t) in st.tasks.iter().enumerate() {
            if last.get(t.as_str()) != Some(&st.number) {
                continue;
            }
            let is_active = active.as_ref().map(|a| a.contains(&i));
            if store.has_result(t) {
                d += 1;
            } else if store.failure(t).is_some() || is_active == Some(false) {
                f += 1;
                failed.push(t.clone());
            } else if store.started(t) {
                r += 1;
            } else {
                p += 1;
            }
        }
        s.push_str(&format!(
            "stage {}: {} task(s): {d} done, {r} running, {p} pending, {f} failed (Slurm jobs: {})\n",
            st.number,
            st.tasks.len(),
            if st.jobs.is_empty() {
                "none".to_owned()
            } else {
                st.jobs.join(", ")
            }
        ));
        done += d;
        running += r;
        pending += p;
    }
    s.push_str(&format!(
        "total: {done} done, {running} running, {pending} pending, {} failed\n",
        failed.len()
    ));
    if !failed.is_empty() {
        s.push_str(&failure_report(store, &failed));
    }
    Ok(s)
}
