//! Tests on a fitted model: Wald chi-square tests of terms, Wald z tests of contrasts,
//! Holm's step-down adjustment, and likelihood-ratio tests.

use crate::dist::{chi2_sf, normal_two_sided_p};
use crate::error::{Result, StatsError};
use crate::lmm::LmmFit;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Joint Wald chi-square test that all coefficients of a term are zero.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaldTest {
    /// Term (factor) tested.
    pub term: String,
    /// `W = b_S' V_SS^{-1} b_S`.
    pub statistic: f64,
    /// Degrees of freedom (number of coefficients of the term).
    pub df: usize,
    /// `P(chi2_df >= W)`.
    pub p_value: f64,
}

/// Wald chi-square test of the term called `term` (R's `car::Anova(fit, type = 2 or 3)`
/// for models without interactions, where both types test the same hypothesis).
pub fn wald_test(fit: &LmmFit, term: &str) -> Result<WaldTest> {
    let cols = fit.term(term)?.columns.clone();
    let k = cols.len();
    let b = DVector::from_iterator(k, cols.iter().map(|&c| fit.beta[c]));
    let v = DMatrix::from_fn(k, k, |i, j| fit.cov_beta[(cols[i], cols[j])]);
    let chol = v.cholesky().ok_or_else(|| {
        StatsError::Singular(format!(
            "covariance of term `{term}` is not positive definite"
        ))
    })?;
    let statistic = b.dot(&chol.solve(&b));
    Ok(WaldTest {
        term: term.to_string(),
        statistic,
        df: k,
        p_value: chi2_sf(statistic, k as f64)?,
    })
}

/// A linear combination `c' beta` of the fixed effects with its Wald z test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContrastTest {
    /// Estimate `c' beta`.
    pub estimate: f64,
    /// Standard error `sqrt(c' V c)`.
    pub std_error: f64,
    /// `z = estimate / std_error`.
    pub z: f64,
    /// Two-sided normal p-value (unadjusted).
    pub p_value: f64,
}

/// Wald z test of the contrast `weights' beta = 0`.
pub fn contrast_test(fit: &LmmFit, weights: &DVector<f64>) -> Result<ContrastTest> {
    if weights.len() != fit.beta.len() {
        return Err(StatsError::InvalidData(format!(
            "contrast has {} weights for {} coefficients",
            weights.len(),
            fit.beta.len()
        )));
    }
    let estimate = weights.dot(&fit.beta);
    let var = weights.dot(&(&fit.cov_beta * weights));
    if var.is_nan() || var <= 0.0 {
        return Err(StatsError::Singular(format!("contrast variance {var}")));
    }
    let std_error = var.sqrt();
    let z = estimate / std_error;
    Ok(ContrastTest {
        estimate,
        std_error,
        z,
        p_value: normal_two_sided_p(z)?,
    })
}

/// Holm's (1979) step-down adjustment of a family of p-values (R's `p.adjust(p, "holm")`):
/// sorted ascending, the `j`-th smallest (1-based) becomes `max_{i <= j} min(1, (m - i + 1) p_(i))`.
/// The result is in the input order.
pub fn holm(p: &[f64]) -> Result<Vec<f64>> {
    if p.iter().any(|v| !(0.0..=1.0).contains(v)) {
        return Err(StatsError::InvalidData(format!(
            "p-values outside [0, 1]: {p:?}"
        )));
    }
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    Ok(adjusted)
}

/// One pairwise comparison of two levels of a factor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairwiseComparison {
    /// Factor.
    pub term: String,
    /// The level subtracted (the comparison's baseline).
    pub level_a: String,
    /// The level compared with it.
    pub level_b: String,
    /// Wald z test of `mu_b - mu_a`.
    pub test: ContrastTest,
    /// Holm-adjusted p-value within the factor's family of comparisons.
    pub p_holm: f64,
}

