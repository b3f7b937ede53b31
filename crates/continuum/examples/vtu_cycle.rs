//! One Chapter 5 cycle from rest as a ParaView time series: `cycle.pvd` plus one `.vtu` per
//! written step (fibre stretch, activation, kinetic energy density, displacement, velocity,
//! elastic energy density, region).
//!
//! `cargo run --release -p continuum --example vtu_cycle -- [--out DIR] [--level R]
//! [--every N] [--scale S] [--alpha0 DEG] [--strain E]`: default mesh (16 x 4 x 1 x 3 Q2
//! elements) unless `--level R`, alpha0 = 20 deg, s = 1, 5 %, e_max = 1, backward Euler at
//! dt = 0.01 s, every 2nd step written, into `out/ch5_vtu/`.

use continuum::fem::Model;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{Protocol, Scheme, Simulation};
use continuum::vtu;

fn arg(args: &[String], key: &str) -> Option<String> {
    args.windows(2).find(|w| w[0] == key).map(|w| w[1].clone())
}

fn main() -> continuum::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let num = |key: &str, default: f64| -> f64 {
        arg(&args, key)
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let out = std::path::PathBuf::from(arg(&args, "--out").unwrap_or_else(|| "out/ch5_vtu".into()));
    let every = (num("--every", 2.0) as usize).max(1);
    let res = match arg(&args, "--level").and_then(|s| s.parse().ok()) {
        Some(r) => Resolution::level(r),
        None => Resolution::default_q2(),
    };
    std::fs::create_dir_all(&out)?;
    let g = Geometry::table_5_2(num("--alpha0", 20.0), num("--scale", 1.0));
    let model = Model::new(Mesh::muscle(&g, res, 2)?, Materials::default())?;
    let mut p = Protocol::chapter5(num("--strain", 0.05), 1.0);
    p.cycles = 1;
    let mut sim = Simulation::new(model, Scheme::BackwardEuler, p)?;
    let mut frames = Vec::new();
    let n = p.cycles * p.steps_per_cycle;
    for k in 0..=n {
        if k > 0 {
            sim.step()?;
        }
        if k % every == 0 || k == n {
            let name = format!("cycle_{k:04}.vtu");
            vtu::write(&sim, &out.join(&name))?;
            frames.push((sim.t, name));
        }
    }
    vtu::write_pvd(&out.join("cycle.pvd"), &frames)?;
    println!(
        "{} frames of {n} steps in {}/cycle.pvd; W* = {:.4} J/kg",
        frames.len(),
        out.display(),
        sim.cycle(0).map_or(f64::NAN, |c| c.work_specific)
    );
    Ok(())
}
