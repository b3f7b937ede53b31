//! Real-time factor of the Chapter 3 control condition (issue 2's speed targets).
//!
//! `cargo bench -p muscle --bench realtime` — for each model, runs the oscillator-coupled
//! muscle to steady state (not timed), then times 10 steady cycles (f = 1 Hz, u_max = 1,
//! fast fibres, Table 2.3) at the default tolerances, single thread, and prints simulated
//! seconds per wall second. Targets: root model >= 20000x, 16-mass chain at s = 1 >= 1000x.
//! A name filter runs only the matching cases: `cargo bench -p muscle --bench realtime -- root`.
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;
use std::time::Instant;

fn case(
    name: &str,
    n_masses: usize,
    scale: f64,
    target: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut p = MuscleParams::preset("fibre_bundle_fast")?;
    p.n_masses = n_masses;
    p.scale = scale;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None)?;
    let exc = SquareWave::chapter3_control();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let opts = CycleOptions {
        samples: 0,
        ..Default::default()
    };
    run_cycles(&mut sim, &exc, &opts)?;
    // Best of several repetitions of 10 steady cycles from the same steady state.
    let start = sim.clone();
    let mut best = f64::INFINITY;
    let mut stats = (0, 0, 0);
    let reps = if n_masses == 0 { 50 } else { 5 };
    for _ in 0..reps {
        let mut s = start.clone();
        let (a0, r0, n0) = (
            s.stats().accepted,
            s.stats().rhs_evals,
            s.stats().newton_iters,
        );
        let t_end = s.t() + 10.0;
        let t = Instant::now();
        s.advance_with(&exc, t_end)?;
        best = best.min(t.elapsed().as_secs_f64());
        stats = (
            s.stats().accepted - a0,
            s.stats().rhs_evals - r0,
            s.stats().newton_iters - n0,
        );
    }
    let factor = 10.0 / best;
    println!(
        "{name:<36} {:>8.0}x real time  (10 cycles in {:>8.3} ms; {} steps, {} Newton its, {} rhs; target {:>6.0}x: {})",
        factor,
        best * 1e3,
        stats.0,
        stats.2,
        stats.1,
        target,
        if factor >= target { "met" } else { "NOT met" }
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "machine: {} logical cores; single-threaded run",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    // Optional filter: `cargo bench -p muscle --bench realtime -- root` runs only the cases
    // whose name contains "root" (for profiling one case).
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let cases: [(&str, usize, f64, f64); 4] = [
        ("root model (massless) + oscillator", 0, 1.0, 20000.0),
        ("16-mass chain, s = 1 + oscillator", 16, 1.0, 1000.0),
        ("16-mass chain, s = 100 + oscillator", 16, 100.0, 0.0),
        ("64-mass chain, s = 1 + oscillator", 64, 1.0, 0.0),
    ];
    for (name, n, s, target) in cases {
        if filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str())) {
            case(name, n, s, target)?;
        }
    }
    Ok(())
}
