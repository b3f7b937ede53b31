//! FMU-level tests: the built `libmtu_fmu.so` is loaded with libloading and driven like a
//! master (fmi2-testkit, real variadic C logger).

use std::ffi::{c_int, CStr};
use std::path::PathBuf;
use std::sync::OnceLock;

use fmi2_testkit::calls::{get, get_int, get_str, set_int, set_str};
use fmi2_testkit::{check_rejected, errors, Fmu, Rejected, Slave, DISCARD, ERROR, FATAL, OK};
use mtu_fmu::input::{hermite, InputTrack};
use mtu_fmu::{vr, MtuFmu};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::curves::MuscleCurves;
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

fn so_path() -> PathBuf {
    fmi2_testkit::cdylib_path("MTU_FMU_SO", "libmtu_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        Fmu::load(&so_path()).expect("load the mtu FMU binary (cargo build -p mtu-fmu)")
    })
}

fn guid() -> String {
    fmi2_slave::guid::<MtuFmu>()
}

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn resource_uri() -> String {
    format!("file://{}", resources().display())
}

fn new_slave(name: &str) -> Slave<'static> {
    Slave::instantiate(fmu(), name, &guid(), Some(&resource_uri()), false).expect("instantiate")
}

/// A parameter value for [`started`].
#[derive(Clone, Debug)]
enum P {
    R(u32, f64),
    I(u32, i32),
    B(u32, bool),
    S(u32, &'static str),
}

fn apply(s: &Slave, params: &[P]) {
    for p in params {
        let st = match *p {
            P::R(r, v) => s.set_real(&[r], &[v]),
            P::I(r, v) => set_int(s, r, v),
            P::B(r, v) => s.set_boolean(&[r], &[c_int::from(v)]),
            P::S(r, v) => set_str(s, r, v),
        };
        assert_eq!(st, OK, "set {p:?}: {:?}", s.take_logs());
    }
}

/// Instantiated, parameters set, initialized at t = 0.
fn started(params: &[P]) -> Slave<'static> {
    let s = new_slave("mtu");
    apply(&s, params);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK, "{:?}", s.take_logs());
    s
}

/// Every Real output (value references from the model's own table).
fn output_vrs() -> Vec<u32> {
    <MtuFmu as fmi2_slave::Model>::variables()
        .into_iter()
        .filter(|v| v.causality == fmi2_slave::Causality::Output)
        .map(|v| v.vr)
        .collect()
}

fn outputs(s: &Slave) -> Vec<u64> {
    let vrs = output_vrs();
    let (st, v) = s.get_real(&vrs);
    assert_eq!(st, OK, "{:?}", s.take_logs());
    v.iter().map(|x| x.to_bits()).collect()
}

/// The Chapter 4 in situ work loop (spec section 9): rat plantaris, 16 masses, 2 Hz
/// sinusoid +-5 % about L0 (shortening starts at t = 0), excitation duty 0.4 from 25 ms
/// before shortening.
fn chapter4() -> (MuscleParams, Motion, SquareWave) {
    let p = MuscleParams::preset("rat_plantaris").unwrap();
    let l0 = p.derived().l0;
    (
        p,
        Motion::sinusoid(l0, 0.05 * l0, 2.0),
        SquareWave::chapter4(1.0),
    )
}

const H: f64 = 1e-3;

/// Drives an initialized slave for `n` steps from step `k0` with the Chapter 4 inputs
/// (value and both derivatives, or the value only); returns `work` after every step.
fn drive(s: &Slave, k0: usize, n: usize, derivatives: bool) -> Vec<f64> {
    let (_, motion, exc) = chapter4();
    let mut work = Vec::with_capacity(n);
    for k in k0..k0 + n {
        let t = k as f64 * H;
        let (x, v, a) = motion.eval(t);
        assert_eq!(
            s.set_real(
                &[vr::EXCITATION, vr::MTU_LENGTH],
                &[exc.value_between(t, t + H), x]
            ),
            OK
        );
        if derivatives {
            assert_eq!(
                s.set_input_derivatives(&[vr::MTU_LENGTH, vr::MTU_LENGTH], &[1, 2], &[v, a]),
                OK
            );
        }
        assert_eq!(s.do_step(t, H), OK, "step {k}: {:?}", s.take_logs());
        work.push(get(s, vr::WORK));
    }
    work
}

/// A slave at t = 0 with the Chapter 4 inputs set before initialization.
fn chapter4_slave(params: &[P]) -> Slave<'static> {
    let (_, motion, exc) = chapter4();
    let s = new_slave("chapter4");
    apply(&s, params);
    let (x, v, a) = motion.eval(0.0);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(
        s.set_real(
            &[vr::EXCITATION, vr::MTU_LENGTH],
            &[exc.value_between(0.0, H), x]
        ),
        OK
    );
    assert_eq!(
        s.set_input_derivatives(&[vr::MTU_LENGTH, vr::MTU_LENGTH], &[1, 2], &[v, a]),
        OK
    );
    assert_eq!(s.exit_init(), OK, "{:?}", s.take_logs());
    s
}

fn per_cycle(work: &[f64], steps_per_cycle: usize) -> Vec<f64> {
    let mut w = vec![0.0];
    w.extend(
        work.iter()
            .skip(steps_per_cycle - 1)
            .step_by(steps_per_cycle),
    );
    w.windows(2).map(|p| p[1] - p[0]).collect()
}

