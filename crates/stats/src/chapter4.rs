//! The statistics of the thesis's section 4.2.4 re-derived from Table 4.2.
//!
//! Four random-intercept models (subject = rat), each `response ~ mass + strain + (1 | rat)`
//! with mass (0, 85, 123 %) and strain (5, 7.5, 10 %) as treatment-coded categorical fixed
//! effects and no interaction (the thesis: it "did not improve the model fit"), fitted by
//! maximum likelihood:
//!
//! | key | trials | response |
//! |---|---|---|
//! | `active_absolute` | active, all 63 | mean work |
//! | `active_relative` | active, loaded 42 | work / work of the unloaded trial (same rat, strain) |
//! | `passive_absolute` | passive, all 63 | mean work |
//! | `passive_relative` | passive, loaded 42 | work / work of the unloaded trial |
//!
//! The thesis reports the mass effects from `active_absolute` (and the passive mass
//! p = 0.078 from `passive_absolute`), the strain effects from `active_relative` (and the
//! passive strain p = 0.834 from `passive_relative`). Main effects: Wald chi-square of the
//! factor's coefficients jointly; pairwise comparisons: Wald z of each pair of levels, Holm
//! within the factor. Percent changes are the pairwise difference over the observed mean
//! response at the baseline level (the balanced design makes this the fitted marginal mean).

use crate::data::{relative_to_unloaded, select, ForceCondition, WorkLoop};
use crate::design::{Design, Factor};
use crate::error::{Result, StatsError};
use crate::inference::{
    likelihood_ratio, pairwise, wald_test, LikelihoodRatioTest, PairwiseComparison, WaldTest,
};
use crate::lmm::{LmmFit, RandomInterceptModel};
use serde::Serialize;

/// Name of the added-mass factor (levels `0`, `85`, `123`, in % of muscle mass).
pub const MASS: &str = "mass";
/// Name of the strain factor (levels `5`, `7.5`, `10`, in % of `L0`).
pub const STRAIN: &str = "strain";

/// One fixed-effect coefficient.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoefficientRow {
    /// Coefficient name (`(Intercept)`, `mass85`, `strain7.5`, ...).
    pub name: String,
    /// Estimate.
    pub estimate: f64,
    /// Standard error.
    pub std_error: f64,
    /// Wald z.
    pub z: f64,
    /// Two-sided p-value of the z.
    pub p_value: f64,
}

/// Main-effect tests of one factor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MainEffect {
    /// Factor.
    pub term: String,
    /// Wald chi-square test of the factor's coefficients jointly (the thesis's test).
    pub wald: WaldTest,
    /// Likelihood-ratio test against the model without the factor (both ML).
    pub lrt: LikelihoodRatioTest,
    /// Maximised log-likelihood of the model without the factor.
    pub reduced_loglik: f64,
}

/// A pairwise comparison with its effect in percent of the baseline level's mean.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairwiseRow {
    /// The comparison `level_b - level_a`.
    #[serde(flatten)]
    pub comparison: PairwiseComparison,
    /// Observed mean response at `level_a`.
    pub baseline_mean: f64,
    /// `100 * estimate / baseline_mean`.
    pub percent: f64,
    /// `100 * std_error / |baseline_mean|`.
    pub percent_se: f64,
}

/// One fitted model and its tests.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelReport {
    /// Key (`active_absolute`, ...).
    pub key: String,
    /// What is modelled, in words.
    pub description: String,
    /// Model formula in R notation.
    pub formula: String,
    /// Number of observations.
    pub n_obs: usize,
    /// Number of subjects (rats).
    pub n_subjects: usize,
    /// Maximised log-likelihood (ML).
    pub loglik: f64,
    /// Akaike's information criterion.
    pub aic: f64,
    /// Residual variance.
    pub sigma2: f64,
    /// Between-rat variance of the random intercept.
    pub sigma2_subject: f64,
    /// `sigma2_subject / sigma2`.
    pub variance_ratio: f64,
    /// Whether the subject variance is on its boundary 0.
    pub at_boundary: bool,
    /// Derivative of the profile log-likelihood at the solution.
    pub profile_gradient: f64,
    /// Fixed effects.
    pub coefficients: Vec<CoefficientRow>,
    /// Main-effect tests of mass and strain.
    pub main_effects: Vec<MainEffect>,
    /// Pairwise comparisons of the mass levels, then of the strain levels.
    pub pairwise: Vec<PairwiseRow>,
}

