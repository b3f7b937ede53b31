//! Cycle analysis: steady-state detection, work per cycle, `W*`, `P*`, peaks, work loops.
//!
//! The thesis reports steady-state cycles only (spec section 4). [`run_cycles`] runs whole
//! excitation cycles until the work per cycle changes by less than a tolerance from one
//! cycle to the next, reports how many cycles that took, and records the last cycle.
//!
//! ```text
//!   W = \int_cycle -F_end dl_end,   W* = W / m_m,   P* = W f / m_m
//! ```

use crate::chain::{quad, Observation};
use crate::excitation::SquareWave;
use crate::metabolics::CostModel;
use crate::simulation::Simulation;
use crate::{Error, Result};

/// Options of a steady-state run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleOptions {
    /// Give up after this many cycles.
    pub max_cycles: usize,
    /// Run at least this many cycles.
    pub min_cycles: usize,
    /// Steady when `|W_k - W_{k-1}| <= rtol max(|W_k|, 1e-3 F0 l0)` ...
    pub steady_rtol: f64,
    /// ... and the state is periodic: `max_i |y_i(t_k) - y_i(t_{k-1})| / scale_i <= periodic_tol`
    /// (scales from [`crate::chain::Chain::periodicity_scales`]). This
    /// catches point masses that keep ringing while the work per cycle looks settled.
    pub periodic_tol: f64,
    /// Samples recorded over the last cycle (0: none).
    pub samples: usize,
    /// Fail (instead of returning a flagged result) when no steady state is reached.
    pub require_steady: bool,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions {
            max_cycles: 60,
            min_cycles: 3,
            steady_rtol: 1e-5,
            periodic_tol: 1e-4,
            samples: 200,
            require_steady: true,
        }
    }
}

impl CycleOptions {
    /// Exactly one cycle, steady or not (for transient checks such as the energy balance of
    /// a first cycle).
    pub fn single_cycle() -> Self {
        CycleOptions {
            max_cycles: 1,
            min_cycles: 1,
            require_steady: false,
            ..Default::default()
        }
    }
}

/// Summary of one cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CycleSummary {
    /// Net work delivered to the end over the cycle, `W` (J).
    pub work: f64,
    /// Work done by the contractile elements (J).
    pub ce_work: f64,
    /// Energy dissipated by damping (J).
    pub dissipated: f64,
    /// Work of the force-enhancement element (J; part of `ce_work`, 0 without history).
    pub fe_work: f64,
    /// Work of the force-depression element (J; part of `ce_work`, <= 0 in practice).
    pub fd_work: f64,
    /// Change of kinetic energy over the cycle (J; ~0 in steady state).
    pub d_kinetic: f64,
    /// Change of elastic energy over the cycle (J).
    pub d_elastic: f64,
    /// `W* = W / m_m` (J/kg).
    pub w_star: f64,
    /// `P* = W f / m_m` (W/kg).
    pub p_star: f64,
    /// Peak force over `F0` (= peak stress over sigma0).
    pub peak_stress: f64,
    /// Peak shortening velocity over `l0 edot0` (positive number).
    pub peak_shortening_velocity: f64,
    /// Range of `l / l0` over the cycle.
    pub length_range: (f64, f64),
    /// Peak instantaneous power delivered to the end (W).
    pub peak_power: f64,
    /// Metabolic energy and efficiency of the cycle per cost model, in
    /// [`CostModel::ALL`] order (only when the chain's metabolics are enabled).
    pub metabolic: Option<[CycleEnergetics; 6]>,
}