#[test]
fn binary_exports_all_34_functions_and_matches_the_table() {
    assert_eq!(fmi2_testkit::FUNCTION_NAMES.len(), 34);
    let f = fmu();
    let v = unsafe { CStr::from_ptr((f.fmi2GetVersion)()) };
    assert_eq!(v.to_str().unwrap(), "2.0");
    let lib = f
        .helper_string("fmi2slave_model_description")
        .expect("helper symbol");
    assert_eq!(lib, fmi2_slave::model_description::<MtuFmu>().unwrap());
    let html = f
        .helper_string("fmi2slave_documentation_html")
        .expect("helper symbol");
    for v in <MtuFmu as fmi2_slave::Model>::variables() {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{}",
            v.name
        );
    }
    assert_eq!(fmi2_testkit::guid_from_xml(&lib).unwrap(), guid());
}

#[test]
fn checked_in_model_description_is_up_to_date_and_has_the_spec_names() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription/mtu.xml");
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    let generated = fmi2_slave::model_description::<MtuFmu>().unwrap();
    assert!(
        on_disk == generated,
        "modelDescription/mtu.xml is stale: run `cargo xtask dist` and commit it"
    );
    let mut names: Vec<String> = [
        "excitation",
        "mtu_length",
        "force",
        "muscle_length",
        "muscle_velocity",
        "tendon_length",
        "activation",
        "work",
        "kinetic_energy",
        "elastic_energy",
        "dissipated_energy",
        "ce_work",
        "probe_position",
        "probe_velocity",
        "probe_acceleration",
        "n_masses",
        "scale",
        "preset",
        "optimal_length",
        "max_isometric_stress",
        "density",
        "aspect_ratio",
        "max_strain_rate",
        "tau_act",
        "beta",
        "damping",
        "tendon",
        "tendon_slack_length",
        "tendon_stiffness_factor",
        "history_effects",
        "added_mass",
        "added_mass_index",
        "added_mass_distributed",
        "probe_index",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for m in ["b04", "h06", "lw05", "ma97", "u03", "u10"] {
        for q in [
            "heat_rate",
            "metabolic_rate",
            "metabolic_rate_abs",
            "metabolic_energy",
            "metabolic_energy_abs",
        ] {
            names.push(format!("{q}_{m}"));
        }
    }
    for n in &names {
        assert!(generated.contains(&format!("name=\"{n}\"")), "{n} missing");
    }
    // input interpolation is declared
    assert!(generated.contains("canInterpolateInputs=\"true\""));
    assert!(generated.contains("maxOutputDerivativeOrder=\"0\""));
    // structural parameters are fixed, the probe index is tunable
    let vars = <MtuFmu as fmi2_slave::Model>::variables();
    for v in &vars {
        if v.causality == fmi2_slave::Causality::Parameter {
            let tunable = v.variability == fmi2_slave::Variability::Tunable;
            assert_eq!(tunable, v.name == "probe_index", "{}", v.name);
        }
    }
}

#[test]
fn shipped_resources_equal_the_library_data_and_start_values_are_the_default_preset() {
    for name in muscle::params::PRESETS {
        let file = resources().join("presets").join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&file).unwrap();
        assert_eq!(
            text,
            muscle::params::preset_toml(name).unwrap(),
            "{} differs from crates/muscle/presets",
            file.display()
        );
    }
    let curves = std::fs::read_to_string(resources().join("curves/thesis.toml")).unwrap();
    assert_eq!(
        MuscleCurves::from_toml(&curves).unwrap(),
        MuscleCurves::default()
    );
    // start values of the table are the rat_plantaris preset
    let p = MuscleParams::preset("rat_plantaris").unwrap();
    let s = new_slave("starts");
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(get(&s, vr::OPTIMAL_LENGTH), p.optimal_length);
    assert_eq!(get(&s, vr::MAX_ISOMETRIC_STRESS), p.max_isometric_stress);
    assert_eq!(get(&s, vr::TAU_ACT), p.tau_act);
    assert_eq!(get_int(&s, vr::N_MASSES), (OK, 16));
    assert_eq!(get(&s, vr::MTU_LENGTH), p.derived().l0);
    // Table 4.1: m_m = 5.71e-4 kg, F0 = 4.89 N
    assert!((get(&s, vr::MUSCLE_MASS) - 5.71e-4).abs() < 1e-9);
    assert!((get(&s, vr::MAX_ISOMETRIC_FORCE) - 4.89).abs() < 1e-9);
}

