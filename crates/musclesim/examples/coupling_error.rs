//! P* error of the co-simulation (muscle FMU + oscillator FMU) against the physics library's
//! monolithic solution at the Chapter 3 control condition, for Jacobi, Gauss-Seidel and the
//! iterative scheme over macro steps. Prints the Markdown table of `docs/master.md`.
//!
//! `cargo xtask dist && cargo run --release -p musclesim --example coupling_error [-- N...]`
//! (N: point masses, default 0 and 16; `SCALE=100` for the scale, `ORDERS=0,1,2` for the
//! input derivative orders, default 2).

use std::path::Path;

use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;
use musclesim::cycles::{run_steady, CycleSpec};
use musclesim::fmu::Fmu;
use musclesim::system::Algorithm;
use musclesim::thesis::{MuscleOscillator, ThesisData, THESIS_FILE};
use rayon::prelude::*;

fn reference(n: usize, scale: f64) -> muscle::Result<f64> {
    let mut p = MuscleParams::preset("fibre_bundle_fast")?;
    p.n_masses = n;
    p.scale = scale;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None)?;
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let opts = CycleOptions {
        steady_rtol: 1e-7,
        max_cycles: 100,
        ..CycleOptions::default()
    };
    Ok(
        run_cycles(&mut sim, &SquareWave::chapter3_control(), &opts)?
            .last
            .p_star,
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mtu = Fmu::load(Path::new("dist/mtu.fmu"))?;
    let osc = Fmu::load(Path::new("dist/oscillator.fmu"))?;
    let thesis = ThesisData::load(Path::new(THESIS_FILE))?;
    let steps = [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3];
    let algs = [
        Algorithm::Jacobi,
        Algorithm::GaussSeidel,
        Algorithm::Iterative,
    ];
    let ns: Vec<i32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let ns = if ns.is_empty() { vec![0, 16] } else { ns };
    let scale: f64 = std::env::var("SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let orders: Vec<u32> = std::env::var("ORDERS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or_else(|| vec![2]);
    for n in ns {
        let t = std::time::Instant::now();
        let p_ref = reference(n as usize, scale)?;
        println!(
            "\nN = {n}, s = {scale}: monolithic P* = {p_ref:.6} W/kg ({:.2} s)\n",
            t.elapsed().as_secs_f64()
        );
        for &order in &orders {
            println!("input derivative order {order}\n");
            println!("| macro step | Jacobi | Gauss-Seidel | iterative | iterative repetitions per step |");
            println!("|---|---|---|---|---|");
            let jobs: Vec<(f64, Algorithm)> = steps
                .iter()
                .flat_map(|&h| algs.iter().map(move |&a| (h, a)))
                .collect();
            let results: Vec<Result<(f64, f64), String>> = jobs
                .par_iter()
                .map(|&(h, alg)| {
                    let mut spec = MuscleOscillator::chapter3_control(&thesis, n, scale)
                        .and_then(|m| m.build(&mtu, &osc))
                        .map_err(|e| e.to_string())?;
                    spec.algorithm = alg;
                    spec.step = h;
                    spec.input_order = order;
                    let mass = {
                        let mut s = musclesim::system::Simulation::new(&spec, &[])
                            .map_err(|e| e.to_string())?;
                        match s
                            .read_variable("mtu.muscle_mass")
                            .map_err(|e| e.to_string())?
                        {
                            musclesim::fmu::Value::Real(m) => m,
                            _ => return Err("muscle_mass".into()),
                        }
                    };
                    let mut cyc = CycleSpec::new(1.0, "mtu.force", "osc.position", mass);
                    cyc.work = Some("mtu.work".into());
                    cyc.rtol = 1e-7;
                    cyc.max_cycles = 100;
                    let r = run_steady(&spec, &cyc).map_err(|e| e.to_string())?;
                    if !r.ok {
                        return Err(r.error.unwrap_or_default());
                    }
                    let reps = r.stats.repetitions as f64 / r.stats.macro_steps.max(1) as f64;
                    Ok((r.p_star, reps))
                })
                .collect();
            for (k, &h) in steps.iter().enumerate() {
                let cell = |i: usize| match &results[3 * k + i] {
                    Ok((p, _)) => format!("{:+.4} %", 100.0 * (p / p_ref - 1.0)),
                    Err(e) => format!("failed: {}", e.lines().next().unwrap_or("")),
                };
                let reps = match &results[3 * k + 2] {
                    Ok((_, r)) => format!("{r:.2}"),
                    Err(_) => "-".into(),
                };
                println!(
                    "| {} ms | {} | {} | {} | {} |",
                    h * 1e3,
                    cell(0),
                    cell(1),
                    cell(2),
                    reps
                );
            }
            println!();
        }
        println!("(N = {n}: {:.1} s)", t.elapsed().as_secs_f64());
    }
    Ok(())
}
