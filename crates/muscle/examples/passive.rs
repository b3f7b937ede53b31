//! Passive prescribed-length cycle of the rat plantaris (Chapter 4), with or without damping.
//! `cargo run --release -p muscle --example passive -- [damping] [scale] [strain]`
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut p = MuscleParams::preset("rat_plantaris")?;
    p.damping = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(0.0);
    p.scale = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(1.0);
    let strain: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(0.1);
    let l0 = p.derived().l0;
    let motion = Motion::sinusoid(l0, strain * l0, 2.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None)?;
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter4(0.0);
    let r = run_cycles(
        &mut sim,
        &exc,
        &CycleOptions {
            require_steady: false,
            max_cycles: 40,
            ..Default::default()
        },
    );
    match r {
        Ok(run) => {
            println!(
                "cycles {} steady {} W {:e} K_end {:e}",
                run.cycles,
                run.steady,
                run.last.work,
                sim.observe().kinetic
            );
            println!(
                "history {:?}",
                &run.work_history[run.work_history.len().saturating_sub(5)..]
            );
            println!("periodicity {:?}", &run.periodicity_history);
            let (x, _) = sim.chain().node_kinematics(sim.t(), sim.y());
            let n = x.len() - 1;
            let dev: f64 = (1..=n)
                .map(|j| (x[j] - x[n] * j as f64 / n as f64).abs())
                .fold(0.0, f64::max);
            println!(
                "max deviation from uniform strain / segment length: {:e}",
                dev / (x[n] / n as f64)
            );
        }
        Err(e) => println!("error: {e}"),
    }
    println!("stats {:?}", sim.stats());
    Ok(())
}