#[test]
fn preset_selects_the_base_and_explicit_parameters_override_it() {
    let slow = MuscleParams::preset("fibre_bundle_slow").unwrap();
    let s = new_slave("preset");
    // overrides first, preset afterwards: order does not matter
    assert_eq!(s.set_real(&[vr::DAMPING], &[0.08]), OK);
    assert_eq!(set_int(&s, vr::N_MASSES, 4), OK);
    // setting a value equal to the default preset's still overrides
    assert_eq!(s.set_real(&[vr::TAU_ACT], &[0.033]), OK);
    assert_eq!(set_str(&s, vr::PRESET, "fibre_bundle_slow"), OK);
    assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[slow.optimal_length]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK, "{:?}", s.take_logs());
    assert_eq!(get(&s, vr::DAMPING), 0.08);
    assert_eq!(get(&s, vr::TAU_ACT), 0.033);
    assert_eq!(get(&s, vr::MAX_STRAIN_RATE), slow.max_strain_rate);
    assert_eq!(get(&s, vr::OPTIMAL_LENGTH), slow.optimal_length);
    assert_eq!(get_int(&s, vr::N_MASSES), (OK, 4));
    assert_eq!(get_str(&s, vr::FIBRE_TYPE), (OK, "slow".to_string()));
    assert_eq!(
        get_str(&s, vr::PRESET),
        (OK, "fibre_bundle_slow".to_string())
    );
    let d = MuscleParams {
        n_masses: 4,
        ..slow.clone()
    }
    .derived();
    assert_eq!(get(&s, vr::MUSCLE_MASS), d.mass);
    // the simulation really uses them: 4 masses -> probe 4 is the end, at mtu_length
    assert_eq!(set_int(&s, vr::PROBE_INDEX, 4), OK);
    assert_eq!(get(&s, vr::PROBE_POSITION), slow.optimal_length);
    assert_eq!(set_int(&s, vr::PROBE_INDEX, 5), ERROR);
    assert!(errors(&s.take_logs()).contains("probe_index"));
}

#[test]
fn invalid_parameters_are_rejected_at_exit_initialization_naming_the_field() {
    // Values outside the declared [min, max] are refused when set (tests/hostile.rs checks
    // every bound); what remains for initialization are the combinations.
    for (r, name) in [
        (vr::TAU_ACT, "tau_act"),
        (vr::SCALE, "scale"),
        (vr::BETA, "beta"),
    ] {
        let s = new_slave("bad");
        assert_eq!(s.set_real(&[r], &[0.0]), ERROR, "{name} = 0");
        assert!(errors(&s.take_logs()).contains(name));
    }
    let cases: Vec<(Vec<P>, &str)> = vec![
        (
            vec![P::I(vr::N_MASSES, 0), P::B(vr::TENDON, true)],
            "`tendon`",
        ),
        (vec![P::B(vr::HISTORY_EFFECTS, true)], "`history_effects`"),
        (
            vec![P::R(vr::ADDED_MASS, 1e-4), P::I(vr::ADDED_MASS_INDEX, 17)],
            "`added_mass_index`",
        ),
        (vec![P::S(vr::PRESET, "no_such_preset")], "`preset`"),
        (vec![P::S(vr::CURVES, "missing.toml")], "`curves`"),
        (vec![P::I(vr::PROBE_INDEX, 17)], "`probe_index`"),
    ];
    for (params, field) in cases {
        let s = new_slave("bad");
        apply(&s, &params);
        assert_eq!(s.setup(0.0, None), OK);
        assert_eq!(s.enter_init(), OK);
        assert_eq!(s.exit_init(), ERROR, "{params:?}");
        let e = errors(&s.take_logs());
        assert!(e.contains(field), "{params:?}: {e}");
        // recoverable by reset
        assert_eq!(s.reset(), OK);
        assert_eq!(s.setup(0.0, None), OK);
        assert_eq!(s.enter_init(), OK);
        assert_eq!(
            s.exit_init(),
            OK,
            "{params:?} after reset: {:?}",
            s.take_logs()
        );
    }
    // a bad fibre type is rejected when set
    let s = new_slave("fibre");
    assert_eq!(set_str(&s, vr::FIBRE_TYPE, "medium"), ERROR);
    assert!(errors(&s.take_logs()).contains("`fibre_type`"));
}

