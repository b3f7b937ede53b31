//! The results store: a directory on a file system that every node sees.
//!
//! ```text
//! DIR/job.txt              what to run: script, parameters, directories, Slurm options
//! DIR/script.rhai          the script as submitted (later edits of the original do not leak in)
//! DIR/state.txt            one line: where the job stands (written by submit and the drivers)
//! DIR/tasks/ID.result      a finished task: its inputs' hash, the FMU binaries' hashes, the value
//! DIR/tasks/ID.failed      a task that failed: the reason
//! DIR/tasks/ID.started     a task that began (host, Slurm job), left behind if it was killed
//! DIR/stages/K.tasks       the task ids of submitted stage K (array index = line number)
//! DIR/stages/K.jobs        the Slurm job ids of stage K's array and of its driver
//! DIR/slurm/*.sbatch       the batch scripts as submitted
//! DIR/logs/                the Slurm output of every array element and driver
//! DIR/work/                scratch outputs of passes that stop at a stage
//! ```
//!
//! Every file is written to a temporary name in the same directory and renamed, so a reader
//! (or a node killed mid-write) never sees half a file. A stored result is reused only if its
//! inputs' hash and the hashes of the FMU binaries it was computed with still match.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use sha2::{Digest, Sha256};

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Write `text` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, text: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// What a submitted job runs; `DIR/job.txt`, one `key=value` a line (`set=NAME=VALUE` for
/// each script parameter).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Job {
    /// The script's name as given to `submit` (shown in messages).
    pub script_name: String,
    /// Directory relative FMU and data paths are resolved against (the submit directory).
    pub base_dir: PathBuf,
    /// Where the finished driver writes the outputs.
    pub out_dir: PathBuf,
    /// `--quick`.
    pub quick: bool,
    /// Worker threads of every task and driver (`jobs()` in scripts).
    pub jobs: usize,
    /// `--set` parameters.
    pub params: BTreeMap<String, String>,
    /// The `musclesim` binary the batch scripts run (on the shared file system).
    pub exe: PathBuf,
    /// Slurm options.
    pub slurm: SlurmOptions,
}

/// The `sbatch` options of the array elements and drivers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (e.g. `00:30:00`).
    pub time: Option<String>,
    /// `--cpus-per-task`.
    pub cpus_per_task: Option<usize>,
    /// `--mem` (e.g. `2G`).
    pub mem: Option<String>,
    /// The `%K` of `--array=0-(n-1)%K`: at most K elements run at once.
    pub max_parallel: Option<usize>,
}

impl Job {
    fn to_text(&self) -> String {
        let mut s = String::from("# musclesim batch job\n");
        let mut kv = |k: &str, v: &str| s.push_str(&format!("{k}={v}\n"));
        kv("script", &self.script_name);
        kv("base_dir", &self.base_dir.to_string_lossy());
        kv("out_dir", &self.out_dir.to_string_lossy());
        kv("quick", if self.quick { "true" } else { "false" });
        kv("jobs", &self.jobs.to_string());
        kv("exe", &self.exe.to_string_lossy());
        if let Some(p) = &self.slurm.partition {
            kv("partition", p);
        }
        if let Some(t) = &self.slurm.time {
            kv("time", t);
        }
        if let Some(c) = self.slurm.cpus_per_task {
            kv("cpus_per_task", &c.to_string());
        }
        if let Some(m) = &self.slurm.mem {
            kv("mem", m);
        }
        if let Some(k) = self.slurm.max_parallel {
            kv("max_parallel", &k.to_string());
        }
        for (k, v) in &self.params {
            kv("set", &format!("{k}={v}"));
        }
        s
    }

