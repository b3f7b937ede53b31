//! The Rhai scenario engine: a sandboxed script drives the master.
//!
//! The API is documented in `docs/master.md` (section "Scenario API"). In short:
//!
//! ```text
//! let osc = fmu("dist/oscillator.fmu");
//! let sys = system();
//! sys.add("osc", osc, #{ mass: 1.0, stiffness: 40.0 });
//! sys.square("u", #{ frequency: 1.0, duty: 0.5, amplitude: 1.0 });
//! sys.connect("osc.position", "mtu.mtu_length");
//! let c = steady(sys, #{ force: "mtu.force", length: "osc.position", mass: 1e-3 });
//! let p = par_map(grid(#{ d: [0.3, 0.5] }), |pt| steady(with_duty(pt.d), opts).p_star);
//! ```
//!
//! Sandboxing: an operation limit, call-depth, string, array and map size limits; files are
//! written only below the output directory (relative paths without `..`), and nothing else
//! on the machine is reachable from a script. Errors report `file:line:column`.

mod api;
pub(crate) mod convert;
mod plot;
mod report;
mod table;
mod tasks;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use rhai::{Engine, EvalAltResult, Position, AST};

use crate::error::{Error, Result};

pub(crate) use api::{check_keys, FmuRef};
pub use report::Verdict;
pub use table::Table;

/// How a script is run.
#[derive(Debug, Clone)]
pub struct ScriptOptions {
    /// Where results are written (created if missing).
    pub out_dir: PathBuf,
    /// Directory that relative FMU and data paths are resolved against.
    pub base_dir: PathBuf,
    /// CI-sized runs: scripts read it with `quick()`.
    pub quick: bool,
    /// Worker threads for `par_map`, sweeps and optimisers.
    pub jobs: usize,
    /// Show a progress bar (only when stderr is a terminal).
    pub progress: bool,
    /// Operation limit of the script (sandbox).
    pub max_operations: u64,
    /// Echo every FMU log message to stderr.
    pub verbose: bool,
    /// Named script parameters (`musclesim run ... --set name=value`); scripts read them
    /// with `param(name, default)`.
    pub params: std::collections::BTreeMap<String, String>,
    /// A batch pass (driver or worker of a batch job, see [`crate::batch`]); `None` runs
    /// every `par_map` on this machine's threads.
    pub batch: Option<Arc<crate::batch::BatchRun>>,
}

impl Default for ScriptOptions {
    fn default() -> Self {
        ScriptOptions {
            out_dir: PathBuf::from("out"),
            base_dir: PathBuf::from("."),
            quick: false,
            jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
            progress: false,
            max_operations: 500_000_000,
            verbose: false,
            params: std::collections::BTreeMap::new(),
            batch: None,
        }
    }
}

/// Shared state of one script run (every worker engine sees the same).
pub(crate) struct Ctx {
    pub opts: ScriptOptions,
    /// The script's name in messages and in batch task ids.
    pub file: String,
    /// SHA-256 of the script text (part of every batch task's inputs).
    pub src_hash: String,
    pub ast: OnceLock<Arc<AST>>,
    pub fmus: Mutex<Vec<(PathBuf, Arc<crate::fmu::Fmu>)>>,
    pub written: Mutex<Vec<PathBuf>>,
    pub partial: std::sync::atomic::AtomicUsize,
    pub pool: rayon::ThreadPool,
    /// Names of the parameters the script (or a scenario it ran) asked for with `param`.
    pub params_read: Mutex<std::collections::BTreeSet<String>>,
    /// The comparisons the script recorded (`record_verdict`), in order.
    pub verdicts: Mutex<Vec<Verdict>>,
}

impl Ctx {
    /// A path relative to the base directory (absolute paths as they are).
    pub(crate) fn resolve_input(&self, p: &str) -> PathBuf {
        let path = Path::new(p);
        if path.is_absolute() {
            path.to_owned()
        } else {
            self.opts.base_dir.join(path)
        }
    }

    /// A path below the output directory (sandbox: relative, no `..`).
    pub(crate) fn resolve_output(&self, p: &str) -> std::result::Result<PathBuf, String> {
        let path = Path::new(p);
        if path.is_absolute()
            || path.components().any(|c| {
                !matches!(
                    c,
                    std::path::Component::Normal(_) | std::path::Component::CurDir
                )
            })
        {
            return Err(format!(
                "output path '{p}' must be relative to the output directory and must not contain '..'"
            ));
        }
        let full = self.opts.out_dir.join(path);
        if let Some(parent) = full.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        if let Ok(mut w) = self.written.lock() {
            if !w.contains(&full) {
                w.push(full.clone());
            }
        }
        Ok(full)
    }
}

/// What a finished script produced.
#[derive(Debug, Clone, Default)]
pub struct ScriptOutcome {
    /// Files written (in the order first written).
    pub written: Vec<PathBuf>,
    /// Parameter names the script (or a scenario it ran) read with `param`; a `--set` name
    /// missing here was never used (a typo, or a parameter of another script).
    pub params_read: std::collections::BTreeSet<String>,
    /// The comparisons the script recorded with `record_verdict`, in order.
    pub verdicts: Vec<Verdict>,
}

