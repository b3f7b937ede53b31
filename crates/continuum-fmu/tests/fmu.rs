//! FMU-level tests of the continuum FMU: the built `libcontinuum_fmu.so` is loaded and driven
//! like a master (coarse Q1-P0 mesh, refinement 1, so the whole file runs in seconds).

use std::path::PathBuf;
use std::sync::OnceLock;

use continuum::fem::Model as FeModel;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{Protocol, Scheme, Simulation};
use continuum_fmu::{vr, ContinuumFmu};
use fmi2_testkit::calls::{get, set_int, set_str};
use fmi2_testkit::{errors, Fmu, Slave, DISCARD, ERROR, OK};

const PI: f64 = std::f64::consts::PI;

/// `CONTINUUM_FMU_SO`, else the newer of this profile's `.so` and the release one (which
/// `cargo xtask dist` builds before `cargo test` in tests/run_all.sh; with an unoptimised
/// faer the file takes about 10 times longer).
fn so_path() -> PathBuf {
    fmi2_testkit::newest_cdylib_path("CONTINUUM_FMU_SO", "libcontinuum_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the continuum FMU binary"))
}

/// Instantiated with the coarse Q1-P0 mesh, `scheme`, `scale`; initialized.
fn started(name: &str, scheme: &str, scale: f64) -> Slave<'static> {
    let s = Slave::instantiate(
        fmu(),
        name,
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
        false,
    )
    .expect("instantiate");
    assert_eq!(set_int(&s, vr::ELEMENT_ORDER, 1), OK);
    assert_eq!(set_int(&s, vr::REFINEMENT, 1), OK);
    assert_eq!(set_str(&s, vr::TIME_SCHEME, scheme), OK);
    assert_eq!(s.set_real(&[vr::SCALE], &[scale]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK, "{}", errors(&s.take_logs()));
    s
}

/// The Chapter 5 protocol signals: l(t) = L (1 + eps sin(4 pi t)) with its two
/// derivatives, excitation square wave (duty 0.3, onset at t = 0.1 s).
fn length_signal(l0: f64, eps: f64, t: f64) -> [f64; 3] {
    let w = 4.0 * PI;
    [
        l0 * (1.0 + eps * (w * t).sin()),
        l0 * eps * w * (w * t).cos(),
        -l0 * eps * w * w * (w * t).sin(),
    ]
}

fn excitation(t: f64) -> f64 {
    let x = (2.0 * t - 0.2).rem_euclid(1.0);
    if x < 0.3 {
        1.0
    } else {
        0.0
    }
}

/// One communication step of the protocol at `t` (value + both derivatives).
fn drive(s: &Slave, l0: f64, t: f64, h: f64) -> i32 {
    let l = length_signal(l0, 0.05, t);
    assert_eq!(
        s.set_real(
            &[vr::MTU_LENGTH, vr::EXCITATION],
            &[l[0], excitation(t + 0.5 * h)]
        ),
        OK
    );
    assert_eq!(
        s.set_input_derivatives(&[vr::MTU_LENGTH, vr::MTU_LENGTH], &[1, 2], &[l[1], l[2]]),
        OK
    );
    s.do_step(t, h)
}

const OUTS: [u32; 12] = [
    vr::FORCE,
    vr::MUSCLE_LENGTH,
    vr::MUSCLE_VELOCITY,
    vr::ACTIVATION,
    vr::WORK,
    vr::KINETIC_ENERGY,
    vr::ELASTIC_ENERGY,
    vr::DISSIPATED_ENERGY,
    vr::CE_WORK,
    vr::ED_MUSCLE_ACTIVE,
    vr::PROBE_POSITION,
    vr::PROBE_ACCELERATION,
];

fn outputs(s: &Slave) -> Vec<u64> {
    let (st, v) = s.get_real(&OUTS);
    assert_eq!(st, OK);
    v.iter().map(|x| x.to_bits()).collect()
}

fn library(scheme: Scheme, scale: f64) -> Simulation {
    let g = Geometry::table_5_2(20.0, scale);
    let mesh = Mesh::muscle(&g, Resolution::level(1), 1).expect("mesh");
    let model = FeModel::new(mesh, Materials::default()).expect("model");
    Simulation::new(model, scheme, Protocol::chapter5(0.05, 1.0)).expect("sim")
}

