//! Optimisers: Brent's bounded 1-D minimiser and differential evolution.
//!
//! Both minimise; maximise by negating the objective. Both take the objective as a callback
//! that may fail (a simulation can), and stop at the first error.

use crate::error::{Error, Result};

/// Result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Arguments of the best point.
    pub x: Vec<f64>,
    /// Objective there.
    pub f: f64,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Iterations (Brent) or generations (differential evolution).
    pub iterations: usize,
    /// Whether the tolerance was met (rather than the iteration limit).
    pub converged: bool,
}

/// Brent's method (golden section with parabolic interpolation, as in Brent 1973, chapter 5,
/// and `fminbound`): minimise `f` on `[lo, hi]` to an absolute tolerance `xtol` in `x`.
pub fn brent<F>(f: F, lo: f64, hi: f64, xtol: f64, max_iter: usize) -> Result<Minimum>
where
    F: FnMut(f64) -> Result<f64>,
{
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::Config(format!(
            "bounded search needs finite lo < hi, got [{lo}, {hi}]"
        )));
    }
    if xtol.is_nan() || xtol <= 0.0 {
        return Err(Error::Config(format!("xtol must be > 0, got {xtol}")));
    }
    // fminbound's tolerance: sqrt(eps) |x| + xtol / 3.
    let s =
        musclestats::optimize::brent_search(f, lo, hi, f64::EPSILON.sqrt(), xtol / 3.0, max_iter)?;
    Ok(Minimum {
        x: vec![s.x],
        f: s.fx,
        evaluations: s.evaluations,
        iterations: s.iterations,
        converged: s.converged,
    })
}

/// Settings of [`differential_evolution`].
#[derive(Debug, Clone, PartialEq)]
pub struct DeOptions {
    /// Population size (default: 10 per dimension, at least 8).
    pub population: usize,
    /// Generations at most.
    pub generations: usize,
    /// Differential weight F.
    pub weight: f64,
    /// Crossover probability CR.
    pub crossover: f64,
    /// Stop when `max f - min f` over the population is below this (absolute).
    pub ftol: f64,
    /// Random seed (the run is deterministic for a given seed).
    pub seed: u64,
}

impl DeOptions {
    /// Defaults for `dim` parameters.
    pub fn new(dim: usize) -> DeOptions {
        DeOptions {
            population: (10 * dim).max(8),
            generations: 100,
            weight: 0.7,
            crossover: 0.9,
            ftol: 1e-8,
            seed: 1,
        }
    }
}

/// SplitMix64: a small deterministic generator (Steele, Lea & Flood 2014).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64) as usize % n.max(1)
    }
}

/// Differential evolution, strategy DE/rand/1/bin (Storn & Price 1997), on the box
/// `bounds`. `eval` scores a whole generation at once (so the caller can run the
/// candidates in parallel); it returns one value per candidate, in order. A mutant that
/// leaves the box is reflected back into it. Lower is better; NaN counts as worst.
pub fn differential_evolution<E>(
    bounds: &[(f64, f64)],
    opts: &DeOptions,
    mut eval: E,
) -> Result<Minimum>
where
    E: FnMut(&[Vec<f64>]) -> Result<Vec<f64>>,
{
    let dim = bounds.len();
    if dim == 0 {
        return Err(Error::Config(
            "differential evolution needs at least one bound".into(),
        ));
    }
    for (lo, hi) in bounds {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Error::Config(format!(
                "bad bound [{lo}, {hi}]: need finite lo < hi"
            )));
        }
    }
    let np = opts.population.max(4);
    let mut rng = SplitMix64::new(opts.seed);
    let score = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let mut pop: Vec<Vec<f64>> = (0..np)
        .map(|_| {
            bounds
                .iter()
                .map(|(lo, hi)| lo + rng.uniform() * (hi - lo))
                .collect()
        })
        .collect();
    let mut fit: Vec<f64> = eval(&pop)?.into_iter().map(score).collect();
    if fit.len() != np {
        return Err(Error::Config(
            "objective returned the wrong number of values".into(),
        ));
    }
    let mut evals = np;
    let mut generation = 0;
    let mut converged = false;
    while generation < opts.generations {
        let (fmin, fmax) = fit
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if fmax - fmin <= opts.ftol {
            converged = true;
            break;
        }
        generation += 1;
        let mut trials = Vec::with_capacity(np);
        for i in 0..np {
            let mut pick = |avoid: &[usize]| loop {
                let k = rng.below(np);
                if !avoid.contains(&k) {
                    break k;
                }
            };
            let a = pick(&[i]);
            let b = pick(&[i, a]);
            let c = pick(&[i, a, b]);
            let jrand = rng.below(dim);
            let trial: Vec<f64> = (0..dim)
                .map(|j| {
                    let (lo, hi) = bounds[j];
                    if j == jrand || rng.uniform() < opts.crossover {
                        let mut v = pop[a][j] + opts.weight * (pop[b][j] - pop[c][j]);
                        if v < lo {
                            v = (2.0 * lo - v).min(hi);
                        }
                        if v > hi {
                            v = (2.0 * hi - v).max(lo);
                        }
                        v
                    } else {
                        pop[i][j]
                    }
                })
                .collect();
            trials.push(trial);
        }
        let tf = eval(&trials)?;
        evals += np;
        for (i, (t, f)) in trials.into_iter().zip(tf).enumerate() {
            let f = score(f);
            if f <= fit[i] {
                pop[i] = t;
                fit[i] = f;
            }
        }
    }
    let best = (0..np)
        .min_by(|&a, &b| fit[a].total_cmp(&fit[b]))
        .unwrap_or(0);
    Ok(Minimum {
        x: pop[best].clone(),
        f: fit[best],
        evaluations: evals,
        iterations: generation,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_a_parabola_minimum() {
        let m = brent(|x| Ok((x - 0.3).powi(2) + 1.0), 0.0, 1.0, 1e-8, 100).unwrap();
        assert!((m.x[0] - 0.3).abs() < 1e-7, "{m:?}");
        assert!(m.converged);
        assert!(m.evaluations < 20, "{m:?}");
    }

    #[test]
    fn brent_respects_the_bounds() {
        let m = brent(Ok, 2.0, 3.0, 1e-6, 100).unwrap();
        assert!(m.x[0] >= 2.0 && m.x[0] < 2.0 + 1e-5, "{m:?}");
    }

    #[test]
    fn de_minimises_rosenbrock_deterministically() {
        let rosen = |p: &[Vec<f64>]| -> Result<Vec<f64>> {
            Ok(p.iter()
                .map(|x| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
                .collect())
        };
        let mut o = DeOptions::new(2);
        o.generations = 400;
        o.population = 30;
        let a = differential_evolution(&[(-2.0, 2.0), (-1.0, 3.0)], &o, rosen).unwrap();
        let b = differential_evolution(&[(-2.0, 2.0), (-1.0, 3.0)], &o, rosen).unwrap();
        assert_eq!(a, b);
        assert!(
            (a.x[0] - 1.0).abs() < 1e-3 && (a.x[1] - 1.0).abs() < 2e-3,
            "{a:?}"
        );
    }
}
