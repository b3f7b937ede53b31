//! `musclesim`: run scenario scripts, list them, inspect FMUs.
//!
//! ```text
//! musclesim                          # the main job: scenarios/all.rhai
//! musclesim run <script> [--out DIR] [--quick] [--jobs N] [--verbose] [--set NAME=VALUE]...
//! musclesim list
//! musclesim info <fmu>
//! musclesim submit <script> --slurm --store DIR [--set ..] [--quick] [--partition P --time T
//!                  --cpus-per-task C --mem M --max-parallel K] [--out DIR] [--dry-run]
//! musclesim submit --resume DIR
//! musclesim status DIR
//! ```
//! Exit code 0 on success; otherwise 1 with a one-line reason on stderr.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use musclesim::batch::drive::{self, Submitted};
use musclesim::batch::store::{Job, SlurmOptions};
use musclesim::batch::Store;
use musclesim::fmu::Fmu;
use musclesim::script::{self, ScriptOptions};

#[derive(Parser, Debug)]
#[command(
    name = "musclesim",
    version,
    about = "FMI 2.0 co-simulation master and Rhai scenario engine for the muscle-mass experiments",
    long_about = "Without a command, runs the main job: scenarios/all.rhai (the full reproduction)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Options for the main job when no command is given.
    #[command(flatten)]
    run: RunOpts,
}

#[derive(clap::Args, Debug, Clone)]
struct RunOpts {
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// CI-sized runs (scripts read it with quick()).
    #[arg(long)]
    quick: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Print every message the FMUs log.
    #[arg(long)]
    verbose: bool,
    /// A script parameter, read in the script with `param(name, default)`; repeatable
    /// (e.g. `--set mesh=default` for scenarios/ch5.rhai).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    set: Vec<(String, String)>,
}

fn parse_set(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_owned(), v.to_owned())),
        _ => Err(format!("'{s}' is not NAME=VALUE")),
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario script (a path, or a name in scenarios/).
    Run {
        /// The script.
        script: PathBuf,
        #[command(flatten)]
        opts: RunOpts,
    },
    /// List the scenarios in scenarios/.
    List,
    /// Describe an FMU: capabilities and variables.
    Info {
        /// The .fmu file.
        fmu: PathBuf,
    },
    /// Run a script as a batch job on Slurm: every par_map is a job array of tasks whose
    /// results go to a store on a shared directory; a driver job runs the rest (docs/cluster.md).
    Submit(SubmitOpts),
    /// Count the done / running / pending / failed tasks of a batch job's store.
    Status {
        /// The store directory.
        store: PathBuf,
    },
    /// One array element of a batch job: compute one task and store it.
    #[command(hide = true)]
    Task {
        /// The store directory.
        store: PathBuf,
        /// The stage.
        #[arg(long)]
        stage: usize,
        /// The array index (default: $SLURM_ARRAY_TASK_ID).
        #[arg(long)]
        index: Option<usize>,
    },
    /// The driver job of a batch job: run the script on the stored results; submit the next
    /// stage, or write the outputs.
    #[command(hide = true)]
    Drive {
        /// The store directory.
        store: PathBuf,
    },
}

#[derive(clap::Args, Debug)]
struct SubmitOpts {
    /// The script (a path, or a name in scenarios/); not with --resume.
    script: Option<PathBuf>,
    /// Submit to Slurm (sbatch job arrays; the only batch system so far).
    #[arg(long)]
    slurm: bool,
    /// The results store: a new directory on a file system every node sees.
    #[arg(long, value_name = "DIR")]
    store: Option<PathBuf>,
    /// Continue the job in this store: submit only the tasks that have no result.
    /// Slurm options given with it replace the stored ones (e.g. a longer --time after a
    /// time limit); what the script computes (--set, --quick, --jobs, --out) stays as submitted.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["script", "store", "out", "quick", "jobs", "set"])]
    resume: Option<PathBuf>,
    /// Where the finished job's outputs go (default: DIR/out).
    #[arg(long)]
    out: Option<PathBuf>,
    /// CI-sized runs (scripts read it with quick()).
    #[arg(long)]
    quick: bool,
    /// Worker threads of every task and driver, what jobs() returns (default: --cpus-per-task, else 1).
    #[arg(long)]
    jobs: Option<usize>,
    /// A script parameter (as for `run`); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    set: Vec<(String, String)>,
    /// sbatch --partition.
    #[arg(long)]
    partition: Option<String>,
    /// sbatch --time of each array element and driver (e.g. 00:30:00).
    #[arg(long)]
    time: Option<String>,
    /// sbatch --cpus-per-task.
    #[arg(long)]
    cpus_per_task: Option<usize>,
    /// sbatch --mem (e.g. 2G).
    #[arg(long)]
    mem: Option<String>,
    /// At most K array elements at once (--array=0-(n-1)%K).
    #[arg(long, value_name = "K")]
    max_parallel: Option<usize>,
    /// Write the batch scripts and print what would be submitted; submit nothing.
    #[arg(long)]
    dry_run: bool,
}

