//! The FMI 3.0 export of the continuum muscle (`fmi3_slave::export_fmi3!`): every FMI 3.0 symbol
//! present, the checked-in FMI 3.0 model description current, the same outputs as the FMI 2.0
//! export of the same binary bit for bit, the state machine and argument checks, FMU states,
//! and the random hostile-call suite.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Duration;

use continuum_fmu::{vr, ContinuumFmu};
use fmi2_testkit::fmi3::{compare_with_fmi2, Fmu3, Fuzz3, Slave3};
use fmi2_testkit::{errors, hostile, Fmu, Slave, ERROR, OK};

fn so_path() -> PathBuf {
    fmi2_testkit::newest_cdylib_path("CONTINUUM_FMU_SO", "libcontinuum_fmu.so")
}

fn fmu3() -> &'static Fmu3 {
    static FMU: OnceLock<Fmu3> = OnceLock::new();
    FMU.get_or_init(|| Fmu3::load(&so_path()).expect("load the FMU binary through FMI 3.0"))
}

fn fmu2() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the FMU binary through FMI 2.0"))
}

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn resource_path() -> Option<String> {
    let r = resources();
    r.is_dir().then(|| format!("{}/", r.display()))
}

fn resource_uri() -> Option<String> {
    let r = resources();
    r.is_dir().then(|| format!("file://{}", r.display()))
}

fn token() -> String {
    fmi3_slave::instantiation_token::<ContinuumFmu>()
}

/// Instantiated with the smallest mesh (Q1-P0, refinement 1).
fn fresh3() -> Slave3<'static> {
    let s = Slave3::instantiate(fmu3(), "fmi3", &token(), resource_path().as_deref(), false)
        .expect("instantiate through FMI 3.0");
    assert_eq!(s.set_i32(&[vr::ELEMENT_ORDER, vr::REFINEMENT], &[1, 1]), OK);
    s
}

/// Instantiated with the smallest mesh (Q1-P0, refinement 1).
fn fresh2() -> Slave<'static> {
    let s = Slave::instantiate(
        fmu2(),
        "fmi2",
        &fmi2_slave::guid::<ContinuumFmu>(),
        resource_uri().as_deref(),
        false,
    )
    .expect("instantiate through FMI 2.0");
    for (r, v) in [(vr::ELEMENT_ORDER, 1), (vr::REFINEMENT, 1)] {
        // SAFETY: live component, one value reference, one value.
        assert_eq!(unsafe { (s.fmu.fmi2SetInteger)(s.c, &r, 1, &v) }, OK);
    }
    s
}

fn call_limit() -> Duration {
    if so_path().to_string_lossy().contains("/release/") {
        Duration::from_secs(20)
    } else {
        Duration::from_secs(120)
    }
}

#[test]
fn exports_the_whole_fmi3_api() {
    assert_eq!(fmu3().missing_functions(), Vec::<&str>::new());
    // SAFETY: fmi3GetVersion takes no arguments and returns a static string.
    let v = unsafe { std::ffi::CStr::from_ptr((fmu3().fmi3GetVersion)()) };
    assert_eq!(v.to_str(), Ok("3.0"));
}

