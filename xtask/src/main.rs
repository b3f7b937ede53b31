//! Packaging tasks for the FMUs of this workspace.
//!
//! ```text
//! cargo xtask dist              # release build, dist/<name>.fmu, modelDescription/<name>.xml,
//!                               # modelDescription/<name>.md (the variable reference),
//!                               # dist/fmi3/<name>.fmu, modelDescription/fmi3/<name>.xml (FMI 3.0)
//!                               # and dist/<name>.ssp for every ssp/<name>/SystemStructure.ssd
//! cargo xtask dist --only NAME  # just one FMU
//! cargo xtask check             # release build, fail if modelDescription/<name>.{xml,md} is stale
//! ```
//!
//! `modelDescription/<name>.md` is the parameter and variable reference generated from the
//! model description ([`reference`]); the unit test `checked_in_references_are_up_to_date`
//! fails when it no longer matches the checked-in XML (and the FMU crates' tests fail when
//! the XML no longer matches the library).
//!
//! The model description and documentation come from the built library itself (the helper
//! symbols `fmi2slave_model_description` / `fmi2slave_documentation_html` emitted by
//! `fmi2_slave::export_fmi2!`), so this tool needs no compile-time knowledge of the models:
//! adding an FMU is one line in [`FMUS`].

mod fmi3;
mod reference;

use std::ffi::{c_char, CStr};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One FMU to package: the archive name (`dist/<name>.fmu`) and the cargo package (a cdylib
/// using `export_fmi2!`, living in `crates/<package>`; its optional `resources/` folder is
/// copied into the FMU).
struct FmuSpec {
    name: &'static str,
    package: &'static str,
}

/// The FMUs of the workspace. Add a line per FMU.
const FMUS: &[FmuSpec] = &[
    FmuSpec {
        name: "oscillator",
        package: "oscillator-fmu",
    },
    FmuSpec {
        name: "mtu",
        package: "mtu-fmu",
    },
    FmuSpec {
        name: "continuum",
        package: "continuum-fmu",
    },
];

type Result<T> = std::result::Result<T, String>;

fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(Path::to_path_buf).unwrap_or(here)
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

fn cargo_build(root: &Path, specs: &[&FmuSpec]) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--release"]);
    for s in specs {
        cmd.args(["-p", s.package]);
    }
    eprintln!("xtask: {cmd:?}");
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build failed ({status})"));
    }
    Ok(())
}

struct Built {
    so: PathBuf,
    model_description: String,
    documentation: String,
}

fn helper_text(lib: &libloading::Library, symbol: &[u8]) -> Result<String> {
    // SAFETY: the helper symbols emitted by export_fmi2! have this signature and return a
    // NUL-terminated string owned by the library (valid while it is loaded).
    unsafe {
        let f = lib
            .get::<unsafe extern "C" fn() -> *const c_char>(symbol)
            .map_err(|e| format!("missing helper symbol: {e}"))?;
        let p = f();
        if p.is_null() {
            return Err("helper returned NULL".into());
        }
        Ok(CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

fn load(root: &Path, spec: &FmuSpec) -> Result<Built> {
    let so = target_dir(root).join("release").join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        spec.package.replace('-', "_"),
        std::env::consts::DLL_SUFFIX
    ));
    // SAFETY: loading our own freshly built cdylib (Rust statics only, no init code).
    let lib = unsafe { libloading::Library::new(&so) }
        .map_err(|e| format!("cannot load {}: {e}", so.display()))?;
    let model_description = helper_text(&lib, b"fmi2slave_model_description\0")?;
    let documentation = helper_text(&lib, b"fmi2slave_documentation_html\0")?;
    if model_description.is_empty() {
        return Err(format!(
            "{}: the variable table is invalid (empty model description)",
            spec.package
        ));
    }
    Ok(Built {
        so,
        model_description,
        documentation,
    })
}

fn attr<'a>(xml: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let s = xml.find(&key)? + key.len();
    let e = xml[s..].find('"')? + s;
    Some(&xml[s..e])
}

