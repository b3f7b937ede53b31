//! Cost of one right-hand side of the root model, exact curve inversion against the compiled
//! curves, side by side in one run.
//!
//! `cargo bench -p muscle --bench rhs` — runs the Chapter 3 control condition (root model on
//! the oscillator, f = 1 Hz, u_max = 1, fast fibres) to steady state, records 2000 states
//! along one steady cycle, then times `Chain::rhs` (with the quadrature integrands, as the
//! integrator calls it) over those states for the same model built with
//! `CurveEvaluation::Exact` and with `CurveEvaluation::Compiled` (the default), alternating
//! the two, best of many short rounds. Also prints the cost of one evaluation of each curve at
//! the states' `l^` and `v^`, and the same for the 16-mass chain. Target: root model
//! <= 60 ns per right-hand side (compiled).
//!
//! Arguments pick parts (for profiling, e.g. under `valgrind --tool=callgrind`): `root`,
//! `chain`, `curves` run only those cases; `compiled` or `exact` times only that path.
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::curves::{BezierCurve, CurveEvaluation, MuscleCurves};
use muscle::excitation::SquareWave;
use muscle::integrate::{StiffSystem, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;
use std::hint::black_box;
use std::time::Instant;

type BenchResult<T> = Result<T, Box<dyn std::error::Error>>;

/// Timing rounds per case. Rounds are short (well under a millisecond) so that the best
/// of them is a round no other process interrupted, on a shared machine too.
const ROUNDS: usize = 300;

/// The model with the given curve evaluation and states along one steady cycle.
fn model(n_masses: usize, mode: CurveEvaluation) -> BenchResult<Chain> {
    let mut p = MuscleParams::preset("fibre_bundle_fast")?;
    p.n_masses = n_masses;
    let load = OscillatorParams::default().load(&p);
    let curves = MuscleCurves::default().with_evaluation(mode);
    Ok(Chain::new(p, EndCondition::Load(load), Some(curves))?)
}

/// `(t, y)` at `n` instants of the last of a run of steady cycles.
fn steady_states(n_masses: usize, n: usize) -> BenchResult<Vec<(f64, Vec<f64>)>> {
    let chain = model(n_masses, CurveEvaluation::Compiled)?;
    let exc = SquareWave::chapter3_control();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let opts = CycleOptions {
        samples: 0,
        ..Default::default()
    };
    run_cycles(&mut sim, &exc, &opts)?;
    let t0 = sim.t();
    let mut states = Vec::with_capacity(n);
    for k in 1..=n {
        sim.advance_with(&exc, t0 + k as f64 / n as f64)?;
        states.push((sim.t(), sim.y().to_vec()));
    }
    Ok(states)
}

/// Nanoseconds per right-hand side over `states` (one pass; excitation on).
fn time_rhs(chain: &Chain, states: &[(f64, Vec<f64>)], passes: usize) -> f64 {
    let mut dy = vec![0.0; chain.n_state()];
    let mut g = vec![0.0; chain.n_quad()];
    let start = Instant::now();
    for _ in 0..passes {
        for (t, y) in states {
            chain.rhs(black_box(*t), black_box(y), &mut dy, Some(&mut g));
            black_box((&dy, &g));
        }
    }
    start.elapsed().as_secs_f64() * 1e9 / (passes * states.len()) as f64
}

/// Nanoseconds per `eval` of `curve` at `xs`.
fn time_curve(curve: &BezierCurve, xs: &[f64], passes: usize) -> f64 {
    let start = Instant::now();
    let mut acc = 0.0;
    for _ in 0..passes {
        for &x in xs {
            let p = curve.eval(black_box(x));
            acc += p.y + p.dydx;
        }
    }
    black_box(acc);
    start.elapsed().as_secs_f64() * 1e9 / (passes * xs.len()) as f64
}

/// Which parts of the benchmark run (all by default).
struct Selection {
    cases: Vec<String>,
    exact: bool,
    compiled: bool,
}

impl Selection {
    fn from_args() -> Self {
        let args: Vec<String> = std::env::args()
            .skip(1)
            .filter(|a| !a.starts_with('-'))
            .collect();
        let only_exact = args.iter().any(|a| a == "exact");
        let only_compiled = args.iter().any(|a| a == "compiled");
        Selection {
            cases: args
                .into_iter()
                .filter(|a| a != "exact" && a != "compiled")
                .collect(),
            exact: !only_compiled || only_exact,
            compiled: !only_exact || only_compiled,
        }
    }

    fn runs(&self, case: &str) -> bool {
        self.cases.is_empty() || self.cases.iter().any(|c| c == case)
    }
}

/// Best-of-`rounds` timings of the exact and the compiled model, alternating.
fn compare(
    sel: &Selection,
    n_masses: usize,
    passes: usize,
    rounds: usize,
) -> BenchResult<(f64, f64)> {
    let states = steady_states(n_masses, 2000)?;
    let exact = model(n_masses, CurveEvaluation::Exact)?;
    let compiled = model(n_masses, CurveEvaluation::Compiled)?;
    // Same model, same outputs to round-off.
    let (mut de, mut dc) = (vec![0.0; exact.n_state()], vec![0.0; exact.n_state()]);
    let mut worst = 0.0_f64;
    for (t, y) in &states {
        exact.rhs(*t, y, &mut de, None);
        compiled.rhs(*t, y, &mut dc, None);
        for (a, b) in de.iter().zip(&dc) {
            worst = worst.max((a - b).abs() / a.abs().max(1.0));
        }
    }
    let (mut best_e, mut best_c) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..rounds {
        if sel.exact {
            best_e = best_e.min(time_rhs(&exact, &states, passes));
        }
        if sel.compiled {
            best_c = best_c.min(time_rhs(&compiled, &states, passes));
        }
    }
    let name = if n_masses == 0 {
        "root model".to_string()
    } else {
        format!("{n_masses}-mass chain")
    };
    println!(
        "{name:<16} rhs: exact inversion {best_e:>8.1} ns   compiled {best_c:>8.1} ns   speed-up {:>5.2}x   (largest difference of dy {worst:.1e})",
        best_e / best_c
    );
    Ok((best_e, best_c))
}

fn main() -> BenchResult<()> {
    println!(
        "single thread; {} logical cores; best of {ROUNDS} short rounds, exact and compiled alternating",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    let sel = Selection::from_args();
    if sel.runs("root") {
        let (_, root) = compare(&sel, 0, 2, ROUNDS)?;
        println!(
            "root model target <= 60 ns per right-hand side (compiled): {}",
            if root <= 60.0 { "met" } else { "NOT met" }
        );
    }
    if sel.runs("chain") {
        compare(&sel, 16, 1, ROUNDS / 4)?;
    }
    if !sel.runs("curves") {
        return Ok(());
    }

    // The curves alone, at the normalised lengths and velocities of the steady root cycle.
    let states = steady_states(0, 2000)?;
    let chain = model(0, CurveEvaluation::Compiled)?;
    let d = chain.derived();
    let l0 = d.l0;
    let v0 = d.l0 * chain.params().max_strain_rate;
    let lh: Vec<f64> = states.iter().map(|(_, y)| y[1] / l0).collect();
    let vh: Vec<f64> = states.iter().map(|(_, y)| y[2] / v0).collect();
    let curves = MuscleCurves::default();
    for (name, curve, xs) in [
        ("F_A", &curves.active_force_length, &lh),
        ("F_P", &curves.passive_force_length, &lh),
        ("F_V", &curves.force_velocity, &vh),
    ] {
        let exact = curve.clone().with_evaluation(CurveEvaluation::Exact);
        let (mut be, mut bc) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..ROUNDS {
            if sel.exact {
                be = be.min(time_curve(&exact, xs, 2));
            }
            if sel.compiled {
                bc = bc.min(time_curve(curve, xs, 2));
            }
        }
        println!(
            "{name} eval: exact inversion {be:>6.1} ns   compiled {bc:>6.1} ns   ({} cells, {} bytes)",
            curve.compiled().n_cells(),
            curve.compiled().table_bytes()
        );
    }
    Ok(())
}