/// The Chapter 4 work loop through DoStep (1 ms steps) against the library driven with the
/// same input the FMU builds (the same Hermite polynomials through the same calls), and
/// against the library's own exact-sinusoid run (the difference is the input
/// interpolation).
#[test]
fn chapter4_work_loop_reproduces_the_library() {
    let cycles = 3;
    let steps = 500;
    let s = chapter4_slave(&[]);
    let (k0, u0) = (get(&s, vr::KINETIC_ENERGY), get(&s, vr::ELASTIC_ENERGY));
    let work = drive(&s, 0, cycles * steps, true);
    let fmu_w = per_cycle(&work, steps);

    // The library, stepped exactly as the FMU steps it.
    let (p, motion, exc) = chapter4();
    let (x0, v0, a0) = motion.eval(0.0);
    let mut track = InputTrack::new(0.0, x0);
    track.pending_v = Some(v0);
    track.pending_a = Some(a0);
    track.commit(0.0);
    let [x, v, a, j] = track.taylor;
    let start = Motion::Polynomial {
        t0: 0.0,
        c: [x, v, 0.5 * a, j / 6.0],
    };
    let mut chain = Chain::new(p.clone(), EndCondition::Prescribed(start), None).unwrap();
    chain.enable_metabolics(Default::default());
    chain.set_excitation(exc.value_between(0.0, H)).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let mut lib_work = Vec::new();
    for k in 0..cycles * steps {
        let t = k as f64 * H;
        let (x, v, a) = motion.eval(t);
        track.pending_x = Some(x);
        track.pending_v = Some(v);
        track.pending_a = Some(a);
        sim.set_excitation(exc.value_between(t, t + H)).unwrap();
        track.commit(t);
        let EndCondition::Prescribed(m) = sim.chain().end() else {
            unreachable!()
        };
        let (xs, vs, _) = m.eval(t);
        let (xe, ve) = track.eval(t + H);
        sim.set_motion(
            Motion::Polynomial {
                t0: t,
                c: hermite(xs, vs, xe, ve, H),
            },
            false,
        )
        .unwrap();
        sim.advance_to(t + H).unwrap();
        lib_work.push(sim.observe().work);
    }
    let lib_w = per_cycle(&lib_work, steps);

    // The library's own work loop with the exact sinusoid (no interpolation).
    let mut chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    chain.enable_metabolics(Default::default());
    let mut exact = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let mut exact_w = Vec::new();
    let mut w_prev = 0.0;
    for c in 1..=cycles {
        exact.advance_with(&exc, c as f64 * 0.5).unwrap();
        let w = exact.observe().work;
        exact_w.push(w - w_prev);
        w_prev = w;
    }
    // The exact sinusoid stepped in the same 1 ms chunks: the remaining difference to the
    // FMU is the input interpolation alone.
    let (p, motion, exc) = chapter4();
    let mut chain = Chain::new(p, EndCondition::Prescribed(motion), None).unwrap();
    chain.enable_metabolics(Default::default());
    chain.set_excitation(exc.value_between(0.0, H)).unwrap();
    let mut chunked = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let mut chunked_work = Vec::new();
    for k in 0..cycles * steps {
        let t = k as f64 * H;
        chunked.set_excitation(exc.value_between(t, t + H)).unwrap();
        chunked.advance_to(t + H).unwrap();
        chunked_work.push(chunked.observe().work);
    }
    let chunked_w = per_cycle(&chunked_work, steps);
    eprintln!("work per cycle (J): FMU {fmu_w:?}\n  library, same input {lib_w:?}\n  library, exact sinusoid, 1 ms chunks {chunked_w:?}\n  library, exact sinusoid, advance_with {exact_w:?}");
    for c in 0..cycles {
        let rel = ((fmu_w[c] - lib_w[c]) / lib_w[c]).abs();
        assert!(rel <= 1e-6, "cycle {c}: FMU vs library {rel:e}");
        // The interpolated input (quadratic Taylor data, C1 Hermite steps) against the exact
        // sinusoid in the same 1 ms chunks: the interpolation alone. Against advance_with
        // (other step sequence): the integrator tolerance as well.
        let rel_interp = ((fmu_w[c] - chunked_w[c]) / chunked_w[c]).abs();
        let rel_exact = ((fmu_w[c] - exact_w[c]) / exact_w[c]).abs();
        eprintln!(
            "cycle {c}: |FMU - library| / W = {rel:e}; vs the exact sinusoid: {rel_interp:e} (same 1 ms chunks), {rel_exact:e} (advance_with)"
        );
        assert!(rel_interp < 1e-6, "cycle {c}: interpolation {rel_interp:e}");
        assert!(rel_exact < 1e-5, "cycle {c}: vs advance_with {rel_exact:e}");
    }
    // a steady active work loop: positive net work, cycles 2 and 3 agree
    assert!(fmu_w[2] > 0.0);
    assert!(((fmu_w[2] - fmu_w[1]) / fmu_w[2]).abs() < 1e-5);
    // the energy balance holds through the FMU outputs
    let ce = get(&s, vr::CE_WORK);
    let w = get(&s, vr::WORK);
    let k = get(&s, vr::KINETIC_ENERGY);
    let u = get(&s, vr::ELASTIC_ENERGY);
    let d = get(&s, vr::DISSIPATED_ENERGY);
    let resid = ce - (w + (k - k0) + (u - u0) + d);
    eprintln!("energy balance over {cycles} cycles: W_CE {ce:e}, residual {resid:e}");
    assert!(
        resid.abs() <= 1e-6 * cycles as f64 * fmu_w[2].abs(),
        "W_CE {ce} vs W + dK + dU + D: residual {resid:e}"
    );
    // metabolic outputs: the library's rates and energies (same state, so exactly), positive
    // energies, E_abs >= E for every model
    let rates = sim.metabolic_rates().unwrap();
    let energies = sim.metabolic_energies().unwrap();
    for m in 0..6 {
        assert_eq!(get(&s, vr::metabolic(m, 0)), rates[m].heat, "model {m}");
        assert_eq!(get(&s, vr::metabolic(m, 1)), rates[m].e, "model {m}");
        assert_eq!(get(&s, vr::metabolic(m, 2)), rates[m].e_abs, "model {m}");
        assert_eq!(get(&s, vr::metabolic(m, 3)), energies[m].0, "model {m}");
        assert_eq!(get(&s, vr::metabolic(m, 4)), energies[m].1, "model {m}");
    }
    for m in 0..6 {
        let e = get(&s, vr::metabolic(m, 3));
        let e_abs = get(&s, vr::metabolic(m, 4));
        assert!(e > 0.0 && e_abs >= e - 1e-15, "model {m}: {e} {e_abs}");
    }
}

