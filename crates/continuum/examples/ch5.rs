//! Chapter 5 comparisons (spec sections 9 and 10): W* vs scale for the four alpha0, e_max,
//! strain; kinetic energy density; accelerations. Prints thesis vs ours.
//!
//! `cargo run --release -p continuum --example ch5 -- [--quick] [--scheme be|newmark]`

use continuum::fem::Model;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{CycleResult, Protocol, Scheme, Simulation};
use std::time::Instant;

struct Run {
    alpha0: f64,
    scale: f64,
    strain: f64,
    e_max: f64,
}

fn simulate(
    r: &Run,
    quick: bool,
    scheme: Scheme,
    cycles: usize,
) -> continuum::Result<(CycleResult, f64, f64)> {
    let g = Geometry::table_5_2(r.alpha0, r.scale);
    let (res, order) = if quick {
        (Resolution::level(1), 2)
    } else {
        (Resolution::default_q2(), 2)
    };
    let mesh = Mesh::muscle(&g, res, order)?;
    let model = Model::new(mesh, Materials::default())?;
    let mut p = Protocol::chapter5(r.strain, r.e_max);
    p.cycles = cycles;
    let t0 = Instant::now();
    let mut sim = Simulation::new(model, scheme, p)?;
    sim.run()?;
    let c = sim
        .cycle(cycles - 1)
        .ok_or(continuum::Error::Solver("no cycle".into()))?;
    let prev = if cycles > 1 {
        sim.cycle(cycles - 2).map_or(f64::NAN, |x| x.work_specific)
    } else {
        f64::NAN
    };
    Ok((c, prev, t0.elapsed().as_secs_f64()))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let scheme = if args
        .windows(2)
        .any(|w| w[0] == "--scheme" && w[1] == "newmark")
    {
        Scheme::AVERAGE_ACCELERATION
    } else {
        Scheme::BackwardEuler
    };
    let cycles = 2;
    println!(
        "Chapter 5 ({}, {:?}, {cycles} cycles, last one analysed)",
        if quick {
            "quick Q2 mesh level 1"
        } else {
            "default Q2 mesh"
        },
        scheme
    );
    let mut table = Vec::new();
    for &alpha0 in &[15.0, 20.0, 25.0, 30.0] {
        for &scale in &[1.0, 2.5, 3.5] {
            let r = Run {
                alpha0,
                scale,
                strain: 0.05,
                e_max: 1.0,
            };
            match simulate(&r, quick, scheme, cycles) {
                Ok((c, prev, secs)) => {
                    println!(
                        "alpha0 {alpha0:>4} s {scale:>3}: W* = {:8.4} J/kg (prev cycle {:8.4}), K mean {:.3e} J/m3, a_mid [{:.3}, {:.3}] a_end [{:.3}, {:.3}] 1/s2, D = {:.3e} J of W_ext {:.3e} J  ({secs:.0} s)",
                        c.work_specific, prev, c.mean_energy_density.kinetic, c.amin_mid, c.amax_mid, c.amin_end, c.amax_end, c.dissipation, c.external_work
                    );
                    table.push((alpha0, scale, c));
                }
                Err(e) => println!("alpha0 {alpha0} s {scale}: FAILED {e}"),
            }
        }
    }
    // alpha0 = 20 deg (beta0 = 15.3): e_max = 0.4 and strain 2.5 / 7.5 %.
    let mut extra = Vec::new();
    for &(strain, e_max) in &[(0.05, 0.4), (0.025, 1.0), (0.075, 1.0)] {
        for &scale in &[1.0, 2.5, 3.5] {
            let r = Run {
                alpha0: 20.0,
                scale,
                strain,
                e_max,
            };
            match simulate(&r, quick, scheme, cycles) {
                Ok((c, _, _)) => extra.push((strain, e_max, scale, c)),
                Err(e) => println!("strain {strain} e_max {e_max} s {scale}: FAILED {e}"),
            }
        }
    }
    for &(strain, e_max) in &[(0.05, 0.4), (0.025, 1.0), (0.05, 1.0), (0.075, 1.0)] {
        let get = |s: f64| {
            if e_max == 1.0 && strain == 0.05 {
                table.iter().find(|x| x.0 == 20.0 && x.1 == s).map(|x| x.2)
            } else {
                extra
                    .iter()
                    .find(|x| x.0 == strain && x.1 == e_max && x.2 == s)
                    .map(|x| x.3)
            }
        };
        if let (Some(c1), Some(c2), Some(c3)) = (get(1.0), get(2.5), get(3.5)) {
            println!(
                "alpha0 20, strain {:.1} %, e_max {e_max}: W* {:.4} / {:.4} / {:.4} J/kg -> {:+.1} % (s=2.5), {:+.1} % (s=3.5)",
                100.0 * strain,
                c1.work_specific,
                c2.work_specific,
                c3.work_specific,
                100.0 * (c2.work_specific / c1.work_specific - 1.0),
                100.0 * (c3.work_specific / c1.work_specific - 1.0)
            );
            for (s, c) in [(1.0, c1), (2.5, c2), (3.5, c3)] {
                println!(
                    "    s {s}: a_max,end - a_max,mid = {:+.4} 1/s2, a_min,end - a_min,mid = {:+.4} 1/s2, mean K density {:.3e} J/m3, mean apo {:.1} base {:.1} J/m3, pennation {:.2}-{:.2} deg, stretch {:.3}-{:.3}",
                    c.amax_end - c.amax_mid,
                    c.amin_end - c.amin_mid,
                    c.mean_energy_density.kinetic,
                    c.mean_energy_density.aponeurosis,
                    c.mean_energy_density.muscle_base,
                    c.pennation_range.0,
                    c.pennation_range.1,
                    c.stretch_range.0,
                    c.stretch_range.1
                );
            }
        }
    }
    println!("thesis: e_max 0.4 larger relative reduction; strain 2.5/5/7.5 % at s=3.5: -8.3/-17.5/-34.5 %; a_max,mid falls and a_min,mid rises relative to the end with scale and strain");
    let mut red = [0.0; 2];
    let mut n = 0;
    for &alpha0 in &[15.0, 20.0, 25.0, 30.0] {
        let w = |s: f64| {
            table
                .iter()
                .find(|x| x.0 == alpha0 && x.1 == s)
                .map(|x| x.2.work_specific)
        };
        if let (Some(w1), Some(w2), Some(w3)) = (w(1.0), w(2.5), w(3.5)) {
            let r2 = 100.0 * (w2 / w1 - 1.0);
            let r3 = 100.0 * (w3 / w1 - 1.0);
            println!("alpha0 {alpha0}: W* change vs s=1: {r2:+.1} % (s=2.5), {r3:+.1} % (s=3.5)");
            red[0] += r2;
            red[1] += r3;
            n += 1;
        }
    }
    if n > 0 {
        println!(
            "mean over beta0: {:+.1} % (thesis -8.8 %), {:+.1} % (thesis -17.1 %)",
            red[0] / n as f64,
            red[1] / n as f64
        );
    }
}
