//! Tests of the generic glue, in process, with a real variadic C logger.

mod common;

use std::ffi::{c_char, CString};

use common::*;
use fmi2_slave::ffi;
use fmi2_slave::types::*;

const OK: i32 = 0;
const WARNING: i32 = 1;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;
const FATAL: i32 = 4;

#[test]
fn instantiate_checks_guid_type_and_name() {
    let guid = fmi2_slave::guid::<Probe>();
    let (i, logs) =
        try_instantiate::<Probe>(Some("a"), FMI2_CO_SIMULATION, Some("{wrong}"), None, false);
    assert!(i.is_none());
    assert!(
        logs.iter()
            .any(|r| r.status == ERROR && r.message.contains("GUID mismatch")),
        "{logs:?}"
    );
    let (i, logs) =
        try_instantiate::<Probe>(Some("a"), FMI2_MODEL_EXCHANGE, Some(&guid), None, false);
    assert!(i.is_none());
    assert!(
        logs.iter().any(|r| r.message.contains("Co-Simulation")),
        "{logs:?}"
    );
    let (i, _) = try_instantiate::<Probe>(None, FMI2_CO_SIMULATION, Some(&guid), None, false);
    assert!(i.is_none());
    let (i, _) = try_instantiate::<Probe>(Some("a"), FMI2_CO_SIMULATION, None, None, false);
    assert!(i.is_none());
    // NULL callbacks
    let g = CString::new(guid.clone()).unwrap();
    let n = CString::new("a").unwrap();
    let c = unsafe {
        ffi::instantiate::<Probe>(
            n.as_ptr(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    let (i, _) = try_instantiate::<Probe>(Some("a"), FMI2_CO_SIMULATION, Some(&guid), None, false);
    assert!(i.is_some());
}

#[test]
fn logger_gets_percent_s_format_and_verbatim_message() {
    let i = Inst::<Probe>::new();
    i.init();
    i.take_logs();
    assert_eq!(i.set_integer(ACTION, ACT_WARN), OK);
    assert_eq!(
        i.step(0.0, 0.1),
        WARNING,
        "a logged warning escalates the status"
    );
    let logs = i.take_logs();
    let w = logs
        .iter()
        .find(|r| r.status == WARNING)
        .expect("warning logged");
    assert_eq!(w.format, "%s");
    assert_eq!(w.message, "100% done, %s %d %n must not be interpreted");
    assert_eq!(w.category, "logStatusWarning");
    assert_eq!(w.instance, "probe");
}

#[test]
fn resource_location_is_decoded_for_the_model() {
    let i = Inst::<Probe>::with_uri(Some("file:///tmp/probe%20fmu/resources/"));
    i.init();
    assert_eq!(
        i.get_string(RESOURCE_DIR),
        (OK, "/tmp/probe fmu/resources".into())
    );
    let i = Inst::<Probe>::with_uri(Some("file:/opt/x/resources"));
    i.init();
    assert_eq!(i.get_string(RESOURCE_DIR), (OK, "/opt/x/resources".into()));
    let i = Inst::<Probe>::with_uri(None);
    i.init();
    assert_eq!(i.get_string(RESOURCE_DIR), (OK, String::new()));
    // an undecodable location is a warning, not a failure
    let guid = fmi2_slave::guid::<Probe>();
    let (i, logs) = try_instantiate::<Probe>(Some("a"), 1, Some(&guid), Some("http://x/y"), true);
    assert!(i.is_some());
    assert!(logs
        .iter()
        .any(|r| r.status == WARNING && r.message.contains("unsupported URI scheme")));
}

#[test]
fn illegal_call_sequences_are_logged_and_leave_the_state() {
    let i = Inst::<Probe>::new();
    i.take_logs();
    assert_eq!(i.step(0.0, 0.1), ERROR);
    assert!(i
        .messages()
        .contains("fmi2DoStep: illegal call sequence (not allowed in state instantiated)"));
    assert_eq!(i.exit(), ERROR);
    assert_eq!(
        i.get_real(Y).0,
        ERROR,
        "GetReal is not allowed before initialization mode"
    );
    assert_eq!(unsafe { ffi::terminate::<Probe>(i.c) }, ERROR);
    assert_eq!(unsafe { ffi::cancel_step::<Probe>(i.c) }, ERROR);
    // still instantiated: the normal sequence works
    i.init();
    assert_eq!(i.setup(), ERROR);
    assert_eq!(i.enter(), ERROR);
    assert_eq!(i.step(0.0, 0.5), OK);
    assert_eq!(unsafe { ffi::terminate::<Probe>(i.c) }, OK);
    assert_eq!(i.step(0.5, 0.5), ERROR);
    assert_eq!(i.set_real(U, 1.0), ERROR);
    assert_eq!(i.get_real(Y).0, OK, "GetReal is allowed after terminate");
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(i.step(0.0, 0.5), OK);
}

#[test]
fn errors_move_to_the_error_state_and_recover_by_reset_or_set_state() {
    let i = Inst::<Probe>::new();
    i.init();
    assert_eq!(i.set_real(U, 1.0), OK);
    assert_eq!(i.step(0.0, 1.0), OK);
    let (s, st) = i.get_state();
    assert_eq!(s, OK);
    i.take_logs();
    // NaN input: error with a reason
    assert_eq!(i.set_real(U, f64::NAN), ERROR);
    assert!(i.messages().contains("is not finite"));
    // now in the error state: only what the standard allows
    assert_eq!(i.step(1.0, 1.0), ERROR);
    assert!(i
        .messages()
        .contains("illegal call sequence (not allowed in state error)"));
    assert_eq!(i.set_real(U, 1.0), ERROR);
    assert_eq!(i.get_real(Y), (OK, 1.0));
    // SetFMUstate recovers (state captured in stepComplete)
    assert_eq!(i.set_state(st), OK);
    assert_eq!(i.step(1.0, 1.0), OK);
    assert_eq!(i.get_real(Y), (OK, 2.0));
    // and Reset recovers too
    assert_eq!(i.step(2.0, 1.0), OK);
    assert_eq!(i.set_real(U, 11.0), ERROR, "outside [min, max]");
    assert!(i.messages().contains("outside [-10, 10]"));
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(i.get_real(Y), (OK, 0.0));
    let mut st = st;
    assert_eq!(i.free_state(&mut st), OK);
    assert!(st.is_null());
    assert_eq!(i.free_state(&mut st), OK, "freeing NULL is a no-op");
}

#[test]
fn unknown_and_mistyped_value_references() {
    let i = Inst::<Probe>::new();
    i.init();
    i.take_logs();
    assert_eq!(i.get_real(12345).0, ERROR);
    assert!(i
        .messages()
        .contains("fmi2GetReal: unknown value reference 12345"));
    assert_eq!(i.reset(), OK);
    i.init();
    let mut v = 0i32;
    assert_eq!(
        unsafe { ffi::get_integer::<Probe>(i.c, &Y, 1, &mut v) },
        ERROR
    );
    assert!(i.messages().contains("is of type Real, not Integer"));
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set_real(777, 1.0), ERROR);
    assert!(i
        .messages()
        .contains("fmi2SetReal: unknown value reference 777"));
}

#[test]
fn parameter_rules_follow_the_standard() {
    let i = Inst::<Probe>::new();
    // instantiated: parameters and inputs may be set
    assert_eq!(i.set_real(P_FIXED, 5.0), OK);
    assert_eq!(i.set_real(P_TUNABLE, 6.0), OK);
    assert_eq!(i.set_real(Y, 1.0), ERROR, "outputs are never set");
    assert!(i.messages().contains("causality 'output'"));
    assert_eq!(i.reset(), OK);
    assert_eq!(i.setup(), OK);
    assert_eq!(i.enter(), OK);
    assert_eq!(i.set_real(P_FIXED, 5.0), OK);
    assert_eq!(i.exit(), OK);
    // after initialization: fixed no, tunable yes, input yes
    assert_eq!(i.set_real(P_TUNABLE, 7.0), OK);
    assert_eq!(i.set_real(U, 1.0), OK);
    i.take_logs();
    assert_eq!(i.set_real(P_FIXED, 5.0), ERROR);
    assert!(i.messages().contains(
        "variable 'p_fixed' (vr 2) is a fixed parameter and can only be set before fmi2ExitInitializationMode"
    ));
    assert_eq!(
        i.get_real(P_FIXED),
        (OK, 5.0),
        "the rejected set changed nothing"
    );
    assert_eq!(i.get_real(P_TUNABLE), (OK, 7.0));
    // a batch with one bad entry changes nothing
    assert_eq!(i.reset(), OK);
    i.init();
    let vrs = [P_TUNABLE, P_FIXED];
    let vals = [9.0, 9.0];
    assert_eq!(
        unsafe { ffi::set_real::<Probe>(i.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        ERROR
    );
    assert_eq!(i.get_real(P_TUNABLE), (OK, 2.0));
}

#[test]
fn integer_boolean_string_round_trips_and_null_pointers() {
    let i = Inst::<Probe>::new();
    let label = CString::new("hello").unwrap();
    let p: *const c_char = label.as_ptr();
    assert_eq!(unsafe { ffi::set_string::<Probe>(i.c, &LABEL, 1, &p) }, OK);
    drop(label); // copied by the FMU
    assert_eq!(unsafe { ffi::set_boolean::<Probe>(i.c, &FLAG, 1, &7) }, OK);
    assert_eq!(i.set_integer(N, 11), ERROR, "outside [0, 10]");
    assert_eq!(i.reset(), OK);
    let label = CString::new("hello").unwrap();
    let p: *const c_char = label.as_ptr();
    assert_eq!(unsafe { ffi::set_string::<Probe>(i.c, &LABEL, 1, &p) }, OK);
    assert_eq!(unsafe { ffi::set_boolean::<Probe>(i.c, &FLAG, 1, &7) }, OK);
    i.init();
    assert_eq!(i.get_string(LABEL), (OK, "hello".into()));
    let mut b = -1;
    assert_eq!(
        unsafe { ffi::get_boolean::<Probe>(i.c, &FLAG, 1, &mut b) },
        OK
    );
    assert_eq!(b, 1, "true is written as fmi2True");
    // zero-length calls are fine with NULL arrays
    assert_eq!(
        unsafe { ffi::get_real::<Probe>(i.c, std::ptr::null(), 0, std::ptr::null_mut()) },
        OK
    );
    // NULL arrays with n > 0 are errors
    assert_eq!(
        unsafe { ffi::get_real::<Probe>(i.c, std::ptr::null(), 1, std::ptr::null_mut()) },
        ERROR
    );
    assert!(i.messages().contains("must not be NULL"));
    // NULL component
    assert_eq!(
        unsafe { ffi::do_step::<Probe>(std::ptr::null_mut(), 0.0, 1.0, 0) },
        ERROR
    );
    unsafe { ffi::free_instance::<Probe>(std::ptr::null_mut()) };
}

#[test]
fn do_step_arguments_are_checked() {
    let i = Inst::<Probe>::new();
    assert_eq!(
        unsafe { ffi::setup_experiment::<Probe>(i.c, 0, 0.0, 0.0, 1, 1.0) },
        OK
    );
    assert_eq!(i.enter(), OK);
    assert_eq!(i.exit(), OK);
    for (t, h, what) in [
        (0.0, -0.1, "communicationStepSize must be finite and > 0"),
        (0.0, 0.0, "communicationStepSize must be finite and > 0"),
        (0.0, f64::NAN, "communicationStepSize"),
        (
            f64::INFINITY,
            0.1,
            "currentCommunicationPoint must be finite",
        ),
        (0.3, 0.1, "does not match the FMU time"),
        (0.0, 2.0, "would pass the stop time"),
    ] {
        assert_eq!(i.step(t, h), ERROR, "{what}");
        assert!(i.messages().contains(what), "{what}");
        assert_eq!(i.reset(), OK);
        assert_eq!(
            unsafe { ffi::setup_experiment::<Probe>(i.c, 0, 0.0, 0.0, 1, 1.0) },
            OK
        );
        assert_eq!(i.enter(), OK);
        assert_eq!(i.exit(), OK);
    }
    // variable step sizes, up to the stop time
    for h in [0.1, 0.25, 0.05, 0.6] {
        let (_, t) = {
            let mut t = f64::NAN;
            let s =
                unsafe { ffi::get_real_status::<Probe>(i.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
            (s, t)
        };
        assert_eq!(i.step(t, h), OK);
    }
}

#[test]
fn discard_terminate_and_status_queries() {
    let i = Inst::<Probe>::new();
    i.init();
    assert_eq!(i.set_integer(ACTION, ACT_DISCARD), OK);
    assert_eq!(i.step(0.0, 0.1), DISCARD);
    assert!(i.messages().contains("cannot do this step"));
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { ffi::get_real_status::<Probe>(i.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) },
        OK
    );
    assert_eq!(t, 0.0);
    // stepFailed: no more steps, but terminate is allowed
    assert_eq!(i.step(0.0, 0.1), ERROR);
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(i.set_integer(ACTION, ACT_TERMINATE), OK);
    assert_eq!(i.step(0.0, 0.1), DISCARD);
    let mut b = 0;
    assert_eq!(
        unsafe { ffi::get_boolean_status::<Probe>(i.c, FMI2_TERMINATED, &mut b) },
        OK
    );
    assert_eq!(b, 1);
    let mut s = -1;
    assert_eq!(
        unsafe { ffi::get_status::<Probe>(i.c, FMI2_DO_STEP_STATUS, &mut s) },
        DISCARD
    );
    let mut n = 0;
    assert_eq!(
        unsafe { ffi::get_integer_status::<Probe>(i.c, 17, &mut n) },
        DISCARD
    );
    let mut p: *const c_char = std::ptr::null();
    assert_eq!(
        unsafe { ffi::get_string_status::<Probe>(i.c, FMI2_PENDING_STATUS, &mut p) },
        DISCARD
    );
    assert_eq!(unsafe { ffi::terminate::<Probe>(i.c) }, OK);
    // model error -> error state
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(i.set_integer(ACTION, ACT_ERROR), OK);
    assert_eq!(i.step(0.0, 0.1), ERROR);
    assert!(i.messages().contains("fmi2DoStep: model failure"));
    assert_eq!(i.set_integer(ACTION, 0), ERROR, "error state");
}

#[test]
fn panics_become_fatal_and_never_unwind_into_the_master() {
    let i = Inst::<Probe>::new();
    i.init();
    assert_eq!(i.set_integer(ACTION, ACT_PANIC), OK);
    assert_eq!(i.step(0.0, 0.1), FATAL);
    let m = i.messages();
    assert!(
        m.contains("internal error (panic): deliberate test panic"),
        "{m}"
    );
    // after fatal: nothing but freeing
    assert_eq!(i.get_real(Y).0, FATAL);
    assert_eq!(i.reset(), FATAL);
    assert_eq!(i.step(0.1, 0.1), FATAL);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(i.free_state(&mut st), OK);
    // Drop frees the instance
}

#[test]
fn debug_logging_categories_are_honoured() {
    let guid = fmi2_slave::guid::<Probe>();
    let (i, logs) = try_instantiate::<Probe>(Some("q"), 1, Some(&guid), None, false);
    let i = i.unwrap();
    assert!(
        logs.iter().all(|r| r.status >= ERROR),
        "logging off: only errors, got {logs:?}"
    );
    i.init();
    assert!(i.take_logs().is_empty());
    assert_eq!(i.get_real(9999).0, ERROR);
    assert!(
        i.messages().contains("unknown value reference"),
        "errors are always reported"
    );
    assert_eq!(i.reset(), OK);
    let cats = [CString::new("logEvents").unwrap()];
    let ps: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(
        unsafe { ffi::set_debug_logging::<Probe>(i.c, 1, 1, ps.as_ptr()) },
        OK
    );
    i.init();
    let logs = i.take_logs();
    assert!(logs.iter().any(|r| r.category == "logEvents"));
    assert!(logs.iter().all(|r| r.category != "logCalls"), "{logs:?}");
    let cats = [
        CString::new("logCalls").unwrap(),
        CString::new("noSuchCategory").unwrap(),
    ];
    let ps: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(
        unsafe { ffi::set_debug_logging::<Probe>(i.c, 1, 2, ps.as_ptr()) },
        WARNING
    );
    // the warning itself is filtered: only logCalls is enabled now
    assert!(!i.messages().contains("noSuchCategory"));
    assert_eq!(i.step(0.0, 0.1), OK);
    let logs = i.take_logs();
    assert!(logs
        .iter()
        .any(|r| r.category == "logCalls" && r.message == "fmi2DoStep"));
    // logAll / no list: everything
    assert_eq!(
        unsafe { ffi::set_debug_logging::<Probe>(i.c, 1, 0, std::ptr::null()) },
        OK
    );
    assert_eq!(
        unsafe { ffi::set_debug_logging::<Probe>(i.c, 0, 0, std::ptr::null()) },
        OK
    );
    i.take_logs();
    assert_eq!(i.step(0.1, 0.1), OK);
    assert!(i.take_logs().is_empty());
}

#[test]
fn state_snapshots_restore_exactly() {
    let i = Inst::<Probe>::new();
    i.init();
    assert_eq!(i.set_real(U, 0.3), OK);
    assert_eq!(i.step(0.0, 0.7), OK);
    let (_, mut st) = i.get_state();
    assert_eq!(i.step(0.7, 0.7), OK);
    let y1 = i.get_real(Y).1;
    assert_eq!(i.set_state(st), OK);
    assert_eq!(i.step(0.7, 0.7), OK, "time is restored too");
    assert_eq!(i.get_real(Y).1.to_bits(), y1.to_bits());
    // overwrite an existing state in place
    let before = st;
    let s = unsafe { ffi::get_fmu_state::<Probe>(i.c, &mut st) };
    assert_eq!(s, OK);
    assert_eq!(st, before);
    assert_eq!(i.free_state(&mut st), OK);
}

#[test]
fn serialization_round_trips_and_rejects_bad_buffers() {
    let a = Inst::<Probe>::new();
    a.init();
    assert_eq!(a.set_real(U, 0.3), OK);
    assert_eq!(a.step(0.0, 0.5), OK);
    let (_, mut st) = a.get_state();
    let (s, bytes) = a.serialize(st);
    assert_eq!(s, OK);
    assert_eq!(&bytes[..8], fmi2_slave::state::MAGIC);
    assert_eq!(bytes[8], fmi2_slave::state::FORMAT_VERSION);
    // wrong size to SerializeFMUstate
    let mut small = vec![0u8; bytes.len() - 1];
    let r = unsafe {
        ffi::serialize_fmu_state::<Probe>(a.c, st, small.as_mut_ptr() as *mut c_char, small.len())
    };
    assert_eq!(r, ERROR);
    assert!(a.messages().contains("does not match the serialized size"));
    assert_eq!(a.reset(), OK);
    a.init();

    // a second instance restores it
    let b = Inst::<Probe>::new();
    b.init();
    let (s, mut st_b) = b.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(b.set_state(st_b), OK);
    assert_eq!(b.get_real(Y), (OK, 0.3 * 0.5));
    assert_eq!(b.step(0.5, 0.5), OK);
    assert_eq!(b.free_state(&mut st_b), OK);

    // every truncation is rejected with a message, and the instance can recover by Reset
    for n in [0, 1, 8, 9, 17, 30, bytes.len() - 9, bytes.len() - 1] {
        let c = Inst::<Probe>::new();
        let (s, stc) = c.deserialize(&bytes[..n]);
        assert_eq!(s, ERROR, "truncated to {n}");
        assert!(stc.is_null());
        let m = c.messages();
        assert!(!m.is_empty(), "no reason logged for length {n}");
        assert_eq!(c.reset(), OK);
    }
    // corrupted bytes
    let c = Inst::<Probe>::new();
    let mut bad = bytes.clone();
    let k = bad.len() - 12;
    bad[k] ^= 0x55;
    assert_eq!(c.deserialize(&bad).0, ERROR);
    assert!(c.messages().contains("checksum"));
    let mut bad = bytes.clone();
    bad[8] = 42;
    assert_eq!(c.reset(), OK);
    assert_eq!(c.deserialize(&bad).0, ERROR);
    assert!(c.messages().contains("format version 42"));
    // another model (different GUID) rejects the buffer
    let d = Inst::<Probe2>::new();
    assert_eq!(d.deserialize(&bytes).0, ERROR);
    assert!(d.messages().contains("belongs to another model"));
    assert_eq!(a.free_state(&mut st), OK);
}

#[test]
fn input_and_output_derivatives_are_checked() {
    let i = Inst::<Probe>::new();
    i.init();
    let order = [1];
    assert_eq!(
        unsafe { ffi::set_real_input_derivatives::<Probe>(i.c, &U, 1, order.as_ptr(), &1.0) },
        OK
    );
    assert_eq!(
        unsafe { ffi::set_real_input_derivatives::<Probe>(i.c, &U, 1, [2].as_ptr(), &1.0) },
        ERROR
    );
    assert!(i.messages().contains("outside 1..=1"));
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(
        unsafe { ffi::set_real_input_derivatives::<Probe>(i.c, &Y, 1, order.as_ptr(), &1.0) },
        ERROR
    );
    assert!(i.messages().contains("is not an input"));
    assert_eq!(i.reset(), OK);
    i.init();
    let mut v = 0.0;
    assert_eq!(
        unsafe { ffi::get_real_output_derivatives::<Probe>(i.c, &Y, 1, order.as_ptr(), &mut v) },
        OK
    );
    assert_eq!(
        unsafe { ffi::get_real_output_derivatives::<Probe>(i.c, &U, 1, order.as_ptr(), &mut v) },
        ERROR
    );
    assert!(i.messages().contains("is not an output"));
    let mut d = 0.0;
    assert_eq!(
        unsafe { ffi::get_directional_derivative::<Probe>(i.c, &Y, 1, &U, 1, &1.0, &mut d,) },
        ERROR
    );
}

#[test]
fn model_description_is_consistent() {
    let xml = fmi2_slave::model_description::<Probe>().unwrap();
    assert!(xml.contains(&format!("guid=\"{}\"", fmi2_slave::guid::<Probe>())));
    assert!(
        xml.contains(r#"<Unknown index="2"/>"#),
        "output y is in Outputs and InitialUnknowns"
    );
    assert_ne!(fmi2_slave::guid::<Probe>(), fmi2_slave::guid::<Probe2>());
    let html = fmi2_slave::documentation_html::<Probe>().unwrap();
    for v in <Probe as fmi2_slave::Model>::variables() {
        assert!(html.contains(&format!("<code>{}</code>", v.name)));
    }
}