/// Metabolic cost of one cycle under one cost model (thesis eqs. 6.1-6.2, 6.6-6.7).
///
/// ```text
///   E* = \int_cycle Edot dt / m_m,   E_abs* = \int_cycle Edot_abs dt / m_m
///   eta = W* / E*,                   eta_abs = W* / E_abs*
/// ```
///
/// `W*` is the net work delivered at the end over the cycle divided by the muscle mass
/// ([`CycleSummary::w_star`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleEnergetics {
    /// The cost model.
    pub model: CostModel,
    /// Metabolic energy of the cycle `E` (J).
    pub e: f64,
    /// Metabolic energy with `|Wdot|`, `E_abs` (J).
    pub e_abs: f64,
    /// `E* = E / m_m` (J/kg).
    pub e_star: f64,
    /// `E_abs* = E_abs / m_m` (J/kg).
    pub e_abs_star: f64,
    /// Efficiency `eta = W / E`.
    pub eta: f64,
    /// Efficiency `eta_abs = W / E_abs`.
    pub eta_abs: f64,
}

/// Result of a steady-state run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CycleRun {
    /// Cycles simulated.
    pub cycles: usize,
    /// Whether the steady-state criterion was met.
    pub steady: bool,
    /// Work of every cycle (J).
    pub work_history: Vec<f64>,
    /// Periodicity defect of every cycle (see [`CycleOptions::periodic_tol`]).
    pub periodicity_history: Vec<f64>,
    /// The last cycle.
    pub last: CycleSummary,
    /// Samples over the last cycle (including both ends).
    pub trace: Vec<Observation>,
}

/// Run whole cycles of `exc` from the simulation's current time until steady.
pub fn run_cycles(sim: &mut Simulation, exc: &SquareWave, opts: &CycleOptions) -> Result<CycleRun> {
    exc.validate()?;
    let period = exc.period();
    let d = *sim.chain().derived();
    let w_floor = 1e-3 * d.f0 * d.l0;
    let y_scale = sim.chain().periodicity_scales();
    let mut history = Vec::new();
    let mut periodicity = Vec::new();
    let mut steady = false;
    let mut cycles = 0;
    let mut last_start = sim.observe();
    let mut q_start = sim.q().to_vec();
    let mut trace = Vec::new();
    while cycles < opts.max_cycles {
        let start = sim.observe();
        let y_start = sim.y().to_vec();
        let q0 = sim.q().to_vec();
        let t0 = start.t;
        let final_candidate = cycles + 1 >= opts.min_cycles;
        trace.clear();
        if opts.samples > 0 && final_candidate {
            trace.push(start.clone());
            let times: Vec<f64> = (1..=opts.samples)
                .map(|i| t0 + period * i as f64 / opts.samples as f64)
                .collect();
            let t_last = times[times.len() - 1];
            sim.advance_with_sampled(exc, t_last, &times, &mut |o| trace.push(o))?;
        } else {
            sim.advance_with(exc, t0 + period)?;
        }
        let end = sim.observe();
        let w = end.work - start.work;
        if !w.is_finite() {
            return Err(Error::Simulation(format!(
                "work of cycle {} is not finite",
                cycles + 1
            )));
        }
        history.push(w);
        let defect = sim
            .y()
            .iter()
            .zip(&y_start)
            .zip(&y_scale)
            .map(|((a, b), s)| (a - b).abs() / s)
            .fold(0.0, f64::max);
        periodicity.push(defect);
        cycles += 1;
        last_start = start;
        q_start = q0;
        if cycles >= opts.min_cycles && history.len() >= 2 {
            let prev = history[history.len() - 2];
            if (w - prev).abs() <= opts.steady_rtol * w.abs().max(w_floor)
                && defect <= opts.periodic_tol
            {
                steady = true;
                break;
            }
        }
    }
    if !steady && opts.require_steady {
        let n = history.len();
        let change = if n >= 2 {
            history[n - 1] - history[n - 2]
        } else {
            f64::NAN
        };
        let p = sim.chain().params();
        let hint = if p.n_masses > 1 && p.damping == 0.0 && exc.amplitude == 0.0 {
            "; this is a passive cycle without damping: the point masses ring at high frequency \
             and never settle (thesis section 4.4.3); set damping > 0 (Chapter 6 uses d = 0.08)"
        } else {
            ""
        };
        return Err(Error::Simulation(format!(
            "no steady state after {cycles} cycles: the work per cycle still changes by {change:e} J \
             (last {:e} J) and the state repeats only to {:.2e} (scaled){hint}",
            history.last().copied().unwrap_or(f64::NAN),
            periodicity.last().copied().unwrap_or(f64::NAN),
        )));
    }
    let end = sim.observe();
    let last = summarize(sim, exc, &last_start, &end, &q_start, &trace);
    Ok(CycleRun {
        cycles,
        steady,
        work_history: history,
        periodicity_history: periodicity,
        last,
        trace,
    })
}

