//! Chapter 5 scenario: the quick variant of `scenarios/ch5.rhai` (the continuum FMU
//! on the coarse Q1-P0 mesh) run through the library entry point; its `key_numbers.csv` and
//! `section.md` are checked.

mod common;

#[test]
fn chapter5_quick_scenario_mass_effects() {
    let out = common::run_quick_chapter("ch5", &["continuum.fmu"]);
    let k = common::key_numbers(&out, "ch5");
    let get = |name: &str| common::key(&k, name);

    // Cycle 1 from rest (the primary comparison) and cycle 2: the physics of the mass effect,
    // not today's size of it (docs/continuum.md discusses the size against the thesis's).
    for sfx in ["", "_cycle2"] {
        let g = |name: &str| get(&format!("{name}{sfx}"));
        // W* falls with scale (mean over beta0), more at 3.5 than at 2.5 ...
        let (m25, m35) = (
            g("w_star_change_s2_5_mean_pct"),
            g("w_star_change_s3_5_mean_pct"),
        );
        assert!(m25 < 0.0 && m35 < m25, "{sfx}: W* change {m25} % / {m35} %");
        // ... and both W* are positive (the muscle does net work on its end).
        assert!(g("w_star_s1_alpha20") > 0.0 && g("w_star_s3_5_alpha20") > 0.0);
        // Greater strain and lower excitation give larger relative reductions (as the thesis).
        let (st25, e10, st75) = (
            g("strain2_5_change_s3_5_pct"),
            g("emax1_change_s3_5_pct"),
            g("strain7_5_change_s3_5_pct"),
        );
        assert!(
            st75 < e10 && e10 < st25,
            "{sfx}: strain {st25} / {e10} / {st75} %"
        );
        assert!(g("emax04_change_s3_5_pct") < e10);
        // Kinetic energy density grows with scale, about as s^2 (velocities scale with s).
        let (k1, k25, k35) = (
            g("kinetic_density_s1"),
            g("kinetic_density_s2_5"),
            g("kinetic_density_s3_5"),
        );
        assert!(k1 > 0.0 && k25 > k1 && k35 > k25, "{sfx}: {k1} {k25} {k35}");
        let ratio = k35 / k1;
        assert!(
            ratio > 8.0 && ratio < 16.0,
            "{sfx}: K(3.5)/K(1) = {ratio} (s^2 = 12.25)"
        );
        // Energy balance: backward Euler only dissipates (work done on the body exceeds the
        // rise in stored + kinetic + active energy), and by less than the muscle's work.
        let d = g("max_dissipation_over_work");
        assert!(d > 0.0 && d < 1.0, "{sfx}: dissipation / work = {d}");
    }
    // Starting from rest, cycle 1 differs from cycle 2, but the run converges towards a
    // steady cycle: the change is below 10 %.
    let c = get("max_cycle_to_cycle_change_pct");
    assert!(c > 0.0 && c < 10.0, "cycle 1 vs 2: {c} %");

    let md = common::read_section(&out, "ch5");
    assert!(md.contains(
        "| quantity | thesis | ours | difference | verdict | cycle 2 | cycle 2 verdict |"
    ));
    let _ = std::fs::remove_dir_all(&out);
}