fn absolute(p: &Path) -> Result<PathBuf, String> {
    if p.is_absolute() {
        return Ok(p.to_owned());
    }
    let cwd = std::env::current_dir().map_err(|e| format!("current directory: {e}"))?;
    Ok(cwd.join(p))
}

fn print_submitted(store: &Store, s: &Submitted) {
    match s {
        Submitted::Finished { files } => println!(
            "finished: every task is stored; {files} output file(s) written to {}",
            store
                .job()
                .map(|j| j.out_dir.display().to_string())
                .unwrap_or_default()
        ),
        Submitted::Stage {
            number,
            tasks,
            jobs,
        } if jobs.len() == 2 => {
            println!(
                "stage {number}: {tasks} task(s) submitted as array job {} (logs: {}/logs/stage{number}_*.log)",
                jobs[0],
                store.dir.display()
            );
            println!(
                "driver job {} runs after it (log: {}/logs/driver{number}.log); `musclesim status {}` shows progress",
                jobs[1],
                store.dir.display(),
                store.dir.display()
            );
        }
        Submitted::Stage { .. } => {}
    }
}

/// A multi-line failure report (the failed tasks) goes to stderr in full; `main` then adds
/// the one-line reason.
fn print_report(report: &str) {
    if report.trim_end().contains('\n') {
        eprint!("{report}");
    }
}

fn submit_cmd(o: &SubmitOpts) -> Result<(), String> {
    let mut created = false;
    let (store, resume) = if let Some(dir) = &o.resume {
        let store = Store::open(&absolute(dir)?);
        let mut job = store.job()?;
        let old = job.slurm.clone();
        let sl = &mut job.slurm;
        sl.partition = o.partition.clone().or(sl.partition.take());
        sl.time = o.time.clone().or(sl.time.take());
        sl.cpus_per_task = o.cpus_per_task.or(sl.cpus_per_task);
        sl.mem = o.mem.clone().or(sl.mem.take());
        sl.max_parallel = o.max_parallel.or(sl.max_parallel);
        if job.slurm != old && !o.dry_run {
            store
                .update_job(&job)
                .map_err(|e| format!("{}: {e}", store.dir.display()))?;
        }
        (store, Some(job))
    } else {
        if !o.slurm {
            return Err("submit needs --slurm (the batch system to use)".into());
        }
        let script = o
            .script
            .as_ref()
            .ok_or("submit needs a script (or --resume DIR)")?;
        let script = resolve_script(script);
        if !script.is_file() {
            return Err(format!(
                "no scenario script {} (see `musclesim list`)",
                script.display()
            ));
        }
        let dir = absolute(o.store.as_ref().ok_or("submit needs --store DIR")?)?;
        let store = Store::open(&dir);
        if dir.join("job.txt").exists() {
            return Err(format!(
                "{} already holds a job; continue it with `musclesim submit --resume {}`, or choose another --store",
                dir.display(),
                dir.display()
            ));
        }
        if std::fs::read_dir(&dir).is_ok_and(|mut d| d.next().is_some()) {
            return Err(format!(
                "--store {} is a directory that is not empty; give a new one",
                dir.display()
            ));
        }
        created = !dir.exists();
        let text =
            std::fs::read_to_string(&script).map_err(|e| format!("{}: {e}", script.display()))?;
        let exe = std::env::current_exe().map_err(|e| format!("cannot locate musclesim: {e}"))?;
        let job = Job {
            script_name: script.display().to_string(),
            base_dir: std::env::current_dir().map_err(|e| format!("current directory: {e}"))?,
            out_dir: match &o.out {
                Some(p) => absolute(p)?,
                None => dir.join("out"),
            },
            quick: o.quick,
            jobs: o.jobs.or(o.cpus_per_task).unwrap_or(1).max(1),
            params: o.set.iter().cloned().collect(),
            exe,
            slurm: SlurmOptions {
                partition: o.partition.clone(),
                time: o.time.clone(),
                cpus_per_task: o.cpus_per_task,
                mem: o.mem.clone(),
                max_parallel: o.max_parallel,
            },
        };
        store
            .create(&job, &text)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        (store, None)
    };
    let s = match &resume {
        Some(job) => drive::submit_job(&store, job, true, o.dry_run),
        None => drive::submit(&store, false, o.dry_run),
    }
    .inspect_err(|report| print_report(report));
    if o.dry_run && resume.is_none() {
        // A dry run leaves no store behind (the directory was new or empty): the real
        // submit creates it.
        if created {
            let _ = std::fs::remove_dir_all(&store.dir);
        } else if let Ok(entries) = std::fs::read_dir(&store.dir) {
            for e in entries.flatten() {
                let p = e.path();
                let _ = if p.is_dir() {
                    std::fs::remove_dir_all(&p)
                } else {
                    std::fs::remove_file(&p)
                };
            }
        }
    }
    let s = s?;
    print_submitted(&store, &s);
    Ok(())
}

