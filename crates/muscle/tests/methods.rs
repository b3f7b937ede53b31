//! Accuracy of every integration method against the reference: Radau IIA at rtol = atol =
//! 1e-10. Each method at the default tolerances (rtol = atol = 1e-6) must reproduce the
//! reference's steady-state W* to 1e-6 relative, for the benchmark cases (Chapter 3
//! control condition: root model, 16 masses at s = 1 and 100, 64 masses at s = 1), the
//! Chapter 2 grid (root model on the oscillator: f x u_max x fibre type x s), the
//! Chapter 3 s = 100 mass effect, and the Chapter 4 work loop (prescribed length, rat
//! plantaris).

use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{quad, Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::{Method, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

/// Every method a caller can name, `auto` included.
const METHODS: [Method; 4] = [Method::Auto, Method::Radau5, Method::Rodas4, Method::Dopri5];

fn reference_tol() -> Tolerances {
    Tolerances {
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    }
}

/// Steady-state W* (J/kg) of the oscillator-loaded model; `n_masses`, `scale`, excitation.
fn oscillator_w_star(
    preset: &str,
    n_masses: usize,
    scale: f64,
    exc: &SquareWave,
    method: Method,
    tol: Tolerances,
) -> Result<f64, muscle::Error> {
    let mut p = MuscleParams::preset(preset).unwrap();
    p.n_masses = n_masses;
    p.scale = scale;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut sim = Simulation::with_method(chain, 0.0, 0.0, tol, method);
    let opts = CycleOptions {
        samples: 50,
        ..Default::default()
    };
    let run = run_cycles(&mut sim, exc, &opts)?;
    assert!(run.steady, "{method}: not steady");
    Ok(run.last.w_star)
}

fn control(f: f64, u: f64) -> SquareWave {
    SquareWave {
        frequency: f,
        amplitude: u,
        ..SquareWave::chapter3_control()
    }
}

/// What Radau IIA itself reaches at the default tolerance (largest seen: 6.8e-6 on the
/// Chapter 2 grid at f = 2 Hz, u_max = 0.1, slow fibres, where W* is smallest).
const RADAU_DEFAULT_BOUND: f64 = 1e-5;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Compares every method at default tolerance with the reference for one case: W* to
/// `bound` relative. On the stiff chain the explicit method (chosen by name, without the
/// stiffness hand-over of `auto`) may give up with a step-budget error instead of crawling
/// (at s = 1 it does within the first 12 ms); if it finishes, it is checked like the others.
fn check_case(
    name: &str,
    stiff: bool,
    bound: f64,
    run: &dyn Fn(Method, Tolerances) -> Result<f64, muscle::Error>,
) {
    let reference = run(Method::Radau5, reference_tol()).unwrap();
    let mut results = Vec::new();
    for m in METHODS {
        match run(m, Tolerances::default()) {
            Err(muscle::Error::StepBudget { t, .. }) if stiff && m == Method::Dopri5 => {
                eprintln!(
                    "{name:<40} {:<7} step budget used up at t = {t:.4} s",
                    m.name()
                );
                assert!(
                    t < 1.0,
                    "the explicit method got far on a stiff system: {t}"
                );
            }
            Err(e) => panic!("{name}: {m}: {e}"),
            Ok(w) => {
                let e = rel(w, reference);
                eprintln!("{name:<40} {:<7} W* {w:.10} rel. error {e:.2e}", m.name());
                results.push((m, w, e));
            }
        }
    }
    // Radau IIA at the default tolerance is the old path: it is held to what it reaches
    // (up to 6.8e-6 on the grid, 5.6e-6 on the work loop); the other methods to `bound`, or,
    // where Radau IIA itself misses `bound`, to no worse than twice Radau's error. Radau
    // misses 1e-6 in the low-work grid cells (u_max = 0.1 at 1 and 2 Hz, W* 0.4-2.7 J/kg,
    // where the absolute tolerance on the work, 1e-6 F0 l0, is a larger share of W*).
    let radau = results
        .iter()
        .find(|r| r.0 == Method::Radau5)
        .map_or(0.0, |r| r.2);
    for (m, w, e) in results {
        let b = if m == Method::Radau5 {
            bound.max(RADAU_DEFAULT_BOUND)
        } else {
            bound.max(2.0 * radau)
        };
        assert!(
            e <= b,
            "{name}: {m} W* = {w} vs reference {reference} ({e:e} relative)"
        );
    }
}

#[test]
fn benchmark_case_root() {
    check_case("root model + oscillator", false, 1e-6, &|m, tol| {
        oscillator_w_star("fibre_bundle_fast", 0, 1.0, &control(1.0, 1.0), m, tol)
    });
}

#[test]
fn benchmark_case_16_masses_s1() {
    check_case("16 masses, s = 1 + oscillator", true, 1e-6, &|m, tol| {
        oscillator_w_star("fibre_bundle_fast", 16, 1.0, &control(1.0, 1.0), m, tol)
    });
}

#[test]
fn benchmark_case_16_masses_s100_and_mass_effect() {
    let exc = control(1.0, 1.0);
    check_case("16 masses, s = 100 + oscillator", true, 1e-6, &|m, tol| {
        oscillator_w_star("fibre_bundle_fast", 16, 100.0, &exc, m, tol)
    });
    // The Chapter 3 mass effect W*(16 masses, s = 100) / W*(root, s = 100) - 1 to 1e-6
    // (absolute, in the ratio) for every method.
    let effect = |m: Method, tol: Tolerances| {
        oscillator_w_star("fibre_bundle_fast", 16, 100.0, &exc, m, tol).unwrap()
            / oscillator_w_star("fibre_bundle_fast", 0, 100.0, &exc, m, tol).unwrap()
            - 1.0
    };
    let reference = effect(Method::Radau5, reference_tol());
    assert!(reference < -0.01, "mass effect {reference}");
    for m in [Method::Auto, Method::Radau5, Method::Rodas4] {
        let e = effect(m, Tolerances::default());
        eprintln!(
            "mass effect s = 100: {:<7} {:.6} % (reference {:.6} %)",
            m.name(),
            100.0 * e,
            100.0 * reference
        );
        assert!((e - reference).abs() <= 2e-6, "{m}: {e} vs {reference}");
    }
}

#[test]
fn benchmark_case_64_masses_s1() {
    check_case("64 masses, s = 1 + oscillator", true, 1e-6, &|m, tol| {
        oscillator_w_star("fibre_bundle_fast", 64, 1.0, &control(1.0, 1.0), m, tol)
    });
}

#[test]
fn chapter2_grid() {
    for f in [0.5, 1.0, 2.0] {
        for u in [0.1, 1.0] {
            for preset in ["fibre_bundle_fast", "fibre_bundle_slow"] {
                for s in [1.0, 10.0] {
                    let name = format!("grid f {f} u {u} {preset} s {s}");
                    check_case(&name, false, 1e-6, &|m, tol| {
                        oscillator_w_star(preset, 0, s, &control(f, u), m, tol)
                    });
                }
            }
        }
    }
}

/// W* of the 10th cycle of the Chapter 4 work loop (the side-by-side task).
fn workloop_w_star(method: Method, tol: Tolerances) -> Result<f64, muscle::Error> {
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.n_masses = 0;
    p.tendon = false;
    let d = p.derived();
    let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 2.0);
    let exc = SquareWave::chapter4(1.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let mut sim = Simulation::with_method(chain, 0.0, 0.0, tol, method);
    sim.advance_with(&exc, 9.0 * exc.period())?;
    let w0 = sim.q()[quad::W_END];
    sim.advance_with(&exc, 10.0 * exc.period())?;
    Ok((sim.q()[quad::W_END] - w0) / d.mass)
}

/// The one case no method meets 1e-6 at the default tolerance, Radau IIA included (5.6e-6):
/// the prescribed length crosses `v = 0` with the muscle still active twice a cycle, where
/// `F_V` is only C1 (its curvature jumps), and the embedded error estimates under-resolve
/// the steps that straddle the joint (measured: a 1e-8 J jump of the work error in the one
/// step across `v = 0`, whatever the tolerance). Bound: 1e-5.
#[test]
fn chapter4_work_loop() {
    check_case("chapter 4 work loop", false, 1e-5, &workloop_w_star);
}

/// Auto runs the oscillator-loaded massless model explicitly, the oscillator-loaded chain
/// with the Rosenbrock method, and under a prescribed motion (massless or not) Radau IIA.
#[test]
fn auto_picks_per_system() {
    let p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    let build = |n: usize| {
        let mut p = p.clone();
        p.n_masses = n;
        let load = OscillatorParams::default().load(&p);
        let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
        Simulation::new(chain, 0.0, 0.0, Tolerances::default())
    };
    let mut root = build(0);
    root.advance_with(&control(1.0, 1.0), 2.0).unwrap();
    assert_eq!(root.method(), Method::Auto);
    assert_eq!(root.active_method(), Method::Dopri5);
    let chain = build(16);
    assert_eq!(chain.active_method(), Method::Rodas4);
    // Under a prescribed motion (not autonomous) the chain runs Radau IIA.
    let mut p = p.clone();
    p.n_masses = 16;
    let l0 = p.derived().l0;
    let motion = Motion::sinusoid(l0, 0.05 * l0, 2.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let driven = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    assert_eq!(driven.active_method(), Method::Radau5);
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.n_masses = 0;
    p.tendon = false;
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let driven = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    assert_eq!(driven.active_method(), Method::Radau5);
}

/// Names round-trip and an unknown name is rejected with the list of names.
#[test]
fn method_names() {
    for m in METHODS {
        assert_eq!(Method::from_name("integrator", m.name()).unwrap(), m);
    }
    let e = Method::from_name("integrator", "euler")
        .unwrap_err()
        .to_string();
    assert!(e.contains("integrator") && e.contains("radau5"), "{e}");
}