impl ModelReport {
    /// Main effect of `term`.
    pub fn main_effect(&self, term: &str) -> Result<&MainEffect> {
        self.main_effects
            .iter()
            .find(|m| m.term == term)
            .ok_or_else(|| StatsError::UnknownTerm(term.to_string()))
    }

    /// Pairwise comparison of `level_b` with `level_a` of `term`.
    pub fn comparison(&self, term: &str, level_a: &str, level_b: &str) -> Result<&PairwiseRow> {
        self.pairwise
            .iter()
            .find(|p| {
                p.comparison.term == term
                    && p.comparison.level_a == level_a
                    && p.comparison.level_b == level_b
            })
            .ok_or_else(|| StatsError::UnknownTerm(format!("{term}: {level_b} - {level_a}")))
    }
}

/// A reported number of the thesis (or the spec) beside ours.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonRow {
    /// Model key the number comes from.
    pub model: String,
    /// What the number is.
    pub quantity: String,
    /// Where it is reported.
    pub source: String,
    /// The reported value.
    pub thesis: f64,
    /// Decimals it is reported to.
    pub decimals: u32,
    /// Our value (unrounded).
    pub ours: f64,
    /// Whether ours rounds to the reported value (`|ours - thesis| <= 0.5 * 10^-decimals`).
    pub matches: bool,
}

/// Everything [`analyse`] computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chapter4Report {
    /// The four models.
    pub models: Vec<ModelReport>,
    /// The thesis's numbers beside ours.
    pub comparison: Vec<ComparisonRow>,
}

impl Chapter4Report {
    /// The model called `key`.
    pub fn model(&self, key: &str) -> Result<&ModelReport> {
        self.models
            .iter()
            .find(|m| m.key == key)
            .ok_or_else(|| StatsError::UnknownTerm(key.to_string()))
    }
}

/// Label of a strain level: `0.075 -> "7.5"` (percent of `L0`).
fn strain_label(s: f64) -> String {
    format!("{}", (s * 1000.0).round() / 10.0)
}

fn factor(records: &[WorkLoop], name: &str) -> Result<Factor> {
    match name {
        MASS => {
            let v: Vec<f64> = records
                .iter()
                .map(|r| f64::from(r.added_mass_pct))
                .collect();
            Factor::from_numeric(MASS, &v, |m| format!("{m}"))
        }
        STRAIN => {
            let v: Vec<f64> = records.iter().map(|r| r.strain_amplitude).collect();
            Factor::from_numeric(STRAIN, &v, strain_label)
        }
        other => Err(StatsError::UnknownTerm(other.to_string())),
    }
}

/// The random-intercept model `work ~ terms + (1 | rat)` of `records`.
pub fn model(records: &[WorkLoop], terms: &[&str]) -> Result<RandomInterceptModel> {
    let factors = terms
        .iter()
        .map(|t| factor(records, t))
        .collect::<Result<Vec<_>>>()?;
    let design = Design::treatment(records.len(), &factors)?;
    let y: Vec<f64> = records.iter().map(|r| r.work).collect();
    let rats: Vec<u32> = records.iter().map(|r| r.rat).collect();
    RandomInterceptModel::new(&y, design, &rats)
}

