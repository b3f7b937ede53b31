//! The packaged FMUs in `dist/` and whether they are up to date.
//!
//! Packaging is `cargo xtask dist`'s job, never the master's: inside the project's workspace
//! the main job only checks that every `dist/<name>.fmu` of an FMU crate `crates/<name>-fmu`
//! exists and is newer than every source it is built from (the crate and, recursively, its
//! path dependencies: `Cargo.toml`, `build.rs`, `src/` and data such as `curves/`, not
//! `tests/`, `benches/` or `examples/`), and otherwise fails with a message saying to run
//! `cargo xtask dist`.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Directories of a crate that do not go into its library.
const NOT_BUILT: &[&str] = &["tests", "benches", "examples", "target"];

/// Check the packaged FMUs of the workspace at `root`. Outside a workspace (no
/// `xtask/Cargo.toml`) there is nothing to compare with and the check passes; a script that
/// loads a missing FMU reports it itself.
pub fn check_packaged(root: &Path) -> Result<(), String> {
    if !root.join("xtask/Cargo.toml").is_file() {
        return Ok(());
    }
    let crates = root.join("crates");
    let mut fmu_crates: Vec<(String, PathBuf)> = std::fs::read_dir(&crates)
        .map_err(|e| format!("{}: {e}", crates.display()))?
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let fmu = name.strip_suffix("-fmu")?.to_owned();
            e.path()
                .join("Cargo.toml")
                .is_file()
                .then(|| (fmu, e.path()))
        })
        .collect();
    fmu_crates.sort();
    for (name, dir) in fmu_crates {
        let fmu = Path::new("dist").join(format!("{name}.fmu"));
        let packaged = match std::fs::metadata(root.join(&fmu)).and_then(|m| m.modified()) {
            Ok(t) => t,
            Err(_) => {
                return Err(format!(
                    "{} is missing: package the FMUs first with `cargo xtask dist` (the main command is `cargo xtask dist && cargo run --release -p musclesim`)",
                    fmu.display()
                ))
            }
        };
        let mut seen = Vec::new();
        if let Some((t, src)) = newest_source(&dir, &mut seen)? {
            if t > packaged {
                let base = root.canonicalize().unwrap_or_else(|_| root.to_owned());
                let shown = src
                    .strip_prefix(&base)
                    .unwrap_or(&src)
                    .display()
                    .to_string();
                return Err(format!(
                    "{} is older than {shown}: re-package the FMUs with `cargo xtask dist` (the main command is `cargo xtask dist && cargo run --release -p musclesim`)",
                    fmu.display()
                ));
            }
        }
    }
    Ok(())
}

/// The newest file a crate's library is built from: the crate at `dir` and its path
/// dependencies (each crate once).
fn newest_source(
    dir: &Path,
    seen: &mut Vec<PathBuf>,
) -> Result<Option<(SystemTime, PathBuf)>, String> {
    let dir = dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    if seen.contains(&dir) {
        return Ok(None);
    }
    seen.push(dir.clone());
    let mut newest = None;
    newest_in(&dir, true, &mut newest)?;
    let manifest = dir.join("Cargo.toml");
    let text =
        std::fs::read_to_string(&manifest).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let doc: toml::Table =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", manifest.display()))?;
    for section in ["dependencies", "build-dependencies"] {
        let Some(deps) = doc.get(section).and_then(|d| d.as_table()) else {
            continue;
        };
        for dep in deps.values() {
            if let Some(p) = dep.get("path").and_then(|p| p.as_str()) {
                if let Some(found) = newest_source(&dir.join(p), seen)? {
                    keep_newer(&mut newest, found);
                }
            }
        }
    }
    Ok(newest)
}

fn keep_newer(newest: &mut Option<(SystemTime, PathBuf)>, found: (SystemTime, PathBuf)) {
    if !matches!(newest, Some((t, _)) if *t >= found.0) {
        *newest = Some(found);
    }
}

fn newest_in(
    dir: &Path,
    top: bool,
    newest: &mut Option<(SystemTime, PathBuf)>,
) -> Result<(), String> {
    let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in rd.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || (top && NOT_BUILT.contains(&name.as_str())) {
            continue;
        }
        let path = entry.path();
        let Ok(meta) = entry.metadata() else { continue };
        if meta.is_dir() {
            newest_in(&path, false, newest)?;
        } else if let Ok(t) = meta.modified() {
            keep_newer(newest, (t, path));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check_packaged;
    use std::fs;
    use std::time::{Duration, SystemTime};

    fn touch(p: &std::path::Path, t: SystemTime) {
        fs::File::options()
            .write(true)
            .open(p)
            .and_then(|f| f.set_modified(t))
            .unwrap();
    }

    #[test]
    fn missing_stale_and_fresh_fmus() {
        let root = std::env::temp_dir().join(format!("musclesim-dist-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        for d in [
            "xtask",
            "crates/a-fmu/src",
            "crates/a-fmu/tests",
            "crates/phys/src",
            "dist",
        ] {
            fs::create_dir_all(root.join(d)).unwrap();
        }
        fs::write(root.join("xtask/Cargo.toml"), "[package]\n").unwrap();
        fs::write(
            root.join("crates/a-fmu/Cargo.toml"),
            "[package]\nname = \"a-fmu\"\n[dependencies]\nphys = { path = \"../phys\" }\n",
        )
        .unwrap();
        fs::write(root.join("crates/a-fmu/src/lib.rs"), "").unwrap();
        fs::write(root.join("crates/a-fmu/tests/t.rs"), "").unwrap();
        fs::write(root.join("crates/phys/Cargo.toml"), "[package]\n").unwrap();
        fs::write(root.join("crates/phys/src/lib.rs"), "").unwrap();
        let e = check_packaged(&root).unwrap_err();
        assert!(
            e.starts_with("dist/a.fmu is missing") && e.contains("cargo xtask dist"),
            "{e}"
        );

        let t0 = SystemTime::now() - Duration::from_secs(100);
        for f in [
            "crates/a-fmu/Cargo.toml",
            "crates/a-fmu/src/lib.rs",
            "crates/phys/Cargo.toml",
            "crates/phys/src/lib.rs",
        ] {
            touch(&root.join(f), t0);
        }
        fs::write(root.join("dist/a.fmu"), "").unwrap();
        touch(&root.join("dist/a.fmu"), t0 + Duration::from_secs(10));
        // A test file newer than the FMU does not make it stale.
        touch(
            &root.join("crates/a-fmu/tests/t.rs"),
            t0 + Duration::from_secs(20),
        );
        check_packaged(&root).unwrap();
        // A source of a path dependency newer than the FMU does.
        touch(
            &root.join("crates/phys/src/lib.rs"),
            t0 + Duration::from_secs(20),
        );
        let e = check_packaged(&root).unwrap_err();
        assert!(
            e.starts_with("dist/a.fmu is older than crates/phys/src/lib.rs")
                && e.contains("cargo xtask dist"),
            "{e}"
        );
        let _ = fs::remove_dir_all(&root);
    }
}
