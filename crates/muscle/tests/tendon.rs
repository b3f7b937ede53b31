//! The series tendon (spec section 6): validation, the tendon element itself, the
//! energy balance with a tendon, and the Chapter 6 sinusoidal cycle at s = 10 with k_t = 1.

use muscle::analysis::{run_cycles, CycleOptions, CycleRun};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::curves::MuscleCurves;
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

/// Chapter 6 motor cycle: square wave at 1 Hz, D = 0.46, u_max = 1, phase -2.6 %.
fn chapter6_exc() -> SquareWave {
    SquareWave {
        frequency: 1.0,
        duty: 0.46,
        amplitude: 1.0,
        phase: -0.026,
    }
}

fn chapter6_params(scale: f64, tendon: bool) -> MuscleParams {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.n_masses = 16;
    p.damping = 0.08;
    p.scale = scale;
    p.tendon = tendon;
    p.tendon_stiffness_factor = 1.0;
    p
}

/// The end length: the MTU length `l0 + l_ts` with a tendon, `l0` without; +-10 % at 1 Hz.
fn chapter6_run(p: MuscleParams, samples: usize) -> (Simulation, CycleRun) {
    let d = p.derived();
    let mean = if p.tendon {
        d.l0 + d.tendon_slack
    } else {
        d.l0
    };
    let motion = Motion::sinusoid(mean, 0.1 * mean, 1.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let y0 = chain.initial_state(0.0, 0.0);
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    assert_eq!(sim.y().len(), y0.len());
    let opts = CycleOptions {
        samples,
        ..Default::default()
    };
    let run = run_cycles(&mut sim, &chapter6_exc(), &opts).unwrap();
    (sim, run)
}

fn balance_residual(run: &CycleRun) -> f64 {
    let l = &run.last;
    l.ce_work - (l.work + l.d_kinetic + l.d_elastic + l.dissipated)
}

#[test]
fn tendon_input_is_validated_naming_the_fields() {
    let mut p = chapter6_params(1.0, true);
    let motion = Motion::Constant(0.04);
    p.tendon_stiffness_factor = -1.0;
    let e = Chain::new(p.clone(), EndCondition::Prescribed(motion), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("tendon_stiffness_factor"), "{e}");
    p.tendon_stiffness_factor = 1.0;
    for bad in [0.0, -0.01, f64::NAN] {
        p.tendon_slack_length = bad;
        let e = Chain::new(p.clone(), EndCondition::Prescribed(motion), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("tendon_slack_length"), "{e}");
    }
    p.tendon_slack_length = 0.02;
    // The massless muscle with a tendon is rejected, naming both switches.
    p.n_masses = 0;
    let e = Chain::new(p.clone(), EndCondition::Prescribed(motion), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("tendon") && e.contains("n_masses"), "{e}");
    // A tendon needs a prescribed MTU end.
    p.n_masses = 4;
    let load = OscillatorParams::default().load(&p);
    let e = Chain::new(p.clone(), EndCondition::Load(load), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("tendon") && e.contains("prescribed"), "{e}");
    assert!(Chain::new(p, EndCondition::Prescribed(motion), None).is_ok());
}

/// `F_T = 0` while slack, `F_T(l_ts (1 + 0.049 / k_t)) = F0`, and `dU_T / dl_t = F_T`.
#[test]
fn tendon_force_and_energy_are_consistent() {
    let curves = MuscleCurves::default();
    for k_t in [0.5, 1.0, 2.0] {
        let mut p = chapter6_params(10.0, true);
        p.tendon_stiffness_factor = k_t;
        let chain = Chain::new(p, EndCondition::Prescribed(Motion::Constant(0.4)), None).unwrap();
        let td = *chain.tendon().unwrap();
        let lts = td.slack_length;
        assert!((lts - 0.2).abs() < 1e-12, "l_ts scales with s: {lts}");
        assert_eq!(td.eval(&curves, 0.9 * lts).force, 0.0);
        assert_eq!(td.elastic_energy(&curves, 0.9 * lts), 0.0);
        let f = td.eval(&curves, lts * (1.0 + 0.049 / k_t)).force;
        assert!(
            (f / td.f0 - 1.0).abs() < 2e-3,
            "k_t {k_t}: F_T/F0 = {}",
            f / td.f0
        );
        for e in [0.005, 0.02, 0.03, 0.06] {
            let lt = lts * (1.0 + e / k_t);
            let h = 1e-7 * lts;
            let du = (td.elastic_energy(&curves, lt + h) - td.elastic_energy(&curves, lt - h))
                / (2.0 * h);
            let ft = td.eval(&curves, lt);
            assert!(
                (du - ft.force).abs() <= 1e-6 * td.f0,
                "dU/dl {du} vs F_T {}",
                ft.force
            );
            let dk = (td.eval(&curves, lt + h).force - td.eval(&curves, lt - h).force) / (2.0 * h);
            assert!((dk - ft.stiffness).abs() <= 1e-5 * ft.stiffness.abs().max(td.f0 / lts));
        }
    }
}

/// Chapter 6 with a tendon: with k_t = 1 at s = 10, MTU work differs from the no-tendon case,
/// the tendon stores energy and returns it within the cycle, and the balance closes.
#[test]
fn chapter6_cycle_with_tendon() {
    let (_, with) = chapter6_run(chapter6_params(10.0, true), 400);
    let (_, without) = chapter6_run(chapter6_params(10.0, false), 0);
    let (w_t, w_0) = (with.last.work, without.last.work);
    let l = &with.last;
    eprintln!(
        "s = 10, k_t = 1: W_MTU {w_t:e} J ({} cycles) vs no tendon {w_0:e} J; W_CE {:e}, D {:e}",
        with.cycles, l.ce_work, l.dissipated
    );
    assert!(
        (w_t - w_0).abs() > 0.02 * w_0.abs(),
        "MTU work {w_t:e} should differ from the no-tendon work {w_0:e}"
    );
    // Energy stored in the tendon and returned within the cycle.
    let u_t: Vec<f64> = with.trace.iter().map(|o| o.tendon_energy).collect();
    let u_max = u_t.iter().copied().fold(0.0, f64::max);
    let u_min = u_t.iter().copied().fold(f64::INFINITY, f64::min);
    let (u_start, u_end) = (u_t[0], *u_t.last().unwrap());
    let stored: f64 = u_t.windows(2).map(|w| (w[1] - w[0]).max(0.0)).sum();
    let returned: f64 = u_t.windows(2).map(|w| (w[0] - w[1]).max(0.0)).sum();
    eprintln!(
        "U_T: start {u_start:e}, max {u_max:e}, min {u_min:e}, end {u_end:e} J; \
         stored {stored:e}, returned {returned:e} J over the cycle"
    );
    assert!(
        u_max > 0.01 * l.ce_work.abs(),
        "peak tendon energy {u_max:e}"
    );
    assert!(
        (stored - returned).abs() < 1e-3 * stored,
        "{stored:e} vs {returned:e}"
    );
    assert!(
        u_max - u_min > 0.9 * u_max,
        "the tendon must release its energy"
    );
    assert!((u_end - u_start).abs() < 1e-4 * u_max, "U_T periodic");
    // Length outputs are consistent: MTU = muscle + tendon.
    assert!(with.trace[0].tendon_length > 0.0);
    for o in &with.trace {
        assert!((o.length - o.muscle_length - o.tendon_length).abs() < 1e-12);
        assert!((o.elastic - o.tendon_energy) >= 0.0);
    }
    let resid = balance_residual(&with);
    eprintln!(
        "balance residual {resid:e} (work {w_t:e}, dK {:e}, dU {:e})",
        l.d_kinetic, l.d_elastic
    );
    assert!(resid.abs() <= 1e-6 * w_t.abs().max(u_max));
}

/// The balance `W_CE = W_end + dK + dU + D` with a tendon over a first, non-steady cycle.
#[test]
fn energy_balance_with_tendon_first_cycle() {
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.n_masses = 8;
    p.scale = 5.0;
    p.damping = 0.08;
    p.tendon = true;
    p.tendon_stiffness_factor = 2.0;
    let d = p.derived();
    let mean = d.l0 + d.tendon_slack;
    let motion = Motion::sinusoid(mean, 0.08 * mean, 2.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter4(1.0);
    let opts = CycleOptions::single_cycle();
    let run = run_cycles(&mut sim, &exc, &opts).unwrap();
    let l = &run.last;
    let resid = balance_residual(&run);
    eprintln!(
        "first cycle: W_CE {:e}, W {:e}, dK {:e}, dU {:e}, D {:e}, residual {resid:e}",
        l.ce_work, l.work, l.d_kinetic, l.d_elastic, l.dissipated
    );
    assert!(l.d_elastic.abs() > 0.0 && l.dissipated > 0.0);
    assert!(resid.abs() <= 1e-6 * l.work.abs().max(l.ce_work.abs()));
}
