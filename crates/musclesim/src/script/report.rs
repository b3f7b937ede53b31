//! Composing a report from scenarios: running one scenario from another, its verdicts, and
//! publishing the generated report.
//!
//! - `scenario_exists(path)`: whether a scenario script exists (path relative to the base
//!   directory, e.g. `"scenarios/ch5.rhai"`).
//! - `record_verdict(#{ quantity, thesis, ours, verdict, ok })`: one comparison of a computed
//!   value with a reference value, as the script shows it (cells as text) and whether it
//!   matches (`ok`); the scenario that runs this script gets them back from `run_scenario`.
//! - `record_verdicts(table)`: every row of a comparison table (columns `quantity`, `thesis`,
//!   `ours`, `verdict`, any others ignored) as one verdict each; a row matches when its
//!   verdict cell starts with "match", "yes", "ok" or "pass" (any case).
//! - `run_scenario(path)`: run another scenario script with the same options (output
//!   directory, `quick()`, worker threads) and return `#{ seconds, files, verdicts }`: its
//!   wall time, the files it wrote (relative to the output directory, sorted) and the
//!   verdicts it recorded (maps as given to `record_verdict`, in order).
//! - `read_output(path)`: the text of a file below the output directory (e.g. a chapter's
//!   `section.md`).
//! - `read_input(path)`: the text of a file relative to the base directory (e.g. a section
//!   published by an earlier on-demand run, `docs/reproduction/ch5_default_mesh/section.md`);
//!   `input_exists(path)` says whether it is there.
//! - `publish(src, dest)`: copy a file from below the output directory to
//!   `<base>/docs/<dest>`. This is the one exception to the output sandbox and is limited to
//!   the generated report: `dest` must be `reproduction.md` or lie below `reproduction/`
//!   (relative, no `..`).

use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use super::api::check_keys;
use super::convert::cell;
use super::table::Table;
use super::{rt, Ctx, RhaiResult};

/// One recorded comparison (`record_verdict`).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// What is compared.
    pub quantity: String,
    /// The reference value as shown.
    pub thesis: String,
    /// The computed value as shown.
    pub ours: String,
    /// The verdict as shown.
    pub verdict: String,
    /// Whether it matches.
    pub ok: bool,
}

impl Verdict {
    fn from_map(m: &Map) -> RhaiResult<Verdict> {
        check_keys(
            m,
            &["quantity", "thesis", "ours", "verdict", "ok"],
            "record_verdict",
        )?;
        let text = |k: &str| -> RhaiResult<String> {
            match m.get(k) {
                Some(d) => Ok(cell(d)),
                None => rt(format!("record_verdict: '{k}' is missing")),
            }
        };
        let ok = match m.get("ok").map(|d| d.as_bool()) {
            Some(Ok(b)) => b,
            _ => return rt("record_verdict: 'ok' must be true or false"),
        };
        Ok(Verdict {
            quantity: text("quantity")?,
            thesis: text("thesis")?,
            ours: text("ours")?,
            verdict: text("verdict")?,
            ok,
        })
    }

    /// The rows of `t` (columns `quantity`, `thesis`, `ours`, `verdict`).
    fn from_table(t: &Table) -> RhaiResult<Vec<Verdict>> {
        let col = |name: &str| -> RhaiResult<usize> {
            match t.columns.iter().position(|c| c.eq_ignore_ascii_case(name)) {
                Some(i) => Ok(i),
                None => rt(format!(
                    "record_verdicts: the table has no '{name}' column (columns: {})",
                    t.columns.join(", ")
                )),
            }
        };
        let (q, th, o, v) = (
            col("quantity")?,
            col("thesis")?,
            col("ours")?,
            col("verdict")?,
        );
        Ok(t.rows
            .iter()
            .map(|r| Verdict {
                quantity: r[q].clone(),
                thesis: r[th].clone(),
                ours: r[o].clone(),
                verdict: r[v].clone(),
                ok: word_matches(&r[v]),
            })
            .collect())
    }

    fn to_map(&self) -> Map {
        let mut m = Map::new();
        m.insert("quantity".into(), Dynamic::from(self.quantity.clone()));
        m.insert("thesis".into(), Dynamic::from(self.thesis.clone()));
        m.insert("ours".into(), Dynamic::from(self.ours.clone()));
        m.insert("verdict".into(), Dynamic::from(self.verdict.clone()));
        m.insert("ok".into(), Dynamic::from_bool(self.ok));
        m
    }
}

/// Whether a verdict cell says the comparison matches.
fn word_matches(cell: &str) -> bool {
    let w = cell.trim().to_lowercase();
    ["match", "yes", "ok", "pass"]
        .iter()
        .any(|p| w.starts_with(p))
}