#[test]
fn value_only_input_follows_the_signal_to_second_order() {
    let steps = 500;
    let s = chapter4_slave(&[]);
    let with = per_cycle(&drive(&s, 0, 2 * steps, true), steps);
    let s = chapter4_slave(&[]);
    let without = per_cycle(&drive(&s, 0, 2 * steps, false), steps);
    let rel = ((with[1] - without[1]) / with[1]).abs();
    eprintln!("work per cycle with derivatives {with:?}, value only {without:?}: rel {rel:e}");
    assert!(rel < 2e-5, "{rel:e}");
    // with no new input at all the end keeps following the last polynomial: at rest it
    // stays exactly where it is
    let s = started(&[]);
    let l = get(&s, vr::MTU_LENGTH);
    for k in 0..20 {
        assert_eq!(s.do_step(k as f64 * H, H), OK);
    }
    assert_eq!(get(&s, vr::MUSCLE_LENGTH), l);
    assert_eq!(get(&s, vr::MUSCLE_VELOCITY), 0.0);
    // a step of a value-only input (after at least three held values) is followed without
    // overshoot: the end reaches the new value in one step and stays there
    for k in 20..25 {
        assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[l]), OK);
        assert_eq!(s.do_step(k as f64 * H, H), OK);
    }
    let l1 = 1.01 * l;
    for k in 25..30 {
        assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[l1]), OK);
        assert_eq!(s.do_step(k as f64 * H, H), OK, "{:?}", s.take_logs());
        let x = get(&s, vr::MUSCLE_LENGTH);
        assert!((x - l1).abs() <= 1e-15 * l1, "step {k}: {x} vs {l1}");
        assert!(get(&s, vr::FORCE).is_finite());
    }
}

#[test]
fn get_set_state_is_bit_identical() {
    let s = chapter4_slave(&[P::I(vr::PROBE_INDEX, 9)]);
    drive(&s, 0, 150, true);
    let (st, mut saved) = s.get_state();
    assert_eq!(st, OK);
    let run = |s: &Slave| -> Vec<Vec<u64>> {
        (150..250)
            .map(|k| {
                drive(s, k, 1, k % 2 == 0);
                outputs(s)
            })
            .collect()
    };
    let first = run(&s);
    assert_eq!(s.set_state(saved), OK);
    let second = run(&s);
    assert_eq!(first, second);
    // also after the tunable probe index changed
    assert_eq!(set_int(&s, vr::PROBE_INDEX, 3), OK);
    assert_eq!(s.set_state(saved), OK);
    assert_eq!(get_int(&s, vr::PROBE_INDEX), (OK, 9));
    assert_eq!(run(&s), first);
    assert_eq!(s.free_state(&mut saved), OK);
}

#[test]
fn serialized_state_round_trips_across_instances() {
    let a = chapter4_slave(&[P::R(vr::DAMPING, 0.05), P::I(vr::PROBE_INDEX, 9)]);
    drive(&a, 0, 120, true);
    let (_, mut st) = a.get_state();
    let (s, bytes) = a.serialize(st);
    assert_eq!(s, OK);
    // B has other parameters (and another preset) and has not run
    let b = started(&[
        P::S(vr::PRESET, "fibre_bundle_fast"),
        P::I(vr::N_MASSES, 3),
        P::R(vr::MTU_LENGTH, 0.02),
    ]);
    let (s, mut st_b) = b.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", b.take_logs());
    assert_eq!(b.set_state(st_b), OK);
    assert_eq!(outputs(&a), outputs(&b));
    assert_eq!(get(&b, vr::DAMPING), 0.05);
    assert_eq!(get_int(&b, vr::N_MASSES), (OK, 16));
    for k in 120..200 {
        drive(&a, k, 1, true);
        drive(&b, k, 1, true);
        assert_eq!(outputs(&a), outputs(&b), "step {k}");
    }
    // re-serializing the deserialized state gives the same bytes
    let (_, again) = b.serialize(st_b);
    assert_eq!(again, bytes);
    // truncated / extended / corrupted buffers are rejected with a reason
    let c = started(&[]);
    for n in [
        0usize,
        8,
        59,
        61,
        100,
        bytes.len() / 2,
        bytes.len() - 9,
        bytes.len() - 1,
    ] {
        let (s, p) = c.deserialize(&bytes[..n]);
        assert_eq!(s, ERROR, "truncated to {n}");
        assert!(p.is_null());
        assert!(!errors(&c.take_logs()).is_empty());
        assert_eq!(c.reset(), OK);
    }
    let mut long = bytes.clone();
    long.push(0);
    assert_eq!(c.deserialize(&long).0, ERROR);
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 4;
    assert_eq!(c.deserialize(&flipped).0, ERROR);
    assert!(errors(&c.take_logs()).contains("checksum"));
    // a state saved before initialization round-trips too
    let fresh = new_slave("fresh");
    assert_eq!(set_str(&fresh, vr::PRESET, "fibre_bundle_slow"), OK);
    let (_, mut st0) = fresh.get_state();
    let (_, bytes0) = fresh.serialize(st0);
    let (s, mut st0b) = c.deserialize(&bytes0);
    assert_eq!(s, OK, "{:?}", c.take_logs());
    assert_eq!(c.set_state(st0b), OK);
    assert_eq!(c.setup(0.0, None), OK);
    assert_eq!(c.enter_init(), OK);
    assert_eq!(
        get_str(&c, vr::PRESET),
        (OK, "fibre_bundle_slow".to_string()),
        "{:?}",
        c.take_logs()
    );
    for (owner, p) in [
        (&a, &mut st),
        (&b, &mut st_b),
        (&fresh, &mut st0),
        (&c, &mut st0b),
    ] {
        assert_eq!(owner.free_state(p), OK);
    }
}

