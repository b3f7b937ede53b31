//! Steady-state cycles of a periodically driven system: work per cycle, work loops, `W*`,
//! `P*`, per-cycle changes of cumulative outputs (metabolic energy: `E*`, efficiency).
//!
//! ```text
//!   W = \oint -F dl   (or the change of a cumulative work output over the cycle)
//!   W* = W / m_m,  P* = W f / m_m,  E* = E / m_m,  eta = W / E
//! ```
//!
//! Cycles are simulated one at a time from the start time until the work per cycle changes
//! by at most `rtol * |W|` from one cycle to the next (the thesis reports steady-state cycles
//! only, spec section 4); the number of cycles it took is reported.

use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::system::{Simulation, Stats, SystemSpec, Trace};

/// What to measure and when to stop.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleSpec {
    /// Cycle period (s).
    pub period: f64,
    /// Probe of the force (tension positive).
    pub force: String,
    /// Probe of the length the force acts along (`W = oint -F dl`).
    pub length: String,
    /// Probe of a cumulative work output; when given, `W` is its change over the cycle.
    pub work: Option<String>,
    /// Muscle mass for `W*`, `P*`, `E*` (kg).
    pub mass: f64,
    /// Cumulative outputs whose change over the last cycle is reported (e.g. metabolic energy).
    pub energies: Vec<String>,
    /// Further probes recorded over the last cycle.
    pub extra: Vec<String>,
    /// Run at least this many cycles.
    pub min_cycles: usize,
    /// Give up after this many.
    pub max_cycles: usize,
    /// Relative change of the work per cycle that counts as steady.
    pub rtol: f64,
}

impl CycleSpec {
    /// Defaults: at least 3, at most 60 cycles, `rtol = 1e-5`.
    pub fn new(period: f64, force: &str, length: &str, mass: f64) -> CycleSpec {
        CycleSpec {
            period,
            force: force.into(),
            length: length.into(),
            work: None,
            mass,
            energies: Vec::new(),
            extra: Vec::new(),
            min_cycles: 3,
            max_cycles: 60,
            rtol: 1e-5,
        }
    }
}

/// The outcome of a steady-state run.
#[derive(Debug, Clone, Default)]
pub struct CycleResult {
    /// Cycles simulated.
    pub cycles: usize,
    /// Whether the steady-state criterion was met.
    pub steady: bool,
    /// Work of every cycle (J).
    pub work_history: Vec<f64>,
    /// Work of the last cycle (J).
    pub work: f64,
    /// `W* = W / m_m` (J/kg).
    pub w_star: f64,
    /// `P* = W f / m_m` (W/kg).
    pub p_star: f64,
    /// Change of each of [`CycleSpec::energies`] over the last cycle.
    pub deltas: Vec<(String, f64)>,
    /// Samples of the last cycle (every macro step, both ends included).
    pub trace: Trace,
    /// Peak force over the last cycle.
    pub peak_force: f64,
    /// Peak power `-F dl/dt` over the last cycle (finite differences of the samples).
    pub peak_power: f64,
    /// Minimum and maximum length over the last cycle.
    pub length_range: (f64, f64),
    /// Whether the run finished (false: an FMU failed; the fields hold what was reached).
    pub ok: bool,
    /// Why it stopped.
    pub error: Option<String>,
    /// Counters.
    pub stats: Stats,
    /// Wall time.
    pub wall: Duration,
}

/// Work `oint -F dl` over samples by the trapezoidal rule.
pub fn loop_work(force: &[f64], length: &[f64]) -> f64 {
    force
        .windows(2)
        .zip(length.windows(2))
        .map(|(f, l)| -0.5 * (f[0] + f[1]) * (l[1] - l[0]))
        .sum()
}

