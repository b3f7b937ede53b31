//! The history-dependent element (spec section 7): the Chapter 3 control condition
//! against the root model, the analytic Jacobian with the element, validation, and the
//! element's discrete state surviving a copy.

use muscle::analysis::{run_cycles, CycleOptions, CycleRun};
use muscle::banded::Jacobian;
use muscle::chain::{enhancement_modulus, Chain, EndCondition, HistoryState, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::{StiffSystem, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

fn control_run(history: bool) -> (Simulation, CycleRun) {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.history_effects = history;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let run = run_cycles(
        &mut sim,
        &SquareWave::chapter3_control(),
        &CycleOptions::default(),
    )
    .unwrap();
    (sim, run)
}

/// Chapter 3: at the control condition the history model's W* and P* are 4-10 % below the
/// root model's (thesis: 7 %), dominated by force depression; force enhancement contributes
/// < 1 % of the cycle's work; the energy balance closes with the element.
#[test]
fn chapter3_history_model_at_control_condition() {
    let (_, root) = control_run(false);
    let (sim, hist) = control_run(true);
    let dw = hist.last.w_star / root.last.w_star - 1.0;
    let dp = hist.last.p_star / root.last.p_star - 1.0;
    let l = &hist.last;
    eprintln!(
        "history vs root: W* {:.4} vs {:.4} J/kg ({:.2} %), P* {:.3} vs {:.3} W/kg ({:.2} %), \
         FE work {:e} J, FD work {:e} J, cycle work {:e} J, {} cycles",
        l.w_star,
        root.last.w_star,
        100.0 * dw,
        l.p_star,
        root.last.p_star,
        100.0 * dp,
        l.fe_work,
        l.fd_work,
        l.work,
        hist.cycles
    );
    assert!(hist.steady);
    assert!((-0.10..=-0.04).contains(&dw), "W* change {dw}");
    assert!((-0.10..=-0.04).contains(&dp), "P* change {dp}");
    assert!(
        l.fe_work.abs() < 0.01 * l.work.abs(),
        "FE work {:e}",
        l.fe_work
    );
    assert!(l.fd_work < 0.0);
    let resid = l.ce_work - (l.work + l.d_kinetic + l.d_elastic + l.dissipated);
    assert!(
        resid.abs() <= 1e-6 * l.work.abs(),
        "balance residual {resid:e}"
    );
    // Force depression acts during the cycle, and the discrete state is sane at its end.
    assert!(hist.trace.iter().any(|o| o.force_depression < 0.0));
    assert!(hist.trace.iter().all(|o| o.force_depression <= 0.0));
    assert!(sim.chain().history_state().u_max == 1.0);
}

#[test]
fn enhancement_modulus_reconstruction() {
    for (x, y) in [
        (0.3, 0.2),
        (0.6, 0.2),
        (0.8, 0.6),
        (1.0, 1.0),
        (1.2, 1.7),
        (1.4, 2.4),
    ] {
        assert!((enhancement_modulus(x) - y).abs() < 1e-12, "{x}");
    }
    assert_eq!(enhancement_modulus(2.0), 2.4);
}

#[test]
fn history_element_is_validated() {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.history_effects = true;
    p.n_masses = 4;
    let e = Chain::new(p, EndCondition::Prescribed(Motion::Constant(0.02)), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("history_effects") && e.contains("n_masses"),
        "{e}"
    );
}

/// The analytic Jacobian with the history element (active, enhanced, W_c > 0, a above the
/// held maximum) against central differences; head rows keep only their diagonal.
#[test]
fn analytic_jacobian_with_history_element() {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.history_effects = true;
    p.scale = 3.0;
    p.damping = 0.08;
    let d = p.derived();
    let load = OscillatorParams::default().load(&p);
    let motion = Motion::Sinusoid {
        mean: d.l0,
        amplitude: 0.1 * d.l0,
        frequency: 1.0,
        t_short: 0.1,
    };
    for end in [EndCondition::Load(load), EndCondition::Prescribed(motion)] {
        for (active, residual) in [(true, false), (false, true)] {
            let mut chain = Chain::new(p.clone(), end, None).unwrap();
            chain.set_excitation(0.9).unwrap();
            let t = 0.37;
            let l = chain.node_kinematics(t, &chain.initial_state(t, 0.6)).0[1];
            chain.set_history_state(HistoryState {
                active,
                enhanced: true,
                residual,
                l_e: 0.97 * l,
                a_hold: 0.55,
                u_max: 0.9,
            });
            let mut y = chain.initial_state(t, 0.6);
            y[1] = 0.05 * d.f0 * d.l0;
            if y.len() > 2 {
                y[3] = -0.3 * d.l0;
            }
            let n = chain.n_state();
            let mut jac = Jacobian::new(chain.n_head(), chain.n_body(), 3, 2);
            chain.jacobian(t, &y, &mut jac);
            let mut sc = vec![0.0; n + chain.n_quad()];
            chain.scales(&mut sc);
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            for j in 0..n {
                let h = 1e-6 * sc[j];
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[j] += h;
                ym[j] -= h;
                chain.rhs(t, &yp, &mut fp, None);
                chain.rhs(t, &ym, &mut fm, None);
                for i in 0..n {
                    if i < chain.n_head() && i != j {
                        continue;
                    }
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let an = jac.entry(i, j);
                    let tol = 1e-5 * (fd.abs() + an.abs()) + 1e-8 / sc[j];
                    assert!(
                        (fd - an).abs() <= tol.max(1e-6),
                        "J[{i}][{j}] analytic {an:e} vs fd {fd:e} (active {active})"
                    );
                }
            }
        }
    }
}

/// The discrete state is part of the simulation value: a copy continues identically.
#[test]
fn history_state_survives_copies() {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.history_effects = true;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut a = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    a.advance_with(&SquareWave::chapter3_control(), 0.3)
        .unwrap();
    assert!(a.chain().history_state().active);
    let mut b = a.clone();
    a.advance_with(&SquareWave::chapter3_control(), 1.4)
        .unwrap();
    b.advance_with(&SquareWave::chapter3_control(), 1.4)
        .unwrap();
    assert_eq!(a, b);
}
