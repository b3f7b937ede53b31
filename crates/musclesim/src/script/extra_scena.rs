//! Scenario helpers for `scenarios/all.rhai` (the main job) and the chapter scripts
//! `scenarios/ch2.rhai` and `scenarios/ch3.rhai`.
//!
//! - `scenario_exists(path)`: whether a scenario script exists (path relative to the base
//!   directory, e.g. `"scenarios/ch5.rhai"`).
//! - `run_scenario(path)`: run another scenario script with the same options (output
//!   directory, `quick()`, worker threads) and return `#{ seconds, files }`: its wall time
//!   and the files it wrote, relative to the output directory and sorted.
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

use super::{rt, Ctx, RhaiResult};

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

/// Register the helpers with `e`.
pub(crate) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    e.register_fn("scenario_exists", move |path: &str| -> bool {
        c.resolve_input(path).is_file()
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
    fn only_plain_relative_paths() {
        assert!(plain_relative("ch2/section.md"));
        assert!(plain_relative("reproduction/ch2/a.svg"));
        assert!(!plain_relative("../x"));
        assert!(!plain_relative("a/../../x"));
        assert!(!plain_relative("/etc/passwd"));
        assert!(!plain_relative(""));
    }
}
