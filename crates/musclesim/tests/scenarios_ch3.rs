//! Chapter 3 scenario (`scenarios/ch3.rhai --quick`) through the library entry point: the
//! control condition against the thesis (P* within 2 % of 42 W/kg) and the library, the
//! s = 100 mass effect (fast larger than slow), the history model below the root model.
//! Needs `dist/*.fmu` (`cargo xtask dist`, run by `tests/run_all.sh`).

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::num;

/// Run the quick variant once per test binary; the output directory.
fn out() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| common::run_quick_chapter("ch3", &["mtu.fmu", "oscillator.fmu"]))
}

/// A CSV written by the scenario as rows of column -> cell.
fn csv(name: &str) -> Vec<HashMap<String, String>> {
    common::csv_rows(&out().join(name))
}

fn control(q: &str) -> f64 {
    let rows = csv("ch3/control.csv");
    let r = rows
        .iter()
        .find(|r| r["quantity"] == q)
        .unwrap_or_else(|| panic!("no {q} in control.csv"));
    num(r, "value")
}

/// Change of W* vs the root model at the same f, u_max and D (percent).
fn change(fibre: &str, model: &str, duty: Option<f64>) -> f64 {
    let rows = csv("ch3/sweep.csv");
    let r = rows
        .iter()
        .find(|r| {
            r["fibre"] == fibre
                && r["model"] == model
                && r["f_Hz"] == "1"
                && r["u_max"] == "1"
                && duty.map_or(true, |d| (num(r, "D") - d).abs() < 1e-9)
        })
        .unwrap_or_else(|| panic!("no {fibre} {model} run"));
    num(r, "change_vs_root_percent")
}

#[test]
fn control_condition_matches_thesis_and_library() {
    let p = control("P_star_W_per_kg");
    assert!((p / 42.0 - 1.0).abs() <= 0.02, "control P* {p} vs 42 W/kg");
    // The library's monolithic solution (crates/muscle/examples/chapter3_control.rs).
    assert!(
        (p - 41.64).abs() < 0.05,
        "control P* {p} vs the library's 41.64"
    );
    let stress = control("peak_stress_sigma0");
    assert!((stress - 0.671).abs() < 0.005, "peak stress {stress}");
    let v = control("peak_shortening_velocity_v0");
    assert!((v - 0.155).abs() < 0.003, "peak shortening velocity {v}");
    // Weis-Fogh & Alexander bound from the F_V control points: the library's 95.6 W/kg.
    let pmax = control("theoretical_max_P_star_W_per_kg");
    assert!((pmax - 95.6).abs() < 0.1, "theoretical maximum {pmax}");
}

#[test]
fn mass_effect_at_s_100_is_larger_for_fast_fibres() {
    let t23 = Some(0.528821);
    let fast = change("fast", "mass s=100", t23);
    let slow = change("slow", "mass s=100", t23);
    assert!(fast < slow && slow < 0.0, "fast {fast} %, slow {slow} %");
    // The library with Table 2.3's D: -9.7 % and -6.0 %.
    assert!((fast + 9.7).abs() < 0.3, "fast {fast} %");
    assert!((slow + 6.0).abs() < 0.4, "slow {slow} %");
    // With the re-optimised D as well.
    let fast_opt = change("fast", "mass s=100", None);
    let slow_opt = change("slow", "mass s=100", None);
    assert!(
        fast_opt < slow_opt && slow_opt < 0.0,
        "{fast_opt} {slow_opt}"
    );
    // Negligible at s = 1 (0.67 mg).
    assert!(change("fast", "mass s=1", None).abs() < 0.1);
    assert!(change("slow", "mass s=1", None).abs() < 0.1);
}

#[test]
fn history_model_is_below_the_root_model() {
    let h = change("fast", "history", Some(0.528821));
    assert!(
        h < -4.0 && h > -10.0,
        "history model at the control condition: {h} %"
    );
    let h_slow = change("slow", "history", Some(0.528821));
    assert!(h_slow < 0.0, "{h_slow}");
    let section = std::fs::read_to_string(out().join("ch3/section.md")).expect("section.md");
    assert!(section.contains("| quantity | thesis | ours | difference | verdict |"));
    assert!(section.contains("### Diagnoses"));
}
