//! Chapter 5 mismatch diagnosis: how the W* mass effect (s = 3.5 vs s = 1) responds
//! to the numerical and modelling choices that the thesis leaves open. Every row is a measured
//! run; nothing is fitted. `docs/continuum.md` section "Chapter 5 mismatch" tabulates the output.
//!
//! ```text
//! cargo run --release -p continuum --example ch5_sensitivity -- GROUP...
//! ```
//!
//! Groups: `scheme`, `cycles`, `tau`, `dt`, `mesh`, `default-mesh` (slow: ~10 min),
//! `default-dt` (the default mesh at half the step and with BDF2; slow: ~25 min), `l2dt`
//! (Q2 level 2 at a smaller step and with Newmark, slow), `fine` (Q2 level 3; the default mesh
//! with Newmark; slow), `scale`
//! (larger scales, to measure how much inertia -17 % would need), `kinetic` (when in the
//! cycle the kinetic energy peaks), `oned` (the 1D mass-enhanced Hill chain of the `muscle`
//! crate with the Chapter 5 length, frequency, strain and excitation), `all` (everything but
//! `default-mesh`). Base case: alpha0 = 20 deg, strain 5 %, e_max = 1, Q2 mesh level 1,
//! backward Euler, dt = 0.01 s, 2 cycles, last analysed.

use continuum::fem::Model;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{CycleResult, Protocol, Scheme, Simulation};
use std::time::Instant;

#[derive(Clone, Copy)]
struct Case {
    scheme: Scheme,
    cycles: usize,
    steps: usize,
    tau_act: f64,
    res: Resolution,
    order: usize,
    strain: f64,
    e_max: f64,
}

impl Case {
    fn base() -> Self {
        Case {
            scheme: Scheme::BackwardEuler,
            cycles: 2,
            steps: 50,
            tau_act: 0.045,
            res: Resolution::level(1),
            order: 2,
            strain: 0.05,
            e_max: 1.0,
        }
    }
}

struct Out {
    cycles: Vec<CycleResult>,
    sim: Simulation,
    secs: f64,
}

fn run(c: &Case, scale: f64) -> continuum::Result<Out> {
    let g = Geometry::table_5_2(20.0, scale);
    let mesh = Mesh::muscle(&g, c.res, c.order)?;
    let model = Model::new(mesh, Materials::default())?;
    let mut p = Protocol::chapter5(c.strain, c.e_max);
    p.cycles = c.cycles;
    p.steps_per_cycle = c.steps;
    p.activation.tau_act = c.tau_act;
    let t0 = Instant::now();
    let mut sim = Simulation::new(model, c.scheme, p)?;
    sim.run()?;
    let cycles = (0..c.cycles).filter_map(|k| sim.cycle(k)).collect();
    Ok(Out {
        cycles,
        sim,
        secs: t0.elapsed().as_secs_f64(),
    })
}

/// W* of the last cycle at s = 1 and s = 3.5 and the relative change; prints one table row.
fn pair(label: &str, c: &Case) {
    let r1 = run(c, 1.0);
    let r3 = run(c, 3.5);
    match (r1, r3) {
        (Ok(a), Ok(b)) => {
            let (Some(ca), Some(cb)) = (a.cycles.last(), b.cycles.last()) else {
                println!("| {label} | no cycle | | | |");
                return;
            };
            println!(
                "| {label} | {:.4} | {:.4} | {:+.2} % | {:.2} / {:.2} | {:.1} / {:.1} | {:.0} s |",
                ca.work_specific,
                cb.work_specific,
                100.0 * (cb.work_specific / ca.work_specific - 1.0),
                ca.mean_energy_density.kinetic,
                cb.mean_energy_density.kinetic,
                100.0 * ca.dissipation / ca.external_work.abs(),
                100.0 * cb.dissipation / cb.external_work.abs(),
                a.secs + b.secs
            );
        }
        (Err(e), _) | (_, Err(e)) => println!("| {label} | FAILED: {e} | | | |"),
    }
}

