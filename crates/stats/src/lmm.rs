//! Random-intercept linear mixed model fitted by exact profile maximum likelihood.
//!
//! Model: `y = X beta + Z b + e`, one random intercept `b_i ~ N(0, sigma_b^2)` per subject,
//! `e ~ N(0, sigma^2 I)`. With the variance ratio `gamma = sigma_b^2 / sigma^2` the covariance
//! of subject `i`'s `n_i` observations is `sigma^2 (I + gamma 1 1')`, whose inverse is
//! `sigma^{-2} W_i`, `W_i = I - c_i 1 1'`, `c_i = gamma / (1 + n_i gamma)`, and whose
//! determinant is `sigma^{2 n_i} (1 + n_i gamma)`. For fixed `gamma` the maximum-likelihood
//! `beta` is the GLS solution `(X'WX)^{-1} X'Wy` and `sigma^2 = r'Wr / n`, which leaves the
//! one-dimensional profile log-likelihood
//!
//! `l_p(gamma) = -n/2 (ln(2 pi r'Wr / n) + 1) - 1/2 sum_i ln(1 + n_i gamma)`
//!
//! with derivative (envelope theorem, `beta` and `sigma^2` at their optima)
//!
//! `l_p'(gamma) = n / (2 r'Wr) sum_i (1'r_i)^2 / (1 + n_i gamma)^2 - 1/2 sum_i n_i / (1 + n_i gamma)`.
//!
//! [`RandomInterceptModel::fit_ml`] maximises `l_p` over `gamma >= 0`: a log-spaced grid
//! (plus `gamma = 0`) brackets the global maximum, Brent's method locates it, and a root of
//! `l_p'` polishes it; `gamma = 0` (no subject variance) is accepted when `l_p'(0) <= 0`.
//! This is the same maximum that R's `lme4::lmer(..., REML = FALSE)` reaches (its `theta`
//! is `sqrt(gamma)`).

use crate::design::{Design, Term};
use crate::error::{Result, StatsError};
use crate::optimize::{brent_minimize, brent_root};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Per-subject sufficient statistics of the design and response.
#[derive(Debug, Clone)]
struct GroupBlock {
    /// Row indices of the subject's observations.
    rows: Vec<usize>,
    /// `X_i' X_i`.
    xtx: DMatrix<f64>,
    /// `X_i' 1` (column sums).
    xt1: DVector<f64>,
    /// `X_i' y_i`.
    xty: DVector<f64>,
    /// `1' y_i`.
    sum_y: f64,
}

/// The profile likelihood evaluated at one variance ratio.
#[derive(Debug, Clone)]
pub struct ProfilePoint {
    /// Variance ratio `gamma = sigma_b^2 / sigma^2`.
    pub ratio: f64,
    /// Profile log-likelihood `l_p(gamma)`.
    pub loglik: f64,
    /// Derivative `l_p'(gamma)`.
    pub gradient: f64,
    /// GLS fixed effects at this ratio.
    pub beta: DVector<f64>,
    /// ML residual variance `r'Wr / n` at this ratio.
    pub sigma2: f64,
    /// `(X'WX)^{-1}`.
    pub xtwx_inv: DMatrix<f64>,
}

/// A random-intercept linear mixed model: response, fixed-effects design and subjects.
#[derive(Debug, Clone)]
pub struct RandomInterceptModel {
    y: DVector<f64>,
    design: Design,
    groups: Vec<GroupBlock>,
}

