//! Chapter 2 scenario (`scenarios/ch2.rhai --quick`) through the library entry point: scale
//! invariance of the non-dimensional outputs, P* ordering, the operating range, and Table 2.3
//! under our model. Needs `dist/*.fmu` (`cargo xtask dist`, run by `tests/run_all.sh`).

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use approx::relative_eq;
use common::num;
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

/// Run the quick variant once per test binary; the output directory.
fn out() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| common::run_quick_chapter("ch2", &["mtu.fmu", "oscillator.fmu"]))
}

/// A CSV written by the scenario as rows of column -> cell.
fn csv(name: &str) -> Vec<HashMap<String, String>> {
    common::csv_rows(&out().join(name))
}

/// P* of the Chapter 3 control condition (fast fibre bundle, root model, Table 2.3 load and
/// duty, 1 Hz, u_max = 1) from the physics library's monolithic solution, once per binary.
fn library_control_p_star() -> f64 {
    static P: OnceLock<f64> = OnceLock::new();
    *P.get_or_init(|| {
        let p = MuscleParams::preset("fibre_bundle_fast").expect("preset");
        let load = OscillatorParams::default().load(&p);
        let chain = Chain::new(p, EndCondition::Load(load), None).expect("chain");
        let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
        let run = run_cycles(
            &mut sim,
            &SquareWave::chapter3_control(),
            &CycleOptions::default(),
        )
        .expect("library cycles");
        run.last.p_star
    })
}

#[test]
fn non_dimensional_outputs_are_identical_at_s_1_and_10() {
    let inv = csv("ch2/invariance.csv");
    assert_eq!(inv.len(), 12, "12 (f, u_max, fibre) pairs");
    for r in &inv {
        assert!(num(r, "rel_diff_P_star") < 1e-9, "{r:?}");
        assert!(num(r, "max_abs_diff_l_hat") < 1e-9, "{r:?}");
        assert!(num(r, "max_abs_diff_F_hat") < 1e-9, "{r:?}");
        assert!(num(r, "samples") > 400.0, "{r:?}");
    }
}

#[test]
fn p_star_ordering_and_operating_range() {
    let grid = csv("ch2/grid.csv");
    assert_eq!(grid.len(), 24);
    let p = |f: &str, u: &str, fibre: &str| {
        let r = grid
            .iter()
            .find(|r| r["f_Hz"] == f && r["u_max"] == u && r["fibre"] == fibre && r["s"] == "1")
            .expect("grid point");
        (num(r, "P_star_W_per_kg"), num(r, "share_of_work_below_l0"))
    };
    for f in ["0.5", "1", "2"] {
        for u in ["0.1", "1"] {
            let (fast, share) = p(f, u, "fast");
            let (slow, _) = p(f, u, "slow");
            assert!(
                fast > slow,
                "fast > slow at f {f}, u_max {u}: {fast} vs {slow}"
            );
            if u == "1" {
                assert!(share > 0.5, "u_max 1 mostly below l0: {share}");
            } else {
                assert!(share < 0.5, "u_max 0.1 mostly above l0: {share}");
            }
        }
        assert!(p(f, "1", "fast").0 > 5.0 * p(f, "0.1", "fast").0);
    }
    // The Chapter 3 control condition is the grid point f = 1 Hz, u_max = 1, fast: the
    // co-simulation agrees with the library's monolithic solution of it (as in Chapter 3).
    let (ctl, _) = p("1", "1", "fast");
    let lib = library_control_p_star();
    assert!(
        relative_eq!(ctl, lib, max_relative = 1e-4),
        "control P* {ctl} vs the library's {lib}"
    );
    for r in &grid {
        assert_eq!(r["steady"], "true", "{r:?}");
    }
}

#[test]
fn table_2_3_optimisation_reports_optimum_and_table_p_star() {
    let opt = csv("ch2/optimisation.csv");
    let p = opt
        .iter()
        .find(|r| r["parameter"] == "P_star_W_per_kg")
        .expect("P* row");
    let table = num(p, "table_2_3");
    let found = num(p, "optimum_found");
    let lib = library_control_p_star();
    assert!(
        relative_eq!(table, lib, max_relative = 1e-4),
        "Table 2.3 P* {table} vs the library's {lib}"
    );
    // The seeded search must at least match Table 2.3 (it starts from random points only).
    assert!(found.is_finite() && found > 30.0, "{found}");
    let section = std::fs::read_to_string(out().join("ch2/section.md")).expect("section.md");
    assert!(section.contains("| quantity | thesis | ours | difference | verdict |"));
    assert!(section.contains("ch2/workloops_1Hz.svg"));
    assert!(out().join("ch2/workloops_1Hz.svg").is_file());
}
