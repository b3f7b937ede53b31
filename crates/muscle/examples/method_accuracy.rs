//! Work-precision table of the integration methods: steady-state W* error against Radau
//! IIA at rtol = atol = 1e-11, wall time and steps of 10 steady cycles, for a range of
//! tolerances.
//!
//! ```text
//! cargo run --release -p muscle --example method_accuracy -- [CASE-FILTER]
//! ```
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{quad, Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::{Method, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;
use std::time::Instant;

fn tol(rtol: f64) -> Tolerances {
    Tolerances {
        rtol,
        atol: rtol,
        ..Default::default()
    }
}

/// (W* of the 10 timed cycles / 10, best wall time, steps).
fn run(case: &str, method: Method, rtol: f64) -> Result<(f64, f64, u64), muscle::Error> {
    let (sim, exc) = if case == "workloop" {
        let mut p = MuscleParams::preset("rat_plantaris")?;
        p.n_masses = 0;
        p.tendon = false;
        let d = p.derived();
        let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 2.0);
        let chain = Chain::new(p, EndCondition::Prescribed(motion), None)?;
        let mut sim = Simulation::with_method(chain, 0.0, 0.0, tol(rtol), method);
        let exc = SquareWave::chapter4(1.0);
        sim.advance_with(&exc, 5.0)?;
        (sim, exc)
    } else {
        let (n, s) = match case {
            "root" => (0, 1.0),
            "n16s1" => (16, 1.0),
            "n16s100" => (16, 100.0),
            _ => (64, 1.0),
        };
        let mut p = MuscleParams::preset("fibre_bundle_fast")?;
        p.n_masses = n;
        p.scale = s;
        let load = OscillatorParams::default().load(&p);
        let chain = Chain::new(p, EndCondition::Load(load), None)?;
        let mut sim = Simulation::with_method(chain, 0.0, 0.0, tol(rtol), method);
        let exc = SquareWave::chapter3_control();
        let opts = CycleOptions {
            samples: 0,
            ..Default::default()
        };
        run_cycles(&mut sim, &exc, &opts)?;
        (sim, exc)
    };
    let mass = sim.chain().derived().mass;
    let mut best = f64::INFINITY;
    let mut out = (0.0, 0);
    let reps = if sim.chain().is_massless() { 20 } else { 3 };
    for _ in 0..reps {
        let mut s = sim.clone();
        let (w0, a0) = (s.q()[quad::W_END], s.stats().accepted);
        let t_end = s.t() + 10.0 * exc.period();
        let t = Instant::now();
        s.advance_with(&exc, t_end)?;
        best = best.min(t.elapsed().as_secs_f64());
        out = (
            (s.q()[quad::W_END] - w0) / mass / 10.0,
            s.stats().accepted - a0,
        );
    }
    Ok((out.0, best, out.1))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let filter: Vec<String> = std::env::args().skip(1).collect();
    for case in ["root", "workloop", "n16s1", "n16s100", "n64s1"] {
        if !filter.is_empty() && !filter.iter().any(|f| case.contains(f.as_str())) {
            continue;
        }
        let (reference, _, _) = run(case, Method::Radau5, 1e-11)?;
        println!("{case}: reference W* {reference:.12}");
        for m in [Method::Radau5, Method::Rodas4, Method::Dopri5, Method::Auto] {
            for rtol in [1e-5, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9] {
                match run(case, m, rtol) {
                    Ok((w, wall, steps)) => println!(
                        "  {:<7} rtol {rtol:.0e}: W* rel. error {:.2e}  {:>9.3} ms  {steps:>6} steps",
                        m.name(),
                        (w - reference).abs() / reference.abs(),
                        wall * 1e3
                    ),
                    Err(e) => println!("  {:<7} rtol {rtol:.0e}: {e}", m.name()),
                }
            }
        }
    }
    Ok(())
}
