//! Hostile calls on the built mtu FMU: extreme steps and inputs, values at and beyond the
//! declared bounds. Every call runs under a wall-clock limit: a hang ends the test run.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use fmi2_testkit::calls::{set_int, set_str};
use fmi2_testkit::hostile::{self, within};
use fmi2_testkit::{errors, Fmu, Slave, DISCARD, ERROR, OK};
use mtu_fmu::{vr, MtuFmu};

fn so_path() -> PathBuf {
    fmi2_testkit::cdylib_path("MTU_FMU_SO", "libmtu_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the mtu FMU binary"))
}

fn resource_uri() -> String {
    format!(
        "file://{}",
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("resources")
            .display()
    )
}

fn fresh() -> Slave<'static> {
    Slave::instantiate(
        fmu(),
        "mtu",
        &fmi2_slave::guid::<MtuFmu>(),
        Some(&resource_uri()),
        false,
    )
    .expect("instantiate")
}

fn started() -> Slave<'static> {
    let s = fresh();
    let init = within(Duration::from_secs(30), "mtu initialization", || {
        (s.setup(0.0, None), s.enter_init(), s.exit_init())
    });
    assert_eq!(init, (OK, OK, OK), "{}", errors(&s.take_logs()));
    s
}

fn outputs(s: &Slave) -> Vec<f64> {
    let vrs: Vec<u32> = (vr::FORCE..=vr::PROBE_ACCELERATION)
        .chain(vr::METABOLIC_BASE..vr::METABOLIC_BASE + 60)
        .filter(|r| r % 10 < 5 || *r < vr::METABOLIC_BASE)
        .collect();
    let (st, y) = s.get_real(&vrs);
    assert_eq!(st, OK, "{}", errors(&s.take_logs()));
    y
}

/// `fmi2DoStep(0, 1e-300)` returned fmi2OK with NaN force and lengths. A step below the
/// documented minimum is now discarded (model unchanged), and no step returns fmi2OK with a
/// non-finite output.
#[test]
fn tiny_step_never_returns_ok_with_nan() {
    for h in [1e-300, 5e-324, 1e-200, 1e-15] {
        let s = started();
        let before = outputs(&s);
        let r = within(
            Duration::from_secs(10),
            &format!("fmi2DoStep(0, {h:e})"),
            || s.do_step(0.0, h),
        );
        let log = s
            .take_logs()
            .iter()
            .map(|l| l.message.clone())
            .collect::<Vec<_>>()
            .join("\n");
        if r == OK {
            let y = outputs(&s);
            assert!(
                y.iter().all(|x| x.is_finite()),
                "h = {h:e}: fmi2OK with non-finite outputs {y:?}"
            );
        } else {
            assert_eq!(r, DISCARD, "h = {h:e}: {log}");
            let y = outputs(&s);
            assert_eq!(
                y.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "h = {h:e}: discarded step changed the outputs"
            );
        }
        assert!(hostile::longest_digit_run(&log) < 20, "{log}");
    }
}

/// At `mtu_length` = 2.0 m (50 L0) one `fmi2DoStep(0.1, 100)` ran for more than 900 s. The
/// work of one step is bounded: the step is discarded when the integrator's budget is used
/// up, with the model left at the start of the step.
#[test]
fn work_per_step_is_bounded() {
    let s = fresh();
    assert_eq!(s.set_real(&[vr::EXCITATION], &[1.0]), OK);
    assert_eq!(
        (s.setup(0.0, None), s.enter_init(), s.exit_init()),
        (OK, OK, OK)
    );
    let r = within(Duration::from_secs(60), "fmi2DoStep(0, 0.1)", || {
        s.do_step(0.0, 0.1)
    });
    assert_eq!(r, OK, "{}", errors(&s.take_logs()));
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    // The master moves the end to 2.0 m (50 L0) at t = 0.1 s.
    assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[2.0]), OK);
    let before = outputs(&s);
    let t0 = Instant::now();
    let r = within(
        Duration::from_secs(60),
        "fmi2DoStep(0.1, 100) at 2.0 m",
        || s.do_step(0.1, 100.0),
    );
    let wall = t0.elapsed();
    let log = s.take_logs();
    eprintln!("fmi2DoStep(0.1, 100) at 2.0 m: status {r} after {wall:?}");
    assert_eq!(r, DISCARD, "{log:?}");
    assert!(
        log.iter().any(|l| l.message.contains("budget")),
        "the reason names the step budget: {log:?}"
    );
    assert_eq!(s.last_successful_time(), (OK, 0.1));
    let after = outputs(&s);
    assert_eq!(
        after.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        "the discarded step left the model at the start of the step"
    );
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
        &[(
            "probe_index",
            "its upper bound is n_masses (checked at initialization); 256 is the largest n_masses",
        )],
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Huge values are refused or discarded with numbers in exponent notation.
#[test]
fn huge_values_are_reported_in_exponent_notation() {
    let s = started();
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    let r = s.do_step(0.0, 1e300);
    let log = s
        .take_logs()
        .iter()
        .map(|l| l.message.clone())
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(r, OK);
    for (r, name) in [
        (vr::EXCITATION, "excitation"),
        (vr::MTU_LENGTH, "mtu_length"),
        (vr::SCALE, "scale"),
    ] {
        let s = fresh();
        let st = s.set_real(&[r], &[1e300]);
        let log = errors(&s.take_logs());
        assert_eq!(st, ERROR, "{name} = 1e300 accepted");
        assert!(log.contains(name), "{log}");
        assert!(hostile::longest_digit_run(&log) < 20, "{log}");
    }
    assert!(hostile::longest_digit_run(&log) < 20, "{log}");
}

