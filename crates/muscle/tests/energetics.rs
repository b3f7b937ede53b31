//! Metabolic energy integrated along simulations: the cumulative energies are the
//! integrals of the reported rates, the segment sum reduces to the whole-muscle evaluation,
//! the net mechanical power integrates to the work at the end, and the Chapter 6 result:
//! with mass (s = 100) the efficiency `eta_abs` of the sinusoidal motor cycle is lower than
//! massless under all six cost models.

use muscle::analysis::{run_cycles, CycleOptions, CycleRun};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::metabolics::{CostModel, MetabolicOptions};
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

/// The Chapter 6 sinusoidal motor cycle (spec section 9): 1 Hz, +-10 % strain about `l0`,
/// excitation on for `D` of the cycle from 2.6 % of the cycle before shortening,
/// `u_max = 1`, fast fibres, `d = 0.08`.
fn chapter6_sinusoid(n_masses: usize, scale: f64, duty: f64) -> (Simulation, SquareWave) {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.n_masses = n_masses;
    p.scale = scale;
    p.damping = 0.08;
    let d = p.derived();
    let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 1.0);
    let mut chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    chain.enable_metabolics(MetabolicOptions::default());
    let sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave {
        frequency: 1.0,
        duty,
        amplitude: 1.0,
        phase: -0.026,
    };
    (sim, exc)
}

fn steady(n_masses: usize, scale: f64) -> (Simulation, SquareWave, CycleRun) {
    let (mut sim, exc) = chapter6_sinusoid(n_masses, scale, 0.46);
    let run = run_cycles(&mut sim, &exc, &CycleOptions::default()).unwrap();
    assert!(run.steady);
    (sim, exc, run)
}

/// Over one steady cycle, the quadrature of each model's `E` and `E_abs` equals the
/// trapezoidal integral of the rates sampled along the trajectory, and the sampled net
/// power `Wdot = sum_j -F_j w_j` integrates to the work delivered at the end.
#[test]
fn cumulative_energies_are_integrals_of_the_rates() {
    for (n, s) in [(0, 1.0), (16, 100.0)] {
        let (mut sim, exc, _) = steady(n, s);
        let t0 = sim.t();
        let e0 = sim.metabolic_energies().unwrap();
        let w0 = sim.observe().work;
        let steps = 4000;
        let mut prev = sim.metabolic_rates().unwrap();
        let mut acc = [[0.0f64; 3]; 6];
        let dt = 1.0 / steps as f64;
        for i in 1..=steps {
            sim.advance_with(&exc, t0 + i as f64 * dt).unwrap();
            let r = sim.metabolic_rates().unwrap();
            for k in 0..6 {
                acc[k][0] += 0.5 * dt * (prev[k].e + r[k].e);
                acc[k][1] += 0.5 * dt * (prev[k].e_abs + r[k].e_abs);
                acc[k][2] += 0.5 * dt * (prev[k].wdot + r[k].wdot);
            }
            prev = r;
        }
        let e1 = sim.metabolic_energies().unwrap();
        let work = sim.observe().work - w0;
        for (k, m) in CostModel::ALL.iter().enumerate() {
            let q_e = e1[k].0 - e0[k].0;
            let q_abs = e1[k].1 - e0[k].1;
            let scale = q_abs.abs().max(1e-12);
            assert!(
                (q_e - acc[k][0]).abs() < 2e-4 * scale,
                "{m} N={n} s={s}: E quadrature {q_e:e} vs sampled {:e}",
                acc[k][0]
            );
            assert!(
                (q_abs - acc[k][1]).abs() < 2e-4 * scale,
                "{m} N={n} s={s}: E_abs quadrature {q_abs:e} vs sampled {:e}",
                acc[k][1]
            );
            // W = \int Wdot over a periodic cycle (dK = dU = 0): the model-independent power.
            assert!(
                (acc[k][2] - work).abs() < 1e-3 * work.abs(),
                "{m} N={n} s={s}: \\int Wdot = {:e} vs W_end = {work:e}",
                acc[k][2]
            );
            if matches!(m, CostModel::MA97 | CostModel::U10) {
                assert_eq!(q_e, q_abs, "{m}: E_abs must equal E");
            } else {
                // E_abs - E = \int (|Wdot| - Wdot) >= 0, and > 0 here (the muscle is
                // stretched while still active at the start of lengthening).
                assert!(
                    q_abs - q_e > 1e-6 * q_abs,
                    "{m}: E_abs {q_abs:e} vs E {q_e:e}"
                );
            }
        }
    }
}

