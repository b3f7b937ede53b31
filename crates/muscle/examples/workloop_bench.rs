//! The side-by-side benchmark task for our library (`benches/side_by_side.py` runs
//! it beside our FMU and OpenSim): a rigid-tendon Hill muscle (the massless root model, no
//! series tendon) under a prescribed sinusoidal length, square-wave excitation, 10 cycles.
//!
//! Chapter 4 work loop of the rat plantaris preset: `l(t) = l0 (1 + strain cos(2 pi f t))`,
//! f = 2 Hz, excitation `SquareWave::chapter4(1)` (duty 0.4, onset 25 ms before shortening),
//! `a(0) = 0`, default tolerances (`rtol = atol = 1e-6`), 10 cycles = 5 s from `t = 0`.
//!
//! ```text
//! cargo run --release -p muscle --example workloop_bench -- [STRAIN] [REPETITIONS]
//! ```
//!
//! Prints one line of `key=value` pairs: the best wall time of the repetitions (the model is
//! built outside the timed region; each repetition starts from the same fresh simulation),
//! integrator counters, and the net work of the first and last cycle.

use std::time::Instant;

use muscle::chain::{quad, Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

const CYCLES: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let strain: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0.1);
    let reps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(20);
    if reps == 0 {
        return Err("REPETITIONS must be >= 1".into());
    }
    let mut p = MuscleParams::preset("rat_plantaris")?;
    p.n_masses = 0;
    p.tendon = false;
    let l0 = p.derived().l0;
    let motion = Motion::sinusoid(l0, strain * l0, 2.0);
    let exc = SquareWave::chapter4(1.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None)?;
    let fresh = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let period = exc.period();

    let mut best = f64::INFINITY;
    let mut result = None;
    for _ in 0..reps {
        let mut sim = fresh.clone();
        let mut works = Vec::with_capacity(CYCLES);
        let start = Instant::now();
        let mut w_prev = sim.q()[quad::W_END];
        for k in 1..=CYCLES {
            sim.advance_with(&exc, k as f64 * period)?;
            let w = sim.q()[quad::W_END];
            works.push(w - w_prev);
            w_prev = w;
        }
        let elapsed = start.elapsed().as_secs_f64();
        if elapsed < best {
            best = elapsed;
        }
        result = Some((sim.stats(), works));
    }
    let (stats, works) = result.ok_or("no repetition ran")?;
    println!(
        "task=workloop cycles={CYCLES} simulated_s={} wall_s={best:e} steps={} rejected={} \
         rhs={} newton={} work_first_J={:e} work_last_J={:e} reps={reps}",
        CYCLES as f64 * period,
        stats.accepted,
        stats.rejected,
        stats.rhs_evals,
        stats.newton_iters,
        works[0],
        works[CYCLES - 1],
    );
    Ok(())
}