fn header() {
    println!("| case | W* s=1 (J/kg) | W* s=3.5 (J/kg) | change | mean K density s=1 / 3.5 (J/m^3) | energy residual s=1 / 3.5 (% of W_ext) | wall |");
    println!("|---|---|---|---|---|---|---|");
}

fn group_scheme() {
    println!("\n## scheme at dt = 0.01 s (and 0.0025 s)");
    header();
    pair("backward Euler, 50 steps/cycle", &Case::base());
    pair(
        "Newmark avg. acceleration, 50 steps/cycle",
        &Case {
            scheme: Scheme::AVERAGE_ACCELERATION,
            ..Case::base()
        },
    );
    pair(
        "Newmark avg. acceleration, 200 steps/cycle",
        &Case {
            scheme: Scheme::AVERAGE_ACCELERATION,
            steps: 200,
            ..Case::base()
        },
    );
    pair(
        "BDF2, 50 steps/cycle",
        &Case {
            scheme: Scheme::Bdf2,
            ..Case::base()
        },
    );
    pair(
        "BDF2, 200 steps/cycle",
        &Case {
            scheme: Scheme::Bdf2,
            steps: 200,
            ..Case::base()
        },
    );
    pair(
        "quasi-static (no inertia)",
        &Case {
            scheme: Scheme::QuasiStatic,
            ..Case::base()
        },
    );
}