/// Run cycles of `spec` until steady (see the module documentation).
pub fn run_steady(spec: &SystemSpec, cyc: &CycleSpec) -> Result<CycleResult> {
    if !(cyc.period.is_finite() && cyc.period > 0.0) {
        return Err(Error::Config(format!(
            "cycle period must be > 0, got {}",
            cyc.period
        )));
    }
    if !(cyc.mass.is_finite() && cyc.mass > 0.0) {
        return Err(Error::Config(format!(
            "muscle mass must be > 0 kg, got {}",
            cyc.mass
        )));
    }
    if cyc.max_cycles == 0 || cyc.min_cycles > cyc.max_cycles {
        return Err(Error::Config(
            "need 1 <= min_cycles <= max_cycles".to_string(),
        ));
    }
    let clock = Instant::now();
    let mut probes = vec![cyc.force.clone(), cyc.length.clone()];
    if let Some(w) = &cyc.work {
        probes.push(w.clone());
    }
    probes.extend(cyc.energies.iter().cloned());
    for e in &cyc.extra {
        if !probes.contains(e) {
            probes.push(e.clone());
        }
    }
    let mut sim = Simulation::new(spec, &probes)?;
    let mut trace = sim.new_trace();
    let mut res = CycleResult::default();
    let mut failure = None;
    let t_start = sim.time();
    while res.cycles < cyc.max_cycles {
        trace.clear();
        sim.sample(&mut trace);
        let t_end = t_start + (res.cycles + 1) as f64 * cyc.period;
        if let Err(e) = sim.advance_to(t_end, Some(&mut trace)) {
            failure = Some(format!("at t = {}: {e}", sim.time()));
            break;
        }
        let w = match &cyc.work {
            Some(_) => {
                let c = &trace.columns[3];
                c[c.len() - 1] - c[0]
            }
            None => loop_work(&trace.columns[1], &trace.columns[2]),
        };
        if !w.is_finite() {
            failure = Some(format!(
                "the work of cycle {} is not finite",
                res.cycles + 1
            ));
            break;
        }
        res.work_history.push(w);
        res.cycles += 1;
        if res.cycles >= cyc.min_cycles && res.cycles >= 2 {
            let prev = res.work_history[res.cycles - 2];
            if (w - prev).abs() <= cyc.rtol * w.abs().max(1e-300) {
                res.steady = true;
                break;
            }
        }
    }
    if failure.is_none() {
        if let Err(e) = sim.terminate() {
            failure = Some(e.to_string());
        }
    }
    res.ok = failure.is_none();
    res.error = failure;
    res.work = res.work_history.last().copied().unwrap_or(f64::NAN);
    res.w_star = res.work / cyc.mass;
    res.p_star = res.w_star / cyc.period;
    let col = |k: usize| trace.columns.get(k).cloned().unwrap_or_default();
    let (f, l, t) = (col(1), col(2), col(0));
    res.peak_force = f.iter().copied().fold(f64::NAN, f64::max);
    res.length_range = (
        l.iter().copied().fold(f64::NAN, f64::min),
        l.iter().copied().fold(f64::NAN, f64::max),
    );
    res.peak_power = (1..t.len())
        .filter(|&i| t[i] > t[i - 1])
        .map(|i| -0.5 * (f[i] + f[i - 1]) * (l[i] - l[i - 1]) / (t[i] - t[i - 1]))
        .fold(f64::NAN, f64::max);
    for e in &cyc.energies {
        let c = trace.column(e)?;
        let d = match (c.first(), c.last()) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        res.deltas.push((e.clone(), d));
    }
    res.stats = sim.stats().clone();
    res.trace = trace;
    res.wall = clock.elapsed();
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_work_of_a_circle() {
        // l = cos, F = sin over one turn: oint -F dl = oint sin^2 = pi (counter-clockwise).
        let n = 2000;
        let th: Vec<f64> = (0..=n)
            .map(|i| 2.0 * std::f64::consts::PI * i as f64 / n as f64)
            .collect();
        let l: Vec<f64> = th.iter().map(|t| t.cos()).collect();
        let f: Vec<f64> = th.iter().map(|t| t.sin()).collect();
        assert!((loop_work(&f, &l) - std::f64::consts::PI).abs() < 1e-5);
    }
}