#[test]
fn instances_with_different_parameters_do_not_interfere() {
    let pa = [P::R(vr::DAMPING, 0.08)];
    let pb = [P::R(vr::SCALE, 5.0), P::B(vr::METABOLICS, false)];
    let alone = |p: &[P]| {
        let s = chapter4_slave(p);
        (0..200)
            .map(|k| {
                drive(&s, k, 1, true);
                outputs(&s)
            })
            .collect::<Vec<_>>()
    };
    let alone_a = alone(&pa);
    let alone_b = alone(&pb);
    let a = chapter4_slave(&pa);
    let b = chapter4_slave(&pb);
    let (mut oa, mut ob) = (Vec::new(), Vec::new());
    for k in 0..200 {
        drive(&a, k, 1, true);
        drive(&b, k, 1, true);
        oa.push(outputs(&a));
        ob.push(outputs(&b));
    }
    assert_eq!(oa, alone_a);
    assert_eq!(ob, alone_b);
    assert_ne!(alone_a, alone_b);
    // metabolics = false: the metabolic outputs are NaN, the mechanics still run
    assert!(get(&b, vr::metabolic(0, 0)).is_nan());
    assert!(get(&b, vr::FORCE) > 0.0);
}

#[test]
fn tendon_massless_and_history_configurations_run() {
    // tendon (Chapter 6): MTU length = muscle + tendon, force = tendon force
    let p = MuscleParams::preset("rat_plantaris").unwrap();
    let d = p.derived();
    let l_mtu = d.l0 + 1.02 * p.tendon_slack_length;
    let s = started(&[
        P::B(vr::TENDON, true),
        P::R(vr::MTU_LENGTH, l_mtu),
        P::R(vr::EXCITATION, 1.0),
        P::R(vr::DAMPING, 0.08),
    ]);
    for k in 0..100 {
        assert_eq!(s.do_step(k as f64 * H, H), OK, "{:?}", s.take_logs());
    }
    let (lm, lt) = (get(&s, vr::MUSCLE_LENGTH), get(&s, vr::TENDON_LENGTH));
    assert!((lm + lt - l_mtu).abs() < 1e-12, "{lm} + {lt} vs {l_mtu}");
    assert!(lt > p.tendon_slack_length && get(&s, vr::FORCE) > 0.1 * d.f0);
    // massless root model with the history element (Chapter 3)
    let s = started(&[
        P::S(vr::PRESET, "fibre_bundle_fast"),
        P::B(vr::HISTORY_EFFECTS, true),
        P::R(vr::MTU_LENGTH, 0.02),
        P::R(vr::EXCITATION, 1.0),
    ]);
    for k in 0..100 {
        assert_eq!(s.do_step(k as f64 * H, H), OK, "{:?}", s.take_logs());
    }
    // isometric at l0 (no history force: W_c = 0, l = l_e): F = F0 (a F_A(1) F_V(0) + F_P(1))
    // = F0 (a + F_P(1)); a -> 1 after 4 tau_act
    let f0 = get(&s, vr::MAX_ISOMETRIC_FORCE);
    let a = get(&s, vr::ACTIVATION);
    assert!(a > 0.95, "{a}");
    let fp = MuscleCurves::default().passive_force_length.value(1.0);
    let expected = f0 * (a + fp);
    assert!(
        (get(&s, vr::FORCE) - expected).abs() < 1e-9 * f0,
        "{} vs {expected}",
        get(&s, vr::FORCE)
    );
    // massless: the probe is the end
    assert_eq!(get(&s, vr::PROBE_POSITION), 0.02);
}

