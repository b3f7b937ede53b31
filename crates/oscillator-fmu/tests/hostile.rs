//! Hostile calls on the built oscillator FMU: values a careless or malicious master may send
//! (subnormal, huge, at and beyond the declared bounds), forged state buffers and extreme
//! steps. Every call runs under a wall-clock limit: a hang ends the test run with a message.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Duration;

use fmi2_testkit::hostile::{self, within};
use fmi2_testkit::{errors, Fmu, Slave, ERROR, OK};
use oscillator_fmu::{vr, Oscillator};

const LIMIT: Duration = Duration::from_secs(10);

fn so_path() -> PathBuf {
    fmi2_testkit::cdylib_path("OSCILLATOR_FMU_SO", "liboscillator_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the oscillator FMU binary"))
}

fn fresh() -> Slave<'static> {
    Slave::instantiate(fmu(), "osc", &fmi2_slave::guid::<Oscillator>(), None, false)
        .expect("instantiate")
}

fn init(s: &Slave) -> (i32, i32, i32) {
    within(LIMIT, "oscillator initialization", || {
        (s.setup(0.0, None), s.enter_init(), s.exit_init())
    })
}

/// A subnormal mass (the declared minimum used to be 0) made the matrix exponential square
/// 2^31 times: `fmi2DoStep` never returned. It is now refused when set, naming the variable.
#[test]
fn subnormal_mass_is_refused_and_never_hangs() {
    for m in [4e-312, 1e-310, 5e-324] {
        let s = fresh();
        let st = s.set_real(&[vr::MASS], &[m]);
        let log = errors(&s.take_logs());
        if st == OK {
            // Whatever the set did, the step must come back.
            let _ = init(&s);
            let r = within(
                LIMIT,
                &format!("fmi2DoStep(0, 1e-3) with mass {m:e}"),
                || s.do_step(0.0, 1e-3),
            );
            assert_ne!(r, OK, "mass {m:e}: a step with a subnormal mass succeeded");
        }
        assert_eq!(st, ERROR, "mass {m:e} accepted");
        assert!(log.contains("mass"), "mass {m:e}: {log}");
    }
}

/// A forged state (valid envelope and checksum) whose payload carries a subnormal mass is
/// refused by fmi2DeSerializeFMUstate, or at the latest the step after it fails fast.
#[test]
fn forged_state_with_subnormal_mass_is_refused() {
    let s = fresh();
    assert_eq!(init(&s), (OK, OK, OK));
    assert_eq!(s.do_step(0.0, 1e-3), OK);
    let (st, state) = s.get_state();
    assert_eq!(st, OK);
    let (st, bytes) = s.serialize(state);
    assert_eq!(st, OK);
    // payload: version byte, then mass, stiffness, damping, rest length (f64 each)
    for (what, offset, x) in [
        ("mass", 1, 4e-312),
        ("mass", 1, 5e-324),
        ("stiffness", 9, 1e-310),
        ("mass", 1, 1e308),
    ] {
        let forged = hostile::forge(&bytes, |p| hostile::put_f64(p, offset, x));
        let s = fresh();
        assert_eq!(init(&s), (OK, OK, OK));
        let (st, fs) = s.deserialize(&forged);
        if st == OK {
            assert_eq!(s.set_state(fs), OK);
            let r = within(
                LIMIT,
                &format!("fmi2DoStep after a forged {what} {x:e}"),
                || s.do_step(1e-3, 1e-3),
            );
            assert_ne!(r, OK, "forged {what} {x:e}: step succeeded");
        }
        assert_eq!(st, ERROR, "forged {what} = {x:e} accepted");
        let log = errors(&s.take_logs());
        assert!(log.contains(what), "forged {what} {x:e}: {log}");
    }
}

/// Extreme communication steps come back promptly with a non-OK status or finite outputs.
#[test]
fn extreme_steps_return_promptly_and_finite() {
    for h in [1e-300, 5e-324, 1e-12, 3601.0, 1e6, 1e300] {
        let s = fresh();
        assert_eq!(init(&s), (OK, OK, OK));
        let r = within(LIMIT, &format!("fmi2DoStep(0, {h:e})"), || {
            s.do_step(0.0, h)
        });
        let log = errors(&s.take_logs());
        assert!(
            hostile::longest_digit_run(&log) < 20,
            "h = {h:e}: a number in long decimal form: {log}"
        );
        if r == OK {
            let (st, y) = s.get_real(&[vr::POSITION, vr::VELOCITY, vr::ACCELERATION]);
            assert_eq!(st, OK);
            assert!(
                y.iter().all(|x| x.is_finite()),
                "h = {h:e}: fmi2OK with {y:?}"
            );
        }
    }
}

/// The declared min/max of every parameter are what the FMU accepts.
#[test]
fn declared_bounds_are_truthful() {
    let xml = fmu()
        .helper_string("fmi2slave_model_description")
        .expect("model description");
    let vars = hostile::variables(&xml);
    let bad = hostile::declared_bounds_violations(&vars, fresh, &[]);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A huge value is refused with the number in exponent notation, naming the variable.
#[test]
fn huge_values_are_refused_in_exponent_notation() {
    for (r, name) in [
        (vr::MASS, "mass"),
        (vr::FORCE, "force"),
        (vr::SCALE, "scale"),
    ] {
        let s = fresh();
        let st = s.set_real(&[r], &[1e300]);
        let log = errors(&s.take_logs());
        assert_eq!(st, ERROR, "{name} = 1e300 accepted");
        assert!(log.contains(name), "{log}");
        assert!(hostile::longest_digit_run(&log) < 20, "{log}");
    }
}

/// The random-call fuzzer (fmi2-testkit::hostile::Fuzz): hostile values for every variable,
/// extreme steps, forged state buffers, two threads with their own instances. The test
/// command runs 4 000 calls; `FUZZ_CALLS=100000 cargo test --release -p oscillator-fmu
/// --test hostile fuzz -- --nocapture` is the on-demand run (it prints the counts).
#[test]
fn fuzz_random_calls() {
    let fuzz = hostile::Fuzz {
        fmu: fmu(),
        fresh: &fresh,
        prepare: &|_, _| {},
        nan_allowed: &|_, _| false,
        steps: &[1e-3, 1e-3, 1e-2, 0.1, 1.0],
        strings: &[],
        limit: LIMIT,
        never_set: &[],
    };
    let n = hostile::fuzz_calls(4000);
    let c = fuzz.run_concurrently(0x05c1_11a7, n, 2);
    eprintln!("oscillator fuzz: {c}");
    assert_eq!(c.calls, n);
    assert_eq!(c.status[4], 0, "fatal: {c}");
    assert_eq!(c.ok_non_finite, 0, "{c}");
    assert_eq!(c.error_without_reason, 0, "{c}");
    assert!(
        c.steps_ok > n / 50,
        "too few successful steps to mean anything: {c}"
    );
}
