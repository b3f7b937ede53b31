//! Slurm: the batch scripts of a stage (a job array and its driver) and Slurm's own tools
//! (`sbatch`, `squeue`, `sacct`) to submit and inspect them. No scheduling happens here.
//!
//! A stage of `n` tasks is one job array `--array=0-(n-1)%K`; element `i` runs
//! `musclesim task DIR --stage S` with `SLURM_ARRAY_TASK_ID = i`, i.e. line `i` of
//! `DIR/stages/S.tasks`. The driver job, `--dependency=afterany:<array>`, runs
//! `musclesim drive DIR` once every element has ended, successfully or not (with `afterok` a
//! failed element would leave the driver pending forever instead of reporting the failure).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use super::store::{Job, Store};

fn quote(p: &Path) -> String {
    let s = p.to_string_lossy();
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn header(job: &Job, name: &str, log: &Path) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!("#SBATCH --job-name={name}\n"));
    s.push_str(&format!("#SBATCH --output={}\n", log.display()));
    s.push_str(&format!("#SBATCH --chdir={}\n", job.base_dir.display()));
    s.push_str("#SBATCH --ntasks=1\n");
    let o = &job.slurm;
    if let Some(p) = &o.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &o.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(c) = o.cpus_per_task {
        s.push_str(&format!("#SBATCH --cpus-per-task={c}\n"));
    }
    if let Some(m) = &o.mem {
        s.push_str(&format!("#SBATCH --mem={m}\n"));
    }
    s
}

/// The job array of stage `stage` with `n` tasks.
pub fn array_script(store: &Store, job: &Job, stage: usize, n: usize) -> String {
    let log = store.dir.join("logs").join(format!("stage{stage}_%a.log"));
    let mut s = header(job, &format!("musclesim-s{stage}"), &log);
    let limit = job
        .slurm
        .max_parallel
        .map(|k| format!("%{k}"))
        .unwrap_or_default();
    s.push_str(&format!(
        "#SBATCH --array=0-{}{limit}\n",
        n.saturating_sub(1)
    ));
    s.push_str(&format!(
        "exec {} task {} --stage {stage}\n",
        quote(&job.exe),
        quote(&store.dir)
    ));
    s
}

/// The driver that runs after stage `stage` (whose array job is `array_job`).
pub fn driver_script(store: &Store, job: &Job, stage: usize, array_job: &str) -> String {
    let log = store.dir.join("logs").join(format!("driver{stage}.log"));
    let mut s = header(job, &format!("musclesim-d{stage}"), &log);
    s.push_str(&format!("#SBATCH --dependency=afterany:{array_job}\n"));
    s.push_str(&format!(
        "exec {} drive {}\n",
        quote(&job.exe),
        quote(&store.dir)
    ));
    s
}

/// `sbatch --parsable FILE`: the job id.
pub fn sbatch(file: &Path) -> Result<String, String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .arg(file)
        .output()
        .map_err(|e| {
            format!("cannot run sbatch ({e}); is Slurm installed and on PATH on this node?")
        })?;
    if !out.status.success() {
        return Err(format!(
            "sbatch {} failed: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_owned();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(format!("sbatch printed no job id: '{}'", text.trim()));
    }
    Ok(id)
}

/// The array indices of job `array_job` that Slurm still has queued or running
/// (`squeue -r`); `None` if `squeue` is not available.
pub fn active_elements(array_job: &str) -> Option<BTreeSet<usize>> {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-o", "%i", "-j", array_job])
        .output()
        .ok()?;
    if !out.status.success() {
        // squeue fails for a job id it no longer knows: nothing is active.
        let err = String::from_utf8_lossy(&out.stderr);
        return if err.contains("Invalid job id") {
            Some(BTreeSet::new())
        } else {
            None
        };
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.trim().rsplit_once('_'))
            .filter_map(|(_, i)| i.parse().ok())
            .collect(),
    )
}

/// Whether job `id` (any job: a driver) is still queued or running; `None` without squeue.
pub fn job_active(id: &str) -> Option<bool> {
    let out = Command::new("squeue")
        .args(["-h", "-o", "%i", "-j", id])
        .output()
        .ok()?;
    if !out.status.success() {
        return if String::from_utf8_lossy(&out.stderr).contains("Invalid job id") {
            Some(false)
        } else {
            None
        };
    }
    Some(!String::from_utf8_lossy(&out.stdout).trim().is_empty())
}

/// Slurm accounting's state of array element `array_job_index` (e.g. `CANCELLED by 0`,
/// `TIMEOUT`), when `sacct` works on this cluster.
pub fn accounting_state(array_job: &str, index: usize) -> Option<String> {
    let out = Command::new("sacct")
        .args(["-n", "-P", "-X", "-o", "State,ExitCode", "-j"])
        .arg(format!("{array_job}_{index}"))
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().next()?.trim();
    (!line.is_empty()).then(|| line.replace('|', ", exit code "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::store::SlurmOptions;

    #[test]
    fn array_and_driver_scripts_carry_the_options() {
        let store = Store::open(Path::new("/shared/st"));
        let job = Job {
            base_dir: "/shared/proj".into(),
            exe: "/shared/proj/target/release/musclesim".into(),
            slurm: SlurmOptions {
                partition: Some("short".into()),
                time: Some("00:30:00".into()),
                cpus_per_task: Some(2),
                mem: Some("2G".into()),
                max_parallel: Some(4),
            },
            ..Job::default()
        };
        let a = array_script(&store, &job, 3, 21);
        for line in [
            "#SBATCH --array=0-20%4\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --time=00:30:00\n",
            "#SBATCH --cpus-per-task=2\n",
            "#SBATCH --mem=2G\n",
            "#SBATCH --chdir=/shared/proj\n",
            "#SBATCH --output=/shared/st/logs/stage3_%a.log\n",
            "exec '/shared/proj/target/release/musclesim' task '/shared/st' --stage 3\n",
        ] {
            assert!(a.contains(line), "{line} missing in\n{a}");
        }
        let d = driver_script(&store, &job, 3, "4711");
        assert!(d.contains("#SBATCH --dependency=afterany:4711\n"), "{d}");
        assert!(d.ends_with("exec '/shared/proj/target/release/musclesim' drive '/shared/st'\n"));
    }
}