/// At s = 1 the 16 masses weigh 0.67 mg: the segment-wise energetics of the chain agree
/// with the one-segment (massless) evaluation.
#[test]
fn chain_energetics_at_unit_scale_match_the_massless_model() {
    let (_, _, m0) = steady(0, 1.0);
    let (_, _, m16) = steady(16, 1.0);
    let (a, b) = (m0.last.metabolic.unwrap(), m16.last.metabolic.unwrap());
    for k in 0..6 {
        let rel = (b[k].e_abs - a[k].e_abs).abs() / a[k].e_abs.abs();
        assert!(
            rel < 1e-3,
            "{}: E_abs {:e} (N = 16) vs {:e} (massless), rel {rel:e}",
            a[k].model,
            b[k].e_abs,
            a[k].e_abs
        );
        let rel = (b[k].eta_abs - a[k].eta_abs).abs() / a[k].eta_abs.abs();
        assert!(rel < 1e-3, "{}: eta_abs rel diff {rel:e}", a[k].model);
    }
}

/// Chapter 6 (spec section 9): for the sinusoidal motor cycle, `eta_abs` at s = 100 is lower
/// than massless under all six cost models (thesis: W* -13.2 %, eta_abs -13.5 %).
#[test]
fn chapter6_mass_lowers_efficiency_under_all_six_models() {
    let (_, _, m0) = steady(0, 100.0);
    let (_, _, m100) = steady(16, 100.0);
    let dw = m100.last.w_star / m0.last.w_star - 1.0;
    eprintln!(
        "W*: massless {:.3} J/kg, s = 100 {:.3} J/kg ({:+.2} %; thesis -13.2 %)",
        m0.last.w_star,
        m100.last.w_star,
        100.0 * dw
    );
    assert!(dw < -0.02, "mass must reduce W* (got {:+.2} %)", 100.0 * dw);
    let (a, b) = (m0.last.metabolic.unwrap(), m100.last.metabolic.unwrap());
    for k in 0..6 {
        let d_eta = b[k].eta_abs / a[k].eta_abs - 1.0;
        eprintln!(
            "{:>4}: E_abs* {:8.3} -> {:8.3} J/kg, eta_abs {:.4} -> {:.4} ({:+.2} %)",
            a[k].model.name(),
            a[k].e_abs_star,
            b[k].e_abs_star,
            a[k].eta_abs,
            b[k].eta_abs,
            100.0 * d_eta
        );
        assert!(a[k].eta_abs > 0.0 && a[k].eta_abs < 1.0, "{}", a[k].model);
        assert!(
            d_eta < -0.01,
            "{}: eta_abs must fall with mass (got {:+.2} %)",
            a[k].model,
            100.0 * d_eta
        );
    }
}

/// The force rate fed to LW05's thermoelastic heat is the exact `dF/dt`: recovered from the
/// LW05 rate (shortening branch: `H_thermo = -0.014 l0 dF/dt`), it matches a central
/// difference of the force along the trajectory, for the massless muscle with a prescribed
/// end and coupled to the oscillator (where `dF/dt` needs the load's acceleration).
#[test]
fn force_rate_in_lw05_is_the_time_derivative_of_the_force() {
    use muscle::metabolics::{lw05, MuscleState};
    use muscle::params::OscillatorParams;
    let (prescribed, exc6) = chapter6_sinusoid(0, 10.0, 0.46);
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.scale = 10.0;
    let load = OscillatorParams::default().load(&p);
    let mut chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    chain.enable_metabolics(MetabolicOptions::default());
    let loaded = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc3 = SquareWave::chapter3_control();
    // Times in the first cycle with the muscle active and shortening.
    for (mut sim, exc, t) in [(prescribed, exc6, 0.2), (loaded, exc3, 0.25)] {
        let dt = 1e-5;
        sim.advance_with(&exc, t - dt).unwrap();
        let f_minus = sim.observe().segment_force;
        sim.advance_with(&exc, t).unwrap();
        let o = sim.observe();
        assert!(o.muscle_velocity < 0.0 && o.activation > 0.5, "{o:?}");
        let full = sim.metabolic_rates().unwrap()[2];
        let m = sim.chain().metabolics().unwrap().clone();
        // The same state without the force rate (one segment: the whole muscle).
        let state = MuscleState {
            a: o.activation,
            u: o.excitation,
            l: o.muscle_length,
            v: o.muscle_velocity,
            force: o.segment_force,
            f_a: o.fa,
            f_v: o.fv,
            dforce_dt: 0.0,
            t_stim: m.stim.elapsed(t),
            t_reset: m.reset.elapsed(t),
        };
        let without = lw05(&m.segment, &state, &m.opts);
        let df_dt = (full.heat - without.heat) / (-0.014 * m.segment.l0);
        sim.advance_with(&exc, t + dt).unwrap();
        let f_plus = sim.observe().segment_force;
        let fd = (f_plus - f_minus) / (2.0 * dt);
        assert!(
            (df_dt - fd).abs() < 1e-4 * fd.abs(),
            "dF/dt {df_dt:e} vs central difference {fd:e}"
        );
        eprintln!("dF/dt {df_dt:e} N/s vs central difference {fd:e}");
    }
}
