//! Physics acceptance tests of the 1D model: the Chapter 3 control condition, exact scale
//! invariance of the massless model, the mass effect, energy balance, convergence under
//! tolerance refinement, the undamped passive cycle, and the analytic Jacobian.

use muscle::activation::Activation;
use muscle::analysis::{run_cycles, CycleOptions, CycleRun};
use muscle::banded::Jacobian;
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::{StiffSystem, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

/// Root fibre bundle (fast) + the Table 2.3 oscillator, run to steady state.
fn oscillator_run(n_masses: usize, scale: f64, tol: Tolerances) -> (Simulation, CycleRun) {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.n_masses = n_masses;
    p.scale = scale;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, tol);
    let run = run_cycles(
        &mut sim,
        &SquareWave::chapter3_control(),
        &CycleOptions::default(),
    )
    .unwrap();
    (sim, run)
}

#[test]
fn chapter3_control_condition() {
    let (_, run) = oscillator_run(0, 1.0, Tolerances::default());
    let p = run.last.p_star;
    assert!(run.steady);
    assert!((p - 42.0).abs() <= 0.02 * 42.0, "P* = {p} W/kg, thesis 42");
    let s = run.last.peak_stress;
    assert!(
        (s - 0.66).abs() <= 0.05,
        "peak stress {s} sigma0, thesis 0.66"
    );
    // The muscle works on the ascending limb / plateau at u_max = 1 (Chapter 2).
    assert!(
        run.last.length_range.0 < 0.8 && run.last.length_range.1 < 1.15,
        "{:?}",
        run.last.length_range
    );
    eprintln!(
        "control: P* {p:.3} W/kg, peak stress {s:.4}, cycles {}",
        run.cycles
    );
}

/// Table 2.2 scaling makes the massless model exactly scale-invariant: identical
/// non-dimensional traces and P* at s = 1 and s = 10.
#[test]
fn massless_model_is_scale_invariant() {
    let (s1, r1) = oscillator_run(0, 1.0, Tolerances::default());
    let (s10, r10) = oscillator_run(0, 10.0, Tolerances::default());
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    assert!(
        rel(r1.last.p_star, r10.last.p_star) < 1e-6,
        "{} vs {}",
        r1.last.p_star,
        r10.last.p_star
    );
    let (d1, d10) = (s1.chain().derived(), s10.chain().derived());
    assert!(rel(d10.f0 / d1.f0, 100.0) < 1e-12 && rel(d10.mass / d1.mass, 1000.0) < 1e-12);
    assert_eq!(r1.trace.len(), r10.trace.len());
    for (a, b) in r1.trace.iter().zip(&r10.trace) {
        assert!((a.t - b.t).abs() < 1e-12);
        assert!((a.force / d1.f0 - b.force / d10.f0).abs() < 1e-6);
        assert!((a.length / d1.l0 - b.length / d10.l0).abs() < 1e-6);
        assert!((a.velocity / d1.l0 - b.velocity / d10.l0).abs() < 1e-6);
        assert!((a.activation - b.activation).abs() < 1e-6);
    }
}

/// The mass chain (N = 16) at s = 100 loses 6-15 % of W* (thesis: 12 %); at s = 1 the
/// difference from the root model is below 0.1 %.
#[test]
fn mass_effect_on_work() {
    let (_, root) = oscillator_run(0, 1.0, Tolerances::default());
    let (_, m1) = oscillator_run(16, 1.0, Tolerances::default());
    let (_, m100) = oscillator_run(16, 100.0, Tolerances::default());
    let d1 = m1.last.w_star / root.last.w_star - 1.0;
    let d100 = m100.last.w_star / root.last.w_star - 1.0;
    eprintln!(
        "W* change vs root: s = 1 {:.4} %, s = 100 {:.3} %",
        100.0 * d1,
        100.0 * d100
    );
    assert!(d1.abs() < 1e-3, "s = 1: {d1}");
    assert!((-0.15..=-0.06).contains(&d100), "s = 100: {d100}");
}