fn summarize(
    sim: &Simulation,
    exc: &SquareWave,
    start: &Observation,
    end: &Observation,
    q_start: &[f64],
    trace: &[Observation],
) -> CycleSummary {
    let d = sim.chain().derived();
    let edot0 = sim.chain().params().max_strain_rate;
    let work = end.work - start.work;
    let mut s = CycleSummary {
        work,
        ce_work: end.ce_work - start.ce_work,
        dissipated: end.dissipated - start.dissipated,
        fe_work: end.fe_work - start.fe_work,
        fd_work: end.fd_work - start.fd_work,
        d_kinetic: end.kinetic - start.kinetic,
        d_elastic: end.elastic - start.elastic,
        w_star: work / d.mass,
        p_star: work * exc.frequency / d.mass,
        length_range: (f64::INFINITY, f64::NEG_INFINITY),
        ..Default::default()
    };
    if sim.chain().metabolics().is_some() {
        let q = sim.q();
        s.metabolic = Some(std::array::from_fn(|k| {
            let (ie, ia) = (quad::metabolic_energy(k), quad::metabolic_energy_abs(k));
            let e = q[ie] - q_start[ie];
            let e_abs = q[ia] - q_start[ia];
            CycleEnergetics {
                model: CostModel::ALL[k],
                e,
                e_abs,
                e_star: e / d.mass,
                e_abs_star: e_abs / d.mass,
                eta: work / e,
                eta_abs: work / e_abs,
            }
        }));
    }
    for o in trace {
        s.peak_stress = s.peak_stress.max(o.force / d.f0);
        s.peak_shortening_velocity = s.peak_shortening_velocity.max(-o.velocity / (d.l0 * edot0));
        let lh = o.length / d.l0;
        s.length_range = (s.length_range.0.min(lh), s.length_range.1.max(lh));
        s.peak_power = s.peak_power.max(-o.force * o.velocity);
    }
    s
}

/// The theoretical maximum of `P*` for a muscle in cyclic contraction (Weis-Fogh &
/// Alexander 1977; thesis section 3.4: 92 W/kg for the control condition).
///
/// The bound assumes full activation at optimal length (`F_A = 1`), shortening at the
/// constant velocity of maximum power for half of each cycle, and lengthening at zero force
/// for the other half:
///
/// ```text
///   P*_max = 1/2 * sigma0 * edot0 * max_{v^ in [-1, 0]} ( -v^ F_V(v^) ) / rho
/// ```
///
/// (`sigma0 edot0 / rho` is the power per unit mass of a muscle shortening at `v0` under
/// `sigma0`). It depends on neither scale nor frequency. Returns `(P*_max, v^_opt)`, the
/// bound in W/kg and the normalised velocity of maximum power (negative). The maximum is
/// located by golden-section search, to 1e-12 in `v^`, on the curve as given (`-v F_V(v)`
/// is unimodal on `[-1, 0]` for any monotone `F_V` with `F_V(-1) = 0`).
pub fn theoretical_max_power(
    params: &crate::params::MuscleParams,
    curves: &crate::curves::MuscleCurves,
) -> (f64, f64) {
    let power = |v: f64| -v * curves.force_velocity.value(v);
    let (mut a, mut b) = (-1.0_f64, 0.0_f64);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (power(c), power(d));
    while b - a > 1e-12 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = power(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = power(d);
        }
    }
    let v_opt = 0.5 * (a + b);
    let p =
        0.5 * params.max_isometric_stress * params.max_strain_rate * power(v_opt) / params.density;
    (p, v_opt)
}
