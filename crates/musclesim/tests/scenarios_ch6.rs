//! Chapter 6 scenario: the quick variant of `scenarios/ch6.rhai` run
//! through the library entry point; its `key_numbers.csv` is checked.

mod common;

use std::collections::HashMap;
use std::path::PathBuf;

/// Runs a chapter script (quick) into a fresh directory and reads its key numbers.
fn run_chapter(ch: &str) -> (PathBuf, HashMap<String, f64>) {
    let out = common::run_quick_chapter(ch, &["mtu.fmu", "oscillator.fmu"]);
    let k = common::key_numbers(&out, ch);
    (out, k)
}

use common::key as get;

#[test]
fn chapter6_quick_scenario_efficiency_falls_with_mass_and_kt_has_an_interior_maximum() {
    let (out, k) = run_chapter("ch6");
    assert_eq!(get(&k, "all_steady"), 1.0);

    // Efficiency lower with mass under all six cost models: every (model, condition) pair
    // of the s = 100 motor cycles (sinusoid D 0.46 and 0.3, oscillator; fast/slow x u_max
    // 0.2/1 = 12 conditions x 6 models), for eta and eta_abs.
    let pairs = get(&k, "eta_pairs");
    assert_eq!(pairs, 72.0);
    assert_eq!(get(&k, "eta_lower_with_mass"), pairs);
    assert_eq!(get(&k, "eta_abs_lower_with_mass"), pairs);
    for m in ["b04", "h06", "lw05", "ma97", "u03", "u10"] {
        let d = get(&k, &format!("eta_abs_s100_pct_{m}"));
        assert!(d < -2.0 && d > -10.0, "{m}: eta_abs change {d} %");
    }

    // W* maximum strictly inside the k_t sweep (s = 10, D = 0.46, u_max 1, fast).
    assert_eq!(get(&k, "kt_max_w_s10_d046_interior"), 1.0);
    let kt = get(&k, "kt_max_w_s10_d046");
    assert!(kt > 0.3 && kt < 2.0, "k_t of the maximum {kt}");

    // Mass effects: negligible at s = 10 (inertia ~ s^2), clear at s = 100; oscillator
    // s = 100 within the thesis's tolerance (-4.5 %, max(2 points, 30 %)).
    let sin10 = get(&k, "sin_s10_w_pct");
    let sin100 = get(&k, "sin_s100_w_pct");
    let osc100 = get(&k, "osc_s100_w_pct");
    assert!(sin10.abs() < 0.05, "sinusoid s = 10: {sin10} %");
    assert!(
        (sin100 - (-4.52)).abs() < 0.2,
        "sinusoid s = 100: {sin100} %"
    );
    assert!(
        (osc100 - (-4.5)).abs() <= 2.0,
        "oscillator s = 100: {osc100} %"
    );
    assert!(get(&k, "peak_power_s100_pct") < get(&k, "peak_power_s10_pct"));
    // The diagnosis of the s = 10 mismatch: the mass model at s = 1 equals the massless one,
    // and an undamped massless reference moves the s = 10 number towards the thesis's -9.2 %.
    assert!(get(&k, "sens_mass_s1_pct").abs() < 0.01);
    assert!(get(&k, "sens_undamped_ref_s10_pct") < -3.0);

    let md = common::read_section(&out, "ch6");
    assert!(md.starts_with("## Chapter 6"));
    let _ = std::fs::remove_dir_all(&out);
}
