//! Hostile calls on the built continuum FMU (coarse Q1-P0 mesh, refinement 1): extreme steps,
//! subnormal and tiny parameters, values at and beyond the declared bounds. Every call runs
//! under a wall-clock limit: a hang ends the test run with a message.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Duration;

use continuum_fmu::{vr, ContinuumFmu};
use fmi2_testkit::calls::set_int;
use fmi2_testkit::hostile::{self, within};
use fmi2_testkit::{errors, Fmu, Slave, DISCARD, ERROR, OK};

const LIMIT: Duration = Duration::from_secs(10);

/// As in tests/fmu.rs: `CONTINUUM_FMU_SO`, else the newer of this profile's `.so` and the
/// release one.
fn so_path() -> PathBuf {
    fmi2_testkit::newest_cdylib_path("CONTINUUM_FMU_SO", "libcontinuum_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the continuum FMU binary"))
}

/// The per-call wall-clock limit of the fuzzer: 10 s for an optimised binary; 120 s for the
/// unoptimised debug `.so` (faer without optimisation is about ten times slower: building the
/// Q2 mesh's initial equilibrium alone takes seconds).
fn call_limit() -> Duration {
    if so_path().to_string_lossy().contains("/release/") {
        LIMIT
    } else {
        Duration::from_secs(120)
    }
}

/// Instantiated with the smallest mesh (Q1-P0, refinement 1), nothing else set.
fn fresh() -> Slave<'static> {
    let s = Slave::instantiate(
        fmu(),
        "continuum",
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
        false,
    )
    .expect("instantiate");
    assert_eq!(set_int(&s, vr::ELEMENT_ORDER, 1), OK);
    assert_eq!(set_int(&s, vr::REFINEMENT, 1), OK);
    s
}

fn init(s: &Slave) -> (i32, i32, i32) {
    within(Duration::from_secs(60), "continuum initialization", || {
        (s.setup(0.0, None), s.enter_init(), s.exit_init())
    })
}

fn started() -> Slave<'static> {
    let s = fresh();
    assert_eq!(init(&s), (OK, OK, OK), "{}", errors(&s.take_logs()));
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    s
}

fn all_messages(s: &Slave) -> String {
    s.take_logs()
        .iter()
        .map(|l| l.message.clone())
        .collect::<Vec<_>>()
        .join("\n")
}

fn outputs(s: &Slave) -> Vec<f64> {
    let vrs: Vec<u32> = (vr::FORCE..=vr::END_ACCELERATION).collect();
    let (st, y) = s.get_real(&vrs);
    assert_eq!(st, OK);
    y
}

