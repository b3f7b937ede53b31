//! Chapter 5 scenario: the quick variant of `scenarios/ch5.rhai` (the continuum FMU
//! on the coarse Q1-P0 mesh) run through the library entry point; its `key_numbers.csv` and
//! `section.md` are checked.

mod common;

#[test]
fn chapter5_quick_scenario_mass_effects() {
    let out = common::run_quick_chapter("ch5", &["continuum.fmu"]);
    let k = common::key_numbers(&out, "ch5");
    let get = |name: &str| common::key(&k, name);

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

    let md = common::read_section(&out, "ch5");
    assert!(md.contains("| quantity | thesis | ours | difference | verdict |"));
    let _ = std::fs::remove_dir_all(&out);
}