fn scenarios_dir() -> PathBuf {
    PathBuf::from("scenarios")
}

fn resolve_script(p: &Path) -> PathBuf {
    if p.exists() {
        return p.to_owned();
    }
    let in_dir = scenarios_dir().join(p);
    if in_dir.exists() {
        return in_dir;
    }
    let with_ext = scenarios_dir().join(p).with_extension("rhai");
    if with_ext.exists() {
        return with_ext;
    }
    p.to_owned()
}

fn run(script: &Path, o: &RunOpts) -> Result<(), String> {
    if !script.is_file() {
        return Err(format!(
            "no scenario script {} (see `musclesim list`)",
            script.display()
        ));
    }
    let opts = ScriptOptions {
        out_dir: o.out.clone(),
        base_dir: PathBuf::from("."),
        quick: o.quick,
        jobs: o
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1),
        progress: true,
        verbose: o.verbose,
        params: o.set.iter().cloned().collect(),
        ..ScriptOptions::default()
    };
    let t = std::time::Instant::now();
    let outcome = script::run_file(script, &opts).map_err(|e| e.to_string())?;
    for name in opts.params.keys() {
        if !outcome.params_read.contains(name) {
            eprintln!(
                "musclesim: warning: --set {name} was never read by {} (misspelt?)",
                script.display()
            );
        }
    }
    eprintln!(
        "musclesim: {} finished in {:.1} s; {} file(s) written under {}",
        script.display(),
        t.elapsed().as_secs_f64(),
        outcome.written.len(),
        o.out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => {
            let main_job = scenarios_dir().join("all.rhai");
            if !main_job.is_file() {
                Err(format!(
                    "the main job {} does not exist yet; run a scenario with `musclesim run <script>` (see `musclesim list`)",
                    main_job.display()
                ))
            } else {
                musclesim::dist::check_packaged(Path::new("."))
                    .and_then(|_| run(&main_job, &cli.run))
            }
        }
        Some(Command::Run { script, opts }) => run(&resolve_script(&script), &opts),
        Some(Command::List) => match script::list_scenarios(&scenarios_dir()) {
            Ok(list) if list.is_empty() => {
                println!("no scenarios in {}", scenarios_dir().display());
                Ok(())
            }
            Ok(list) => {
                for (name, about) in list {
                    println!("{name:<24} {about}");
                }
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        },
        Some(Command::Info { fmu }) => match Fmu::load(&fmu) {
            Ok(f) => {
                print!("{}", f.summary());
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        },
        Some(Command::Submit(o)) => submit_cmd(&o),
        Some(Command::Status { store }) => {
            absolute(&store).and_then(|d| drive::status(&Store::open(&d)).map(|s| print!("{s}")))
        }
        Some(Command::Task {
            store,
            stage,
            index,
        }) => index
            .or_else(|| {
                std::env::var("SLURM_ARRAY_TASK_ID")
                    .ok()
                    .and_then(|v| v.parse().ok())
            })
            .ok_or_else(|| "task needs --index or $SLURM_ARRAY_TASK_ID".to_owned())
            .and_then(|i| drive::run_task(&Store::open(&store), stage, i)),
        Some(Command::Drive { store }) => {
            let store = Store::open(&store);
            match drive::submit(&store, false, false) {
                Ok(s) => {
                    print_submitted(&store, &s);
                    Ok(())
                }
                Err(report) => {
                    print_report(&report);
                    Err(report)
                }
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            let line = msg.lines().next().unwrap_or("failed").to_owned();
            eprintln!("musclesim: error: {line}");
            ExitCode::FAILURE
        }
    }
}