/// Run the script file `path`.
pub fn run_file(path: &Path, opts: &ScriptOptions) -> Result<ScriptOutcome> {
    let src = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    run_source(&path.display().to_string(), &src, opts)
}

/// Run script text; `file` names it in error messages.
pub fn run_source(file: &str, src: &str, opts: &ScriptOptions) -> Result<ScriptOutcome> {
    std::fs::create_dir_all(&opts.out_dir).map_err(|e| Error::io(&opts.out_dir, e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::Config(format!("cannot start {} worker threads: {e}", opts.jobs)))?;
    let ctx = Arc::new(Ctx {
        opts: opts.clone(),
        file: file.to_owned(),
        src_hash: crate::batch::store::sha256_hex(src.as_bytes()),
        ast: OnceLock::new(),
        fmus: Mutex::new(Vec::new()),
        written: Mutex::new(Vec::new()),
        partial: std::sync::atomic::AtomicUsize::new(0),
        pool,
        params_read: Mutex::new(std::collections::BTreeSet::new()),
        verdicts: Mutex::new(Vec::new()),
    });
    let engine = api::engine(&ctx);
    let ast = engine.compile(src).map_err(|e| {
        let pos = e.position();
        Error::Script {
            file: file.to_owned(),
            line: pos.line().unwrap_or(0),
            column: pos.position().unwrap_or(0),
            msg: format!("syntax error: {}", e.err_type()),
        }
    })?;
    let ast = Arc::new(ast);
    let _ = ctx.ast.set(ast.clone());
    let ran = engine.run_ast(&ast);
    if opts.batch.as_ref().is_some_and(|b| b.stopped()) {
        // A batch pass stopped at a stage (even if the script caught the error).
        return Err(Error::Stopped);
    }
    ran.map_err(|e| script_error(file, &e))?;
    let written = ctx.written.lock().map(|w| w.clone()).unwrap_or_default();
    let params_read = ctx
        .params_read
        .lock()
        .map(|p| p.clone())
        .unwrap_or_default();
    let verdicts = ctx.verdicts.lock().map(|v| v.clone()).unwrap_or_default();
    Ok(ScriptOutcome {
        written,
        params_read,
        verdicts,
    })
}

/// Turn a Rhai error into `file:line:col: message`, reporting the innermost position and
/// the chain of function calls that led there.
pub(crate) fn script_error(file: &str, e: &EvalAltResult) -> Error {
    let mut calls = Vec::new();
    let mut cur = e;
    let mut outer_pos = e.position();
    while let EvalAltResult::ErrorInFunctionCall(name, _src, inner, pos) = cur {
        if !pos.is_none() {
            outer_pos = *pos;
        }
        let shown = if name.starts_with("anon$") {
            "a closure".to_owned()
        } else {
            format!("'{name}'")
        };
        calls.push(format!(
            "in {shown} called at line {}",
            pos.line().unwrap_or(0)
        ));
        cur = inner;
    }
    let mut pos = cur.position();
    if pos.is_none() {
        pos = outer_pos;
    }
    let msg = match cur {
        EvalAltResult::ErrorRuntime(d, _) => d.to_string(),
        EvalAltResult::ErrorTooManyOperations(_) => {
            "the script exceeded its operation limit (sandbox); is there an endless loop?".into()
        }
        other => {
            let mut s = other.to_string();
            if let Some(i) = s.rfind(" (line ") {
                s.truncate(i);
            }
            s
        }
    };
    let msg = if calls.is_empty() {
        msg
    } else {
        format!("{msg} ({})", calls.join(", "))
    };
    Error::Script {
        file: file.to_owned(),
        line: pos.line().unwrap_or(0),
        column: pos.position().unwrap_or(0),
        msg,
    }
}

pub(crate) fn rt<T>(msg: impl Into<String>) -> std::result::Result<T, Box<EvalAltResult>> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        msg.into().into(),
        Position::NONE,
    )))
}

pub(crate) type RhaiResult<T> = std::result::Result<T, Box<EvalAltResult>>;

pub(crate) fn lift<T>(r: Result<T>) -> RhaiResult<T> {
    r.or_else(|e| rt(e.to_string()))
}

/// Names of the scenario scripts in `dir` (files ending in `.rhai`), sorted.
pub fn list_scenarios(dir: &Path) -> Result<Vec<(String, String)>> {
    let rd = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io(dir, e)),
    };
    let mut out = Vec::new();
    for entry in rd {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let p = entry.path();
        if p.extension().and_then(|s| s.to_str()) == Some("rhai") {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            let about = text
                .lines()
                .find_map(|l| {
                    l.trim()
                        .strip_prefix("//!")
                        .or_else(|| l.trim().strip_prefix("//"))
                })
                .map(|s| s.trim().to_owned())
                .unwrap_or_default();
            out.push((
                p.file_name()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                about,
            ));
        }
    }
    out.sort();
    Ok(out)
}

#[allow(dead_code)]
fn _assert_send_sync() {
    fn ok<T: Send + Sync>() {}
    ok::<Engine>();
}
