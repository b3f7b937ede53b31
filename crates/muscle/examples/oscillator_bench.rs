//! The oscillator benchmark task for our library (`benches/side_by_side.py` runs it beside
//! MuJoCo's `muscle` actuator on the same load): the Chapter 3 control condition, the
//! massless root model of the fast fibre bundle (Table 2.3) driving the damped spring-mass
//! oscillator, square-wave excitation at 1 Hz (duty 0.528821, u_max = 1), default
//! tolerances.
//!
//! ```text
//! cargo run --release -p muscle --example oscillator_bench -- [REPETITIONS]
//! ```
//!
//! Runs to steady state (not timed), then times 10 steady cycles from that state (best of
//! the repetitions) and prints two lines of `key=value` pairs: the task's constants (what
//! another simulator needs to set up the same muscle and load) and the result (wall time,
//! real-time factor, integrator counters, work delivered to the load per cycle).

use std::time::Instant;

use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{quad, Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

const CYCLES: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let reps: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(20);
    if reps == 0 {
        return Err("REPETITIONS must be >= 1".into());
    }
    let p = MuscleParams::preset("fibre_bundle_fast")?;
    let d = p.derived();
    let load = OscillatorParams::default().load(&p);
    let exc = SquareWave::chapter3_control();
    let chain = Chain::new(p.clone(), EndCondition::Load(load), None)?;
    let l_start = chain.passive_equilibrium(&load);
    println!(
        "task=oscillator f0_N={:e} l0_m={:e} edot0_per_s={:e} tau_act_s={:e} beta={:e} \
         damping={:e} muscle_mass_kg={:e} load_mass_kg={:e} stiffness_N_per_m={:e} \
         damping_N_s_per_m={:e} rest_length_m={:e} start_length_m={l_start:e} \
         frequency_Hz={:e} duty={:e} amplitude={:e}",
        d.f0,
        d.l0,
        p.max_strain_rate,
        p.tau_act,
        p.beta,
        p.damping,
        d.mass,
        load.mass,
        load.stiffness,
        load.damping,
        load.rest_length,
        exc.frequency,
        exc.duty,
        exc.amplitude,
    );
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let opts = CycleOptions {
        samples: 0,
        ..Default::default()
    };
    let steady = run_cycles(&mut sim, &exc, &opts)?;
    let period = exc.period();
    let mut best = f64::INFINITY;
    let mut result = None;
    for _ in 0..reps {
        let mut s = sim.clone();
        let t0 = s.t();
        let (w0, n0) = (s.q()[quad::W_END], s.stats());
        let start = Instant::now();
        s.advance_with(&exc, t0 + CYCLES as f64 * period)?;
        best = best.min(start.elapsed().as_secs_f64());
        let (w1, n1) = (s.q()[quad::W_END], s.stats());
        result = Some((
            n1.accepted - n0.accepted,
            n1.rhs_evals - n0.rhs_evals,
            (w1 - w0) / CYCLES as f64,
        ));
    }
    let (steps, rhs, work) = result.ok_or("no repetition ran")?;
    println!(
        "result cycles={CYCLES} simulated_s={} wall_s={best:e} realtime_factor={:e} steps={steps} \
         rhs={rhs} work_cycle_J={work:e} warmup_cycles={} reps={reps}",
        CYCLES as f64 * period,
        CYCLES as f64 * period / best,
        steady.cycles,
    );
    Ok(())
}
