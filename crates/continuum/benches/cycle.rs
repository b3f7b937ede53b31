//! Benchmark: one 2 Hz cycle (0.5 s simulated) of the Chapter 5 model at the default Q2 mesh
//! (16 x 4 x 1 x 3 elements, ~9e3 displacement unknowns), alpha0 = 20 deg, scale 1, strain
//! 5 %, e_max = 1, dt = 0.01 s. Run with `cargo bench -p continuum --bench cycle`.
//! Optional arguments: `--scheme newmark` or `--scheme bdf2`, `--steps N` (steps per cycle), `--level R` (Q2 mesh
//! `Resolution::level(R)` instead of the default), `--q1`, `--method full|modified` (default: both,
//! side by side, full Newton first), `--contraction C` (modified Newton's required residual
//! contraction per iteration).

use continuum::fem::Model;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{NewtonMethod, NewtonOptions, Protocol, Scheme, Simulation};
use std::time::Instant;

fn arg(args: &[String], key: &str) -> Option<String> {
    args.windows(2).find(|w| w[0] == key).map(|w| w[1].clone())
}

fn main() -> continuum::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let scheme = match arg(&args, "--scheme").as_deref() {
        Some("newmark") => Scheme::AVERAGE_ACCELERATION,
        Some("bdf2") => Scheme::Bdf2,
        _ => Scheme::BackwardEuler,
    };
    let steps: usize = arg(&args, "--steps")
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    let order = if args.iter().any(|a| a == "--q1") {
        1
    } else {
        2
    };
    let res = match arg(&args, "--level").and_then(|s| s.parse().ok()) {
        Some(r) => Resolution::level(r),
        None => Resolution::default_q2(),
    };
    let g = Geometry::table_5_2(20.0, 1.0);
    let t0 = Instant::now();
    let mesh = Mesh::muscle(&g, res, order)?;
    let model = Model::new(mesh, Materials::default())?;
    let n_dofs = model.mesh.n_dofs();
    let n_free = model.n_free();
    let t_setup = t0.elapsed().as_secs_f64();
    // Cost of the two kernels of a Newton iteration.
    let mut model = model;
    let u0 = vec![0.0; n_dofs];
    let lam = vec![1.0; model.nq * model.mesh.elements.len()];
    let step = continuum::fem::StepData {
        activation: 0.5,
        inv_dt: 100.0,
        lambda_prev: &lam,
    };
    let ta = Instant::now();
    let asm = model.assemble(&u0, &step, true)?;
    let t_asm = ta.elapsed().as_secs_f64();
    let mut kd = asm.k.clone();
    let ts = Instant::now();
    let b = vec![1.0; n_free];
    model.solve(&kd, &b)?;
    let t_llt = ts.elapsed().as_secs_f64();
    for (k, m) in kd.iter_mut().zip(model.mass_free()) {
        *k += 1e4 * m;
    }
    let ts = Instant::now();
    model.solve(&kd, &b)?;
    let t_llt2 = ts.elapsed().as_secs_f64();
    let ta = Instant::now();
    model.assemble(&u0, &step, false)?;
    let t_res = ta.elapsed().as_secs_f64();
    let tf = Instant::now();
    model.factorize(&kd, false)?;
    let t_fac = tf.elapsed().as_secs_f64();
    let tb = Instant::now();
    model.solve_factored(&b)?;
    let t_bs = tb.elapsed().as_secs_f64();
    println!(
        "residual-only assembly {t_res:.3} s, LDL^T factorisation {t_fac:.3} s, solve with it {t_bs:.4} s"
    );
    let mm = model.mass_free().to_vec();
    model.solve(&mm, &b)?;
    println!(
        "solves so far (Cholesky, LU) after K, K + 1e4 M, M: {:?}",
        model.solves
    );
    println!(
        "assembly with tangent {t_asm:.3} s, first solve {t_llt:.3} s, second solve {t_llt2:.3} s"
    );
    let mut p = Protocol::chapter5(0.05, 1.0);
    p.cycles = 1;
    p.steps_per_cycle = steps;
    let modified = match arg(&args, "--contraction").and_then(|s| s.parse().ok()) {
        Some(contraction) => NewtonMethod::Modified { contraction },
        None => NewtonOptions::MODIFIED,
    };
    let methods: Vec<(&str, NewtonMethod)> = match arg(&args, "--method").as_deref() {
        Some("full") => vec![("full Newton", NewtonMethod::Full)],
        Some("modified") => vec![("modified Newton", modified)],
        _ => vec![
            ("full Newton", NewtonMethod::Full),
            ("modified Newton", modified),
        ],
    };
    println!(
        "Q{order} mesh {res:?}: {n_dofs} displacement dofs ({n_free} free), {} elements, threads {}",
        model.mesh.elements.len(),
        rayon::current_num_threads()
    );
    println!("setup {t_setup:.2} s");
    let mut rows = Vec::new();
    for (name, method) in methods {
        let mut m = model.clone();
        m.solves = (0, 0);
        let t1 = Instant::now();
        let newton = NewtonOptions {
            method,
            ..Default::default()
        };
        let mut sim = Simulation::with_newton(m, scheme, p, newton)?;
        let t_eq = t1.elapsed().as_secs_f64();
        let (n0, f0) = (sim.newton_total, sim.factorizations);
        let t2 = Instant::now();
        sim.run()?;
        let t_cycle = t2.elapsed().as_secs_f64();
        let c = sim
            .cycle(0)
            .ok_or(continuum::Error::Solver("no cycle".into()))?;
        let its = sim.newton_total - n0;
        let facs = sim.factorizations - f0;
        println!(
            "{name}: static pre-equilibrium {t_eq:.2} s; one cycle ({steps} steps, {scheme:?}): {t_cycle:.1} s wall, {its} Newton iterations ({:.2} per step), {facs} tangents ({:.2} per step) -> {:.1} s per simulated second; solves {} LDL^T, {} LU",
            its as f64 / steps as f64,
            facs as f64 / steps as f64,
            t_cycle / 0.5,
            sim.model.solves.0,
            sim.model.solves.1
        );
        rows.push((
            name,
            t_cycle / 0.5,
            its,
            facs,
            c.work_specific,
            c.dissipation,
        ));
    }
    println!("| method | s per simulated second | Newton iterations per step | tangents per step | W* (J/kg) | W* rel. to first |");
    println!("|---|---|---|---|---|---|");
    let w0 = rows.first().map_or(f64::NAN, |r| r.4);
    for (name, sps, its, facs, w, _) in &rows {
        println!(
            "| {name} | {sps:.1} | {:.2} | {:.2} | {w:.10} | {:.2e} |",
            *its as f64 / steps as f64,
            *facs as f64 / steps as f64,
            (w - w0) / w0
        );
    }
    Ok(())
}
