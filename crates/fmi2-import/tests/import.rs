//! The compiled logger formats printf-style arguments and passes NULL arguments through;
//! loading a missing library fails with a message naming it.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::Path;
use std::sync::Mutex;

use fmi2_import::{fmi2_import_logger, Api, Complete, LoggerEnv, COMPLETE_FUNCTION_NAMES};

type Got = Mutex<
    Vec<(
        Option<String>,
        c_int,
        Option<String>,
        Option<String>,
        String,
    )>,
>;

fn text(p: *const c_char) -> Option<String> {
    // SAFETY: the logger passes NUL-terminated strings or NULL.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

extern "C" fn sink(
    ctx: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: ctx is the Got of the test, alive for the call.
    let got = unsafe { &*(ctx as *const Got) };
    got.lock().unwrap().push((
        text(instance),
        status,
        text(category),
        text(format),
        text(message).unwrap_or_default(),
    ));
}

#[test]
fn logger_formats_variadic_arguments_and_keeps_null_arguments() {
    let got: Got = Mutex::new(Vec::new());
    let mut env = LoggerEnv {
        sink,
        ctx: &got as *const Got as *const c_void,
    };
    let env_ptr = &mut env as *mut LoggerEnv as *mut c_void;
    // SAFETY: NUL-terminated literals and arguments matching the format.
    unsafe {
        fmi2_import_logger(
            env_ptr,
            c"m1".as_ptr(),
            3,
            c"logStatusError".as_ptr(),
            c"%s = %d (%.3f)".as_ptr(),
            c"x".as_ptr(),
            42 as c_int,
            0.5f64,
        );
        fmi2_import_logger(
            env_ptr,
            std::ptr::null(),
            1,
            std::ptr::null(),
            std::ptr::null(),
        );
        // No environment: nothing is called, nothing crashes.
        fmi2_import_logger(
            std::ptr::null_mut(),
            c"m1".as_ptr(),
            0,
            c"c".as_ptr(),
            c"%s".as_ptr(),
            c"y".as_ptr(),
        );
    }
    let got = got.into_inner().unwrap();
    assert_eq!(got.len(), 2);
    assert_eq!(
        got[0],
        (
            Some("m1".into()),
            3,
            Some("logStatusError".into()),
            Some("%s = %d (%.3f)".into()),
            "x = 42 (0.500)".into()
        )
    );
    assert_eq!(got[1], (None, 1, None, None, String::new()));
}

#[test]
fn loading_a_missing_library_names_it() {
    let p = Path::new("/nonexistent/libnothing.so");
    let e = Complete::load(p).err().expect("must fail");
    assert!(e.contains("/nonexistent/libnothing.so"), "{e}");
    assert!(Api::load(p).is_err());
    assert_eq!(COMPLETE_FUNCTION_NAMES.len(), 34);
}