#[test]
fn bad_input_gets_the_right_status_and_a_logged_reason() {
    let cases: &[Rejected] = &[
        (
            "NaN excitation",
            |s| s.set_real(&[vr::EXCITATION], &[f64::NAN]),
            "not finite",
        ),
        (
            "inf excitation",
            |s| s.set_real(&[vr::EXCITATION], &[f64::INFINITY]),
            "not finite",
        ),
        (
            "excitation > 1",
            |s| s.set_real(&[vr::EXCITATION], &[1.5]),
            "outside [0, 1]",
        ),
        (
            "excitation < 0",
            |s| s.set_real(&[vr::EXCITATION], &[-0.1]),
            "outside [0, 1]",
        ),
        (
            "NaN position",
            |s| s.set_real(&[vr::MTU_LENGTH], &[f64::NAN]),
            "not finite",
        ),
        (
            "negative position",
            |s| s.set_real(&[vr::MTU_LENGTH], &[-0.01]),
            "outside [0, 100]",
        ),
        (
            "inf position derivative",
            |s| s.set_input_derivatives(&[vr::MTU_LENGTH], &[1], &[f64::INFINITY]),
            "not finite",
        ),
        (
            "excitation derivative",
            |s| s.set_input_derivatives(&[vr::EXCITATION], &[1], &[1.0]),
            "zero-order hold",
        ),
        (
            "negative step",
            |s| s.do_step(0.0, -1e-3),
            "communicationStepSize must be finite and > 0",
        ),
        (
            "wrong time",
            |s| s.do_step(1.0, 1e-3),
            "does not match the FMU time",
        ),
        (
            "unknown vr get",
            |s| s.get_real(&[4242]).0,
            "unknown value reference 4242",
        ),
        (
            "unknown vr set",
            |s| s.set_real(&[4242], &[1.0]),
            "unknown value reference 4242",
        ),
        (
            "output set",
            |s| s.set_real(&[vr::FORCE], &[1.0]),
            "cannot be set in this state",
        ),
        (
            "fixed real after init",
            |s| s.set_real(&[vr::DAMPING], &[0.1]),
            "is a fixed parameter",
        ),
        (
            "fixed integer after init",
            |s| set_int(s, vr::N_MASSES, 3),
            "is a fixed parameter",
        ),
        (
            "fixed string after init",
            |s| set_str(s, vr::PRESET, "rat_plantaris"),
            "is a fixed parameter",
        ),
        (
            "fixed boolean after init",
            |s| s.set_boolean(&[vr::TENDON], &[1]),
            "is a fixed parameter",
        ),
        (
            "calculated parameter",
            |s| s.set_real(&[vr::MUSCLE_MASS], &[1.0]),
            "calculatedParameter",
        ),
        (
            "probe beyond N",
            |s| set_int(s, vr::PROBE_INDEX, 20),
            "`probe_index`",
        ),
        (
            "wrong type",
            |s| s.get_boolean(&[vr::DAMPING]).0,
            "is of type Real, not Boolean",
        ),
    ];
    check_rejected(cases, || started(&[]), vr::FORCE, H);
    // a step too long to integrate is discarded before anything changes
    let s = started(&[]);
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    let before = outputs(&s);
    assert_eq!(s.do_step(0.0, 1e300), DISCARD);
    let logs = s.take_logs();
    assert!(
        logs.iter().any(|r| r
            .message
            .contains("outside the accepted range [1e-9, 3600] s")),
        "{logs:?}"
    );
    assert_eq!(outputs(&s), before);
    assert_eq!(s.last_successful_time(), (OK, 0.0));
    assert_eq!(s.reset(), OK);
    // DoStep before initialization: illegal call sequence, state unchanged, usable afterwards
    let s = new_slave("early");
    assert_eq!(s.do_step(0.0, H), ERROR);
    assert!(errors(&s.take_logs()).contains("illegal call sequence"));
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    assert_eq!(s.do_step(0.0, H), OK);
    // an error state is left by restoring a saved state, too
    let s = started(&[]);
    let (_, mut good) = s.get_state();
    assert_eq!(s.set_real(&[vr::EXCITATION], &[2.0]), ERROR);
    assert_eq!(s.do_step(0.0, H), ERROR);
    assert_eq!(s.set_state(good), OK);
    assert_eq!(s.do_step(0.0, H), OK);
    assert_eq!(s.free_state(&mut good), OK);
}

/// xorshift64*
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn f64(&mut self) -> f64 {
        match self.below(14) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -1.0,
            5 => 1e300,
            6 => 1.0,
            7..=9 => 0.0403 * (0.9 + 0.2 * self.unit()),
            _ => self.unit() * 0.1 - 0.02,
        }
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A value for `vr`: two times in three a plausible one (near the start value, inside
    /// [min, max]), else anything (NaN, inf, out of range).
    fn value_for(&mut self, vr: u32) -> f64 {
        if self.below(3) == 0 {
            return self.f64();
        }
        let all = <MtuFmu as fmi2_slave::Model>::variables();
        let Some(v) = all.iter().find(|v| v.vr == vr) else {
            return self.f64();
        };
        let x = match v.start {
            Some(fmi2_slave::Value::Real(s)) => s * (0.8 + 0.4 * self.unit()),
            _ => self.unit(),
        };
        x.clamp(v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX))
    }
    fn vr(&mut self) -> u32 {
        if self.below(3) == 0 {
            return [vr::EXCITATION, vr::MTU_LENGTH][self.below(2) as usize];
        }
        if self.below(6) == 0 {
            return self.next() as u32;
        }
        let all = <MtuFmu as fmi2_slave::Model>::variables();
        all[self.below(all.len() as u64) as usize].vr
    }
}