/// A relative path made of plain components only (no `..`, no root, no prefix).
fn plain_relative(p: &str) -> bool {
    let path = Path::new(p);
    !p.is_empty()
        && !path.is_absolute()
        && path
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

fn output_path(ctx: &Ctx, p: &str) -> RhaiResult<PathBuf> {
    if !plain_relative(p) {
        return rt(format!(
            "'{p}' must be relative to the output directory and must not contain '..'"
        ));
    }
    Ok(ctx.opts.out_dir.join(p))
}

fn relative_to(base: &Path, p: &Path) -> String {
    p.strip_prefix(base)
        .unwrap_or(p)
        .to_string_lossy()
        .replace('\\', "/")
}

/// Register these functions with `e`.
pub(crate) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    e.register_fn("scenario_exists", move |path: &str| -> bool {
        c.resolve_input(path).is_file()
    });

    let c = ctx.clone();
    e.register_fn("record_verdict", move |m: Map| -> RhaiResult<()> {
        let v = Verdict::from_map(&m)?;
        if let Ok(mut all) = c.verdicts.lock() {
            all.push(v);
        }
        Ok(())
    });

    let c = ctx.clone();
    e.register_fn("record_verdicts", move |t: Table| -> RhaiResult<()> {
        let rows = Verdict::from_table(&t)?;
        if let Ok(mut all) = c.verdicts.lock() {
            all.extend(rows);
        }
        Ok(())
    });

    let c = ctx.clone();
    e.register_fn("run_scenario", move |path: &str| -> RhaiResult<Map> {
        let full = c.resolve_input(path);
        if !full.is_file() {
            return rt(format!("run_scenario: no script {}", full.display()));
        }
        let clock = std::time::Instant::now();
        let outcome = match super::run_file(&full, &c.opts) {
            Ok(o) => o,
            // A batch pass stopped inside the scenario: unwind this script too.
            Err(crate::Error::Stopped) => return Err(super::tasks::stop()),
            Err(e) => return rt(e.to_string()),
        };
        let seconds = clock.elapsed().as_secs_f64();
        if let Ok(mut read) = c.params_read.lock() {
            read.extend(outcome.params_read.iter().cloned());
        }
        let mut files: Vec<String> = outcome
            .written
            .iter()
            .map(|p| relative_to(&c.opts.out_dir, p))
            .collect();
        files.sort();
        let mut m = Map::new();
        m.insert("seconds".into(), Dynamic::from_float(seconds));
        m.insert(
            "files".into(),
            Dynamic::from_array(files.into_iter().map(Dynamic::from).collect::<Array>()),
        );
        m.insert(
            "verdicts".into(),
            Dynamic::from_array(
                outcome
                    .verdicts
                    .iter()
                    .map(|v| Dynamic::from_map(v.to_map()))
                    .collect::<Array>(),
            ),
        );
        Ok(m)
    });

    let c = ctx.clone();
    e.register_fn("read_output", move |path: &str| -> RhaiResult<String> {
        let p = output_path(&c, path)?;
        std::fs::read_to_string(&p).or_else(|e| rt(format!("{}: {e}", p.display())))
    });

    let c = ctx.clone();
    e.register_fn("input_exists", move |path: &str| -> bool {
        c.resolve_input(path).is_file()
    });
    let c = ctx.clone();
    e.register_fn("read_input", move |path: &str| -> RhaiResult<String> {
        let p = c.resolve_input(path);
        std::fs::read_to_string(&p).or_else(|e| rt(format!("{}: {e}", p.display())))
    });

    let c = ctx.clone();
    e.register_fn("publish", move |src: &str, dest: &str| -> RhaiResult<()> {
        let from = output_path(&c, src)?;
        let allowed = plain_relative(dest)
            && (dest == "reproduction.md" || dest.starts_with("reproduction/"));
        if !allowed {
            return rt(format!(
                "publish: '{dest}' must be docs/reproduction.md or below docs/reproduction/"
            ));
        }
        let to = c.opts.base_dir.join("docs").join(dest);
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent)
                .or_else(|e| rt(format!("{}: {e}", parent.display())))?;
        }
        std::fs::copy(&from, &to)
            .map(|_| ())
            .or_else(|e| rt(format!("{} -> {}: {e}", from.display(), to.display())))
    });
}

#[cfg(test)]
mod tests {
    use super::plain_relative;

    #[test]
    fn verdict_words() {
        for w in ["match", "matches (near optimal)", "Yes", "ok", "PASS"] {
            assert!(super::word_matches(w), "{w}");
        }
        for w in ["MISMATCH", "**mismatch**", "no", "-", ""] {
            assert!(!super::word_matches(w), "{w}");
        }
    }

    #[test]
    fn only_plain_relative_paths() {
        assert!(plain_relative("ch2/section.md"));
        assert!(plain_relative("reproduction/ch2/a.svg"));
        assert!(!plain_relative("../x"));
        assert!(!plain_relative("a/../../x"));
        assert!(!plain_relative("/etc/passwd"));
        assert!(!plain_relative(""));
    }
}
