//! Verification tests of the continuum model.
#![allow(clippy::needless_range_loop)]

use continuum::fem::{Model, StepData};
use continuum::material::{Materials, Yeoh};
use continuum::mesh::{Constraint, Geometry, Mesh, Region, Resolution};
use continuum::sim::{CycleResult, Protocol, Scheme, Simulation};

fn quick_model(alpha0: f64, scale: f64, order: usize, level: usize) -> Model {
    let g = Geometry::table_5_2(alpha0, scale);
    let mesh = Mesh::muscle(&g, Resolution::level(level), order).unwrap();
    Model::new(mesh, Materials::default()).unwrap()
}

/// The condensed element tangent (Q1-P0 and Q2-P1, with the fibre-velocity term) equals
/// the finite-difference derivative of the element force.
#[test]
fn element_tangent_matches_finite_differences() {
    for order in [1, 2] {
        let model = quick_model(20.0, 1.0, order, 1);
        let n = model.mesh.n_dofs();
        // A smooth, non-trivial displacement field.
        let mut u = vec![0.0; n];
        for (k, x) in model.mesh.nodes.iter().enumerate() {
            u[3 * k] = 0.01 * x[0] + 0.004 * (30.0 * x[2]).sin();
            u[3 * k + 1] = -0.006 * x[1] + 0.002 * (20.0 * x[0]).cos();
            u[3 * k + 2] = 0.003 * x[0] - 0.01 * x[2];
        }
        let lam = vec![0.995; model.nq * model.mesh.elements.len()];
        let step = StepData {
            activation: 0.8,
            inv_dt: 100.0,
            lambda_prev: &lam,
        };
        // One muscle element and one aponeurosis element.
        for e in [0usize, model.mesh.elements.len() / 2] {
            let (_, k) = model.element(e, &u, &step, true, None).unwrap();
            let el = &model.mesh.elements[e];
            let dofs: Vec<usize> = el
                .nodes
                .iter()
                .flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2])
                .collect();
            let nde = dofs.len();
            let kmax = k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let h = 1e-8;
            let mut worst = 0.0f64;
            for (j, &d) in dofs.iter().enumerate() {
                let mut up = u.clone();
                up[d] += h;
                let mut um = u.clone();
                um[d] -= h;
                let (fp, _) = model.element(e, &up, &step, false, None).unwrap();
                let (fm, _) = model.element(e, &um, &step, false, None).unwrap();
                for i in 0..nde {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    worst = worst.max((fd - k[i * nde + j]).abs() / kmax);
                }
            }
            assert!(
                worst < 1e-6,
                "order {order} element {e} ({:?}): tangent error {worst:.2e}",
                el.region
            );
        }
    }
}

