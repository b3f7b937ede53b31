//! The byte snapshot of a running simulation (`Simulation::write_state` / `read_state`):
//! a state restored into a *separate* simulation continues bit-identically, and bad buffers
//! are rejected without touching the target.

use muscle::chain::{Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::{Method, Tolerances};
use muscle::metabolics::MetabolicOptions;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

fn work_loop_sim(metabolics: bool) -> Simulation {
    work_loop_sim_with(metabolics, Method::default())
}

fn work_loop_sim_with(metabolics: bool, method: Method) -> Simulation {
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.scale = 25.0;
    p.damping = 0.08;
    let d = p.derived();
    let motion = Motion::sinusoid(d.l0, 0.05 * d.l0, 2.0);
    let mut chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    if metabolics {
        chain.enable_metabolics(MetabolicOptions::default());
    }
    Simulation::with_method(chain, 0.0, 0.0, Tolerances::default(), method)
}

/// Every method, and the massless model under `auto` (explicit): restored into another
/// instance, the run continues bit-identically and rewrites the same bytes.
#[test]
fn snapshot_round_trips_with_every_method() {
    let exc = SquareWave::chapter4(1.0);
    let massless = |method: Method| {
        let mut p = MuscleParams::preset("rat_plantaris").unwrap();
        p.n_masses = 0;
        p.tendon = false;
        let d = p.derived();
        let motion = Motion::sinusoid(d.l0, 0.1 * d.l0, 2.0);
        let mut chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
        chain.enable_metabolics(MetabolicOptions::default());
        Simulation::with_method(chain, 0.0, 0.0, Tolerances::default(), method)
    };
    type Build = Box<dyn Fn() -> Simulation>;
    let builders: Vec<(&str, Build)> = vec![
        (
            "chain radau5",
            Box::new(|| work_loop_sim_with(true, Method::Radau5)),
        ),
        (
            "chain rodas4",
            Box::new(|| work_loop_sim_with(true, Method::Rodas4)),
        ),
        (
            "chain auto",
            Box::new(|| work_loop_sim_with(true, Method::Auto)),
        ),
        ("massless auto", Box::new(move || massless(Method::Auto))),
        (
            "massless dopri5",
            Box::new(move || massless(Method::Dopri5)),
        ),
        (
            "massless rodas4",
            Box::new(move || massless(Method::Rodas4)),
        ),
    ];
    for (name, build) in builders {
        let mut a = build();
        a.advance_with(&exc, 0.137).unwrap();
        let mut bytes = Vec::new();
        a.write_state(&mut bytes);
        let mut b = build();
        b.advance_with(&exc, 0.02).unwrap();
        b.read_state(&bytes).unwrap();
        assert_eq!(b.active_method(), a.active_method(), "{name}");
        a.advance_with(&exc, 0.7).unwrap();
        b.advance_with(&exc, 0.7).unwrap();
        assert_eq!(a.y(), b.y(), "{name}");
        assert_eq!(a.q(), b.q(), "{name}");
        assert_eq!(a.stats(), b.stats(), "{name}");
        let (mut sa, mut sb) = (Vec::new(), Vec::new());
        a.write_state(&mut sa);
        b.write_state(&mut sb);
        assert_eq!(sa, sb, "{name}");
    }
}

/// A snapshot of one method restored into a simulation built with another takes the
/// snapshot's method (the snapshot holds the complete integrator).
#[test]
fn snapshot_carries_its_method() {
    let exc = SquareWave::chapter4(1.0);
    let mut a = work_loop_sim_with(true, Method::Radau5);
    a.advance_with(&exc, 0.1).unwrap();
    let mut bytes = Vec::new();
    a.write_state(&mut bytes);
    let mut b = work_loop_sim_with(true, Method::Rodas4);
    b.read_state(&bytes).unwrap();
    assert_eq!(b.method(), Method::Radau5);
    assert_eq!(b.active_method(), Method::Radau5);
    a.advance_with(&exc, 0.3).unwrap();
    b.advance_with(&exc, 0.3).unwrap();
    assert_eq!(a.y(), b.y());
}

#[test]
fn snapshot_restores_bit_identically_into_another_instance() {
    let exc = SquareWave::chapter4(1.0);
    let mut a = work_loop_sim(true);
    a.advance_with(&exc, 0.137).unwrap();
    let mut bytes = Vec::new();
    a.write_state(&mut bytes);

    // A fresh instance of the same configuration, elsewhere in its own history.
    let mut b = work_loop_sim(true);
    b.advance_with(&exc, 0.02).unwrap();
    b.read_state(&bytes).unwrap();
    assert_eq!(b.t(), a.t());
    a.advance_with(&exc, 0.9).unwrap();
    b.advance_with(&exc, 0.9).unwrap();
    assert_eq!(a.y(), b.y());
    assert_eq!(a.q(), b.q());
    assert_eq!(a.metabolic_energies(), b.metabolic_energies());
    // The rewritten snapshot is the same bytes.
    let (mut sa, mut sb) = (Vec::new(), Vec::new());
    a.write_state(&mut sa);
    b.write_state(&mut sb);
    assert_eq!(sa, sb);
}

#[test]
fn snapshot_round_trips_the_history_element_and_the_load() {
    let mut p = MuscleParams::preset("fibre_bundle_fast").unwrap();
    p.history_effects = true;
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let exc = SquareWave::chapter3_control();
    let mut a = Simulation::new(chain.clone(), 0.0, 0.0, Tolerances::default());
    a.advance_with(&exc, 0.31).unwrap(); // inside the active period: history state set
    assert!(a.chain().history_state().active);
    let mut bytes = Vec::new();
    a.write_state(&mut bytes);
    let mut b = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    b.read_state(&bytes).unwrap();
    assert_eq!(b.chain().history_state(), a.chain().history_state());
    a.advance_with(&exc, 1.5).unwrap();
    b.advance_with(&exc, 1.5).unwrap();
    assert_eq!(a.y(), b.y());
    assert_eq!(a.q(), b.q());
}

#[test]
fn bad_snapshots_are_rejected_and_leave_the_target_unchanged() {
    let exc = SquareWave::chapter4(1.0);
    let mut a = work_loop_sim(true);
    a.advance_with(&exc, 0.1).unwrap();
    let mut bytes = Vec::new();
    a.write_state(&mut bytes);

    let mut b = work_loop_sim(true);
    let before = b.clone();
    // Truncated at every length.
    for cut in (0..bytes.len()).step_by(7) {
        assert!(b.read_state(&bytes[..cut]).is_err(), "cut {cut} accepted");
        assert_eq!(b, before);
    }
    // Trailing garbage, wrong magic, wrong version.
    let mut long = bytes.clone();
    long.push(0);
    assert!(b.read_state(&long).is_err());
    let mut bad = bytes.clone();
    bad[0] = b'X';
    let e = b.read_state(&bad).unwrap_err().to_string();
    assert!(e.contains("magic"), "{e}");
    let mut bad = bytes.clone();
    bad[4] = 99;
    let e = b.read_state(&bad).unwrap_err().to_string();
    assert!(e.contains("version 99"), "{e}");
    assert_eq!(b, before);

    // A different structure: metabolics off (fewer quadratures), or another N.
    let mut c = work_loop_sim(false);
    let e = c.read_state(&bytes).unwrap_err().to_string();
    assert!(e.contains("quadratures"), "{e}");
    let mut p = MuscleParams::preset("rat_plantaris").unwrap();
    p.n_masses = 4;
    let d = p.derived();
    let chain = Chain::new(p, EndCondition::Prescribed(Motion::Constant(d.l0)), None).unwrap();
    let mut c = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    assert!(c.read_state(&bytes).is_err());

    // The intact buffer still restores.
    let mut ok = work_loop_sim(true);
    ok.read_state(&bytes).unwrap();
}