#[test]
fn random_call_sequences_never_crash() {
    let f = fmu();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut slaves: Vec<Slave> = Vec::new();
    let mut states: Vec<fmi2_testkit::FmuState> = Vec::new();
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    let mut counts = [0usize; 5];
    let mut steps_ok = 0usize;
    // status of the last call per instance; FRESH: just instantiated or reset
    const FRESH: i32 = -1;
    let mut last: Vec<i32> = Vec::new();
    let calls = 6000;
    for _ in 0..calls {
        if slaves.is_empty() || (slaves.len() < 3 && rng.below(60) == 0) {
            let s = new_slave("random");
            // keep the muscles small so that the sequence is fast
            set_int(&s, vr::N_MASSES, rng.below(4) as i32);
            slaves.push(s);
            last.push(FRESH);
            continue;
        }
        let i = rng.below(slaves.len() as u64) as usize;
        let s = &slaves[i];
        s.take_logs();
        // like a master: after an error often reset, after a reset often initialize
        let op = if last[i] == ERROR && rng.below(2) == 0 {
            17
        } else if last[i] == FRESH && rng.below(2) == 0 {
            32
        } else {
            rng.below(40)
        };
        let started_at = std::time::Instant::now();
        let status = match op {
            0 => s.setup(
                rng.f64(),
                if rng.below(2) == 0 {
                    Some(rng.f64())
                } else {
                    None
                },
            ),
            1 | 2 => s.enter_init(),
            3 | 4 => s.exit_init(),
            5..=9 | 36..=39 => {
                let (_, t) = s.last_successful_time();
                let t = if rng.below(5) == 0 { rng.f64() } else { t };
                let h = if rng.below(5) == 0 {
                    rng.f64()
                } else {
                    1e-3 * (1 + rng.below(20)) as f64
                };
                let st = s.do_step(t, h);
                steps_ok += usize::from(st == OK);
                st
            }
            10 | 11 => {
                let n = rng.below(4) as usize;
                let vrs: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
                s.get_real(&vrs).0
            }
            12..=14 => {
                let n = rng.below(3) as usize;
                let vrs: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
                let vals: Vec<f64> = vrs.iter().map(|&r| rng.value_for(r)).collect();
                s.set_real(&vrs, &vals)
            }
            15 => s.set_boolean(&[rng.vr()], &[rng.below(3) as i32 - 1]),
            16 => s.get_boolean(&[rng.vr()]).0,
            17 => s.reset(),
            18 => s.terminate(),
            19 => {
                let (st, p) = s.get_state();
                if !p.is_null() {
                    states.push(p);
                }
                st
            }
            20 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                s.set_state(states[k])
            }
            21 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                let mut p = states.swap_remove(k);
                s.free_state(&mut p)
            }
            22 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                let (st, bytes) = s.serialize(states[k]);
                if st == OK {
                    buffers.push(bytes);
                }
                st
            }
            23 if !buffers.is_empty() => {
                let k = rng.below(buffers.len() as u64) as usize;
                let mut b = buffers[k].clone();
                match rng.below(4) {
                    0 => b.truncate(rng.below(b.len() as u64 + 1) as usize),
                    1 => {
                        let j = rng.below(b.len() as u64) as usize;
                        b[j] ^= 1 << rng.below(8);
                    }
                    _ => {}
                }
                let (st, p) = s.deserialize(&b);
                if !p.is_null() {
                    states.push(p);
                }
                st
            }
            24 => s.set_input_derivatives(&[rng.vr()], &[rng.below(5) as i32 - 1], &[rng.f64()]),
            25 => {
                s.get_output_derivatives(&[rng.vr()], &[rng.below(3) as i32])
                    .0
            }
            26 => set_int(s, rng.vr(), rng.below(40) as i32 - 3),
            27 => get_int(s, rng.vr()).0,
            28 => {
                let v = [
                    "rat_plantaris",
                    "fibre_bundle_slow",
                    "",
                    "../x",
                    "thesis.toml",
                    "fast",
                    "slow",
                ];
                set_str(s, rng.vr(), v[rng.below(v.len() as u64) as usize])
            }
            29 => get_str(s, rng.vr()).0,
            30 => {
                let mut v = 0;
                unsafe { (f.fmi2GetStatus)(s.c, rng.below(6) as i32 - 1, &mut v) }
            }
            31 if slaves.len() > 1 && rng.below(20) == 0 => {
                let mut gone = slaves.swap_remove(i);
                last.swap_remove(i);
                gone.free();
                continue;
            }
            32..=35 => {
                // the whole initialization sequence at once
                let a = s.setup(0.0, None);
                let b = s.enter_init();
                let c = s.exit_init();
                a.max(b).max(c)
            }
            _ => continue,
        };
        assert!((OK..=FATAL).contains(&status), "status {status}");
        assert_ne!(status, FATAL, "a fatal status means a panic or corruption");
        counts[status as usize] += 1;
        last[i] = if op == 17 && status == OK {
            FRESH
        } else {
            status
        };
        let took = started_at.elapsed().as_secs_f64();
        assert!(took < 30.0, "call {op} took {took} s");
        if status == ERROR {
            if let Some(s) = slaves.get(i) {
                let logs = s.take_logs();
                assert!(
                    logs.iter()
                        .any(|r| r.status >= ERROR && !r.message.is_empty()),
                    "an error without a logged reason"
                );
            }
        }
    }
    for mut p in states {
        assert_eq!(slaves[0].free_state(&mut p), OK);
    }
    eprintln!("status counts [OK, Warning, Discard, Error, Fatal]: {counts:?}; {steps_ok} successful DoSteps");
    assert!(steps_ok > 200, "{steps_ok} successful steps");
    assert!(
        counts[OK as usize] > 500 && counts[ERROR as usize] > 100,
        "{counts:?}"
    );
}

/// Input derivatives that extrapolate the MTU length below zero within the step: the step
/// is discarded with the reason and the model is left at the start of the step.
#[test]
fn derivative_extrapolating_below_zero_discards_the_step() {
    let s = started(&[]);
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    let before = outputs(&s);
    assert_eq!(
        s.set_input_derivatives(&[vr::MTU_LENGTH], &[1], &[-1e3]),
        OK
    );
    assert_eq!(s.do_step(0.0, 1e-3), DISCARD);
    let logs = s.take_logs();
    assert!(
        logs.iter()
            .any(|r| r.message.contains("mtu_length extrapolated")),
        "{logs:?}"
    );
    assert_eq!(outputs(&s), before);
    assert_eq!(s.last_successful_time(), (OK, 0.0));
}