/// The FMU's force and work equal the library driven with the same step inputs (bit for
/// bit), and its work per cycle is within 1e-3 of the library's own protocol run with the
/// exact sinusoid at every step end (the FMU follows the master's quadratic Taylor
/// polynomial over each step).
#[test]
fn work_loop_reproduces_the_library() {
    let s = started("wl", "backward_euler", 1.0);
    let l0 = get(&s, vr::REST_LENGTH);
    assert!((l0 - 0.27).abs() < 1e-12);
    let mut lib = library(Scheme::BackwardEuler, 1.0);
    let h = 0.01;
    let n = 50;
    for k in 0..n {
        let t = k as f64 * h;
        assert_eq!(drive(&s, l0, t, h), OK, "{}", errors(&s.take_logs()));
        let l = length_signal(l0, 0.05, t);
        let end = l[0] + l[1] * h + 0.5 * l[2] * h * h;
        lib.step_driven(h, excitation(t + 0.5 * h), end - l0)
            .expect("library step");
        let rec = lib.records.last().expect("record");
        assert_eq!(
            get(&s, vr::FORCE).to_bits(),
            rec.force.to_bits(),
            "step {k}"
        );
        assert_eq!(
            get(&s, vr::WORK).to_bits(),
            (-rec.account.external_work).to_bits()
        );
        assert_eq!(get(&s, vr::ACTIVATION).to_bits(), rec.activation.to_bits());
    }
    let w_fmu = get(&s, vr::WORK);
    let mut exact = library(Scheme::BackwardEuler, 1.0);
    for _ in 0..n {
        exact.step().expect("protocol step");
    }
    let w_exact = -exact.records.last().expect("record").account.external_work;
    let c = exact.cycle(0).expect("cycle");
    println!("work: FMU {w_fmu:.6e} J, library (exact sinusoid) {w_exact:.6e} J, cycle trapezoid {:.6e} J", c.work);
    assert!(w_fmu > 0.0, "a motor loop does positive work");
    assert!(
        ((w_fmu - w_exact) / w_exact).abs() < 1e-3,
        "{w_fmu} vs {w_exact}"
    );
    // Peak tension during the burst, and the muscle really followed the input.
    let lm = get(&s, vr::MUSCLE_LENGTH);
    let l_end = length_signal(l0, 0.05, 0.5)[0];
    assert!((lm - l_end).abs() < 1e-4 * l0, "{lm} vs {l_end}");
}

/// Energy bookkeeping through the FMU: backward Euler dissipates (positive, percent level),
/// Newmark keeps the residual two orders smaller, BDF2 (second order, dissipative) lies between.
#[test]
fn dissipation_is_reported() {
    let mut d = Vec::new();
    for scheme in ["backward_euler", "newmark", "bdf2"] {
        let s = started(scheme, scheme, 1.0);
        let l0 = get(&s, vr::REST_LENGTH);
        for k in 0..50 {
            assert_eq!(drive(&s, l0, k as f64 * 0.01, 0.01), OK);
        }
        let diss = get(&s, vr::DISSIPATED_ENERGY);
        let ce = get(&s, vr::CE_WORK);
        println!(
            "{scheme}: dissipated {diss:.4e} J of ce_work {ce:.4e} J, work {:.4e} J",
            get(&s, vr::WORK)
        );
        assert!(ce > 0.0);
        d.push(diss / ce);
    }
    assert!(d[0] > 0.01 && d[0] < 0.5, "backward Euler {}", d[0]);
    assert!(d[1].abs() < 0.01 * d[0], "Newmark {} vs BE {}", d[1], d[0]);
    assert!(
        d[2] > d[1].abs() && d[2] < 0.2 * d[0],
        "BDF2 {} vs BE {}, Newmark {}",
        d[2],
        d[0],
        d[1]
    );
}

/// fmi2GetFMUstate / SetFMUstate and serialization give bit-identical continuations.
#[test]
fn state_get_set_and_serialize_are_exact() {
    // BDF2 also carries the previous step's displacement and velocity in its state.
    for scheme in ["backward_euler", "bdf2"] {
        state_roundtrip(scheme);
    }
}