fn add_dir_recursive(
    zip: &mut ZipWriter<fs::File>,
    dir: &Path,
    prefix: &str,
    opts: SimpleFileOptions,
) -> Result<()> {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let zname = format!("{prefix}{name}");
        if p.is_dir() {
            zip.add_directory(format!("{zname}/"), opts)
                .map_err(|e| e.to_string())?;
            add_dir_recursive(zip, &p, &format!("{zname}/"), opts)?;
        } else {
            let data = fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            zip.start_file(zname, opts).map_err(|e| e.to_string())?;
            zip.write_all(&data).map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

fn write_fmu(root: &Path, spec: &FmuSpec, built: &Built) -> Result<PathBuf> {
    let id = attr(&built.model_description, "modelIdentifier")
        .ok_or("modelIdentifier not found in the model description")?;
    let dist = root.join("dist");
    fs::create_dir_all(&dist).map_err(|e| e.to_string())?;
    let out = dist.join(format!("{}.fmu", spec.name));
    let file = fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    // Fixed timestamps and permissions: the archive depends only on its contents.
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let dir_opts = opts.unix_permissions(0o755);
    let platform = fmi_platform()?;
    let so = stripped_library(root, &built.so, id)?;
    zip.start_file("modelDescription.xml", opts)
        .map_err(|e| e.to_string())?;
    zip.write_all(built.model_description.as_bytes())
        .map_err(|e| e.to_string())?;
    for d in ["binaries/".to_owned(), format!("binaries/{platform}/")] {
        zip.add_directory(d, dir_opts).map_err(|e| e.to_string())?;
    }
    zip.start_file(
        format!("binaries/{platform}/{id}{}", std::env::consts::DLL_SUFFIX),
        opts.unix_permissions(0o755),
    )
    .map_err(|e| e.to_string())?;
    zip.write_all(&so).map_err(|e| e.to_string())?;
    zip.add_directory("documentation/", dir_opts)
        .map_err(|e| e.to_string())?;
    zip.start_file("documentation/index.html", opts)
        .map_err(|e| e.to_string())?;
    zip.write_all(built.documentation.as_bytes())
        .map_err(|e| e.to_string())?;
    zip.add_directory("resources/", dir_opts)
        .map_err(|e| e.to_string())?;
    let res = root.join("crates").join(spec.package).join("resources");
    if res.is_dir() {
        add_dir_recursive(&mut zip, &res, "resources/", opts)?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

/// The FMI 2.0 platform folder of the machine this runs on (`binaries/<platform>/`): the
/// FMUs are packaged for the platform they are built on. Only linux64 is built and tested
/// here; the others follow the FMI 2.0 names (section 2.1.8) and are untested.
fn fmi_platform() -> Result<&'static str> {
    let bits64 = cfg!(target_pointer_width = "64");
    match (std::env::consts::OS, bits64) {
        ("linux", true) => Ok("linux64"),
        ("linux", false) => Ok("linux32"),
        ("macos", true) => Ok("darwin64"),
        ("windows", true) => Ok("win64"),
        ("windows", false) => Ok("win32"),
        (os, _) => Err(format!("no FMI 2.0 platform name for {os}")),
    }
}

/// The library without debug information (the release profile keeps `debug = 1` for
/// profiling); falls back to the unstripped file when `strip` is not available.
fn stripped_library(root: &Path, so: &Path, id: &str) -> Result<Vec<u8>> {
    let dir = target_dir(root).join("xtask");
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let tmp = dir.join(format!("{id}{}", std::env::consts::DLL_SUFFIX));
    fs::copy(so, &tmp).map_err(|e| format!("{}: {e}", so.display()))?;
    let ok = Command::new("strip")
        .arg("--strip-debug")
        .arg(&tmp)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("xtask: warning: `strip` failed or is missing; packaging the unstripped library");
    }
    fs::read(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))
}

fn selected(args: &[String]) -> Result<Vec<&'static FmuSpec>> {
    match args.iter().position(|a| a == "--only") {
        None => Ok(FMUS.iter().collect()),
        Some(i) => {
            let name = args.get(i + 1).ok_or("--only needs a name")?;
            let v: Vec<_> = FMUS.iter().filter(|s| s.name == name).collect();
            if v.is_empty() {
                return Err(format!("unknown FMU '{name}'"));
            }
            Ok(v)
        }
    }
}

fn md_path(root: &Path, spec: &FmuSpec) -> PathBuf {
    root.join("modelDescription")
        .join(format!("{}.xml", spec.name))
}

/// `modelDescription/<name>.md`: the reference generated from the model description.
fn reference_path(root: &Path, spec: &FmuSpec) -> PathBuf {
    root.join("modelDescription")
        .join(format!("{}.md", spec.name))
}

fn reference_of(spec: &FmuSpec, xml: &str) -> Result<String> {
    reference::markdown(spec.name, xml)
        .map_err(|e| format!("{}: cannot generate the variable reference: {e}", spec.name))
}

fn dist(args: &[String]) -> Result<()> {
    let root = workspace_root();
    let specs = selected(args)?;
    cargo_build(&root, &specs)?;
    for spec in specs {
        let built = load(&root, spec)?;
        let md = md_path(&root, spec);
        if let Some(dir) = md.parent() {
            fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        }
        fs::write(&md, &built.model_description).map_err(|e| format!("{}: {e}", md.display()))?;
        let doc = reference_path(&root, spec);
        let text = reference_of(spec, &built.model_description)?;
        fs::write(&doc, text).map_err(|e| format!("{}: {e}", doc.display()))?;
        let out = write_fmu(&root, spec, &built)?;
        fmi3::package(&root, spec, &built.so)?;
        eprintln!(
            "xtask: wrote {}, {} and {}",
            out.display(),
            md.display(),
            doc.display()
        );
    }
    pack_ssps(&root)
}