/// Zero activation, no end motion: the pre-equilibrated state stays at rest.
#[test]
fn rest_state_stays_at_rest() {
    for scheme in [
        Scheme::BackwardEuler,
        Scheme::AVERAGE_ACCELERATION,
        Scheme::Bdf2,
    ] {
        let model = quick_model(20.0, 1.0, 1, 1);
        let mut p = Protocol::chapter5(0.0, 0.0);
        p.steps_per_cycle = 20;
        p.cycles = 1;
        let mut sim = Simulation::new(model, scheme, p).unwrap();
        let u0 = sim.u.clone();
        sim.run().unwrap();
        let du = sim
            .u
            .iter()
            .zip(&u0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let vmax = sim.v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let umax = u0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        println!(
            "{scheme:?}: prestress displacement {umax:.3e} m, drift {du:.3e} m, v {vmax:.3e} m/s"
        );
        assert!(
            umax > 1e-7,
            "the fibre prestress must deform the reference state"
        );
        assert!(du < 1e-9 * umax.max(1e-6) + 1e-12, "drift {du:.3e}");
        assert!(vmax < 1e-9, "velocity {vmax:.3e}");
        let f: Vec<f64> = sim.records.iter().map(|r| r.force).collect();
        assert!(f
            .iter()
            .all(|x| (x - f[0]).abs() < 1e-6 * f[0].abs().max(1.0)));
    }
}

/// Smoke: one quick active cycle gives positive net work.
#[test]
fn quick_cycle_does_positive_work() {
    let model = quick_model(20.0, 1.0, 1, 1);
    let mut p = Protocol::chapter5(0.05, 1.0);
    p.cycles = 1;
    let mut sim = Simulation::new(model, Scheme::BackwardEuler, p).unwrap();
    sim.run().unwrap();
    let c = sim.cycle(0).unwrap();
    println!("{c:#?}");
    for r in sim.records.iter().step_by(5) {
        println!(
            "t {:.3} l {:.5} F {:9.3} a {:.3} lam {:.4} pen {:.2} newton {}",
            r.t, r.length, r.force, r.activation, r.fibre_stretch, r.pennation_deg, r.newton
        );
    }
    assert!(c.work_specific > 0.0);
}

fn block_sim(
    order: usize,
    n: usize,
    size: f64,
    region: Region,
    fibre: [f64; 3],
    constraints: Vec<Constraint>,
    mesh: Option<Mesh>,
) -> Simulation {
    let mut mesh = mesh.unwrap_or_else(|| Mesh::block([size; 3], [n; 3], order, region, fibre));
    mesh.constraints = constraints;
    let model = Model::new(mesh, Materials::default()).unwrap();
    let mut p = Protocol::chapter5(0.0, 0.0);
    p.cycles = 0;
    // Full Newton: its last, quadratically convergent iterate puts the solver error far below
    // the discretisation errors these block tests measure (1e-11 m); modified Newton stops
    // just inside the residual tolerance.
    let newton = continuum::sim::NewtonOptions {
        method: continuum::sim::NewtonMethod::Full,
        ..Default::default()
    };
    Simulation::with_newton(model, Scheme::QuasiStatic, p, newton).unwrap()
}

/// Patch test: a homogeneous deformation imposed on the boundary of a block with distorted
/// interior nodes (Q1) / a uniform Q2 block is reproduced exactly inside, with fibres.
#[test]
fn patch_test_reproduces_homogeneous_deformation() {
    let f0 = [
        [1.06, 0.02, -0.01],
        [0.015, 0.97, 0.03],
        [-0.02, 0.01, 0.99],
    ];
    let size = 0.02;
    for order in [1, 2] {
        let mut mesh = Mesh::block([size; 3], [3; 3], order, Region::Muscle, [0.8, 0.0, 0.6]);
        let on_boundary = |x: &[f64; 3]| {
            x.iter()
                .any(|&c| c.abs() < 1e-12 || (c - size).abs() < 1e-12)
        };
        if order == 1 {
            // Distort the interior nodes.
            for (k, x) in mesh.nodes.iter_mut().enumerate() {
                if !on_boundary(x) {
                    let d = 0.12 * size / 3.0;
                    x[0] += d * ((k % 3) as f64 - 1.0);
                    x[1] -= 0.7 * d * ((k % 2) as f64 - 0.5);
                    x[2] += 0.5 * d;
                }
            }
        }
        let affine = |x: &[f64; 3], i: usize| (0..3).map(|j| f0[i][j] * x[j]).sum::<f64>() - x[i];
        let mut cons = Vec::new();
        for (k, x) in mesh.nodes.iter().enumerate() {
            if on_boundary(x) {
                for i in 0..3 {
                    cons.push(Constraint {
                        dof: 3 * k + i,
                        base: affine(x, i),
                        motion: 0.0,
                    });
                }
            }
        }
        let nodes = mesh.nodes.clone();
        let sim = block_sim(
            order,
            3,
            size,
            Region::Muscle,
            [0.8, 0.0, 0.6],
            cons,
            Some(mesh),
        );
        let mut err = 0.0f64;
        for (k, x) in nodes.iter().enumerate() {
            for i in 0..3 {
                err = err.max((sim.u[3 * k + i] - affine(x, i)).abs());
            }
        }
        println!("Q{order} patch test: max nodal error {err:.3e} m");
        assert!(err < 1e-11, "Q{order}: patch test error {err:.3e} m");
    }
}

/// Analytic uniaxial tension of a compressible Yeoh block (three-field energy with
/// `Psi_vol`): lateral stretch from `tau_yy = 0`, nominal stress `tau_xx / lambda`.
fn yeoh_uniaxial(y: &Yeoh, sigma0: f64, kappa: f64, lam: f64) -> f64 {
    let tau = |t: f64| -> (f64, f64) {
        let j = lam * t * t;
        let jm = j.powf(-2.0 / 3.0);
        let i1 = jm * (lam * lam + 2.0 * t * t);
        let d1 = sigma0 * y.eval(i1).1;
        let p = 0.5 * kappa * (j - 1.0 / j);
        (
            2.0 * d1 * (jm * lam * lam - i1 / 3.0) + j * p,
            2.0 * d1 * (jm * t * t - i1 / 3.0) + j * p,
        )
    };
    // tau_yy(t) increases with t: bisection.
    let (mut lo, mut hi) = (0.5 / lam.sqrt(), 1.5 / lam.sqrt());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tau(mid).1 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    tau(0.5 * (lo + hi)).0 / lam
}

#[test]
fn uniaxial_yeoh_block_matches_analytic() {
    let size = 0.01;
    let mat = Materials::default();
    for (region, yeoh) in [
        (Region::Muscle, Yeoh::MUSCLE),
        (Region::Aponeurosis, Yeoh::APONEUROSIS),
    ] {
        for order in [1, 2] {
            let mesh = Mesh::block([size; 3], [2; 3], order, region, [0.0; 3]);
            let mut cons = Vec::new();
            let mut fdofs = Vec::new();
            for (k, x) in mesh.nodes.iter().enumerate() {
                for i in 0..3 {
                    if x[i].abs() < 1e-12 {
                        cons.push(Constraint {
                            dof: 3 * k + i,
                            base: 0.0,
                            motion: 0.0,
                        });
                    }
                }
                if (x[0] - size).abs() < 1e-12 {
                    cons.push(Constraint {
                        dof: 3 * k,
                        base: 0.0,
                        motion: 1.0,
                    });
                    fdofs.push(3 * k);
                }
            }
            let mut mesh = mesh;
            mesh.force_dofs = fdofs.clone();
            let mut sim = block_sim(order, 2, size, region, [0.0; 3], cons, Some(mesh));
            for lam in [1.05, 1.1, 1.2] {
                let steps = 4;
                let m0 = sim.u[fdofs[0]];
                for k in 1..=steps {
                    let m = m0 + ((lam - 1.0) * size - m0) * k as f64 / steps as f64;
                    sim.static_solve(0.0, m, 1).unwrap();
                }
                let f = sim.reaction_force();
                let exact = yeoh_uniaxial(&yeoh, mat.sigma0, mat.kappa, lam) * size * size;
                println!("{region:?} Q{order} lambda {lam}: F = {f:.6e} N, analytic {exact:.6e} N");
                assert!(
                    (f - exact).abs() < 1e-6 * exact.abs(),
                    "{region:?} Q{order} lambda {lam}: {f} vs {exact}"
                );
            }
        }
    }
}

/// Mesh convergence of the isometric (a = 1, l = l0) end force; Q1-P0 converges towards
/// the Q2-P1 answer.
#[test]
fn end_force_converges_with_mesh_refinement() {
    let run = |order: usize, level: usize| {
        let model = quick_model(20.0, 1.0, order, level);
        let n = model.mesh.n_dofs();
        let mut sim =
            Simulation::new(model, Scheme::QuasiStatic, Protocol::chapter5(0.0, 1.0)).unwrap();
        sim.static_solve(1.0, 0.0, 8).unwrap();
        (n, sim.reaction_force())
    };
    let q2: Vec<(usize, f64)> = (1..=2).map(|l| run(2, l)).collect();
    let q1: Vec<(usize, f64)> = (1..=3).map(|l| run(1, l)).collect();
    let best = q2[1].1;
    for (l, (n, f)) in q2.iter().enumerate() {
        println!("Q2 level {} ({n} dofs): F = {f:.4} N", l + 1);
    }
    for (l, (n, f)) in q1.iter().enumerate() {
        println!(
            "Q1 level {} ({n} dofs): F = {f:.4} N ({:+.2} % vs Q2 level 2)",
            l + 1,
            100.0 * (f / best - 1.0)
        );
    }
    let e: Vec<f64> = q1.iter().map(|x| (x.1 - best).abs()).collect();
    assert!(e[1] < e[0] && e[2] < e[1], "Q1 errors must decrease: {e:?}");
    assert!(
        (q2[1].1 - q2[0].1).abs() < 0.03 * best.abs(),
        "Q2 levels 1 and 2 differ: {q2:?}"
    );
    assert!(
        best > 100.0,
        "isometric force should be hundreds of N: {best}"
    );
}

/// Energy balance over a cycle: external work = change in elastic + kinetic + active fibre
/// energy + numerical dissipation. The dissipation is reported and must vanish as dt -> 0
/// (second order for average-acceleration Newmark, first order for backward Euler).
#[test]
fn energy_balance_over_a_cycle() {
    for scheme in [
        Scheme::AVERAGE_ACCELERATION,
        Scheme::BackwardEuler,
        Scheme::Bdf2,
    ] {
        let mut d = Vec::new();
        let mut w = Vec::new();
        for steps in [50, 100, 200] {
            let model = quick_model(20.0, 2.5, 1, 1);
            let mut p = Protocol::chapter5(0.05, 1.0);
            p.cycles = 1;
            p.steps_per_cycle = steps;
            let mut sim = Simulation::new(model, scheme, p).unwrap();
            sim.run().unwrap();
            let c = sim.cycle(0).unwrap();
            let de = c.energy_change;
            println!(
                "{scheme:?} {steps} steps: W_ext {:.5} J = dU {:.5} + dK {:.2e} + dPsi_act {:.5} + D {:.5} J (BE kinetic part {:.2e}); W = {:.5} J",
                c.external_work,
                de.elastic(),
                de.kinetic,
                de.muscle_active,
                c.dissipation,
                c.be_kinetic_dissipation,
                c.work
            );
            d.push(c.dissipation / c.external_work.abs());
            w.push(c.work_specific);
        }
        let (r1, r2) = (d[0] / d[1], d[1] / d[2]);
        // Convergence order of W* itself: ratio of successive differences (2 = first order,
        // 4 = second order).
        let rw = (w[0] - w[1]) / (w[1] - w[2]);
        println!(
            "{scheme:?}: relative dissipation {d:?}, ratios {r1:.2} {r2:.2}; W* {w:?}, difference ratio {rw:.2}"
        );
        match scheme {
            Scheme::BackwardEuler => assert!(r1 > 1.6 && r2 > 1.6, "first order: {d:?}"),
            // Second order in the inertia, but W* converges at first order for every scheme
            // (the fibre rate is the lab's backward difference over the step; Newmark's
            // ratio is 2.6): successive differences still shrink. Its dissipation (damping of
            // the resolved motion plus the trapezoidal work quadrature) is a tenth of
            // backward Euler's or less at every step.
            Scheme::Bdf2 => assert!(
                rw > 1.8 && d.iter().all(|&x| x > 0.0 && x < 0.01),
                "BDF2: {d:?}, W* {w:?}"
            ),
            // Trapezoidal in the potentials; the fibre rate is a backward difference, so the
            // observed order lies between 1 and 2. Already < 0.1 % of the work at dt = 0.01 s.
            _ => assert!(r1 > 1.6 && r2 > 1.6 && d[0].abs() < 1e-3, "Newmark: {d:?}"),
        }
    }
}

/// Without inertia the model is exactly scale invariant in W* and the energy densities.
#[test]
fn quasi_static_runs_are_scale_invariant() {
    let run = |scale: f64| {
        let model = quick_model(25.0, scale, 1, 1);
        let mut p = Protocol::chapter5(0.05, 1.0);
        p.cycles = 1;
        let mut sim = Simulation::new(model, Scheme::QuasiStatic, p).unwrap();
        sim.run().unwrap();
        sim.cycle(0).unwrap()
    };
    let (a, b) = (run(1.0), run(3.5));
    println!("W* {} vs {}", a.work_specific, b.work_specific);
    assert!((a.work_specific / b.work_specific - 1.0).abs() < 1e-6);
    let (ea, eb) = (a.mean_energy_density, b.mean_energy_density);
    for (x, y) in [
        (ea.muscle_base, eb.muscle_base),
        (ea.aponeurosis, eb.aponeurosis),
        (ea.muscle_active, eb.muscle_active),
    ] {
        assert!((x / y - 1.0).abs() < 1e-6, "{x} vs {y}");
    }
    assert_eq!(a.mean_energy_density.kinetic, 0.0);
}

/// With inertia, W* falls with scale (the mass effect), on the quick mesh.
#[test]
fn dynamic_work_falls_with_scale() {
    let run = |scale: f64| {
        let model = quick_model(20.0, scale, 1, 1);
        let mut p = Protocol::chapter5(0.05, 1.0);
        p.cycles = 1;
        let mut sim = Simulation::new(model, Scheme::BackwardEuler, p).unwrap();
        sim.run().unwrap();
        sim.cycle(0).unwrap()
    };
    let w: Vec<CycleResult> = [1.0, 2.5, 3.5].iter().map(|&s| run(s)).collect();
    for (s, c) in [1.0, 2.5, 3.5].iter().zip(&w) {
        println!(
            "s {s}: W* {:.4} J/kg, mean kinetic density {:.3e} J/m3",
            c.work_specific, c.mean_energy_density.kinetic
        );
    }
    assert!(w[1].work_specific < w[0].work_specific && w[2].work_specific < w[1].work_specific);
    assert!(w[1].mean_energy_density.kinetic > w[0].mean_energy_density.kinetic);
    assert!(w[2].mean_energy_density.kinetic > w[1].mean_energy_density.kinetic);
}

/// Modified Newton (one tangent per step, refreshed when the residual stops contracting)
/// converges to the same steps as full Newton: W* of a Q2 level-1 cycle agrees to 1e-6
/// relative (backward Euler at s = 1 and 3.5, BDF2) with fewer tangents; and a state
/// restored from a snapshot continues bit-identically (the factorisation is a per-step cache).
#[test]
fn modified_newton_matches_full_newton() {
    use continuum::sim::{NewtonMethod, NewtonOptions};
    for (scheme, scale) in [
        (Scheme::BackwardEuler, 1.0),
        (Scheme::BackwardEuler, 3.5),
        (Scheme::Bdf2, 1.0),
    ] {
        let mut p = Protocol::chapter5(0.05, 1.0);
        p.cycles = 1;
        let mut w = Vec::new();
        let mut tangents = Vec::new();
        for method in [NewtonMethod::Full, NewtonOptions::MODIFIED] {
            let newton = NewtonOptions {
                method,
                ..Default::default()
            };
            let model = quick_model(20.0, scale, 2, 1);
            let mut sim = Simulation::with_newton(model, scheme, p, newton).unwrap();
            sim.run().unwrap();
            w.push(sim.cycle(0).unwrap().work_specific);
            tangents.push(sim.factorizations);
        }
        let rel = ((w[1] - w[0]) / w[0]).abs();
        assert!(
            rel < 1e-6,
            "{scheme:?}, s = {scale}: W* full {} vs modified {} (rel {rel:e})",
            w[0],
            w[1]
        );
        assert!(
            tangents[1] * 2 < tangents[0],
            "{scheme:?}: tangents full {} vs modified {}",
            tangents[0],
            tangents[1]
        );
    }
    // Snapshot and restore mid-cycle: the continuation is bit-identical.
    let mut p = Protocol::chapter5(0.05, 1.0);
    p.cycles = 1;
    let mut sim = Simulation::new(quick_model(20.0, 1.0, 2, 1), Scheme::BackwardEuler, p).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let st = sim.state();
    let mut other = sim.clone();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let mut fresh =
        Simulation::new(quick_model(20.0, 1.0, 2, 1), Scheme::BackwardEuler, p).unwrap();
    fresh.set_state(&st).unwrap();
    for _ in 0..10 {
        other.step().unwrap();
        fresh.step().unwrap();
    }
    assert_eq!(sim.u, other.u);
    assert_eq!(sim.u, fresh.u);
    assert_eq!(sim.reaction_force(), fresh.reaction_force());
}