fn state_roundtrip(scheme: &str) {
    let s = started("st", scheme, 1.0);
    let l0 = get(&s, vr::REST_LENGTH);
    let h = 0.01;
    for k in 0..15 {
        assert_eq!(drive(&s, l0, k as f64 * h, h), OK);
    }
    let (st, state) = s.get_state();
    assert_eq!(st, OK);
    let (st, bytes) = s.serialize(state);
    assert_eq!(st, OK);
    let mut first = Vec::new();
    for k in 15..30 {
        assert_eq!(drive(&s, l0, k as f64 * h, h), OK);
        first.push(outputs(&s));
    }
    assert_eq!(s.set_state(state), OK, "{}", errors(&s.take_logs()));
    for (i, k) in (15..30).enumerate() {
        assert_eq!(drive(&s, l0, k as f64 * h, h), OK);
        assert_eq!(outputs(&s), first[i], "{scheme}: restored state, step {k}");
    }
    // Into a fresh instance (which rebuilds its discretisation from the payload).
    let other = started("other", "newmark", 2.5);
    let (st, restored) = other.deserialize(&bytes);
    assert_eq!(st, OK);
    assert_eq!(
        other.set_state(restored),
        OK,
        "{}",
        errors(&other.take_logs())
    );
    assert!((get(&other, vr::REST_LENGTH) - l0).abs() < 1e-15);
    for (i, k) in (15..30).enumerate() {
        assert_eq!(drive(&other, l0, k as f64 * h, h), OK);
        assert_eq!(
            outputs(&other),
            first[i],
            "{scheme}: deserialized state, step {k}"
        );
    }
}

/// A step the solver cannot take is discarded and leaves the model where it was; bad
/// parameters are named.
#[test]
fn failures_are_reported_and_rolled_back() {
    let s = started("fail", "backward_euler", 1.0);
    let l0 = get(&s, vr::REST_LENGTH);
    for k in 0..5 {
        assert_eq!(drive(&s, l0, k as f64 * 0.01, 0.01), OK);
    }
    let before = outputs(&s);
    // Crush the muscle to a fifth of its length in 10 ms.
    assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[0.2 * l0]), OK);
    let st = s.do_step(0.05, 0.01);
    let logs = s.take_logs();
    assert!(st == DISCARD || st == ERROR, "status {st}");
    assert!(!errors(&logs).is_empty() || st == DISCARD);
    if st == DISCARD {
        assert_eq!(outputs(&s), before, "rolled back");
    }

    let bad = Slave::instantiate(
        fmu(),
        "bad",
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
        false,
    )
    .expect("instantiate");
    assert_eq!(set_str(&bad, vr::TIME_SCHEME, "rk4"), ERROR);
    assert!(errors(&bad.take_logs()).contains("time_scheme"));
    let bad = Slave::instantiate(
        fmu(),
        "bad2",
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
        false,
    )
    .expect("instantiate");
    // outside the declared [min, max]: refused when set (tests/hostile.rs checks every bound)
    assert_eq!(bad.set_real(&[vr::TAU_ACT], &[0.0]), ERROR);
    assert!(errors(&bad.take_logs()).contains("tau_act"));
}

/// Mass and volume scale with s^3; the rest length with s.
#[test]
fn calculated_parameters_scale() {
    let a = started("a", "quasi_static", 1.0);
    let b = started("b", "quasi_static", 2.5);
    let r = get(&b, vr::MASS) / get(&a, vr::MASS);
    assert!((r - 2.5f64.powi(3)).abs() < 1e-9, "{r}");
    assert!((get(&b, vr::REST_LENGTH) - 0.675).abs() < 1e-12);
    // Table 5.2 at alpha0 = 20 deg: L_apo 0.208, L_f 0.065, width 0.055, h 0.003.
    let v = get(&a, vr::VOLUME);
    let expected = 0.055 * (0.208 * 0.065 * (20f64).to_radians().sin() + 2.0 * 0.208 * 0.003);
    assert!(
        ((v - expected) / expected).abs() < 1e-3,
        "{v} vs {expected}"
    );
}