    fn from_text(text: &str) -> Result<Job, String> {
        let mut j = Job::default();
        for (n, line) in text.lines().enumerate() {
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            let Some((k, v)) = line.split_once('=') else {
                return Err(format!("line {}: '{line}' is not key=value", n + 1));
            };
            let num = |v: &str| {
                v.parse::<usize>()
                    .map_err(|_| format!("line {}: {k} '{v}' is not a count", n + 1))
            };
            match k {
                "script" => j.script_name = v.to_owned(),
                "base_dir" => j.base_dir = v.into(),
                "out_dir" => j.out_dir = v.into(),
                "quick" => j.quick = v == "true",
                "jobs" => j.jobs = num(v)?,
                "exe" => j.exe = v.into(),
                "partition" => j.slurm.partition = Some(v.to_owned()),
                "time" => j.slurm.time = Some(v.to_owned()),
                "cpus_per_task" => j.slurm.cpus_per_task = Some(num(v)?),
                "mem" => j.slurm.mem = Some(v.to_owned()),
                "max_parallel" => j.slurm.max_parallel = Some(num(v)?),
                "set" => {
                    let (name, value) = v.split_once('=').unwrap_or((v, ""));
                    j.params.insert(name.to_owned(), value.to_owned());
                }
                _ => return Err(format!("line {}: unknown key '{k}'", n + 1)),
            }
        }
        Ok(j)
    }
}

/// A stored result that is usable, or why it is not.
#[derive(Debug)]
pub enum Lookup {
    /// No result file.
    Missing,
    /// A result computed from other inputs or other FMU binaries (not reused).
    Stale(String),
    /// The encoded value.
    Found(String),
}

/// One submitted stage: its number and task ids in array order.
#[derive(Debug, Clone)]
pub struct Stage {
    /// Stage number (1, 2, ...; a resubmission is a new stage).
    pub number: usize,
    /// Task ids; the array index is the position.
    pub tasks: Vec<String>,
    /// Slurm job ids: the array's, then the driver's (empty for a dry run).
    pub jobs: Vec<String>,
}

/// The store directory and a cache of FMU binary hashes.
#[derive(Debug)]
pub struct Store {
    /// The directory.
    pub dir: PathBuf,
    fmu_hashes: Mutex<BTreeMap<PathBuf, String>>,
}

impl Store {
    /// Open (not create) the store at `dir`.
    pub fn open(dir: &Path) -> Store {
        Store {
            dir: dir.to_owned(),
            fmu_hashes: Mutex::new(BTreeMap::new()),
        }
    }

    /// The job description.
    pub fn job(&self) -> Result<Job, String> {
        let p = self.dir.join("job.txt");
        let text = std::fs::read_to_string(&p).map_err(|e| {
            format!(
                "{} is not a musclesim store (no readable job.txt: {e})",
                self.dir.display()
            )
        })?;
        Job::from_text(&text).map_err(|e| format!("{}: {e}", p.display()))
    }

    /// Write the job description and the script copy.
    pub fn create(&self, job: &Job, script: &str) -> std::io::Result<()> {
        for d in ["tasks", "stages", "slurm", "logs", "work"] {
            std::fs::create_dir_all(self.dir.join(d))?;
        }
        write_atomic(&self.dir.join("script.rhai"), script.as_bytes())?;
        write_atomic(&self.dir.join("job.txt"), job.to_text().as_bytes())
    }

    /// Replace the job description (new Slurm options for a resume).
    pub fn update_job(&self, job: &Job) -> std::io::Result<()> {
        write_atomic(&self.dir.join("job.txt"), job.to_text().as_bytes())
    }

    /// The script copy.
    pub fn script_path(&self) -> PathBuf {
        self.dir.join("script.rhai")
    }

    fn task_file(&self, id: &str, ext: &str) -> PathBuf {
        self.dir.join("tasks").join(format!("{id}.{ext}"))
    }

    /// Hex SHA-256 of an FMU file (cached per process).
    pub fn fmu_hash(&self, path: &Path) -> Result<String, String> {
        if let Ok(c) = self.fmu_hashes.lock() {
            if let Some(h) = c.get(path) {
                return Ok(h.clone());
            }
        }
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let h = sha256_hex(&bytes);
        if let Ok(mut c) = self.fmu_hashes.lock() {
            c.insert(path.to_owned(), h.clone());
        }
        Ok(h)
    }