#[test]
fn checked_in_fmi3_model_description_is_current() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription/fmi3/continuum.xml");
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    let generated = fmi3_slave::model_description::<ContinuumFmu>().expect("valid table");
    assert!(
        on_disk == generated,
        "modelDescription/fmi3/continuum.xml is stale: run `cargo xtask dist` and commit it"
    );
    assert_eq!(
        fmu3().model_description(),
        generated,
        "binary and crate disagree"
    );
    assert!(generated.contains(r#"fmiVersion="3.0""#));
    assert!(generated.contains(&format!(r#"instantiationToken="{}""#, token())));
    assert_ne!(token(), fmi2_slave::guid::<ContinuumFmu>());
    assert!(generated.contains(r#"causality="independent""#));
    assert!(generated.contains("<DisplayUnit "));
    assert!(generated.contains("<Output valueReference="));
    assert!(generated.contains("<InitialUnknown valueReference="));
}

/// The same inputs through the FMI 2.0 and FMI 3.0 entry points of one binary give the
/// same outputs, bit for bit, at every communication point.
#[test]
fn outputs_are_bit_identical_to_fmi2() {
    let s2 = fresh2();
    let s3 = fresh3();

    let n = compare_with_fmi2(&s2, &s3, 20, 1e-2).unwrap_or_else(|e| panic!("{e}"));
    assert!(n > 20, "only {n} values compared");
}

/// Step outputs: no event handling, no early return, lastSuccessfulTime the reached time.
#[test]
fn do_step_reports_no_early_return() {
    let s = fresh3();
    assert_eq!((s.enter_init(0.0, None), s.exit_init()), (OK, OK));
    let r = s.do_step(0.0, 1e-2);
    assert_eq!(r.status, OK, "{}", errors(&s.take_logs()));
    assert!(!r.event_handling_needed && !r.early_return && !r.terminate_simulation);
    assert_eq!(r.last_successful_time, 1e-2);
    // a step from the wrong time is refused and reports where the FMU is
    let r = s.do_step(5.0, 1e-2);
    assert_eq!(r.status, ERROR);
    assert_eq!(r.last_successful_time, 1e-2);
    assert!(errors(&s.take_logs()).contains("does not match the FMU time"));
}

/// Illegal call sequences and bad arguments are logged and refused.
#[test]
fn illegal_calls_and_bad_values_are_refused() {
    let s = fresh3();
    assert_eq!(s.do_step(0.0, 1e-2).status, ERROR);
    assert!(errors(&s.take_logs()).contains("illegal call sequence"));
    assert_eq!(s.exit_init(), ERROR);
    assert!(errors(&s.take_logs()).contains("illegal call sequence"));
    // a NaN parameter: refused, naming the variable
    assert_eq!(s.set_f64(&[vr::DENSITY], &[f64::NAN]), ERROR);
    assert!(errors(&s.take_logs()).contains("density"));
    // a value reference of the wrong type
    let (st, _) = s.get_i32(&[vr::DENSITY]);
    assert_eq!(st, ERROR);
    // Event Mode, Model Exchange and a wrong token are refused at instantiation
    match Slave3::instantiate_with(fmu3(), "x", &token(), None, false, true) {
        Ok(_) => panic!("eventModeUsed = true accepted"),
        Err(logs) => assert!(errors(&logs).contains("Event Mode"), "{}", errors(&logs)),
    }
    match Slave3::instantiate(
        fmu3(),
        "x",
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
        false,
    ) {
        Ok(_) => panic!("the FMI 2.0 GUID accepted as instantiation token"),
        Err(logs) => assert!(errors(&logs).contains("instantiationToken mismatch")),
    }
    let name = std::ffi::CString::new("me").expect("name");
    // SAFETY: valid strings; NULL callback.
    let me = unsafe {
        (fmu3().fmi3InstantiateModelExchange)(
            name.as_ptr(),
            name.as_ptr(),
            std::ptr::null(),
            false,
            false,
            std::ptr::null_mut(),
            None,
        )
    };
    assert!(me.is_null());
    // a stub of another interface type: fmi3Error with a reason
    let s = fresh3();
    // SAFETY: live instance.
    assert_eq!(unsafe { (fmu3().fmi3EnterEventMode)(s.c) }, ERROR);
    assert!(errors(&s.take_logs()).contains("not supported"));
}

/// A serialized state restores the run exactly; an FMI 2.0 state buffer of the same model
/// and corrupted buffers are refused with a reason.
#[test]
fn serialized_state_round_trip_and_foreign_buffers() {
    let a = fresh3();
    assert_eq!((a.enter_init(0.0, None), a.exit_init()), (OK, OK));
    for k in 0..5 {
        assert_eq!(a.do_step(k as f64 * 1e-2, 1e-2).status, OK);
    }
    let (st, snap) = a.get_state();
    assert_eq!(st, OK);
    let (st, bytes) = a.serialize(snap);
    assert_eq!(st, OK);
    let b = fresh3();
    let (st, restored) = b.deserialize(&bytes);
    assert_eq!(st, OK, "{}", errors(&b.take_logs()));
    assert_eq!(b.set_state(restored), OK);
    let t = 5.0 * 1e-2;
    for k in 0..5 {
        let t = t + k as f64 * 1e-2;
        assert_eq!(a.do_step(t, 1e-2).status, OK);
        assert_eq!(b.do_step(t, 1e-2).status, OK);
    }
    let outs: Vec<u32> = fmi2_testkit::fmi3::variables3(&fmu3().model_description())
        .iter()
        .filter(|v| v.causality == "output" && v.var_type == "Real")
        .map(|v| v.vr)
        .collect();
    let (ya, yb) = (a.get_f64(&outs).1, b.get_f64(&outs).1);
    let bits = |y: &[f64]| y.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&ya), bits(&yb));
    // an FMI 2.0 state of the same model
    let s2 = fresh2();
    assert_eq!(
        (s2.setup(0.0, None), s2.enter_init(), s2.exit_init()),
        (OK, OK, OK)
    );
    let (_, st2) = s2.get_state();
    let (st, bytes2) = s2.serialize(st2);
    assert_eq!(st, OK);
    let (st, _) = b.deserialize(&bytes2);
    assert_eq!(st, ERROR);
    assert!(errors(&b.take_logs()).contains("another model"));
    // every truncation and a flipped byte anywhere are refused
    let c = fresh3();
    for n in (0..bytes.len()).step_by(7) {
        assert_eq!(
            c.deserialize(&bytes[..n]).0,
            ERROR,
            "truncation to {n} accepted"
        );
    }
    for i in (0..bytes.len()).step_by(5) {
        let mut x = bytes.clone();
        x[i] ^= 0x10;
        assert_eq!(c.deserialize(&x).0, ERROR, "flip at {i} accepted");
        assert!(!errors(&c.take_logs()).is_empty());
    }
    let mut p = snap;
    assert_eq!(a.free_state(&mut p), OK);
    assert!(p.is_null());
}

/// The random hostile-call suite of the FMI 2.0 export, through FMI 3.0: hostile values for
/// every variable, extreme steps, forged and corrupted state buffers, stubs of other
/// interface types, two threads with their own instances. `FUZZ_CALLS=100000 cargo test
/// --release -p continuum-fmu --test fmi3 fuzz -- --nocapture` is the on-demand run.
#[test]
fn fuzz_random_calls() {
    let fuzz = Fuzz3 {
        fmu: fmu3(),
        fresh: &fresh3,
        prepare: &|_, _| {},
        nan_allowed: &|_, _| false,
        steps: &[1e-3, 5e-3, 1e-2, 2e-2],
        strings: &["backward_euler", "newmark", "bdf2", "rk4", ""],
        limit: call_limit(),
        never_set: &["refinement", "element_order"],
    };
    let n = hostile::fuzz_calls(300);
    let c = fuzz.run_concurrently(0xf3_0003, n, 2);
    eprintln!("continuum FMI 3.0 fuzz: {c}");
    assert_eq!(c.calls, n);
    assert_eq!(c.status[4], 0, "fatal: {c}");
    assert_eq!(c.ok_non_finite, 0, "{c}");
    assert_eq!(c.error_without_reason, 0, "{c}");
    assert!(c.forged_states > 0, "{c}");
    assert!(c.steps_ok > 0, "no successful step: {c}");
}
