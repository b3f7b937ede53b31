//! Chapter 3 control condition: root model + oscillator, f = 1 Hz, u_max = 1, fast fibres.
//! `cargo run --release -p muscle --example control -- [n_masses] [scale]`
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams, TABLE_2_3_DUTY};
use muscle::simulation::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut p = MuscleParams::preset("fibre_bundle_fast")?;
    p.n_masses = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(0);
    p.scale = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(1.0);
    let rtol: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(1e-7);
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None)?;
    let tol = Tolerances {
        rtol,
        atol: rtol,
        ..Default::default()
    };
    let mut sim = Simulation::new(chain, 0.0, 0.0, tol);
    let exc = SquareWave {
        frequency: 1.0,
        duty: TABLE_2_3_DUTY,
        amplitude: 1.0,
        phase: 0.0,
    };
    let t = std::time::Instant::now();
    let run = run_cycles(&mut sim, &exc, &CycleOptions::default())?;
    let el = t.elapsed();
    println!(
        "cycles {} steady {} P* {:.4} W/kg  W {:e} J  peak stress {:.4}  peak vsh {:.4}  l^ {:?}",
        run.cycles,
        run.steady,
        run.last.p_star,
        run.last.work,
        run.last.peak_stress,
        run.last.peak_shortening_velocity,
        run.last.length_range
    );
    println!(
        "balance: ce {:e} = work {:e} + dK {:e} + dU {:e} + D {:e}  -> resid {:e}",
        run.last.ce_work,
        run.last.work,
        run.last.d_kinetic,
        run.last.d_elastic,
        run.last.dissipated,
        run.last.ce_work
            - run.last.work
            - run.last.d_kinetic
            - run.last.d_elastic
            - run.last.dissipated
    );
    println!(
        "stats {:?}  wall {:?}  ({:.0}x real time)",
        sim.stats(),
        el,
        sim.t() / el.as_secs_f64()
    );
    println!("history {:?}", run.work_history);
    Ok(())
}