/// Maximum-likelihood fit of a [`RandomInterceptModel`].
#[derive(Debug, Clone)]
pub struct LmmFit {
    /// Names of the fixed-effect coefficients (design columns).
    pub coefficient_names: Vec<String>,
    /// The factor terms and their columns.
    pub terms: Vec<Term>,
    /// Fixed-effect estimates.
    pub beta: DVector<f64>,
    /// Covariance of the estimates, `sigma^2 (X'WX)^{-1}` at the ML variance ratio (what
    /// `vcov()` of an ML `lmer` fit returns).
    pub cov_beta: DMatrix<f64>,
    /// Residual variance `sigma^2` (ML, divisor `n`).
    pub sigma2: f64,
    /// Subject (random-intercept) variance `sigma_b^2`.
    pub sigma2_subject: f64,
    /// Variance ratio `sigma_b^2 / sigma^2` at the maximum.
    pub variance_ratio: f64,
    /// Maximised log-likelihood.
    pub loglik: f64,
    /// Profile derivative `l_p'` at the solution (0 at an interior maximum, `<= 0` on the
    /// boundary).
    pub profile_gradient: f64,
    /// Whether the maximum is on the boundary `sigma_b^2 = 0`.
    pub at_boundary: bool,
    /// Number of observations.
    pub n_obs: usize,
    /// Number of subjects.
    pub n_subjects: usize,
    /// Profile evaluations used (grid, Brent and polishing).
    pub evaluations: usize,
}

impl LmmFit {
    /// Standard errors of the fixed effects.
    pub fn std_errors(&self) -> DVector<f64> {
        self.cov_beta.diagonal().map(f64::sqrt)
    }

    /// Number of estimated parameters: fixed effects plus the two variance components.
    pub fn n_params(&self) -> usize {
        self.beta.len() + 2
    }

    /// Akaike's information criterion `2k - 2 l`.
    pub fn aic(&self) -> f64 {
        2.0 * self.n_params() as f64 - 2.0 * self.loglik
    }

    /// The term called `name`.
    pub fn term(&self, name: &str) -> Result<&Term> {
        self.terms
            .iter()
            .find(|t| t.name == name)
            .ok_or_else(|| StatsError::UnknownTerm(name.to_string()))
    }

    /// Index of the coefficient called `name`.
    pub fn coefficient_index(&self, name: &str) -> Result<usize> {
        self.coefficient_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| StatsError::UnknownTerm(name.to_string()))
    }
}

/// Lower end of the positive part of the bracketing grid of the variance ratio.
const GRID_LOG10_MIN: f64 = -8.0;
/// Upper end of the bracketing grid of the variance ratio.
const GRID_LOG10_MAX: f64 = 8.0;
/// Grid points per decade.
const GRID_PER_DECADE: usize = 4;

impl RandomInterceptModel {
    /// A model of `y` on the fixed-effects `design` with a random intercept per subject;
    /// `subjects[k]` identifies the subject of observation `k` (any integer labels).
    pub fn new(y: &[f64], design: Design, subjects: &[u32]) -> Result<Self> {
        let n = y.len();
        let p = design.matrix.ncols();
        if design.matrix.nrows() != n || subjects.len() != n {
            return Err(StatsError::InvalidData(format!(
                "{n} responses, {} design rows, {} subject labels",
                design.matrix.nrows(),
                subjects.len()
            )));
        }
        if y.iter().any(|v| !v.is_finite()) {
            return Err(StatsError::InvalidData("non-finite response".into()));
        }
        if n <= p {
            return Err(StatsError::InvalidData(format!(
                "{n} observations for {p} fixed effects"
            )));
        }
        let mut labels: Vec<u32> = Vec::new();
        let mut rows: Vec<Vec<usize>> = Vec::new();
        for (k, s) in subjects.iter().enumerate() {
            match labels.iter().position(|l| l == s) {
                Some(g) => rows[g].push(k),
                None => {
                    labels.push(*s);
                    rows.push(vec![k]);
                }
            }
        }
        if labels.len() < 2 {
            return Err(StatsError::InvalidData(
                "a random intercept needs at least two subjects".into(),
            ));
        }
        let x = &design.matrix;
        let groups = rows
            .into_iter()
            .map(|rows| {
                let mut xtx = DMatrix::zeros(p, p);
                let mut xt1 = DVector::zeros(p);
                let mut xty = DVector::zeros(p);
                let mut sum_y = 0.0;
                for &k in &rows {
                    let xk = x.row(k).transpose();
                    xtx += &xk * xk.transpose();
                    xt1 += &xk;
                    xty += &xk * y[k];
                    sum_y += y[k];
                }
                GroupBlock {
                    rows,
                    xtx,
                    xt1,
                    xty,
                    sum_y,
                }
            })
            .collect();
        Ok(Self {
            y: DVector::from_column_slice(y),
            design,
            groups,
        })
    }