/// The per-call wall-clock limit: 10 s for an optimised binary; 60 s for the unoptimised
/// debug `.so` the test command builds (about ten times slower per integrator step).
fn call_limit() -> Duration {
    if so_path().to_string_lossy().contains("/release/") {
        Duration::from_secs(10)
    } else {
        Duration::from_secs(60)
    }
}

/// The random-call fuzzer (fmi2-testkit::hostile::Fuzz): hostile values for every variable,
/// extreme steps, forged state buffers, two threads with their own instances. The test
/// command runs 3 000 calls; `FUZZ_CALLS=100000 cargo test --release -p mtu-fmu --test
/// hostile fuzz -- --nocapture` is the on-demand run (it prints the counts).
#[test]
fn fuzz_random_calls() {
    let fuzz = hostile::Fuzz {
        fmu: fmu(),
        fresh: &fresh,
        // most instances small (fast); the fuzzer may still set n_masses itself
        prepare: &|s, rng| {
            let _ = set_int(s, vr::N_MASSES, *rng.pick(&[0, 1, 2, 4, 16]));
        },
        // documented: the metabolic outputs are NaN when metabolics = false
        nan_allowed: &|s, v| {
            v.vr >= vr::METABOLIC_BASE
                && v.vr < vr::METABOLIC_BASE + 60
                && s.get_boolean(&[vr::METABOLICS]).1 == [0]
        },
        steps: &[1e-3, 1e-3, 2e-3, 1e-2, 0.1, 1.0],
        strings: &[
            "rat_plantaris",
            "fibre_bundle_slow",
            "fibre_bundle_fast",
            "",
            "../x",
            "thesis.toml",
            "fast",
            "slow",
            "/etc/passwd",
        ],
        limit: call_limit(),
        never_set: &[],
    };
    let n = hostile::fuzz_calls(3000);
    let c = fuzz.run_concurrently(0x0a17_c0de, n, 2);
    eprintln!("mtu fuzz: {c}");
    assert_eq!(c.calls, n);
    assert_eq!(c.status[4], 0, "fatal: {c}");
    assert_eq!(c.ok_non_finite, 0, "{c}");
    assert_eq!(c.error_without_reason, 0, "{c}");
    assert!(
        c.steps_ok > n / 50,
        "too few successful steps to mean anything: {c}"
    );
}

/// A master that does not pass the connected initial value (the oscillator's 0.02 m) leaves
/// `mtu_length` at its start value 0.0403 m through initialization and sets 0.02 m at the
/// first step. That jump, with a single previous sample, used to be extrapolated at the
/// secant slope to a negative length a few steps later ("mtu_length extrapolated ... to
/// -0.0033 m" at t = 0.023 s). The first step now restarts the input track at the new value
/// with a logged warning (fmi2Warning), and the run continues.
#[test]
fn first_step_input_jump_restarts_with_a_warning() {
    let s = fresh();
    assert_eq!(set_str(&s, vr::PRESET, "fibre_bundle_fast"), OK);
    assert_eq!(set_int(&s, vr::N_MASSES, 0), OK);
    assert_eq!(s.set_real(&[vr::EXCITATION], &[1.0]), OK);
    assert_eq!(
        (s.setup(0.0, None), s.enter_init(), s.exit_init()),
        (OK, OK, OK)
    );
    assert_eq!(s.set_debug_logging(true, &[]), OK);
    let (_, l) = s.get_real(&[vr::MTU_LENGTH]);
    assert_eq!(l[0], 0.0403, "the declared start value (rat plantaris l0)");
    let mut t = 0.0;
    for k in 0..100 {
        assert_eq!(s.set_real(&[vr::MTU_LENGTH], &[0.02]), OK);
        let st = s.do_step(t, 1e-3);
        let logs = s.take_logs();
        if k == 0 {
            assert_eq!(st, fmi2_testkit::WARNING, "{logs:?}");
            assert!(
                logs.iter()
                    .any(|r| r.message.contains("restarts from 0.02 m")),
                "{logs:?}"
            );
        } else {
            assert_eq!(st, OK, "step {k} at t = {t}: {logs:?}");
        }
        t += 1e-3;
    }
    let (_, y) = s.get_real(&[vr::MUSCLE_LENGTH, vr::FORCE]);
    assert!((y[0] - 0.02).abs() < 1e-9, "{y:?}");
    assert!(y[1] > 0.0 && y[1].is_finite(), "{y:?}");
}