/// Packs every `ssp/<name>/` folder into `dist/<name>.ssp`: its files (at least
/// `SystemStructure.ssd`) plus each FMU the SSD references as `source="resources/X.fmu"`,
/// taken from `dist/X.fmu`. An SSP whose FMUs are not all in `dist/` (e.g. after
/// `--only`) is skipped with a message.
fn pack_ssps(root: &Path) -> Result<()> {
    let ssp_root = root.join("ssp");
    let Ok(entries) = fs::read_dir(&ssp_root) else {
        return Ok(());
    };
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.join("SystemStructure.ssd").is_file())
        .collect();
    dirs.sort();
    for dir in dirs {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let ssd_path = dir.join("SystemStructure.ssd");
        let ssd =
            fs::read_to_string(&ssd_path).map_err(|e| format!("{}: {e}", ssd_path.display()))?;
        let mut fmus: Vec<String> = ssd
            .split("source=\"resources/")
            .skip(1)
            .filter_map(|rest| rest.split('"').next())
            .map(str::to_owned)
            .collect();
        fmus.sort();
        fmus.dedup();
        let missing: Vec<&String> = fmus
            .iter()
            .filter(|f| !root.join("dist").join(f.as_str()).is_file())
            .collect();
        if !missing.is_empty() {
            eprintln!("xtask: skipped dist/{name}.ssp (not in dist/: {missing:?})");
            continue;
        }
        let out = root.join("dist").join(format!("{name}.ssp"));
        let file = fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
        let mut zip = ZipWriter::new(file);
        let opts = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(0o644);
        add_dir_recursive(&mut zip, &dir, "", opts)?;
        if !dir.join("resources").is_dir() {
            zip.add_directory("resources/", opts.unix_permissions(0o755))
                .map_err(|e| e.to_string())?;
        }
        for f in &fmus {
            let p = root.join("dist").join(f);
            let data = fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            zip.start_file(format!("resources/{f}"), opts)
                .map_err(|e| e.to_string())?;
            zip.write_all(&data).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        eprintln!("xtask: wrote {} ({} FMUs)", out.display(), fmus.len());
    }
    Ok(())
}

fn check(args: &[String]) -> Result<()> {
    let root = workspace_root();
    let specs = selected(args)?;
    cargo_build(&root, &specs)?;
    let mut stale = Vec::new();
    for spec in specs {
        let built = load(&root, spec)?;
        let md = md_path(&root, spec);
        let on_disk = fs::read_to_string(&md).unwrap_or_default();
        if on_disk != built.model_description {
            stale.push(md.display().to_string());
        }
        if !fmi3::up_to_date(&root, spec, &built.so)? {
            stale.push(fmi3::md_path(&root, spec).display().to_string());
        }
        let doc = reference_path(&root, spec);
        let doc_on_disk = fs::read_to_string(&doc).unwrap_or_default();
        if doc_on_disk != reference_of(spec, &built.model_description)? {
            stale.push(doc.display().to_string());
        }
    }
    if stale.is_empty() {
        eprintln!("xtask: model descriptions and references are up to date");
        Ok(())
    } else {
        Err(format!(
            "stale model descriptions or references (run `cargo xtask dist`): {}",
            stale.join(", ")
        ))
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("dist") => dist(&args[1..]),
        Some("check") => check(&args[1..]),
        _ => Err("usage: cargo xtask dist [--only NAME] | cargo xtask check [--only NAME]".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checked-in reference of every FMU is the one generated from the checked-in model
    /// description (which the FMU crates' tests check against the built library).
    #[test]
    fn checked_in_references_are_up_to_date() {
        let root = workspace_root();
        for spec in FMUS {
            let xml = fs::read_to_string(md_path(&root, spec)).expect("modelDescription XML");
            let want = reference_of(spec, &xml).expect("reference");
            let path = reference_path(&root, spec);
            let have = fs::read_to_string(&path).unwrap_or_default();
            assert!(
                have == want,
                "{} is stale: run `cargo xtask dist` and commit it",
                path.display()
            );
            // one row per ScalarVariable: nothing dropped
            let n_vars = xml.matches("<ScalarVariable ").count();
            let rows = have.lines().filter(|l| l.starts_with("| `")).count();
            let categories = xml.matches("<Category ").count();
            assert_eq!(rows, n_vars + categories, "{}", path.display());
        }
    }

    /// Every modelDescription/*.xml belongs to an FMU in [`FMUS`] and so has a reference.
    #[test]
    fn every_model_description_has_a_reference() {
        let root = workspace_root();
        for e in fs::read_dir(root.join("modelDescription")).expect("modelDescription/") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "xml") {
                let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
                assert!(
                    FMUS.iter().any(|s| s.name == stem),
                    "{} has no entry in FMUS",
                    p.display()
                );
                assert!(
                    p.with_extension("md").is_file(),
                    "{} has no reference",
                    p.display()
                );
            }
        }
    }
}
