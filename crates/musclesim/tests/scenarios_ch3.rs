//! Chapter 3 scenario (`scenarios/ch3.rhai --quick`) through the library entry point: the
//! control condition against the thesis (P* within 2 % of 42 W/kg) and against the physics
//! library's monolithic solution of the same experiment computed here (the co-simulation of
//! `mtu.fmu` + `oscillator.fmu` must agree with it), the s = 100 mass effect (fast larger than
//! slow, both as the library computes them), the history model below the root model.
//! Needs `dist/*.fmu` (`cargo xtask dist`, run by `tests/run_all.sh`).

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use approx::relative_eq;
use common::num;
use muscle::analysis::{run_cycles, theoretical_max_power, CycleOptions, CycleSummary};
use muscle::chain::{Chain, EndCondition};
use muscle::curves::MuscleCurves;
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams, TABLE_2_3_DUTY};
use muscle::simulation::Simulation;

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

/// The library's monolithic solution of one Chapter 3 condition (oscillator load, 1 Hz,
/// u_max = 1, Table 2.3's duty): the steady cycle's summary, its peaks taken over 2 000
/// samples of the last cycle (0.5 ms apart, finer than the scenario's communication step;
/// the default 200 samples miss the force peak by about 1 %).
fn library(preset: &str, n_masses: usize, scale: f64, history: bool) -> CycleSummary {
    let mut p = MuscleParams::preset(preset).expect("preset");
    p.n_masses = n_masses;
    p.scale = scale;
    p.history_effects = history;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).expect("chain");
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let opts = CycleOptions {
        samples: 2000,
        ..CycleOptions::default()
    };
    let run = run_cycles(&mut sim, &SquareWave::chapter3_control(), &opts).expect("library cycles");
    run.last
}

#[test]
fn control_condition_matches_thesis_and_library() {
    let p = control("P_star_W_per_kg");
    let thesis = common::thesis("ch3.control_p_star");
    assert!(
        relative_eq!(p, thesis, max_relative = 0.02),
        "control P* {p} vs {thesis} W/kg"
    );
    // The co-simulation against the monolithic library solution of the same condition
    // (docs/master.md: P* within 0.01 % at the default coupling settings).
    let lib = library("fibre_bundle_fast", 0, 1.0, false);
    assert!(
        relative_eq!(p, lib.p_star, max_relative = 1e-4),
        "control P* {p} vs the library's {}",
        lib.p_star
    );
    let stress = control("peak_stress_sigma0");
    assert!(
        relative_eq!(stress, lib.peak_stress, max_relative = 2e-3),
        "peak stress {stress} vs the library's {}",
        lib.peak_stress
    );
    // The scenario takes the peak over the communication points (1 ms apart), the library
    // over its own steps: equal to well under 1 %.
    let v = control("peak_shortening_velocity_v0");
    assert!(
        relative_eq!(v, lib.peak_shortening_velocity, max_relative = 5e-3),
        "peak shortening velocity {v} vs the library's {}",
        lib.peak_shortening_velocity
    );
    // Weis-Fogh & Alexander bound from the F_V control points: the scenario's own
    // golden-section search in Rhai against the library's.
    let pmax = control("theoretical_max_P_star_W_per_kg");
    let params = MuscleParams::preset("fibre_bundle_fast").expect("preset");
    let (lib_pmax, _) = theoretical_max_power(&params, &MuscleCurves::default());
    assert!(
        relative_eq!(pmax, lib_pmax, max_relative = 1e-6),
        "theoretical maximum {pmax} vs the library's {lib_pmax}"
    );
}

#[test]
fn mass_effect_at_s_100_is_larger_for_fast_fibres() {
    let t23 = Some(TABLE_2_3_DUTY);
    let fast = change("fast", "mass s=100", t23);
    let slow = change("slow", "mass s=100", t23);
    assert!(fast < slow && slow < 0.0, "fast {fast} %, slow {slow} %");
    // The same changes from the library's monolithic solutions (Table 2.3's D): the
    // co-simulated mass effect agrees with them to 0.05 percentage points.
    for (fibre, preset, ours) in [
        ("fast", "fibre_bundle_fast", fast),
        ("slow", "fibre_bundle_slow", slow),
    ] {
        let root = library(preset, 0, 1.0, false);
        let mass = library(preset, 16, 100.0, false);
        let lib = 100.0 * (mass.w_star / root.w_star - 1.0);
        assert!(
            (ours - lib).abs() < 0.05,
            "{fibre}: co-simulated {ours} % vs the library's {lib} %"
        );
    }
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
    let h = change("fast", "history", Some(TABLE_2_3_DUTY));
    assert!(h < 0.0, "history model at the control condition: {h} %");
    // The library's history model at the same condition.
    let root = library("fibre_bundle_fast", 0, 1.0, false);
    let hist = library("fibre_bundle_fast", 0, 1.0, true);
    let lib = 100.0 * (hist.w_star / root.w_star - 1.0);
    assert!(
        (h - lib).abs() < 0.05,
        "history model {h} % vs the library's {lib} %"
    );
    let h_slow = change("slow", "history", Some(TABLE_2_3_DUTY));
    assert!(h_slow < 0.0, "{h_slow}");
    let section = std::fs::read_to_string(out().join("ch3/section.md")).expect("section.md");
    assert!(section.contains("| quantity | thesis | ours | difference | verdict |"));
    assert!(section.contains("### Diagnoses"));
}