/// All pairwise comparisons of the levels of `term` (Tukey-style contrasts `b - a` for every
/// pair of levels `a < b` in level order, as `multcomp::mcp(term = "Tukey")`), each a Wald
/// z test, Holm-adjusted within the factor (as `summary(glht(...), test = adjusted("holm"))`).
pub fn pairwise(fit: &LmmFit, term: &str) -> Result<Vec<PairwiseComparison>> {
    let t = fit.term(term)?;
    let mut out = Vec::new();
    for a in 0..t.levels.len() {
        for b in (a + 1)..t.levels.len() {
            let mut w = DVector::zeros(fit.beta.len());
            if let Some(c) = t.column_of(b) {
                w[c] += 1.0;
            }
            if let Some(c) = t.column_of(a) {
                w[c] -= 1.0;
            }
            out.push(PairwiseComparison {
                term: term.to_string(),
                level_a: t.levels[a].clone(),
                level_b: t.levels[b].clone(),
                test: contrast_test(fit, &w)?,
                p_holm: f64::NAN,
            });
        }
    }
    let raw: Vec<f64> = out.iter().map(|c| c.test.p_value).collect();
    for (c, p) in out.iter_mut().zip(holm(&raw)?) {
        c.p_holm = p;
    }
    Ok(out)
}

/// Likelihood-ratio test of nested ML fits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LikelihoodRatioTest {
    /// `2 (l_full - l_reduced)`.
    pub statistic: f64,
    /// Difference in the number of parameters.
    pub df: usize,
    /// `P(chi2_df >= statistic)`.
    pub p_value: f64,
}