fn assert_balance(run: &CycleRun, what: &str) {
    let l = &run.last;
    let resid = l.ce_work - (l.work + l.d_kinetic + l.d_elastic + l.dissipated);
    eprintln!(
        "{what}: W_CE {:e}, W {:e}, dK {:e}, dU {:e}, D {:e}, residual {:e}",
        l.ce_work, l.work, l.d_kinetic, l.d_elastic, l.dissipated, resid
    );
    assert!(
        resid.abs() <= 1e-6 * l.work.abs(),
        "{what}: balance residual {resid:e} vs work {:e}",
        l.work
    );
}

/// `W_CE = W_end + dK + dU + D` over a cycle, to 1e-6 of the cycle's work, for the chain
/// with the oscillator, with damping, and with lumped added mass under a prescribed end.
#[test]
fn energy_balance_of_the_chain() {
    let (_, m100) = oscillator_run(16, 100.0, Tolerances::default());
    assert_balance(&m100, "N = 16, s = 100, oscillator");

    // Damped, prescribed end, added mass lumped on mass 9: the balance must hold over a
    // cycle that is *not* steady (first cycle, dK and dU nonzero).
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.scale = 25.0;
    p.damping = 0.08;
    let d = p.derived();
    p.added_mass = 1.23 * d.mass;
    let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 2.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter4(1.0);
    let opts = CycleOptions::single_cycle();
    let run = run_cycles(&mut sim, &exc, &opts).unwrap();
    assert!(run.last.dissipated > 0.0 && run.last.d_kinetic.abs() > 0.0);
    assert_balance(
        &run,
        "rat plantaris, s = 25, d = 0.08, added mass, first cycle",
    );
}

/// Tightening the tolerance 10x changes W* by less than 1e-5 (relative).
#[test]
fn convergence_under_tolerance_refinement() {
    let fine = Tolerances {
        rtol: 1e-7,
        atol: 1e-7,
        ..Default::default()
    };
    for (n, s) in [(0, 1.0), (16, 100.0)] {
        let (_, a) = oscillator_run(n, s, Tolerances::default());
        let (_, b) = oscillator_run(n, s, fine);
        let rel = (a.last.w_star - b.last.w_star).abs() / b.last.w_star;
        eprintln!(
            "N = {n}, s = {s}: W* {} vs {} (rel {rel:e})",
            a.last.w_star, b.last.w_star
        );
        assert!(rel < 1e-5, "N = {n}, s = {s}: {rel:e}");
    }
}

fn passive_cycle(damping: f64) -> muscle::Result<CycleRun> {
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.damping = damping;
    let l0 = p.derived().l0;
    let motion = Motion::sinusoid(l0, 0.1 * l0, 2.0);
    let chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter4(0.0);
    run_cycles(
        &mut sim,
        &exc,
        &CycleOptions {
            max_cycles: 12,
            ..Default::default()
        },
    )
}

/// Thesis 4.4.3: without damping the passive chain's point masses ring and never settle.
/// That must be reported, not returned as a number; with d = 0.08 the cycle is stable.
#[test]
fn undamped_passive_cycle_is_reported() {
    let err = passive_cycle(0.0).unwrap_err().to_string();
    assert!(
        err.contains("no steady state") && err.contains("ring"),
        "{err}"
    );
    let ok = passive_cycle(0.08).unwrap();
    assert!(ok.steady && ok.cycles <= 6, "{} cycles", ok.cycles);
    // Passive work at +-10 % is small and negative (the damper absorbs energy).
    assert!(ok.last.work < 0.0);
}

