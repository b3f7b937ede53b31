//! `musclesim submit --slurm` on a real single-node Slurm (Debian's slurm-wlm and munge).
//!
//! The test writes a `slurm.conf` for this host under a temporary directory, creates a munge
//! key, starts `munged`, `slurmctld` and `slurmd`, and stops them by PID at the end, also when
//! it fails (a guard's `Drop`). It needs root (SlurmUser=root) and the Slurm binaries, so it is
//! `#[ignore]`d in a plain `cargo test`; the test command (`bash tests/run_all.sh`) installs
//! slurm-wlm and munge and runs it with
//!
//! ```text
//! cargo test -p musclesim --test slurm -- --ignored
//! ```
//!
//! Without Slurm installed it fails at once with a message saying what is missing.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The daemons of a private single-node cluster; stopped by PID when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    fn cmd(&self, prog: &str) -> Command {
        let mut c = Command::new(prog);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn start() -> Cluster {
        let missing: Vec<&str> = [
            "munged",
            "slurmctld",
            "slurmd",
            "sbatch",
            "squeue",
            "scancel",
            "sinfo",
        ]
        .into_iter()
        .filter(|p| !on_path(p))
        .collect();
        assert!(
            missing.is_empty(),
            "Slurm is not installed: {} not found on PATH. Install Debian's slurm-wlm and munge \
             (tests/run_all.sh does: apt-get install slurm-wlm munge) and run this test as root.",
            missing.join(", ")
        );
        let uid = Command::new("id")
            .arg("-u")
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
            .unwrap_or_default();
        assert_eq!(
            uid, "0",
            "the single-node Slurm of this test runs as root (SlurmUser=root); run it as root"
        );
        let dir = common::scratch("slurm-cluster");
        for d in ["state", "spool"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        let host = Command::new("hostname")
            .arg("-s")
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
            .unwrap();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        // Ports of this test's own controller and node daemon (not Slurm's defaults, so that
        // a cluster already on this machine is not disturbed).
        let port = 20000 + (std::process::id() % 20000) as u16;
        let d = dir.display();
        let conf = format!(
            "ClusterName=musclesimtest\n\
             SlurmctldHost={host}\n\
             SlurmUser=root\n\
             SlurmdUser=root\n\
             SlurmctldPort={port}\n\
             SlurmdPort={}\n\
             AuthType=auth/munge\n\
             CredType=cred/munge\n\
             AuthInfo=socket={d}/munge.socket\n\
             ProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\n\
             SelectType=select/cons_tres\n\
             SelectTypeParameters=CR_CPU\n\
             MpiDefault=none\n\
             ReturnToService=2\n\
             JobAcctGatherType=jobacct_gather/none\n\
             AccountingStorageType=accounting_storage/none\n\
             StateSaveLocation={d}/state\n\
             SlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\n\
             SlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldLogFile={d}/slurmctld.log\n\
             SlurmdLogFile={d}/slurmd.log\n\
             NodeName={host} CPUs={cpus} State=UNKNOWN\n\
             PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            port + 1
        );
        let conf_path = dir.join("slurm.conf");
        std::fs::write(&conf_path, conf).unwrap();
        write_munge_key(&dir.join("munge.key"));
        let mut c = Cluster {
            dir: dir.clone(),
            conf: conf_path.clone(),
            daemons: Vec::new(),
        };
        let log = |name: &str| std::fs::File::create(dir.join(format!("{name}.out"))).unwrap();
        let munged = Command::new("munged")
            .arg("--foreground")
            .arg("--force")
            .arg(format!("--socket={d}/munge.socket"))
            .arg(format!("--key-file={d}/munge.key"))
            .arg(format!("--log-file={d}/munged.log"))
            .arg(format!("--pid-file={d}/munged.pid"))
            .arg(format!("--seed-file={d}/munged.seed"))
            .stdout(Stdio::null())
            .stderr(log("munged"))
            .spawn()
            .expect("start munged");
        c.daemons.push(("munged", munged));
        c.wait_for("munged's socket", Duration::from_secs(20), |c| {
            c.dir.join("munge.socket").exists()
        });
        for daemon in ["slurmctld", "slurmd"] {
            let child = c
                .cmd(daemon)
                .args(["-D", "-f"])
                .arg(&conf_path)
                .stdout(Stdio::null())
                .stderr(log(daemon))
                .spawn()
                .unwrap_or_else(|e| panic!("start {daemon}: {e}"));
            c.daemons.push((daemon, child));
        }
        c.wait_for("the node to be idle", Duration::from_secs(60), |c| {
            c.cmd("sinfo")
                .args(["-h", "-o", "%t"])
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
                .unwrap_or(false)
        });
        c
    }

    /// Poll `ok` every 0.2 s; on timeout, fail with the daemons' logs.
    fn wait_for(&self, what: &str, limit: Duration, mut ok: impl FnMut(&Cluster) -> bool) {
        let t = Instant::now();
        while !ok(self) {
            if t.elapsed() > limit {
                let mut logs = String::new();
                for name in [
                    "munged.out",
                    "slurmctld.out",
                    "slurmd.out",
                    "slurmctld.log",
                    "slurmd.log",
                ] {
                    let text = std::fs::read_to_string(self.dir.join(name)).unwrap_or_default();
                    let lines: Vec<&str> = text.lines().collect();
                    logs.push_str(&format!(
                        "--- {name}\n{}\n",
                        lines[lines.len().saturating_sub(15)..].join("\n")
                    ));
                }
                panic!("timed out after {limit:?} waiting for {what}\n{logs}");
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// `musclesim ARGS` in the workspace root, with this cluster's SLURM_CONF.
    fn musclesim(&self, args: &[&str]) -> (i32, String, String) {
        let out = self
            .cmd(env!("CARGO_BIN_EXE_musclesim"))
            .args(args)
            .current_dir(common::root())
            .output()
            .expect("run musclesim");
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    /// Wait until the store's job state says finished or failed; the state line.
    fn wait_job(&self, store: &Path, limit: Duration) -> String {
        let state = || {
            std::fs::read_to_string(store.join("state.txt"))
                .unwrap_or_default()
                .trim()
                .to_owned()
        };
        self.wait_for(&format!("the job in {}", store.display()), limit, |c| {
            let s = state();
            let queued = c
                .cmd("squeue")
                .args(["-h", "-o", "%i"])
                .output()
                .map(|o| !String::from_utf8_lossy(&o.stdout).trim().is_empty())
                .unwrap_or(true);
            (s.starts_with("finished") || s.starts_with("failed")) && !queued
        });
        state()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // No job of this cluster outlives the test; then the daemons, by PID, newest first.
        let _ = self
            .cmd("scancel")
            .arg("--full")
            .arg("--user=root")
            .status();
        for (name, child) in self.daemons.iter_mut().rev() {
            let pid = child.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let t = Instant::now();
            loop {
                match child.try_wait() {
                    Ok(Some(_)) => break,
                    _ if t.elapsed() > Duration::from_secs(10) => {
                        eprintln!("{name} (pid {pid}) ignored SIGTERM; killing it");
                        let _ = child.kill();
                        let _ = child.wait();
                        break;
                    }
                    _ => std::thread::sleep(Duration::from_millis(100)),
                }
            }
        }
    }
}

fn on_path(prog: &str) -> bool {
    std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|d| d.join(prog).is_file()))
        .unwrap_or(false)
}

/// 1024 random bytes, readable by root only (munged refuses a key others can read).
fn write_munge_key(path: &Path) {
    use std::io::Read;
    use std::os::unix::fs::PermissionsExt;
    let mut key = vec![0u8; 1024];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut key))
        .expect("read /dev/urandom");
    std::fs::write(path, key).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o400)).unwrap();
}

