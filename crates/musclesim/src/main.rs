//! `musclesim`: run scenario scripts, list them, inspect FMUs.
//!
//! ```text
//! musclesim                          # the main job: scenarios/all.rhai
//! musclesim run <script> [--out DIR] [--quick] [--jobs N] [--verbose] [--set NAME=VALUE]...
//! musclesim list
//! musclesim info <fmu>
//! ```
//! Exit code 0 on success; otherwise 1 with a one-line reason on stderr.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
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
    /// Main job: do not (re)build the FMUs in dist/ first.
    #[arg(long)]
    no_build: bool,
}

/// The main job builds the FMUs it needs (`cargo xtask dist`) when run inside the project's
/// workspace, so that `cargo run --release -p musclesim` works from a clean clone and never
/// uses stale FMUs. Outside the workspace (or with `--no-build`) dist/ must already exist.
fn build_fmus(skip: bool) -> Result<(), String> {
    if skip || !Path::new("xtask/Cargo.toml").is_file() {
        return Ok(());
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    eprintln!("musclesim: packaging the FMUs (cargo xtask dist) ...");
    let status = std::process::Command::new(&cargo)
        .args(["xtask", "dist"])
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| format!("cannot run cargo xtask dist: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo xtask dist failed ({status}); see its output above"
        ));
    }
    Ok(())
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
                build_fmus(cli.no_build).and_then(|_| run(&main_job, &cli.run))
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