    /// Number of observations.
    pub fn n_obs(&self) -> usize {
        self.y.len()
    }

    /// Number of subjects.
    pub fn n_subjects(&self) -> usize {
        self.groups.len()
    }

    /// The fixed-effects design.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The profile log-likelihood, its derivative and the conditional estimates at the
    /// variance ratio `ratio >= 0`.
    pub fn profile(&self, ratio: f64) -> Result<ProfilePoint> {
        if !ratio.is_finite() || ratio < 0.0 {
            return Err(StatsError::Optimization(format!(
                "variance ratio {ratio} outside [0, inf)"
            )));
        }
        let p = self.design.matrix.ncols();
        let mut xtwx = DMatrix::zeros(p, p);
        let mut xtwy = DVector::zeros(p);
        for g in &self.groups {
            let c = ratio / (1.0 + g.rows.len() as f64 * ratio);
            xtwx += &g.xtx - (&g.xt1 * g.xt1.transpose()) * c;
            xtwy += &g.xty - &g.xt1 * (c * g.sum_y);
        }
        let chol = xtwx.clone().cholesky().ok_or_else(|| {
            StatsError::Singular(format!(
                "X'WX is not positive definite at variance ratio {ratio}: the design columns {:?} are collinear",
                self.design.column_names
            ))
        })?;
        let beta = chol.solve(&xtwy);
        let xtwx_inv = chol.inverse();
        let resid = &self.y - &self.design.matrix * &beta;
        let mut rss = 0.0;
        let mut grad_num = 0.0;
        let mut grad_det = 0.0;
        let mut logdet = 0.0;
        for g in &self.groups {
            let ni = g.rows.len() as f64;
            let denom = 1.0 + ni * ratio;
            let c = ratio / denom;
            let (mut rr, mut r1) = (0.0, 0.0);
            for &k in &g.rows {
                rr += resid[k] * resid[k];
                r1 += resid[k];
            }
            rss += rr - c * r1 * r1;
            grad_num += r1 * r1 / (denom * denom);
            grad_det += ni / denom;
            logdet += (ni * ratio).ln_1p();
        }
        let n = self.n_obs() as f64;
        if rss.is_nan() || rss <= 0.0 {
            return Err(StatsError::InvalidData(format!(
                "residual sum of squares {rss} at variance ratio {ratio}: the model fits exactly"
            )));
        }
        let sigma2 = rss / n;
        let loglik = -0.5 * n * ((2.0 * PI * sigma2).ln() + 1.0) - 0.5 * logdet;
        let gradient = 0.5 * n * grad_num / rss - 0.5 * grad_det;
        Ok(ProfilePoint {
            ratio,
            loglik,
            gradient,
            beta,
            sigma2,
            xtwx_inv,
        })
    }

    /// The log-likelihood at arbitrary parameters (not profiled), for checks and for
    /// likelihood surfaces.
    pub fn loglik_at(&self, beta: &DVector<f64>, sigma2: f64, sigma2_subject: f64) -> Result<f64> {
        if beta.len() != self.design.matrix.ncols()
            || sigma2.is_nan()
            || sigma2 <= 0.0
            || sigma2_subject.is_nan()
            || sigma2_subject < 0.0
        {
            return Err(StatsError::InvalidData(
                "loglik_at: bad parameter dimensions or variances".into(),
            ));
        }
        let ratio = sigma2_subject / sigma2;
        let resid = &self.y - &self.design.matrix * beta;
        let mut total = 0.0;
        for g in &self.groups {
            let ni = g.rows.len() as f64;
            let c = ratio / (1.0 + ni * ratio);
            let (mut rr, mut r1) = (0.0, 0.0);
            for &k in &g.rows {
                rr += resid[k] * resid[k];
                r1 += resid[k];
            }
            total +=
                ni * (2.0 * PI * sigma2).ln() + (ni * ratio).ln_1p() + (rr - c * r1 * r1) / sigma2;
        }
        Ok(-0.5 * total)
    }

