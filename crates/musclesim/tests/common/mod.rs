//! Test helpers: the hand-written C FMU (compiled and zipped here), paths of our FMUs,
//! and running scripts.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use musclesim::script::{self, ScriptOptions};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A value the thesis reports, from `data/thesis.toml` (`thesis("ch3.control_p_star")`).
pub fn thesis(key: &str) -> f64 {
    let path = root().join(musclesim::thesis::THESIS_FILE);
    let data = musclesim::thesis::ThesisData::load(&path).expect("data/thesis.toml");
    data.get(key).expect("a thesis value").value
}

/// A fresh directory under the target dir for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// `dahlquist.fmu`: compiled from tests/fixtures/dahlquist/dahlquist.c with the system C
/// compiler, zipped with its hand-written modelDescription.xml. Built once per test binary.
pub fn dahlquist_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/dahlquist");
        let dir = std::env::temp_dir().join(format!("musclesim-fixture-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("fixture dir");
        let so = dir.join("dahlquist.so");
        let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
        let out = Command::new(&cc)
            .args(["-shared", "-fPIC", "-O1", "-Wall", "-o"])
            .arg(&so)
            .arg(src.join("dahlquist.c"))
            .arg("-lm")
            .output()
            .unwrap_or_else(|e| panic!("cannot run the C compiler '{cc}': {e}"));
        assert!(
            out.status.success(),
            "compiling the fixture FMU failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let fmu = dir.join("dahlquist.fmu");
        let file = std::fs::File::create(&fmu).expect("create fmu");
        let mut zip = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("modelDescription.xml", opts).expect("zip");
        zip.write_all(&std::fs::read(src.join("modelDescription.xml")).expect("xml"))
            .expect("zip");
        zip.start_file("binaries/linux64/dahlquist.so", opts)
            .expect("zip");
        zip.write_all(&std::fs::read(&so).expect("so"))
            .expect("zip");
        zip.finish().expect("zip");
        fmu
    })
    .clone()
}

/// One of our FMUs in dist/ (built by `cargo xtask dist`, which tests/run_all.sh runs first).
pub fn dist(name: &str) -> PathBuf {
    let p = root().join("dist").join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask dist` first (tests/run_all.sh does)",
        p.display()
    );
    p
}

/// Options for a test script run: output in `out`, FMU paths relative to the workspace root.
pub fn options(out: &Path) -> ScriptOptions {
    ScriptOptions {
        out_dir: out.to_owned(),
        base_dir: root(),
        quick: true,
        jobs: 2,
        progress: false,
        max_operations: 5_000_000,
        verbose: false,
        ..ScriptOptions::default()
    }
}

/// Run script text; the error as a string.
pub fn run(name: &str, src: &str, out: &Path) -> Result<script::ScriptOutcome, String> {
    script::run_source(name, src, &options(out)).map_err(|e| e.to_string())
}

/// Runs the quick variant of `scenarios/<ch>.rhai` into a fresh directory and returns it.
/// `needs` are the FMUs under `dist/` the chapter loads (built by `cargo xtask dist`, which
/// `tests/run_all.sh` runs first).
pub fn run_quick_chapter(ch: &str, needs: &[&str]) -> PathBuf {
    let root = root();
    for f in needs {
        assert!(
            root.join("dist").join(f).is_file(),
            "dist/{f} is missing: run `cargo xtask dist` first (tests/run_all.sh does)"
        );
    }
    let out = std::env::temp_dir().join(format!("musclesim-{ch}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ScriptOptions {
        out_dir: out.clone(),
        base_dir: root.clone(),
        quick: true,
        jobs: 2,
        ..ScriptOptions::default()
    };
    script::run_file(&root.join(format!("scenarios/{ch}.rhai")), &opts)
        .unwrap_or_else(|e| panic!("scenarios/{ch}.rhai --quick failed: {e}"));
    out
}

/// A CSV file as rows of column -> cell (the scenarios write plain, unquoted CSV).
pub fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{} not written: {e}", path.display()));
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(str::to_owned))
                .collect()
        })
        .collect()
}

/// A numeric cell (NaN if it does not parse).
pub fn num(row: &std::collections::HashMap<String, String>, col: &str) -> f64 {
    row[col].parse().unwrap_or(f64::NAN)
}

/// The chapter's `key_numbers.csv` (`key,value`; keys may be quoted) under `out/<ch>/`.
pub fn key_numbers(out: &Path, ch: &str) -> std::collections::HashMap<String, f64> {
    let text = std::fs::read_to_string(out.join(ch).join("key_numbers.csv")).expect("key numbers");
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    rdr.records()
        .map(|rec| {
            let rec = rec.expect("csv row");
            (rec[0].to_string(), rec[1].parse().unwrap_or(f64::NAN))
        })
        .collect()
}

/// One key number; panics naming the key if it is missing.
pub fn key(k: &std::collections::HashMap<String, f64>, name: &str) -> f64 {
    *k.get(name)
        .unwrap_or_else(|| panic!("key number '{name}' missing"))
}

/// `out/<ch>/section.md`, after checking that every file it links (a plot, or anything
/// under `<ch>/`) was written.
pub fn read_section(out: &Path, ch: &str) -> String {
    let path = out.join(ch).join("section.md");
    let md = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{} not written: {e}", path.display()));
    for link in md.split("](").skip(1) {
        let target = link.split(')').next().unwrap_or("");
        if target.ends_with(".svg") || target.starts_with(&format!("{ch}/")) {
            assert!(
                out.join(target).is_file(),
                "{ch}/section.md links to missing {target}"
            );
        }
    }
    md
}
