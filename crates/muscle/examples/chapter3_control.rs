//! The main job until the `musclesim` CLI lands: the Chapter 3 control condition (root model +
//! oscillator, f = 1 Hz, u_max = 1, Table 2.3) and the mass effect of the 16-mass chain over
//! scale, for fast and slow fibres, side by side with the thesis's numbers.
//!
//! `cargo run --release -p muscle --example chapter3_control`
use muscle::analysis::{run_cycles, CycleOptions, CycleRun};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

fn run(preset: &str, n_masses: usize, scale: f64) -> muscle::Result<CycleRun> {
    let mut p = MuscleParams::preset(preset)?;
    p.n_masses = n_masses;
    p.scale = scale;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None)?;
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter3_control();
    run_cycles(&mut sim, &exc, &CycleOptions::default())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t = std::time::Instant::now();
    let root = run("fibre_bundle_fast", 0, 1.0)?;
    println!("Chapter 3 control condition (root model + oscillator, f = 1 Hz, u_max = 1, fast, Table 2.3)");
    println!("| quantity | thesis | ours |");
    println!("|---|---|---|");
    println!("| P* (W/kg) | 42 | {:.2} |", root.last.p_star);
    println!(
        "| peak stress (sigma0) | 0.66 | {:.3} |",
        root.last.peak_stress
    );
    println!(
        "| peak shortening velocity (v0) | 0.11 | {:.3} |",
        root.last.peak_shortening_velocity
    );
    println!(
        "| l/l0 range | ascending limb/plateau | {:.3}..{:.3} |",
        root.last.length_range.0, root.last.length_range.1
    );
    println!("| cycles to steady state | - | {} |", root.cycles);
    println!();
    println!("Mass-enhanced model (N = 16) vs root, same condition: change of W* (= change of P*)");
    println!("| fibres | s | mass m_m | W* root (J/kg) | W* mass (J/kg) | change | thesis |");
    println!("|---|---|---|---|---|---|---|");
    for (preset, thesis100) in [
        ("fibre_bundle_fast", "-12 % at s = 100"),
        ("fibre_bundle_slow", "-4 % at s = 100"),
    ] {
        let root = run(preset, 0, 1.0)?;
        for s in [1.0, 10.0, 100.0] {
            let m = run(preset, 16, s)?;
            let mass = MuscleParams {
                scale: s,
                ..MuscleParams::preset(preset)?
            }
            .derived()
            .mass;
            println!(
                "| {} | {s} | {:.3e} kg | {:.3} | {:.3} | {:+.2} % | {} |",
                if preset.ends_with("fast") {
                    "fast"
                } else {
                    "slow"
                },
                mass,
                root.last.w_star,
                m.last.w_star,
                100.0 * (m.last.w_star / root.last.w_star - 1.0),
                if s == 100.0 {
                    thesis100
                } else if s == 1.0 {
                    "negligible"
                } else {
                    "-"
                }
            );
        }
    }
    println!();
    println!("wall time {:.2} s", t.elapsed().as_secs_f64());
    Ok(())
}