fn group_cycles() {
    println!("\n## steady state: W* per cycle, 6 cycles (backward Euler, dt = 0.01 s)");
    println!("| scale | cycle 1 | 2 | 3 | 4 | 5 | 6 |");
    println!("|---|---|---|---|---|---|---|");
    let c = Case {
        cycles: 6,
        ..Case::base()
    };
    let mut w = Vec::new();
    for s in [1.0, 3.5] {
        match run(&c, s) {
            Ok(o) => {
                let ws: Vec<f64> = o.cycles.iter().map(|x| x.work_specific).collect();
                println!(
                    "| {s} | {} |",
                    ws.iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
                w.push(ws);
            }
            Err(e) => println!("| {s} | FAILED {e} |"),
        }
    }
    if w.len() == 2 {
        println!(
            "| change s=3.5 vs 1 | {} |",
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| format!("{:+.2} %", 100.0 * (b / a - 1.0)))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}

fn group_tau() {
    println!("\n## activation time constant tau_act (beta = 0.6)");
    header();
    for tau in [0.015, 0.025, 0.045, 0.09] {
        pair(
            &format!("tau_act = {tau} s"),
            &Case {
                tau_act: tau,
                ..Case::base()
            },
        );
    }
}

fn group_dt() {
    println!("\n## time step (backward Euler)");
    header();
    for steps in [25, 50, 100, 200] {
        pair(
            &format!("{steps} steps/cycle (dt = {} ms)", 500.0 / steps as f64),
            &Case {
                steps,
                ..Case::base()
            },
        );
    }
}

fn group_mesh() {
    println!("\n## mesh (backward Euler, dt = 0.01 s)");
    header();
    for (label, res, order) in [
        ("Q1-P0 level 1", Resolution::level(1), 1),
        ("Q1-P0 level 2", Resolution::level(2), 1),
        ("Q1-P0 level 3", Resolution::level(3), 1),
        ("Q2-P1 level 1 (base)", Resolution::level(1), 2),
        ("Q2-P1 level 2", Resolution::level(2), 2),
    ] {
        pair(
            label,
            &Case {
                res,
                order,
                ..Case::base()
            },
        );
    }
}

fn group_default_mesh() {
    println!("\n## default Q2 mesh (16 x 4 x 1 x 3, 9009 unknowns), backward Euler, dt = 0.01 s");
    header();
    pair(
        "Q2-P1 default mesh",
        &Case {
            res: Resolution::default_q2(),
            ..Case::base()
        },
    );
}

fn group_default_dt() {
    println!(
        "\n## default Q2 mesh: is its effect numerical? (time step and scheme; slow, ~25 min)"
    );
    header();
    let d = Case {
        res: Resolution::default_q2(),
        ..Case::base()
    };
    pair(
        "Q2-P1 default mesh, backward Euler, 100 steps/cycle",
        &Case { steps: 100, ..d },
    );
    pair(
        "Q2-P1 default mesh, BDF2, 50 steps/cycle",
        &Case {
            scheme: Scheme::Bdf2,
            ..d
        },
    );
    pair(
        "Q2-P1 default mesh, BDF2, 100 steps/cycle",
        &Case {
            scheme: Scheme::Bdf2,
            steps: 100,
            ..d
        },
    );
}

fn group_l2dt() {
    println!("\n## Q2-P1 level 2: is its larger effect numerical? (time step and scheme)");
    header();
    let l2 = Case {
        res: Resolution::level(2),
        ..Case::base()
    };
    pair(
        "Q2-P1 level 2, backward Euler, 100 steps/cycle",
        &Case { steps: 100, ..l2 },
    );
    pair(
        "Q2-P1 level 2, Newmark, 50 steps/cycle",
        &Case {
            scheme: Scheme::AVERAGE_ACCELERATION,
            ..l2
        },
    );
}

fn group_fine() {
    println!("\n## finer Q2 meshes (slow)");
    header();
    pair(
        "Q2-P1 level 3 (12 x 6 x 1 x 3), backward Euler",
        &Case {
            res: Resolution::level(3),
            ..Case::base()
        },
    );
    pair(
        "Q2-P1 default mesh, Newmark",
        &Case {
            res: Resolution::default_q2(),
            scheme: Scheme::AVERAGE_ACCELERATION,
            ..Case::base()
        },
    );
}

fn group_scale() {
    println!("\n## larger scales (how much inertia would -17 % need?)");
    println!("| scale | rho (s L)^2 omega^2 eps / sigma0 | W* (J/kg) | change vs s = 1 | mean K density (J/m^3) |");
    println!("|---|---|---|---|---|");
    let c = Case::base();
    let mut w1 = None;
    for s in [1.0f64, 3.5, 5.0, 7.0, 10.0, 14.0, 20.0] {
        let pi_in =
            1060.0 * (0.27 * s).powi(2) * (4.0 * std::f64::consts::PI).powi(2) * 0.05 / 200e3;
        match run(&c, s) {
            Ok(o) => {
                let Some(cy) = o.cycles.last() else { continue };
                let w = cy.work_specific;
                let base = *w1.get_or_insert(w);
                println!(
                    "| {s} | {pi_in:.3} | {w:.4} | {:+.2} % | {:.2} |",
                    100.0 * (w / base - 1.0),
                    cy.mean_energy_density.kinetic
                );
            }
            Err(e) => println!("| {s} | {pi_in:.3} | FAILED {e} | | |"),
        }
    }
}

fn group_kinetic() {
    println!("\n## when does the kinetic energy peak? (last cycle; shortest at t = 0.375 s, longest at 0.125 s mod 0.5)");
    println!("| scale | K at longest (J/m^3) | K at mid-shortening t=0.25 | K at shortest | K at mid-lengthening t=0.5 | time of peak K (s mod 0.5) |");
    println!("|---|---|---|---|---|---|");
    for s in [1.0, 3.5] {
        match run(&Case::base(), s) {
            Ok(o) => {
                let spc = 50;
                let vol = o.sim.model.volume();
                let r = &o.sim.records[spc..=2 * spc];
                let at = |t: f64| {
                    r.iter()
                        .min_by(|a, b| {
                            ((a.t - 0.5) - t)
                                .abs()
                                .partial_cmp(&((b.t - 0.5) - t).abs())
                                .unwrap_or(std::cmp::Ordering::Equal)
                        })
                        .map_or(f64::NAN, |x| x.energy.kinetic / vol)
                };
                let peak = r
                    .iter()
                    .max_by(|a, b| {
                        a.energy
                            .kinetic
                            .partial_cmp(&b.energy.kinetic)
                            .unwrap_or(std::cmp::Ordering::Equal)
                    })
                    .map_or(f64::NAN, |x| x.t - 0.5);
                println!(
                    "| {s} | {:.2} | {:.2} | {:.2} | {:.2} | {peak:.3} |",
                    at(0.125),
                    at(0.25),
                    at(0.375),
                    at(0.5)
                );
            }
            Err(e) => println!("| {s} | FAILED {e} |"),
        }
    }
}

/// The 1D mass-enhanced chain (16 masses, slow fibres, sigma0 = 200 kPa, no damping) under the
/// Chapter 5 protocol: l = l0 (1 + 0.05 sin(4 pi t)), excitation duty 0.3 from 5 % of the cycle
/// before shortening. Lengths l0 = 0.27 m (the 3D muscle length) and 0.065 m (its fibre length).
fn group_oned() -> Result<(), Box<dyn std::error::Error>> {
    use muscle::chain::{quad, Chain, EndCondition, Motion};
    use muscle::excitation::SquareWave;
    use muscle::integrate::Tolerances;
    use muscle::params::MuscleParams;
    use muscle::simulation::Simulation as Sim1;
    println!("\n## 1D mass-enhanced Hill chain (muscle crate, N = 16, slow fibres, d = 0), Chapter 5 protocol");
    println!("| root length l0 | tau_act | W* s=1 (J/kg) | W* s=2.5 | W* s=3.5 | change 2.5 | change 3.5 | massless W* |");
    println!("|---|---|---|---|---|---|---|---|");
    for (l0, tau) in [(0.27, 0.045), (0.065, 0.045), (0.27, 0.025)] {
        let w_of = |s: f64, n: usize| -> Result<f64, Box<dyn std::error::Error>> {
            let mut p = MuscleParams::preset("fibre_bundle_slow")?;
            p.optimal_length = l0;
            p.max_isometric_stress = 200e3;
            p.aspect_ratio = 10.0;
            p.tau_act = tau;
            p.scale = s;
            p.n_masses = n;
            let d = p.derived();
            let motion = Motion::sinusoid(d.l0, 0.05 * d.l0, 2.0);
            // Motion::sinusoid starts shortening at t = 0; onset 5 % earlier, duty 0.3.
            let exc = SquareWave {
                frequency: 2.0,
                duty: 0.3,
                amplitude: 1.0,
                phase: -0.05,
            };
            let chain = Chain::new(p, EndCondition::Prescribed(motion), None)?;
            let mut sim = Sim1::new(chain, 0.0, 0.0, Tolerances::default());
            let cycles = 4;
            let mut w_prev = 0.0;
            let mut w_last = 0.0;
            for k in 1..=cycles {
                sim.advance_with(&exc, k as f64 * 0.5)?;
                let w = sim.q()[quad::W_END];
                w_last = w - w_prev;
                w_prev = w;
            }
            Ok(w_last / d.mass)
        };
        let w1 = w_of(1.0, 16)?;
        let w2 = w_of(2.5, 16)?;
        let w3 = w_of(3.5, 16)?;
        let w0 = w_of(1.0, 0)?;
        println!(
            "| {l0} m | {tau} s | {w1:.4} | {w2:.4} | {w3:.4} | {:+.2} % | {:+.2} % | {w0:.4} |",
            100.0 * (w2 / w1 - 1.0),
            100.0 * (w3 / w1 - 1.0)
        );
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let all = args.iter().any(|a| a == "all");
    let want = |g: &str| all || args.iter().any(|a| a == g);
    if want("oned") {
        if let Err(e) = group_oned() {
            println!("1D group FAILED: {e}");
        }
    }
    if want("kinetic") {
        group_kinetic();
    }
    if want("scheme") {
        group_scheme();
    }
    if want("cycles") {
        group_cycles();
    }
    if want("tau") {
        group_tau();
    }
    if want("dt") {
        group_dt();
    }
    if want("mesh") {
        group_mesh();
    }
    if want("scale") {
        group_scale();
    }
    if args.iter().any(|a| a == "fine") {
        group_fine();
    }
    if args.iter().any(|a| a == "l2dt") {
        group_l2dt();
    }
    if args.iter().any(|a| a == "default-dt") {
        group_default_dt();
    }
    if args.iter().any(|a| a == "default-mesh") {
        group_default_mesh();
    }
}