/// Likelihood-ratio test of `reduced` (nested in `full`, both ML fits of the same data).
pub fn likelihood_ratio(full: &LmmFit, reduced: &LmmFit) -> Result<LikelihoodRatioTest> {
    if full.n_obs != reduced.n_obs || reduced.n_params() >= full.n_params() {
        return Err(StatsError::InvalidData(format!(
            "likelihood ratio needs nested fits of the same data ({} vs {} observations, {} vs {} parameters)",
            full.n_obs,
            reduced.n_obs,
            full.n_params(),
            reduced.n_params()
        )));
    }
    let statistic = (2.0 * (full.loglik - reduced.loglik)).max(0.0);
    let df = full.n_params() - reduced.n_params();
    Ok(LikelihoodRatioTest {
        statistic,
        df,
        p_value: chi2_sf(statistic, df as f64)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Design, Factor};
    use crate::lmm::RandomInterceptModel;
    use approx::assert_relative_eq;

    /// 4 subjects x 3 levels of `f` and 2 of `g`, with subject offsets and fixed noise.
    fn fit() -> LmmFit {
        let noise = [
            0.3, -0.1, 0.2, -0.4, 0.1, 0.0, -0.2, 0.35, -0.05, 0.15, -0.3, 0.25,
        ];
        let (mut y, mut s, mut f, mut g) = (vec![], vec![], vec![], vec![]);
        for subj in 0..4u32 {
            for lf in 0..3 {
                for lg in 0..2 {
                    let k = (subj as usize * 6 + lf * 2 + lg) % noise.len();
                    y.push(2.0 + 0.5 * lf as f64 - 0.3 * lg as f64 + 0.4 * subj as f64 + noise[k]);
                    s.push(subj);
                    f.push(lf);
                    g.push(lg);
                }
            }
        }
        let f = Factor::new("f", vec!["a".into(), "b".into(), "c".into()], f).unwrap();
        let g = Factor::new("g", vec!["x".into(), "y".into()], g).unwrap();
        let d = Design::treatment(y.len(), &[f, g]).unwrap();
        RandomInterceptModel::new(&y, d, &s)
            .unwrap()
            .fit_ml()
            .unwrap()
    }

    #[test]
    fn one_df_wald_is_the_squared_z() {
        let fit = fit();
        let w = wald_test(&fit, "g").unwrap();
        let j = fit.coefficient_index("gy").unwrap();
        let z = fit.beta[j] / fit.cov_beta[(j, j)].sqrt();
        assert_eq!(w.df, 1);
        assert_relative_eq!(w.statistic, z * z, max_relative = 1e-12);
        let pw = pairwise(&fit, "g").unwrap();
        assert_eq!(pw.len(), 1);
        assert_relative_eq!(pw[0].test.z, z, max_relative = 1e-12);
        assert_relative_eq!(pw[0].p_holm, w.p_value, max_relative = 1e-10);
    }

    #[test]
    fn pairwise_contrasts_and_their_holm_family() {
        let fit = fit();
        let pw = pairwise(&fit, "f").unwrap();
        let names: Vec<(&str, &str)> = pw
            .iter()
            .map(|c| (c.level_a.as_str(), c.level_b.as_str()))
            .collect();
        assert_eq!(names, [("a", "b"), ("a", "c"), ("b", "c")]);
        let (b, c) = (
            fit.coefficient_index("fb").unwrap(),
            fit.coefficient_index("fc").unwrap(),
        );
        // c - b: difference of the two dummies, variance V_cc + V_bb - 2 V_bc.
        let est = fit.beta[c] - fit.beta[b];
        let var = fit.cov_beta[(c, c)] + fit.cov_beta[(b, b)] - 2.0 * fit.cov_beta[(b, c)];
        assert_relative_eq!(pw[2].test.estimate, est, max_relative = 1e-12);
        assert_relative_eq!(pw[2].test.std_error, var.sqrt(), max_relative = 1e-12);
        let raw: Vec<f64> = pw.iter().map(|c| c.test.p_value).collect();
        let adj = holm(&raw).unwrap();
        for (c, a) in pw.iter().zip(adj) {
            assert_eq!(c.p_holm, a);
            assert!(c.p_holm >= c.test.p_value);
        }
        // The 2-df Wald statistic is invariant to the reference level: it equals the quadratic
        // form of the two contrasts against level b.
        let w = wald_test(&fit, "f").unwrap();
        let d = nalgebra::DVector::from_vec(vec![-fit.beta[b], fit.beta[c] - fit.beta[b]]);
        let t = nalgebra::DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, -1.0, 1.0]);
        let vb = nalgebra::DMatrix::from_fn(2, 2, |i, k| fit.cov_beta[([b, c][i], [b, c][k])]);
        let v = &t * vb * t.transpose();
        let stat = d.dot(&v.cholesky().unwrap().solve(&d));
        assert_relative_eq!(w.statistic, stat, max_relative = 1e-10);
        assert!(wald_test(&fit, "h").is_err());
        assert!(contrast_test(&fit, &nalgebra::DVector::zeros(2)).is_err());
    }

    #[test]
    fn likelihood_ratio_needs_nested_fits() {
        let full = fit();
        let mut reduced = full.clone();
        reduced.loglik -= 2.5;
        reduced.beta = reduced.beta.rows(0, 3).into_owned();
        let lr = likelihood_ratio(&full, &reduced).unwrap();
        assert_eq!(lr.df, 1);
        assert_relative_eq!(lr.statistic, 5.0, max_relative = 1e-12);
        assert_relative_eq!(lr.p_value, chi2_sf(5.0, 1.0).unwrap(), max_relative = 1e-14);
        assert!(likelihood_ratio(&reduced, &full).is_err());
    }

    #[test]
    fn holm_known_example() {
        // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]).unwrap();
        for (a, e) in adj.iter().zip([0.03, 0.06, 0.06, 0.02]) {
            assert_relative_eq!(*a, e, max_relative = 1e-14);
        }
        // Capped at 1 and monotone: p.adjust(c(0.2, 0.5, 0.9), "holm") = 0.6 1 1
        let adj = holm(&[0.2, 0.5, 0.9]).unwrap();
        assert_relative_eq!(adj[0], 0.6, max_relative = 1e-14);
        assert_eq!(&adj[1..], [1.0, 1.0]);
        assert!(holm(&[]).unwrap().is_empty());
        assert!(holm(&[1.5]).is_err());
    }

    #[test]
    fn holm_matches_the_thesis_pattern() {
        // Two small raw p-values and one large: both small become 2 * the larger of them
        // (step-down monotonicity), as in the thesis's "p = 0.041 for both".
        let adj = holm(&[0.0199, 0.0136, 0.889]).unwrap();
        assert_relative_eq!(adj[0], 0.0408, max_relative = 1e-12);
        assert_relative_eq!(adj[1], 0.0408, max_relative = 1e-12);
        assert_relative_eq!(adj[2], 0.889, max_relative = 1e-12);
    }
}