/// Every file below `dir`, relative path -> bytes.
fn tree(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    fn walk(base: &Path, d: &Path, out: &mut std::collections::BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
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

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap_or_default()
        .lines()
        .map(str::to_owned)
        .collect()
}

fn assert_same_outputs(local: &Path, slurm: &Path) {
    let (a, b) = (tree(local), tree(slurm));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the Slurm run wrote other files than the local run"
    );
    for (k, v) in &a {
        assert!(
            b[k] == *v,
            "{} differs between the local and the Slurm run",
            k.display()
        );
    }
}

#[test]
#[ignore = "needs a real Slurm (slurm-wlm, munge) and root: tests/run_all.sh runs it"]
fn slurm_sweeps_match_local_runs_and_resume_after_a_cancelled_task() {
    let cluster = Cluster::start();
    common::dist("oscillator");
    common::dist("mtu");
    let dir = common::scratch("slurm");
    let limit = Duration::from_secs(600);

    // 1. The quick Chapter 3 sweep (two dependent stages: the duty optimisations choose the
    //    model sweep's duty cycles) through Slurm, byte-identical to a local run.
    let local = dir.join("ch3-local");
    let store = dir.join("ch3-store");
    let (code, _, err) = cluster.musclesim(&[
        "run",
        "ch3",
        "--quick",
        "--jobs",
        "2",
        "--out",
        local.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = cluster.musclesim(&[
        "submit",
        "ch3",
        "--slurm",
        "--quick",
        "--jobs",
        "2",
        "--store",
        store.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("stage 1: 2 task(s) submitted as array job "),
        "{out}"
    );
    let state = cluster.wait_job(&store, limit);
    assert!(
        state.starts_with("finished"),
        "{state}\n{}",
        status(&cluster, &store)
    );
    assert_eq!(
        lines(&store.join("stages/1.tasks")).len(),
        2,
        "stage 1: the duty optimisations"
    );
    assert_eq!(
        lines(&store.join("stages/2.tasks")).len(),
        16,
        "stage 2: the model sweep"
    );
    assert!(!store.join("stages/3.tasks").exists());
    assert_same_outputs(&local, &store.join("out"));

    // 2. Cancel a running array element; the driver reports it and fails; --resume runs it
    //    (and only it) again, then the dependent stage, and the result matches a local run.
    let script = "crates/musclesim/tests/scripts/two_stage.rhai";
    let local = dir.join("two-local");
    let store = dir.join("two-store");
    let s = store.to_str().unwrap();
    let (code, _, err) = cluster.musclesim(&[
        "run",
        script,
        "--set",
        "slow_reps=300",
        "--jobs",
        "2",
        "--out",
        local.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = cluster.musclesim(&[
        "submit",
        script,
        "--slurm",
        "--set",
        "slow_reps=300",
        "--store",
        s,
        "--max-parallel",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    let array = out
        .split("array job ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .expect("array job id")
        .to_owned();
    let first = lines(&store.join("stages/1.tasks"));
    assert_eq!(first.len(), 4);
    // Element 3 is the slow task (k = 8, 300 runs of 100 s: tens of seconds); cancel it
    // once its worker has begun (its `started` marker) and Slurm shows it running.
    let element = format!("{array}_3");
    let marker = store.join(format!("tasks/{}.started", first[3]));
    cluster.wait_for(&format!("{element} to run"), limit, |c| {
        marker.exists()
            && c.cmd("squeue")
                .args(["-h", "-r", "-t", "R", "-o", "%i"])
                .output()
                .map(|o| {
                    String::from_utf8_lossy(&o.stdout)
                        .lines()
                        .any(|l| l.trim() == element)
                })
                .unwrap_or(false)
    });
    let st = cluster.cmd("scancel").arg(&element).status().unwrap();
    assert!(st.success());
    let state = cluster.wait_job(&store, limit);
    assert!(
        !store.join(format!("tasks/{}.result", first[3])).exists(),
        "the slow task finished before scancel took effect (a much faster machine?): raise slow_reps"
    );
    assert!(state.starts_with("failed: 1 task(s)"), "{state}");
    let report = status(&cluster, &store);
    eprintln!("musclesim status after the cancel:\n{report}");
    assert!(
        report.contains("3 done, 0 running, 0 pending, 1 failed"),
        "{report}"
    );
    assert!(
        report.contains(&format!(
            "task {} (stage 1, array element {element})",
            first[3]
        )),
        "{report}"
    );
    assert!(report.contains("ended without a result"), "{report}");
    let driver_log = std::fs::read_to_string(store.join("logs/driver1.log")).unwrap();
    assert!(driver_log.contains("1 task(s) failed"), "{driver_log}");
    assert!(
        !store.join(format!("tasks/{}.result", first[3])).exists(),
        "no half-written result"
    );
    // The finished tasks: their result files must not be touched by the resume.
    let kept: Vec<(PathBuf, std::time::SystemTime, Vec<u8>)> = first[..3]
        .iter()
        .map(|id| {
            let p = store.join(format!("tasks/{id}.result"));
            (
                p.clone(),
                std::fs::metadata(&p).unwrap().modified().unwrap(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();

    let (code, out, err) = cluster.musclesim(&["submit", "--resume", s]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("stage 2: 1 task(s) submitted"), "{out}");
    assert_eq!(lines(&store.join("stages/2.tasks")), vec![first[3].clone()]);
    let state = cluster.wait_job(&store, limit);
    assert!(
        state.starts_with("finished"),
        "{state}\n{}",
        status(&cluster, &store)
    );
    assert_eq!(
        lines(&store.join("stages/3.tasks")).len(),
        5,
        "the dependent stage"
    );
    for (p, mtime, bytes) in kept {
        assert_eq!(
            std::fs::metadata(&p).unwrap().modified().unwrap(),
            mtime,
            "{} rewritten",
            p.display()
        );
        assert_eq!(std::fs::read(&p).unwrap(), bytes);
    }
    assert_same_outputs(&local, &store.join("out"));
    let report = status(&cluster, &store);
    assert!(
        report.contains("total: 9 done, 0 running, 0 pending, 0 failed"),
        "{report}"
    );
    drop(cluster);
    let _ = std::fs::remove_dir_all(&dir);
}

fn status(c: &Cluster, store: &Path) -> String {
    let (_, out, err) = c.musclesim(&["status", store.to_str().unwrap()]);
    format!("{out}{err}")
}