/// A large finite step (3601 s, 1e6 s, 1e300 s) ran for more than 30 s. It is now refused
/// promptly with fmi2Discard, the model left at the start of the step.
#[test]
fn large_steps_are_discarded_promptly() {
    for h in [3601.0, 1e6, 1e300] {
        let s = started();
        let before = outputs(&s);
        let r = within(LIMIT, &format!("fmi2DoStep(0, {h:e})"), || {
            s.do_step(0.0, h)
        });
        let log = all_messages(&s);
        assert_eq!(r, DISCARD, "h = {h:e}: {log}");
        assert!(hostile::longest_digit_run(&log) < 20, "{log}");
        assert_eq!(s.last_successful_time(), (OK, 0.0));
        assert_eq!(
            outputs(&s).iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            before.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
}

/// A subnormal `internal_step` (declared min 0) hung initialization or the first step. It
/// is now refused when set, naming the variable.
#[test]
fn subnormal_internal_step_is_refused() {
    for dt in [5e-324, 1e-310, 1e-300] {
        let s = fresh();
        let st = s.set_real(&[vr::INTERNAL_STEP], &[dt]);
        let log = errors(&s.take_logs());
        if st == OK {
            let _ = init(&s);
            let r = within(
                LIMIT,
                &format!("fmi2DoStep(0, 0.01) with internal_step {dt:e}"),
                || s.do_step(0.0, 0.01),
            );
            assert_ne!(r, OK, "internal_step {dt:e}: the step succeeded");
        }
        assert_eq!(st, ERROR, "internal_step = {dt:e} accepted");
        assert!(log.contains("internal_step"), "{log}");
    }
}

/// `fmi2DoStep(0, 1e-300)` returned fmi2OK with a NaN force, on that step and every later
/// one. No step returns fmi2OK with a non-finite output.
#[test]
fn tiny_step_never_returns_ok_with_nan() {
    for h in [1e-300, 5e-324, 1e-15] {
        let s = started();
        let mut t = 0.0;
        for (k, step) in [h, 0.01, 0.01].into_iter().enumerate() {
            let r = within(LIMIT, &format!("fmi2DoStep({t}, {step:e})"), || {
                s.do_step(t, step)
            });
            let log = all_messages(&s);
            if r != OK {
                assert_eq!(r, DISCARD, "h = {h:e}, step {k}: {log}");
                break;
            }
            let y = outputs(&s);
            assert!(
                y.iter().all(|x| x.is_finite()),
                "h = {h:e}, step {k}: fmi2OK with non-finite outputs {y:?}"
            );
            t += step;
        }
    }
}

/// At a tiny `max_isometric_stress` the message said Newton "did not converge after 1
/// iterations (residual 2.4e-12)". Such a value is refused when set, naming the variable and
/// its range.
#[test]
fn tiny_max_isometric_stress_is_refused_with_its_range() {
    let s = fresh();
    let st = s.set_real(&[vr::MAX_ISOMETRIC_STRESS], &[1e-3]);
    let log = errors(&s.take_logs());
    assert_eq!(st, ERROR, "max_isometric_stress = 1e-3 accepted");
    assert!(log.contains("max_isometric_stress"), "{log}");
    assert!(log.contains("outside ["), "{log}");
}

/// The declared min/max of every parameter are what the FMU accepts.
#[test]
fn declared_bounds_are_truthful() {
    let xml = fmu()
        .helper_string("fmi2slave_model_description")
        .expect("model description");
    let vars = hostile::variables(&xml);
    let bad = hostile::declared_bounds_violations(
        &vars,
        fresh,
        &[
            (
                "refinement",
                "the fuzz mesh is fixed at refinement 1; finer meshes take minutes to build",
            ),
            ("element_order", "set by fresh() to 1"),
        ],
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The random-call fuzzer (fmi2-testkit::hostile::Fuzz) on the smallest mesh: hostile values
/// for every variable, extreme steps, forged state buffers, two threads with their own
/// instances. `refinement` and `element_order` stay at the smallest mesh (a finer one takes
/// minutes to build, which is not a hang but not what this checks). The test command runs
/// 300 calls (about 3 min with the unoptimised debug binary, seconds optimised);
/// `FUZZ_CALLS=5000 cargo test --release -p continuum-fmu --test hostile fuzz --
/// --nocapture` is the on-demand run (it prints the counts).
#[test]
fn fuzz_random_calls() {
    let fuzz = hostile::Fuzz {
        fmu: fmu(),
        fresh: &|| {
            let s = fresh();
            assert_eq!(s.set_debug_logging(false, &[]), OK);
            s
        },
        prepare: &|_, _| {},
        nan_allowed: &|_, _| false,
        steps: &[1e-3, 5e-3, 1e-2, 1e-2, 2e-2],
        strings: &[
            "backward_euler",
            "newmark",
            "bdf2",
            "quasi_static",
            "rk4",
            "",
        ],
        limit: call_limit(),
        never_set: &["refinement", "element_order"],
    };
    let n = hostile::fuzz_calls(300);
    let c = fuzz.run_concurrently(0xc0_4717, n, 2);
    eprintln!("continuum fuzz: {c}");
    assert_eq!(c.calls, n);
    assert_eq!(c.status[4], 0, "fatal: {c}");
    assert_eq!(c.ok_non_finite, 0, "{c}");
    assert_eq!(c.error_without_reason, 0, "{c}");
    assert!(c.steps_ok > 0, "no successful step: {c}");
}