    /// Store a finished task's encoded value with its inputs' hash and FMU hashes.
    pub fn put_result(
        &self,
        id: &str,
        inputs: &str,
        fmus: &[PathBuf],
        value: &str,
    ) -> Result<(), String> {
        let mut s = format!("musclesim task result 1\ntask {id}\ninputs {inputs}\n");
        for f in fmus {
            s.push_str(&format!("fmu {} {}\n", self.fmu_hash(f)?, f.display()));
        }
        s.push_str("value ");
        s.push_str(value);
        let p = self.task_file(id, "result");
        write_atomic(&p, s.as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
        let _ = std::fs::remove_file(self.task_file(id, "failed"));
        Ok(())
    }

    /// Whether a result file exists (without checking it).
    pub fn has_result(&self, id: &str) -> bool {
        self.task_file(id, "result").is_file()
    }

    /// The stored result of task `id`, checked against `inputs` and the FMU binaries.
    pub fn get_result(&self, id: &str, inputs: &str) -> Result<Lookup, String> {
        let p = self.task_file(id, "result");
        let text = match std::fs::read_to_string(&p) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Lookup::Missing),
            Err(e) => return Err(format!("{}: {e}", p.display())),
        };
        let bad = |what: &str| format!("{}: not a task result ({what})", p.display());
        let Some(vpos) = text.find("\nvalue ") else {
            return Err(bad("no value"));
        };
        let (head, value) = (&text[..vpos], &text[vpos + 7..]);
        let mut lines = head.lines();
        if lines.next() != Some("musclesim task result 1") {
            return Err(bad("unknown format"));
        }
        if lines.next() != Some(&format!("task {id}")) {
            return Err(bad("another task's id"));
        }
        match lines.next().and_then(|l| l.strip_prefix("inputs ")) {
            Some(h) if h == inputs => {}
            Some(_) => {
                return Ok(Lookup::Stale(
                    "computed from other inputs (the script, its parameters or a value the task reads changed)"
                        .into(),
                ))
            }
            None => return Err(bad("no inputs hash")),
        }
        for l in lines {
            let Some(rest) = l.strip_prefix("fmu ") else {
                return Err(bad("unexpected line"));
            };
            let (hash, path) = rest.split_once(' ').ok_or_else(|| bad("fmu line"))?;
            let path = Path::new(path);
            match self.fmu_hash(path) {
                Ok(h) if h == hash => {}
                Ok(_) => {
                    return Ok(Lookup::Stale(format!(
                        "computed with another binary of {}",
                        path.display()
                    )))
                }
                Err(e) => return Ok(Lookup::Stale(format!("its FMU is gone: {e}"))),
            }
        }
        Ok(Lookup::Found(value.to_owned()))
    }

    /// Record that task `id` failed and why.
    pub fn put_failure(&self, id: &str, reason: &str) {
        let _ = write_atomic(&self.task_file(id, "failed"), reason.as_bytes());
    }

    /// The failure record of task `id`.
    pub fn failure(&self, id: &str) -> Option<String> {
        std::fs::read_to_string(self.task_file(id, "failed")).ok()
    }

    /// Remove the failure record of `id` (before it is submitted again).
    pub fn clear_failure(&self, id: &str) {
        let _ = std::fs::remove_file(self.task_file(id, "failed"));
        let _ = std::fs::remove_file(self.task_file(id, "started"));
    }

    /// Record that task `id` began, with `what` (host, Slurm ids).
    pub fn put_started(&self, id: &str, what: &str) {
        let _ = write_atomic(&self.task_file(id, "started"), what.as_bytes());
    }

    /// Whether task `id` began (and left its marker).
    pub fn started(&self, id: &str) -> bool {
        self.task_file(id, "started").is_file()
    }

    /// Every submitted stage, in order.
    pub fn stages(&self) -> Vec<Stage> {
        let mut out = Vec::new();
        for k in 1.. {
            let Ok(t) = std::fs::read_to_string(self.dir.join("stages").join(format!("{k}.tasks")))
            else {
                break;
            };
            let jobs = std::fs::read_to_string(self.dir.join("stages").join(format!("{k}.jobs")))
                .unwrap_or_default();
            out.push(Stage {
                number: k,
                tasks: t.lines().map(str::to_owned).collect(),
                jobs: jobs.split_whitespace().map(str::to_owned).collect(),
            });
        }
        out
    }

    /// Record a submitted stage.
    pub fn put_stage(&self, s: &Stage) -> std::io::Result<()> {
        let d = self.dir.join("stages");
        write_atomic(
            &d.join(format!("{}.jobs", s.number)),
            s.jobs.join(" ").as_bytes(),
        )?;
        let mut t = s.tasks.join("\n");
        t.push('\n');
        write_atomic(&d.join(format!("{}.tasks", s.number)), t.as_bytes())
    }

    /// The log of array element `index` of stage `stage`.
    pub fn task_log(&self, stage: usize, index: usize) -> PathBuf {
        self.dir
            .join("logs")
            .join(format!("stage{stage}_{index}.log"))
    }

    /// Set the one-line job state.
    pub fn set_state(&self, line: &str) {
        let _ = write_atomic(&self.dir.join("state.txt"), format!("{line}\n").as_bytes());
    }

    /// The job state line.
    pub fn state(&self) -> String {
        std::fs::read_to_string(self.dir.join("state.txt"))
            .map(|s| s.trim().to_owned())
            .unwrap_or_else(|_| "unknown (no state.txt)".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("musclesim-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn job_round_trips() {
        let mut j = Job {
            script_name: "ch3".into(),
            base_dir: "/proj".into(),
            out_dir: "/proj/out".into(),
            quick: true,
            jobs: 2,
            exe: "/proj/target/release/musclesim".into(),
            ..Job::default()
        };
        j.params.insert("mesh".into(), "a=b".into());
        j.slurm.time = Some("00:10:00".into());
        j.slurm.max_parallel = Some(3);
        assert_eq!(Job::from_text(&j.to_text()).unwrap(), j);
        assert!(Job::from_text("bogus=1\n").unwrap_err().contains("bogus"));
    }

    #[test]
    fn results_are_checked_against_inputs_and_fmu_binaries() {
        let d = scratch("check");
        let s = Store::open(&d);
        s.create(&Job::default(), "// x\n").unwrap();
        let fmu = d.join("a.fmu");
        std::fs::write(&fmu, b"binary 1").unwrap();
        assert!(matches!(s.get_result("t1", "h").unwrap(), Lookup::Missing));
        s.put_result("t1", "h", std::slice::from_ref(&fmu), "s3:a\nb")
            .unwrap();
        match s.get_result("t1", "h").unwrap() {
            Lookup::Found(v) => assert_eq!(v, "s3:a\nb"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            s.get_result("t1", "h2").unwrap(),
            Lookup::Stale(_)
        ));
        // Another binary: a fresh Store has no cached hash.
        std::fs::write(&fmu, b"binary 2").unwrap();
        let s2 = Store::open(&d);
        match s2.get_result("t1", "h").unwrap() {
            Lookup::Stale(why) => assert!(why.contains("a.fmu"), "{why}"),
            other => panic!("{other:?}"),
        }
        // No temporary files are left behind.
        let left: Vec<_> = std::fs::read_dir(d.join("tasks"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, vec!["t1.result".to_owned()]);
        // A truncated file is an error, not a value.
        std::fs::write(
            d.join("tasks/t2.result"),
            "musclesim task result 1\ntask t2\n",
        )
        .unwrap();
        assert!(s.get_result("t2", "h").is_err());
    }
}