/// The analytic Jacobian against central finite differences of the right-hand side, for
/// both end conditions and the tendon, active and at rest, with damping and added mass.
#[test]
fn analytic_jacobian_matches_finite_differences() {
    let mut cases = Vec::new();
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.n_masses = 6;
    p.scale = 10.0;
    p.damping = 0.08;
    p.added_mass = 0.5 * p.derived().mass;
    p.added_mass_index = 3;
    let load = OscillatorParams::default().load(&p);
    cases.push(Chain::new(p.clone(), EndCondition::Load(load), None).unwrap());
    let l0 = p.derived().l0;
    let motion = Motion::Sinusoid {
        mean: l0,
        amplitude: 0.1 * l0,
        frequency: 1.0,
        t_short: 0.1,
    };
    p.added_mass_distributed = true;
    cases.push(Chain::new(p.clone(), EndCondition::Prescribed(motion), None).unwrap());
    // Series tendon (spec section 6): mass N free, pulled by F_T(X - x_N); the MTU motion
    // keeps the tendon stretched into its toe and linear regions.
    let mut pt = p.clone();
    pt.tendon = true;
    pt.tendon_stiffness_factor = 1.7;
    let lts = pt.derived().tendon_slack;
    let mtu = Motion::Sinusoid {
        mean: l0 + 1.03 * lts,
        amplitude: 0.1 * l0,
        frequency: 1.0,
        t_short: 0.1,
    };
    cases.push(Chain::new(pt, EndCondition::Prescribed(mtu), None).unwrap());
    p.n_masses = 0;
    p.added_mass = 0.0;
    cases.push(Chain::new(p, EndCondition::Load(load), None).unwrap());

    for mut chain in cases {
        for u in [0.0, 0.7] {
            chain.set_excitation(u).unwrap();
            let n = chain.n_state();
            let t = 0.37;
            // A perturbed, non-uniform state (segments of different lengths and speeds).
            let mut y = chain.initial_state(t, 0.6);
            for (i, v) in y.iter_mut().enumerate().skip(1) {
                let k = i.div_ceil(2);
                if i % 2 == 1 {
                    *v *= 0.93 + 0.02 * (k as f64).sin();
                } else {
                    *v += 0.05 * l0 * 10.0 * (0.3 * k as f64).cos();
                }
            }
            let mut jac = Jacobian::new(chain.n_head(), chain.n_body(), 3, 2);
            chain.jacobian(t, &y, &mut jac);
            let mut fp = vec![0.0; n];
            let mut fm = vec![0.0; n];
            let mut scale = vec![0.0; n + chain.n_quad()];
            chain.scales(&mut scale);
            for j in 0..n {
                let h = 1e-6 * scale[j];
                let mut yp = y.clone();
                let mut ym = y.clone();
                yp[j] += h;
                ym[j] -= h;
                chain.rhs(t, &yp, &mut fp, None);
                chain.rhs(t, &ym, &mut fm, None);
                for i in 0..n {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let an = jac.entry(i, j);
                    // Head rows keep only their diagonal in the Newton matrix by design.
                    if i == 0 && j != 0 {
                        continue;
                    }
                    let tol = 1e-5 * (fd.abs() + an.abs()) + 1e-8 * (1.0 / scale[j]);
                    assert!(
                        (fd - an).abs() <= tol.max(1e-6),
                        "J[{i}][{j}] analytic {an:e} vs fd {fd:e} (u = {u})"
                    );
                }
            }
        }
    }
}