    /// Maximum-likelihood fit (not REML) by exact maximisation of the profile likelihood in
    /// the variance ratio; see the module documentation.
    pub fn fit_ml(&self) -> Result<LmmFit> {
        let mut evaluations = 0;
        let mut eval = |ratio: f64| -> Result<ProfilePoint> {
            evaluations += 1;
            self.profile(ratio)
        };
        // 1. Bracket the global maximum on a grid: 0 and 10^-8 .. 10^8, 4 points per decade.
        let n_pos = (GRID_LOG10_MAX - GRID_LOG10_MIN) as usize * GRID_PER_DECADE + 1;
        let mut grid = Vec::with_capacity(n_pos + 1);
        grid.push(0.0);
        for k in 0..n_pos {
            grid.push(10f64.powf(GRID_LOG10_MIN + k as f64 / GRID_PER_DECADE as f64));
        }
        let mut values = Vec::with_capacity(grid.len());
        for &g in &grid {
            values.push(eval(g)?.loglik);
        }
        let kmax = values
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, _)| k)
            .ok_or_else(|| StatsError::Optimization("empty grid".into()))?;
        if kmax == grid.len() - 1 {
            return Err(StatsError::Optimization(format!(
                "profile likelihood still rising at variance ratio {:e}: no within-subject variation?",
                grid[kmax]
            )));
        }
        let at_zero = eval(0.0)?;
        let best = if kmax == 0 && at_zero.gradient <= 0.0 {
            // 2a. Boundary maximum: sigma_b^2 = 0 and the likelihood falls into the interior.
            at_zero
        } else {
            // 2b. Interior maximum in (grid[kmax - 1], grid[kmax + 1]).
            let lo = if kmax == 0 { 0.0 } else { grid[kmax - 1] };
            let hi = grid[kmax + 1];
            let m = brent_minimize(|g| Ok(-eval(g)?.loglik), lo, hi, 3e-8, 1e-300, 500)?;
            let mut best = eval(m.x)?;
            // 3. Polish: the root of l_p' next to Brent's point (exact stationarity).
            let h = (1e-6 * m.x).max(1e-12);
            let (a, b) = ((m.x - h).max(lo), (m.x + h).min(hi));
            let (ga, gb) = (eval(a)?.gradient, eval(b)?.gradient);
            if ga > 0.0 && gb < 0.0 {
                let root = brent_root(
                    |g| Ok(eval(g)?.gradient),
                    a,
                    b,
                    1e-15 * m.x.max(1e-300),
                    200,
                )?;
                let polished = eval(root)?;
                if polished.loglik >= best.loglik - 1e-12 * best.loglik.abs().max(1.0) {
                    best = polished;
                }
            }
            if best.loglik < values[kmax] {
                return Err(StatsError::Optimization(format!(
                    "Brent's maximum {} below the grid's {} at ratio {}",
                    best.loglik, values[kmax], grid[kmax]
                )));
            }
            best
        };
        let at_boundary = best.ratio == 0.0;
        Ok(LmmFit {
            coefficient_names: self.design.column_names.clone(),
            terms: self.design.terms.clone(),
            cov_beta: &best.xtwx_inv * best.sigma2,
            sigma2_subject: best.ratio * best.sigma2,
            variance_ratio: best.ratio,
            sigma2: best.sigma2,
            loglik: best.loglik,
            profile_gradient: best.gradient,
            beta: best.beta,
            at_boundary,
            n_obs: self.n_obs(),
            n_subjects: self.n_subjects(),
            evaluations,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Factor;
    use approx::assert_relative_eq;

    /// A small unbalanced repeated-measures data set: 5 subjects, a 3-level factor.
    fn toy(subject_shift: [f64; 5]) -> RandomInterceptModel {
        let mut y = Vec::new();
        let mut subj = Vec::new();
        let mut lev = Vec::new();
        let noise = [
            0.31, -0.12, 0.05, -0.27, 0.18, 0.09, -0.33, 0.22, -0.04, 0.14, -0.21, 0.26, 0.02,
            -0.17,
        ];
        let mut k = 0;
        for (s, shift) in subject_shift.iter().enumerate() {
            let n_levels = if s == 2 { 2 } else { 3 }; // unbalanced
            for l in 0..n_levels {
                y.push(1.0 + 0.4 * l as f64 + shift + noise[k % noise.len()]);
                subj.push(s as u32 + 10);
                lev.push(l);
                k += 1;
            }
        }
        let f = Factor::new("f", vec!["a".into(), "b".into(), "c".into()], lev).unwrap();
        let d = Design::treatment(y.len(), &[f]).unwrap();
        RandomInterceptModel::new(&y, d, &subj).unwrap()
    }

    /// Dense multivariate-normal log-likelihood: -1/2 (n ln 2pi + ln|V| + r'V^{-1}r).
    fn dense_loglik(m: &RandomInterceptModel, beta: &DVector<f64>, s2: f64, s2b: f64) -> f64 {
        let n = m.n_obs();
        let mut v = DMatrix::identity(n, n) * s2;
        for g in &m.groups {
            for &i in &g.rows {
                for &j in &g.rows {
                    v[(i, j)] += s2b;
                }
            }
        }
        let r = &m.y - &m.design.matrix * beta;
        let chol = v.cholesky().unwrap();
        let logdet: f64 = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        let quad = r.dot(&chol.solve(&r));
        -0.5 * (n as f64 * (2.0 * PI).ln() + logdet + quad)
    }

    #[test]
    fn profile_agrees_with_dense_likelihood() {
        let m = toy([0.8, -0.5, 0.3, -0.9, 0.4]);
        for ratio in [0.0, 0.05, 1.0, 7.3] {
            let pp = m.profile(ratio).unwrap();
            let dense = dense_loglik(&m, &pp.beta, pp.sigma2, ratio * pp.sigma2);
            assert_relative_eq!(pp.loglik, dense, max_relative = 1e-12);
            let closed = m.loglik_at(&pp.beta, pp.sigma2, ratio * pp.sigma2).unwrap();
            assert_relative_eq!(pp.loglik, closed, max_relative = 1e-12);
        }
    }

    #[test]
    fn profile_gradient_matches_finite_differences() {
        let m = toy([0.8, -0.5, 0.3, -0.9, 0.4]);
        for ratio in [0.0_f64, 0.3, 2.0, 20.0] {
            let h = 1e-6 * ratio.max(1e-2);
            let up = m.profile(ratio + h).unwrap().loglik;
            let fd = if ratio == 0.0 {
                (up - m.profile(0.0).unwrap().loglik) / h
            } else {
                (up - m.profile(ratio - h).unwrap().loglik) / (2.0 * h)
            };
            let g = m.profile(ratio).unwrap().gradient;
            assert!(
                (g - fd).abs() < 1e-5 * g.abs().max(1.0),
                "ratio {ratio}: {g} vs {fd}"
            );
        }
    }

    #[test]
    fn fit_is_the_maximum_of_a_brute_force_grid() {
        let m = toy([0.8, -0.5, 0.3, -0.9, 0.4]);
        let fit = m.fit_ml().unwrap();
        assert!(!fit.at_boundary);
        assert!(
            fit.profile_gradient.abs() < 1e-9,
            "gradient {}",
            fit.profile_gradient
        );
        // Fine grid over [0, 50]: none beats the fit, and the best grid point is next to it.
        let (mut best_g, mut best_l) = (0.0, f64::NEG_INFINITY);
        for k in 0..=50_000 {
            let g = k as f64 * 1e-3;
            let l = m.profile(g).unwrap().loglik;
            if l > best_l {
                best_l = l;
                best_g = g;
            }
        }
        assert!(fit.loglik >= best_l - 1e-12, "{} < {}", fit.loglik, best_l);
        assert!(
            (fit.variance_ratio - best_g).abs() <= 1e-3,
            "{} vs {}",
            fit.variance_ratio,
            best_g
        );
        // The full likelihood is lower anywhere near the ML parameters.
        let s2b = fit.sigma2_subject;
        for (db, ds, dsb) in [
            (1e-3, 0.0, 0.0),
            (0.0, 1e-3, 0.0),
            (0.0, 0.0, 1e-3),
            (0.0, -1e-3, -1e-3),
        ] {
            let mut b = fit.beta.clone();
            b[1] += db;
            let l = m
                .loglik_at(&b, fit.sigma2 * (1.0 + ds), s2b * (1.0 + dsb))
                .unwrap();
            assert!(l < fit.loglik);
        }
        assert_relative_eq!(
            fit.sigma2_subject,
            fit.variance_ratio * fit.sigma2,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            fit.aic(),
            2.0 * 5.0 - 2.0 * fit.loglik,
            max_relative = 1e-14
        );
    }

    #[test]
    fn boundary_when_subjects_do_not_differ() {
        // Subject effects of opposite sign to the noise's subject means leave no
        // between-subject variance: the ML ratio is exactly 0 and l_p'(0) <= 0.
        let m0 = toy([0.0; 5]);
        let pp = m0.profile(0.0).unwrap();
        let resid = &m0.y - &m0.design.matrix * &pp.beta;
        let mut shift = [0.0; 5];
        for (s, g) in m0.groups.iter().enumerate() {
            let mean: f64 = g.rows.iter().map(|&k| resid[k]).sum::<f64>() / g.rows.len() as f64;
            shift[s] = -mean;
        }
        let m = toy(shift);
        let fit = m.fit_ml().unwrap();
        assert!(fit.at_boundary, "ratio {}", fit.variance_ratio);
        assert_eq!(fit.sigma2_subject, 0.0);
        assert!(fit.profile_gradient <= 0.0);
        // On the boundary the fit is ordinary least squares.
        let x = &m.design.matrix;
        let ols = (x.transpose() * x)
            .cholesky()
            .unwrap()
            .solve(&(x.transpose() * &m.y));
        for (a, b) in fit.beta.iter().zip(ols.iter()) {
            assert_relative_eq!(*a, *b, max_relative = 1e-12);
        }
    }

    #[test]
    fn rejects_degenerate_input() {
        let f = Factor::new("f", vec!["a".into(), "b".into()], vec![0, 1, 0, 1]).unwrap();
        let d = Design::treatment(4, &[f]).unwrap();
        assert!(RandomInterceptModel::new(&[1.0, 2.0, 3.0], d.clone(), &[1, 1, 2]).is_err());
        assert!(
            RandomInterceptModel::new(&[1.0, 2.0, 3.0, f64::NAN], d.clone(), &[1, 1, 2, 2])
                .is_err()
        );
        assert!(
            RandomInterceptModel::new(&[1.0, 2.0, 3.0, 4.0], d.clone(), &[1, 1, 1, 1]).is_err()
        );
        // Collinear design: the same factor twice.
        let f = Factor::new("f", vec!["a".into(), "b".into()], vec![0, 1, 0, 1, 1]).unwrap();
        let g = Factor::new("g", vec!["a".into(), "b".into()], vec![0, 1, 0, 1, 1]).unwrap();
        let d = Design::treatment(5, &[f, g]).unwrap();
        let m = RandomInterceptModel::new(&[1.0, 2.0, 1.5, 2.2, 2.9], d, &[1, 1, 2, 2, 3]).unwrap();
        assert!(matches!(m.fit_ml(), Err(StatsError::Singular(_))));
        assert!(m.profile(-1.0).is_err());
    }
}
