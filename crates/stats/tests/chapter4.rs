//! The thesis's section 4.2.4 statistics re-derived from the shipped Table 4.2 data.

use musclestats::chapter4::{analyse, model, Chapter4Report, MASS, STRAIN};
use musclestats::data::{default_data_path, load_csv, select, ForceCondition};
use musclestats::inference::{holm, pairwise, wald_test};

fn report() -> Chapter4Report {
    let records = load_csv(&default_data_path()).expect("shipped data");
    assert_eq!(
        records.len(),
        126,
        "7 rats x 2 force conditions x 3 masses x 3 strains"
    );
    analyse(&records).expect("analysis")
}

/// Asserts `ours` rounds to the reported `thesis` value at `decimals`.
fn assert_reported(what: &str, ours: f64, thesis: f64, decimals: i32) {
    let half = 0.5 * 10f64.powi(-decimals);
    assert!(
        (ours - thesis).abs() <= half * (1.0 + 1e-9),
        "{what}: ours {ours} vs reported {thesis} (+-{half})"
    );
}

#[test]
fn active_absolute_work_mass_effect() {
    let r = report();
    let m = r.model("active_absolute").unwrap();
    assert_eq!((m.n_obs, m.n_subjects), (63, 7));
    // Maximised ML log-likelihood (spec section 9) to 1e-3, variance ratio 9.29.
    assert!((m.loglik - 264.0256).abs() < 1e-3, "loglik {}", m.loglik);
    assert_reported("variance ratio", m.variance_ratio, 9.29, 2);
    assert!(!m.at_boundary);
    assert!(m.profile_gradient.abs() < 1e-8);
    let mass = m.main_effect(MASS).unwrap();
    assert_eq!(mass.wald.df, 2);
    assert_reported("mass Wald p", mass.wald.p_value, 0.021, 3);
    assert_reported("mass LRT p", mass.lrt.p_value, 0.027, 3);
    // The two tests differ: the Wald p is the thesis's.
    assert!((mass.wald.p_value - mass.lrt.p_value).abs() > 0.004);
    let c85 = m.comparison(MASS, "0", "85").unwrap();
    let c123 = m.comparison(MASS, "0", "123").unwrap();
    let c85_123 = m.comparison(MASS, "85", "123").unwrap();
    assert_reported("0 vs 85 Holm p", c85.comparison.p_holm, 0.041, 3);
    assert_reported("0 vs 123 Holm p", c123.comparison.p_holm, 0.041, 3);
    assert_reported("85 vs 123 Holm p", c85_123.comparison.p_holm, 0.889, 3);
    assert_reported("85 % change", c85.percent, -4.5, 1);
    assert_reported("85 % SE", c85.percent_se, 1.9, 1);
    assert_reported("123 % change", c123.percent, -4.7, 1);
    assert_reported("123 % SE", c123.percent_se, 1.9, 1);
}

#[test]
fn active_relative_work_strain_effect() {
    let r = report();
    let m = r.model("active_relative").unwrap();
    assert_eq!((m.n_obs, m.n_subjects), (42, 7));
    assert_reported(
        "strain Wald p",
        m.main_effect(STRAIN).unwrap().wald.p_value,
        0.003,
        3,
    );
    let c5_10 = m.comparison(STRAIN, "5", "10").unwrap();
    let c5_75 = m.comparison(STRAIN, "5", "7.5").unwrap();
    assert_reported("5 vs 10 Holm p", c5_10.comparison.p_holm, 0.002, 3);
    assert_reported("5 vs 7.5 Holm p", c5_75.comparison.p_holm, 0.204, 3);
    assert_reported(
        "7.5 vs 10 Holm p",
        m.comparison(STRAIN, "7.5", "10").unwrap().comparison.p_holm,
        0.071,
        3,
    );
    assert_reported("10 % change", c5_10.percent, -4.8, 1);
    assert_reported("10 % SE", c5_10.percent_se, 1.4, 1);
    assert_reported("7.5 % change", c5_75.percent, -1.8, 1);
    assert_reported("7.5 % SE", c5_75.percent_se, 1.4, 1);
}

#[test]
fn passive_effects_not_detected() {
    let r = report();
    let pa = r
        .model("passive_absolute")
        .unwrap()
        .main_effect(MASS)
        .unwrap();
    assert_reported("passive mass p", pa.wald.p_value, 0.078, 3);
    let pr = r
        .model("passive_relative")
        .unwrap()
        .main_effect(STRAIN)
        .unwrap();
    assert_reported("passive strain p", pr.wald.p_value, 0.834, 3);
    assert!(pa.wald.p_value > 0.05 && pr.wald.p_value > 0.05);
}

#[test]
fn every_reported_number_is_reproduced() {
    let r = report();
    assert_eq!(r.comparison.len(), 21);
    for row in &r.comparison {
        assert!(
            row.matches,
            "{} / {}: thesis {} ours {}",
            row.model, row.quantity, row.thesis, row.ours
        );
    }
}

#[test]
fn holm_family_is_per_factor() {
    // multcomp's Holm adjustment over the mass comparisons alone gives the thesis's 0.041;
    // one family of all six mass and strain comparisons would give 0.060 and 0.054.
    let records = load_csv(&default_data_path()).unwrap();
    let active = select(&records, ForceCondition::Active);
    let fit = model(&active, &[MASS, STRAIN]).unwrap().fit_ml().unwrap();
    let mut all = pairwise(&fit, MASS).unwrap();
    all.extend(pairwise(&fit, STRAIN).unwrap());
    let raw: Vec<f64> = all.iter().map(|c| c.test.p_value).collect();
    let joint = holm(&raw).unwrap();
    assert_reported("joint Holm 0 vs 85", joint[0], 0.060, 3);
    assert_reported("joint Holm 0 vs 123", joint[1], 0.054, 3);
    // Type II = type III here: without interactions, the Wald test of a factor is the joint
    // test of its coefficients in the full model, whatever the order of the terms.
    let swapped = model(&active, &[STRAIN, MASS]).unwrap().fit_ml().unwrap();
    let a = wald_test(&fit, MASS).unwrap();
    let b = wald_test(&swapped, MASS).unwrap();
    assert!((a.statistic - b.statistic).abs() < 1e-9 * a.statistic);
    assert!((fit.loglik - swapped.loglik).abs() < 1e-9);
}

#[test]
fn variance_ratio_is_the_grid_maximum() {
    // Brute force: the profile likelihood on a fine grid of ratios never beats the fit.
    let records = load_csv(&default_data_path()).unwrap();
    let active = select(&records, ForceCondition::Active);
    let m = model(&active, &[MASS, STRAIN]).unwrap();
    let fit = m.fit_ml().unwrap();
    let (mut best_ratio, mut best) = (0.0, f64::NEG_INFINITY);
    for k in 0..=40_000 {
        let ratio = k as f64 * 5e-4;
        let l = m.profile(ratio).unwrap().loglik;
        if l > best {
            best = l;
            best_ratio = ratio;
        }
    }
    assert!(fit.loglik >= best - 1e-12);
    assert!((fit.variance_ratio - best_ratio).abs() <= 5e-4);
    // The boundary (no random intercept: ordinary least squares) is far worse: 206.1298
    // (an independent NumPy evaluation of the same profile), 57.9 units below the maximum.
    let ols = m.profile(0.0).unwrap().loglik;
    assert!((ols - 206.1298).abs() < 1e-4, "OLS loglik {ols}");
    assert!(ols < fit.loglik - 57.0);
}
