//! Batch passes without a batch system: `musclesim submit` records a stage and then fails
//! to find `sbatch`; running the stage's tasks by hand (`musclesim task`) and the driver
//! (`musclesim drive`) must reproduce a local `musclesim run` byte for byte, reuse nothing
//! stale, and recompute nothing that is stored. (tests/slurm.rs does the same on a real
//! Slurm.)

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const SCRIPT: &str = "crates/musclesim/tests/scripts/two_stage.rhai";

/// Run musclesim in the workspace root with no batch system on PATH.
fn musclesim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .args(args)
        .current_dir(common::root())
        .env("PATH", "/nonexistent")
        .output()
        .expect("run musclesim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn stage_tasks(store: &Path, k: usize) -> Vec<String> {
    std::fs::read_to_string(store.join(format!("stages/{k}.tasks")))
        .unwrap_or_default()
        .lines()
        .map(str::to_owned)
        .collect()
}

/// Every file below `dir`, relative path -> bytes.
fn tree(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    fn walk(base: &Path, d: &Path, out: &mut std::collections::BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(base).unwrap().to_owned(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn run_stage(store: &Path, k: usize) {
    let s = store.to_str().unwrap();
    for i in 0..stage_tasks(store, k).len() {
        let (code, _, err) = musclesim(&[
            "task",
            s,
            "--stage",
            &k.to_string(),
            "--index",
            &i.to_string(),
        ]);
        assert_eq!(code, 0, "task {i} of stage {k}: {err}");
    }
}

#[test]
fn batch_passes_reproduce_a_local_run_and_resume_only_what_is_missing() {
    common::dist("oscillator");
    let dir = common::scratch("batch");
    let local = dir.join("local");
    let store = dir.join("store");
    let (l, s) = (local.to_str().unwrap(), store.to_str().unwrap());
    let (code, _, err) = musclesim(&["run", SCRIPT, "--out", l, "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");

    // Stage 1 is planned, then sbatch is not found: a clear one-line reason, no hang.
    let (code, _, err) = musclesim(&["submit", SCRIPT, "--slurm", "--store", s, "--jobs", "2"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("cannot run sbatch"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    let first = stage_tasks(&store, 1);
    assert_eq!(first.len(), 4, "stage 1 is the four stiffnesses");
    // Task ids are stable: a second planning pass (dry run of a resume) plans the same ids.
    let (code, out, err) = musclesim(&["submit", "--resume", s, "--dry-run", "--time", "00:05:00"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("#SBATCH --time=00:05:00\n"), "{out}");
    let job = std::fs::read_to_string(store.join("job.txt")).unwrap();
    assert!(!job.contains("time="), "a dry run changed job.txt:\n{job}");
    assert!(out.contains("would submit stage 2: 4 task(s)"), "{out}");
    assert!(out.contains("#SBATCH --array=0-3\n"), "{out}");

    run_stage(&store, 1);
    // The driver after stage 1 plans stage 2 (it depends on stage 1's results).
    let (code, _, err) = musclesim(&["drive", s]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot run sbatch"), "{err}");
    assert_eq!(
        stage_tasks(&store, 2).len(),
        5,
        "stage 2 is the five stiffnesses"
    );
    let (code, out, _) = musclesim(&["status", s]);
    assert_eq!(code, 0);
    assert!(out.contains("stage 1: 4 task(s): 4 done"), "{out}");
    assert!(
        out.contains("stage 2: 5 task(s): 0 done, 0 running, 5 pending"),
        "{out}"
    );

    run_stage(&store, 2);
    // A task whose result is stored is skipped.
    let r0 = store.join(format!("tasks/{}.result", first[0]));
    let before = std::fs::metadata(&r0).unwrap().modified().unwrap();
    let (code, _, err) = musclesim(&["task", s, "--stage", "1", "--index", "0"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::metadata(&r0).unwrap().modified().unwrap(), before);

    let (code, out, err) = musclesim(&["drive", s]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("finished: every task is stored; 2 output file(s)"),
        "{out}"
    );
    assert_eq!(
        tree(&store.join("out")),
        tree(&local),
        "driver outputs differ from the local run"
    );

    // A stale result (other inputs) is not reused: the driver reports it missing and --resume
    // submits exactly that one task again.
    let r1 = store.join(format!("tasks/{}.result", first[1]));
    let text = std::fs::read_to_string(&r1).unwrap();
    let inputs = text.lines().nth(2).unwrap().to_owned();
    std::fs::write(
        &r1,
        text.replace(&inputs, &format!("inputs {}", "0".repeat(64))),
    )
    .unwrap();
    let (code, _, err) = musclesim(&["drive", s]);
    assert_eq!(code, 1);
    assert!(
        err.contains("not reused: computed from other inputs"),
        "{err}"
    );
    assert!(err.contains(&format!("task {}", first[1])), "{err}");
    // A resume may change the Slurm options (a longer --time after a time limit), not what
    // the script computes.
    let (code, _, err) = musclesim(&["submit", "--resume", s, "--time", "00:07:00"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot run sbatch"), "{err}");
    assert_eq!(stage_tasks(&store, 3), vec![first[1].clone()]);
    let job = std::fs::read_to_string(store.join("job.txt")).unwrap();
    assert!(job.contains("\ntime=00:07:00\n"), "{job}");
    let sbatch = std::fs::read_to_string(store.join("slurm/stage3.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --time=00:07:00\n"), "{sbatch}");
    let (code, _, err) = musclesim(&["submit", "--resume", s, "--set", "slow_reps=2"]);
    assert_eq!(code, 2, "clap usage error: {err}");
    run_stage(&store, 3);
    std::fs::remove_dir_all(store.join("out")).unwrap();
    let (code, _, err) = musclesim(&["drive", s]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(tree(&store.join("out")), tree(&local));

    // A task that fails leaves a record with the reason and no result.
    let bad = dir.join("bad.rhai");
    std::fs::write(
        &bad,
        "let r = par_map([1, 2], |x| if x == 2 { throw \"no convergence at x = 2\" } else { x });\nwrite_text(\"r.txt\", `${r}`);\n",
    )
    .unwrap();
    let bstore = dir.join("bad-store");
    let b = bstore.to_str().unwrap();
    let (code, _, _) = musclesim(&["submit", bad.to_str().unwrap(), "--slurm", "--store", b]);
    assert_eq!(code, 1);
    let (code, _, _) = musclesim(&["task", b, "--stage", "1", "--index", "0"]);
    assert_eq!(code, 0);
    let (code, _, err) = musclesim(&["task", b, "--stage", "1", "--index", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("no convergence at x = 2"), "{err}");
    let (code, _, err) = musclesim(&["drive", b]);
    assert_eq!(code, 1);
    assert!(err.contains("1 task(s) failed"), "{err}");
    assert!(err.contains("no convergence at x = 2"), "{err}");
    let (_, out, _) = musclesim(&["status", b]);
    assert!(
        out.contains("1 done, 0 running, 0 pending, 1 failed"),
        "{out}"
    );
    assert!(out.contains("no convergence at x = 2"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_dry_run_prints_both_batch_scripts_and_leaves_no_store() {
    common::dist("oscillator");
    let dir = common::scratch("batch-dry");
    let store = dir.join("st");
    let s = store.to_str().unwrap();
    let (code, out, err) = musclesim(&[
        "submit",
        SCRIPT,
        "--slurm",
        "--store",
        s,
        "--dry-run",
        "--partition",
        "short",
        "--time",
        "00:10:00",
        "--cpus-per-task",
        "2",
        "--mem",
        "1G",
        "--max-parallel",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "would submit stage 1: 4 task(s)",
        "#SBATCH --array=0-3%3\n",
        "#SBATCH --partition=short\n",
        "#SBATCH --time=00:10:00\n",
        "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --mem=1G\n",
        "#SBATCH --dependency=afterany:<array job id>\n",
    ] {
        assert!(out.contains(line), "{line} missing:\n{out}");
    }
    assert!(out.contains(&format!("task '{s}' --stage 1\n")), "{out}");
    assert!(out.contains(&format!("drive '{s}'\n")), "{out}");
    assert!(!store.exists(), "a dry run left {s} behind");
    // A directory that is not empty is not taken as a new store.
    std::fs::create_dir_all(&store).unwrap();
    std::fs::write(store.join("notes.txt"), "mine").unwrap();
    let (code, _, err) = musclesim(&["submit", SCRIPT, "--slurm", "--store", s]);
    assert_eq!(code, 1);
    assert!(err.contains("not empty"), "{err}");
    assert_eq!(
        std::fs::read_to_string(store.join("notes.txt")).unwrap(),
        "mine"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scenario_run_by_another_script_runs_its_stages_too() {
    // As the main job (scenarios/all.rhai) runs the chapters: run_scenario inside try/catch.
    common::dist("oscillator");
    let dir = common::scratch("batch-nested");
    let parent = dir.join("parent.rhai");
    std::fs::write(
        &parent,
        format!(
            "let failure = \"\";\nlet r = ();\ntry {{ r = run_scenario(\"{SCRIPT}\"); }} catch (e) {{ failure = `${{e}}`; }}\n\
             write_text(\"parent.txt\", `files ${{r.files}}; failure '${{failure}}'`);\n"
        ),
    )
    .unwrap();
    let p = parent.to_str().unwrap();
    let local = dir.join("local");
    let store = dir.join("store");
    let s = store.to_str().unwrap();
    let (code, _, err) = musclesim(&["run", p, "--out", local.to_str().unwrap(), "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = musclesim(&["submit", p, "--slurm", "--store", s]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot run sbatch"), "{err}");
    assert_eq!(stage_tasks(&store, 1).len(), 4);
    run_stage(&store, 1);
    let (code, _, err) = musclesim(&["drive", s]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot run sbatch"), "{err}");
    assert_eq!(stage_tasks(&store, 2).len(), 5);
    run_stage(&store, 2);
    let (code, _, err) = musclesim(&["drive", s]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(tree(&store.join("out")), tree(&local));
    let text = std::fs::read_to_string(local.join("parent.txt")).unwrap();
    assert!(text.ends_with("failure ''"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