/// An independent check of the work quadrature: the massless muscle under a prescribed
/// sinusoid at constant excitation has `a(t)` in closed form, so `\int -F dl` can be
/// computed by brute-force Simpson quadrature and compared with the integrator's value.
#[test]
fn prescribed_work_matches_independent_quadrature() {
    let p = MuscleParams::preset("rat_plantaris").unwrap();
    let d = p.derived();
    let act: Activation = p.activation();
    let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 2.0);
    let mut mp = p.clone();
    mp.n_masses = 0;
    let mut chain = Chain::new(mp, EndCondition::Prescribed(motion), None).unwrap();
    chain.set_excitation(0.8).unwrap();
    let mut sim = Simulation::new(chain.clone(), 0.0, 0.0, Tolerances::default());
    sim.set_excitation(0.8).unwrap();
    let t_end = 0.5;
    sim.advance_to(t_end).unwrap();
    let w_sim = sim.observe().work;
    assert!((sim.y()[0] - act.exact(0.8, 0.0, t_end)).abs() < 1e-6);

    let seg = muscle::segment::HillSegment {
        l_opt: d.l0,
        f0: d.f0,
        edot0: p.max_strain_rate,
        damping: 0.0,
    };
    let n = 20000;
    let h = t_end / n as f64;
    let power = |t: f64| {
        let (x, v, _) = motion.eval(t);
        let a = act.exact(0.8, 0.0, t);
        -seg.eval(chain.curves(), a, x, v).force * v
    };
    let mut s = power(0.0) + power(t_end);
    for i in 1..n {
        s += power(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let w_ref = s * h / 3.0;
    assert!(
        (w_sim - w_ref).abs() < 1e-5 * w_ref.abs().max(1e-3 * d.f0 * d.l0),
        "{w_sim} vs {w_ref}"
    );
}

/// The whole simulation is a value: a clone advanced the same way gives bit-identical
/// results (what the FMU's get/set state relies on).
#[test]
fn simulation_state_copies_are_exact() {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.n_masses = 8;
    p.scale = 30.0;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut a = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let exc = SquareWave::chapter3_control();
    a.advance_with(&exc, 0.3).unwrap();
    let mut b = a.clone();
    a.advance_with(&exc, 1.7).unwrap();
    b.advance_with(&exc, 1.7).unwrap();
    assert_eq!(a.y(), b.y());
    assert_eq!(a.q(), b.q());
    assert_eq!(a, b);
}

/// The Weis-Fogh & Alexander bound of the control condition (thesis section 3.4: 92 W/kg),
/// and the control condition's P* of 42 W/kg is about half of it ("50 % of the maximum
/// theoretical average mass-specific power per cycle", thesis section 3.5).
///
/// Measured: 95.6 W/kg, i.e. `max(-v^ F_V) = 0.0901` on the Table 2.4 curve; the thesis's
/// 92 W/kg corresponds to 0.0867 (3.8 % less). The thesis does not give its calculation; the
/// bound is asserted to 5 % and the difference is reported (docs/model.md §9).
#[test]
fn theoretical_maximum_power_of_the_control_condition() {
    use muscle::analysis::theoretical_max_power;
    use muscle::curves::MuscleCurves;
    let p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    let curves = MuscleCurves::default();
    let (pmax, v_opt) = theoretical_max_power(&p, &curves);
    eprintln!("P*_max = {pmax:.2} W/kg at v^ = {v_opt:.4}");
    assert!(
        (pmax / 92.0 - 1.0).abs() < 0.05,
        "P*_max = {pmax} W/kg, thesis 92"
    );
    assert!(
        (pmax - 95.63).abs() < 0.01,
        "P*_max = {pmax} W/kg (regression)"
    );
    assert!(v_opt > -0.6 && v_opt < -0.1, "{v_opt}");
    // A maximum: nearby velocities give less.
    let pw = |v: f64| -v * curves.force_velocity.value(v);
    assert!(pw(v_opt) >= pw(v_opt + 1e-3) && pw(v_opt) >= pw(v_opt - 1e-3));
    // Slow fibres: half the strain rate, less than half the bound.
    let slow = MuscleParams::preset("fibre_bundle_slow").unwrap();
    let (pslow, _) = theoretical_max_power(&slow, &curves);
    assert!(pslow < 0.5 * pmax + 1e-9 && pslow > 0.0);
    let (_, root) = oscillator_run(0, 1.0, Tolerances::default());
    let ratio = root.last.p_star / pmax;
    assert!((ratio - 0.45).abs() < 0.06, "P* / P*_max = {ratio}");
}