/// Fits `work ~ mass + strain + (1 | rat)` to `records` and runs all its tests.
pub fn report(records: &[WorkLoop], key: &str, description: &str) -> Result<ModelReport> {
    let full = model(records, &[MASS, STRAIN])?.fit_ml()?;
    let se = full.std_errors();
    let coefficients = full
        .coefficient_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let z = full.beta[i] / se[i];
            Ok(CoefficientRow {
                name: name.clone(),
                estimate: full.beta[i],
                std_error: se[i],
                z,
                p_value: crate::dist::normal_two_sided_p(z)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut main_effects = Vec::new();
    let mut rows = Vec::new();
    for (term, other) in [(MASS, STRAIN), (STRAIN, MASS)] {
        let reduced: LmmFit = model(records, &[other])?.fit_ml()?;
        main_effects.push(MainEffect {
            term: term.to_string(),
            wald: wald_test(&full, term)?,
            lrt: likelihood_ratio(&full, &reduced)?,
            reduced_loglik: reduced.loglik,
        });
        for c in pairwise(&full, term)? {
            let baseline = level_mean(records, term, &c.level_a)?;
            rows.push(PairwiseRow {
                percent: 100.0 * c.test.estimate / baseline,
                percent_se: 100.0 * c.test.std_error / baseline.abs(),
                baseline_mean: baseline,
                comparison: c,
            });
        }
    }
    Ok(ModelReport {
        key: key.to_string(),
        description: description.to_string(),
        formula: "work ~ mass + strain + (1 | rat)".to_string(),
        n_obs: full.n_obs,
        n_subjects: full.n_subjects,
        loglik: full.loglik,
        aic: full.aic(),
        sigma2: full.sigma2,
        sigma2_subject: full.sigma2_subject,
        variance_ratio: full.variance_ratio,
        at_boundary: full.at_boundary,
        profile_gradient: full.profile_gradient,
        coefficients,
        main_effects,
        pairwise: rows,
    })
}

/// Observed mean response at one level of a factor.
fn level_mean(records: &[WorkLoop], term: &str, level: &str) -> Result<f64> {
    let f = factor(records, term)?;
    let code = f
        .levels()
        .iter()
        .position(|l| l == level)
        .ok_or_else(|| StatsError::UnknownTerm(format!("{term} level {level}")))?;
    let ys: Vec<f64> = records
        .iter()
        .zip(f.codes())
        .filter(|(_, &c)| c == code)
        .map(|(r, _)| r.work)
        .collect();
    Ok(ys.iter().sum::<f64>() / ys.len() as f64)
}

/// Runs the four models of section 4.2.4 on the Table 4.2 records and sets the reported
/// numbers beside ours.
pub fn analyse(records: &[WorkLoop]) -> Result<Chapter4Report> {
    let active = select(records, ForceCondition::Active);
    let passive = select(records, ForceCondition::Passive);
    let models = vec![
        report(&active, "active_absolute", "active trials, mean work per cycle (all mass conditions)")?,
        report(
            &relative_to_unloaded(&active)?,
            "active_relative",
            "active trials, work relative to the unloaded trial of the same rat and strain (0 % mass excluded)",
        )?,
        report(&passive, "passive_absolute", "passive trials, mean work per cycle (all mass conditions)")?,
        report(
            &relative_to_unloaded(&passive)?,
            "passive_relative",
            "passive trials, work relative to the unloaded trial of the same rat and strain (0 % mass excluded)",
        )?,
    ];
    let mut report = Chapter4Report {
        models,
        comparison: Vec::new(),
    };
    report.comparison = comparison_rows(&report)?;
    Ok(report)
}

fn comparison_rows(r: &Chapter4Report) -> Result<Vec<ComparisonRow>> {
    const T: &str = "thesis 4.3";
    const S: &str = "spec 9";
    let aa = r.model("active_absolute")?;
    let ar = r.model("active_relative")?;
    let pa = r.model("passive_absolute")?;
    let pr = r.model("passive_relative")?;
    let rows: Vec<(&ModelReport, &str, &str, f64, u32, f64)> = vec![
        (
            aa,
            "mass main effect p (Wald chi2, 2 df)",
            T,
            0.021,
            3,
            aa.main_effect(MASS)?.wald.p_value,
        ),
        (
            aa,
            "mass main effect p (likelihood ratio)",
            S,
            0.027,
            3,
            aa.main_effect(MASS)?.lrt.p_value,
        ),
        (
            aa,
            "0 vs 85 % mass p (Holm)",
            T,
            0.041,
            3,
            aa.comparison(MASS, "0", "85")?.comparison.p_holm,
        ),
        (
            aa,
            "0 vs 123 % mass p (Holm)",
            T,
            0.041,
            3,
            aa.comparison(MASS, "0", "123")?.comparison.p_holm,
        ),
        (
            aa,
            "85 vs 123 % mass p (Holm)",
            T,
            0.889,
            3,
            aa.comparison(MASS, "85", "123")?.comparison.p_holm,
        ),
        (
            aa,
            "85 % vs 0 %: work change (%)",
            T,
            -4.5,
            1,
            aa.comparison(MASS, "0", "85")?.percent,
        ),
        (
            aa,
            "85 % vs 0 %: standard error (%)",
            T,
            1.9,
            1,
            aa.comparison(MASS, "0", "85")?.percent_se,
        ),
        (
            aa,
            "123 % vs 0 %: work change (%)",
            T,
            -4.7,
            1,
            aa.comparison(MASS, "0", "123")?.percent,
        ),
        (
            aa,
            "123 % vs 0 %: standard error (%)",
            T,
            1.9,
            1,
            aa.comparison(MASS, "0", "123")?.percent_se,
        ),
        (aa, "maximised log-likelihood", S, 264.0256, 4, aa.loglik),
        (
            aa,
            "variance ratio sigma_b^2 / sigma^2",
            S,
            9.29,
            2,
            aa.variance_ratio,
        ),
        (
            ar,
            "strain main effect p (Wald chi2, 2 df)",
            T,
            0.003,
            3,
            ar.main_effect(STRAIN)?.wald.p_value,
        ),
        (
            ar,
            "5 vs 10 % strain p (Holm)",
            T,
            0.002,
            3,
            ar.comparison(STRAIN, "5", "10")?.comparison.p_holm,
        ),
        (
            ar,
            "5 vs 7.5 % strain p (Holm)",
            T,
            0.204,
            3,
            ar.comparison(STRAIN, "5", "7.5")?.comparison.p_holm,
        ),
        (
            ar,
            "7.5 vs 10 % strain p (Holm)",
            T,
            0.071,
            3,
            ar.comparison(STRAIN, "7.5", "10")?.comparison.p_holm,
        ),
        (
            ar,
            "10 % vs 5 %: relative work change (%)",
            T,
            -4.8,
            1,
            ar.comparison(STRAIN, "5", "10")?.percent,
        ),
        (
            ar,
            "10 % vs 5 %: standard error (%)",
            T,
            1.4,
            1,
            ar.comparison(STRAIN, "5", "10")?.percent_se,
        ),
        (
            ar,
            "7.5 % vs 5 %: relative work change (%)",
            T,
            -1.8,
            1,
            ar.comparison(STRAIN, "5", "7.5")?.percent,
        ),
        (
            ar,
            "7.5 % vs 5 %: standard error (%)",
            T,
            1.4,
            1,
            ar.comparison(STRAIN, "5", "7.5")?.percent_se,
        ),
        (
            pa,
            "passive mass main effect p (Wald chi2)",
            T,
            0.078,
            3,
            pa.main_effect(MASS)?.wald.p_value,
        ),
        (
            pr,
            "passive strain main effect p (Wald chi2)",
            T,
            0.834,
            3,
            pr.main_effect(STRAIN)?.wald.p_value,
        ),
    ];
    Ok(rows
        .into_iter()
        .map(
            |(m, quantity, source, thesis, decimals, ours)| ComparisonRow {
                model: m.key.clone(),
                quantity: quantity.to_string(),
                source: source.to_string(),
                thesis,
                decimals,
                ours,
                matches: (ours - thesis).abs()
                    <= 0.5 * 10f64.powi(-(decimals as i32)) * (1.0 + 1e-9),
            },
        )
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strain_labels() {
        assert_eq!(strain_label(0.05), "5");
        assert_eq!(strain_label(0.075), "7.5");
        assert_eq!(strain_label(0.1), "10");
    }
}
