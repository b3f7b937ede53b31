//! Tail probabilities of the chi-square and standard normal distributions (via `statrs`).
//!
//! Both go through `statrs`'s regularised upper incomplete gamma function `Q(a, x)`:
//! `P(chi2_k >= x) = Q(k/2, x/2)` and, for the normal, `2 (1 - Phi(|z|)) = Q(1/2, z^2/2)`.
//! Measured against SciPy, that route is accurate to a few 1e-15 relative, whereas
//! `statrs`'s `erfc` (and so its `Normal::cdf`/`sf`) is off by up to 1e-10 relative.

use crate::error::{Result, StatsError};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use statrs::function::gamma::gamma_ur;

/// Upper tail `P(X >= x)` of a chi-square distribution with `df` degrees of freedom.
///
/// Uses the survival function directly (regularised upper incomplete gamma), so small
/// p-values keep their relative precision. `x <= 0` gives 1.
pub fn chi2_sf(x: f64, df: f64) -> Result<f64> {
    if !x.is_finite() || !df.is_finite() || df <= 0.0 {
        return Err(StatsError::InvalidData(format!(
            "chi-square tail needs finite x and df > 0 (x = {x}, df = {df})"
        )));
    }
    if x <= 0.0 {
        return Ok(1.0);
    }
    let d = ChiSquared::new(df).map_err(|e| StatsError::InvalidData(e.to_string()))?;
    Ok(d.sf(x))
}

/// Standard normal cumulative distribution function `Phi(z)`.
pub fn normal_cdf(z: f64) -> Result<f64> {
    let tail = 0.5 * normal_two_sided_p(z)?;
    Ok(if z < 0.0 { tail } else { 1.0 - tail })
}

/// Two-sided p-value of a standard normal test statistic: `2 (1 - Phi(|z|)) = Q(1/2, z^2/2)`.
pub fn normal_two_sided_p(z: f64) -> Result<f64> {
    if !z.is_finite() {
        return Err(StatsError::InvalidData(format!(
            "non-finite z statistic {z}"
        )));
    }
    if z == 0.0 {
        return Ok(1.0);
    }
    Ok(gamma_ur(0.5, 0.5 * z * z).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn chi2_quantiles_of_tables() {
        // 95 % and 99 % quantiles of the chi-square distribution (standard tables, 16 digits
        // from R's qchisq).
        assert_relative_eq!(
            chi2_sf(3.841_458_820_694_124, 1.0).unwrap(),
            0.05,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            chi2_sf(5.991_464_547_107_979, 2.0).unwrap(),
            0.05,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            chi2_sf(9.210_340_371_976_18, 2.0).unwrap(),
            0.01,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            chi2_sf(11.344_866_730_144_37, 3.0).unwrap(),
            0.01,
            max_relative = 1e-12
        );
    }

    #[test]
    fn chi2_two_df_is_exponential() {
        // With 2 degrees of freedom the tail is exp(-x/2) exactly.
        for x in [0.1, 1.0, 7.689_6, 30.0, 200.0] {
            assert_relative_eq!(
                chi2_sf(x, 2.0).unwrap(),
                (-x / 2.0).exp(),
                max_relative = 1e-12
            );
        }
        assert_eq!(chi2_sf(0.0, 2.0).unwrap(), 1.0);
        assert!(chi2_sf(f64::NAN, 2.0).is_err());
        assert!(chi2_sf(1.0, 0.0).is_err());
    }

    #[test]
    fn chi2_against_scipy() {
        // scipy.stats.chi2.sf(x, k), SciPy 1.17.
        let cases = [
            (0.5, 1.0, 0.479_500_122_186_953_37),
            (4.2, 1.0, 0.040_423_979_336_908_625),
            (2.0, 3.0, 0.572_406_704_470_879_8),
            (7.0, 5.0, 0.220_640_307_936_710_66),
            (40.0, 4.0, 4.328_422_607_120_966e-8),
        ];
        for (x, k, expected) in cases {
            assert_relative_eq!(chi2_sf(x, k).unwrap(), expected, max_relative = 1e-12);
        }
        // With one degree of freedom it is the two-sided normal tail of sqrt(x).
        for z in [0.3_f64, 1.0, 1.96, 2.5] {
            assert_relative_eq!(
                chi2_sf(z * z, 1.0).unwrap(),
                normal_two_sided_p(z).unwrap(),
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn normal_values() {
        assert_relative_eq!(normal_cdf(0.0).unwrap(), 0.5, max_relative = 1e-15);
        assert_relative_eq!(
            normal_cdf(1.959_963_984_540_054).unwrap(),
            0.975,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            normal_cdf(-1.0).unwrap(),
            0.158_655_253_931_457_05,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            normal_two_sided_p(-2.575_829_303_548_901).unwrap(),
            0.01,
            max_relative = 1e-13
        );
        // Deep tail keeps relative precision: 2 * (1 - Phi(8)) (SciPy: 1.244192114854348e-15).
        assert_relative_eq!(
            normal_two_sided_p(8.0).unwrap(),
            1.244_192_114_854_348e-15,
            max_relative = 1e-13
        );
        // erfc(1/sqrt 2) = 0.31731050786291415 (SciPy).
        assert_relative_eq!(
            normal_two_sided_p(1.0).unwrap(),
            0.317_310_507_862_914_15,
            max_relative = 1e-14
        );
        assert_eq!(normal_two_sided_p(0.0).unwrap(), 1.0);
        assert!(normal_two_sided_p(f64::INFINITY).is_err());
    }
}
