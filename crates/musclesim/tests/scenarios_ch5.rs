//! Chapter 5 scenario (issue 8): the quick variant of `scenarios/ch5.rhai` (the continuum FMU
//! on the coarse Q1-P0 mesh) run through the library entry point; its `key_numbers.csv` and
//! `section.md` are checked.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use musclesim::script::{run_file, ScriptOptions};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn chapter5_quick_scenario_mass_effects() {
    let root = root();
    assert!(
        root.join("dist/continuum.fmu").is_file(),
        "dist/continuum.fmu is missing: run `cargo xtask dist` first (tests/run_all.sh does)"
    );
    let out = std::env::temp_dir().join(format!("musclesim-ch5-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ScriptOptions {
        out_dir: out.clone(),
        base_dir: root.clone(),
        quick: true,
        jobs: 2,
        ..ScriptOptions::default()
    };
    run_file(&root.join("scenarios/ch5.rhai"), &opts)
        .unwrap_or_else(|e| panic!("scenarios/ch5.rhai failed: {e}"));
    let text = std::fs::read_to_string(out.join("ch5/key_numbers.csv")).expect("key numbers");
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let mut k = HashMap::new();
    for rec in rdr.records() {
        let rec = rec.expect("csv row");
        k.insert(
            rec[0].to_string(),
            rec[1].parse::<f64>().unwrap_or(f64::NAN),
        );
    }
    let get = |key: &str| -> f64 {
        *k.get(key)
            .unwrap_or_else(|| panic!("key number '{key}' missing"))
    };

    // W* falls with scale (mean over beta0), more at 3.5 than at 2.5 ...
    let (m25, m35) = (
        get("w_star_change_s2_5_mean_pct"),
        get("w_star_change_s3_5_mean_pct"),
    );
    assert!(m25 < 0.0 && m35 < m25, "W* change {m25} % / {m35} %");
    // ... but far less than the thesis's -8.8 / -17.1 % (the documented mismatch: with the
    // spec's constants the inertial effect is percent-level, docs/continuum.md).
    assert!(m35 > -3.0, "s = 3.5: {m35} %");
    // Greater strain and lower excitation give larger relative reductions (as the thesis).
    assert!(get("strain7_5_change_s3_5_pct") < get("emax1_change_s3_5_pct"));
    assert!(get("emax1_change_s3_5_pct") < get("strain2_5_change_s3_5_pct"));
    assert!(get("emax04_change_s3_5_pct") < get("emax1_change_s3_5_pct"));
    // Kinetic energy density grows with scale, about as s^2 (velocities scale with s).
    let (k1, k25, k35) = (
        get("kinetic_density_s1"),
        get("kinetic_density_s2_5"),
        get("kinetic_density_s3_5"),
    );
    assert!(k1 > 0.0 && k25 > k1 && k35 > k25, "{k1} {k25} {k35}");
    let ratio = k35 / k1;
    assert!(
        ratio > 8.0 && ratio < 16.0,
        "K(3.5)/K(1) = {ratio} (s^2 = 12.25)"
    );

    let md = std::fs::read_to_string(out.join("ch5/section.md")).expect("section");
    assert!(md.contains("| quantity | thesis | ours | difference | verdict |"));
    for link in md.split("](").skip(1) {
        let target = link.split(')').next().unwrap_or("");
        if target.starts_with("ch5/") {
            assert!(
                out.join(target).is_file(),
                "section.md links to missing {target}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
