//! Test harness for FMI 2.0 Co-Simulation binaries.
//!
//! - [`Fmu`] loads a shared library and resolves all 34 FMI 2.0 Common + Co-Simulation
//!   functions through the `fmi2-import` table ([`fmi2_import::Complete`]). Those C types are
//!   declared from the standard headers, independently of the `fmi2-slave` crate, so the
//!   tests check the ABI rather than assume it.
//! - [`c_logger`] is the variadic C logger of `fmi2-import` (compiled by its build script):
//!   it formats the arguments with `vsnprintf`, exactly as a C master does, and forwards the
//!   text to a Rust [`LogBook`].
//! - [`Slave`] is a thin convenience wrapper around one instance.
// FMU states are opaque handles passed through to the FMU, which validates them.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use fmi2_import::LoggerEnv;
pub use fmi2_import::{
    CallbackFunctions, Component, FmuState, Logger, Status, Vr, CO_SIMULATION, DISCARD, ERROR,
    FATAL, OK, WARNING,
};

pub mod calls;
pub mod fmi3;
pub mod golden;
pub mod hostile;

/// A loaded FMI 2.0 binary with every Common + Co-Simulation function resolved.
pub type Fmu = fmi2_import::Complete;

/// Names of the functions resolved by [`Fmu::load`].
pub const FUNCTION_NAMES: &[&str] = fmi2_import::COMPLETE_FUNCTION_NAMES;

/// One message received by the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRecord {
    /// instanceName argument.
    pub instance: String,
    /// status argument.
    pub status: Status,
    /// category argument.
    pub category: String,
    /// The format string the FMU passed (the glue always passes `"%s"`).
    pub format: String,
    /// The formatted message.
    pub message: String,
}

/// Collected log messages of one instance.
pub type LogBook = Arc<Mutex<Vec<LogRecord>>>;

/// The environment handed to the C logger: the [`LoggerEnv`] it reads first, then the log
/// book its sink fills.
#[repr(C)]
pub struct LogEnv {
    logger: LoggerEnv,
    book: LogBook,
}

fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        return "(null)".into();
    }
    // SAFETY: the C logger always passes NUL-terminated strings.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

extern "C" fn sink(
    ctx: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let rec = LogRecord {
        instance: lossy(instance),
        status,
        category: lossy(category),
        format: lossy(format),
        message: lossy(message),
    };
    if std::env::var_os("FMI2_TESTKIT_PRINT_LOG").is_some() {
        eprintln!(
            "[{}] {} {}: {}",
            rec.status, rec.instance, rec.category, rec.message
        );
    }
    // SAFETY: ctx points to the Mutex inside the LogEnv's Arc, alive as long as the LogEnv.
    let m = unsafe { &*(ctx as *const Mutex<Vec<LogRecord>>) };
    if let Ok(mut v) = m.lock() {
        v.push(rec);
    }
}

impl LogEnv {
    /// A new environment with an empty log book (boxed: its address is handed to the FMU).
    pub fn new() -> Box<LogEnv> {
        let book: LogBook = Arc::new(Mutex::new(Vec::new()));
        let ctx = Arc::as_ptr(&book) as *const c_void;
        Box::new(LogEnv {
            logger: LoggerEnv { sink, ctx },
            book,
        })
    }
    /// The shared log book.
    pub fn book(&self) -> LogBook {
        self.book.clone()
    }
    /// Callback functions using the C logger and this environment.
    pub fn callbacks(&self) -> CallbackFunctions {
        CallbackFunctions {
            logger: Some(c_logger()),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: self as *const LogEnv as *mut c_void,
        }
    }
}

/// The messages of the error and fatal records in `logs`, one per line (what a test
/// searches for a reason).
pub fn errors(logs: &[LogRecord]) -> String {
    logs.iter()
        .filter(|r| r.status >= ERROR)
        .map(|r| r.message.clone())
        .collect::<Vec<_>>()
        .join("\n")
}

/// A call that must be rejected: a label, the call (returning its FMI status) and a fragment
/// its logged reason must contain.
pub type Rejected = (&'static str, fn(&Slave<'_>) -> Status, &'static str);

/// The contract every FMU built on `fmi2-slave` keeps for a rejected call, checked for each
/// case on a fresh instance from `started` (initialized, in step mode): the call returns
/// `fmi2Error`; every record it logs has the format `"%s"` and one of them contains the
/// reason; in the error state `fmi2DoStep` is refused but `probe` (a Real) can still be
/// read; and after `fmi2Reset` and a new initialization a step of `h` from 0 succeeds.
pub fn check_rejected<'a>(cases: &[Rejected], started: impl Fn() -> Slave<'a>, probe: Vr, h: f64) {
    for (what, call, reason) in cases {
        let s = started();
        s.take_logs();
        assert_eq!(call(&s), ERROR, "{what}");
        let logs = s.take_logs();
        assert!(errors(&logs).contains(reason), "{what}: {logs:?}");
        assert!(logs.iter().all(|r| r.format == "%s"), "{what}: {logs:?}");
        assert_eq!(s.do_step(0.0, h), ERROR, "{what}: error state");
        assert_eq!(s.get_real(&[probe]).0, OK, "{what}: inspection");
        assert_eq!(s.reset(), OK, "{what}");
        assert_eq!(s.setup(0.0, None), OK, "{what}");
        assert_eq!(s.enter_init(), OK, "{what}");
        assert_eq!(s.exit_init(), OK, "{what}");
        assert_eq!(s.do_step(0.0, h), OK, "{what}: usable after reset");
    }
}

/// The C logger of `fmi2-import` (linked in; its environment must be a [`LogEnv`]).
pub fn c_logger() -> Logger {
    fmi2_import::fmi2_import_logger
}

/// Extracts the `guid="..."` attribute from a model description.
pub fn guid_from_xml(xml: &str) -> Option<String> {
    let start = xml.find(" guid=\"")? + 7;
    let end = xml[start..].find('"')? + start;
    Some(xml[start..end].to_owned())
}

/// Extracts `name -> valueReference` pairs from a model description (flat names only).
pub fn vrs_from_xml(xml: &str) -> Vec<(String, Vr)> {
    let mut out = Vec::new();
    for part in xml.split("<ScalarVariable ").skip(1) {
        let attr = |key: &str| -> Option<String> {
            let k = format!("{key}=\"");
            let s = part.find(&k)? + k.len();
            let e = part[s..].find('"')? + s;
            Some(part[s..e].to_owned())
        };
        if let (Some(n), Some(v)) = (attr("name"), attr("valueReference")) {
            if let Ok(v) = v.parse() {
                out.push((n, v));
            }
        }
    }
    out
}

/// One instance of a loaded FMU with its own logger environment. Frees itself on drop.
pub struct Slave<'a> {
    /// The loaded binary.
    pub fmu: &'a Fmu,
    /// The raw component (NULL after [`Slave::free`]).
    pub c: Component,
    env: Box<LogEnv>,
}

impl<'a> Slave<'a> {
    /// `fmi2Instantiate` as Co-Simulation; `None` if it returned NULL (the logs are returned
    /// in the error).
    pub fn instantiate(
        fmu: &'a Fmu,
        name: &str,
        guid: &str,
        resource_uri: Option<&str>,
        logging_on: bool,
    ) -> Result<Slave<'a>, Vec<LogRecord>> {
        let env = LogEnv::new();
        let cb = env.callbacks();
        let name = CString::new(name).expect("name");
        let guid = CString::new(guid).expect("guid");
        let res = resource_uri.map(|r| CString::new(r).expect("uri"));
        // SAFETY: valid strings and callback structure for the duration of the call.
        let c = unsafe {
            (fmu.fmi2Instantiate)(
                name.as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &cb,
                0,
                c_int::from(logging_on),
            )
        };
        if c.is_null() {
            let logs = env.book().lock().map(|v| v.clone()).unwrap_or_default();
            return Err(logs);
        }
        Ok(Slave { fmu, c, env })
    }

    /// The log book of this instance.
    pub fn logs(&self) -> LogBook {
        self.env.book()
    }

    /// Removes and returns all messages logged so far.
    pub fn take_logs(&self) -> Vec<LogRecord> {
        self.env
            .book()
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }

    /// `fmi2SetupExperiment` without tolerance.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> Status {
        // SAFETY: live component.
        unsafe {
            (self.fmu.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    /// `fmi2EnterInitializationMode`.
    pub fn enter_init(&self) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2EnterInitializationMode)(self.c) }
    }
    /// `fmi2ExitInitializationMode`.
    pub fn exit_init(&self) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2ExitInitializationMode)(self.c) }
    }
    /// `fmi2DoStep`.
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2DoStep)(self.c, t, h, 1) }
    }
    /// `fmi2Terminate`.
    pub fn terminate(&self) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2Terminate)(self.c) }
    }
    /// `fmi2Reset`.
    pub fn reset(&self) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2Reset)(self.c) }
    }
    /// `fmi2GetReal`.
    pub fn get_real(&self, vrs: &[Vr]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s =
            unsafe { (self.fmu.fmi2GetReal)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// `fmi2SetReal`.
    pub fn set_real(&self, vrs: &[Vr], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of the stated length.
        unsafe { (self.fmu.fmi2SetReal)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// `fmi2GetBoolean`.
    pub fn get_boolean(&self, vrs: &[Vr]) -> (Status, Vec<c_int>) {
        let mut out = vec![-1; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s =
            unsafe { (self.fmu.fmi2GetBoolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// `fmi2SetBoolean`.
    pub fn set_boolean(&self, vrs: &[Vr], values: &[c_int]) -> Status {
        // SAFETY: arrays of the stated length.
        unsafe { (self.fmu.fmi2SetBoolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// `fmi2SetRealInputDerivatives`.
    pub fn set_input_derivatives(&self, vrs: &[Vr], orders: &[c_int], values: &[f64]) -> Status {
        // SAFETY: arrays of the stated length.
        unsafe {
            (self.fmu.fmi2SetRealInputDerivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        }
    }
    /// `fmi2GetRealOutputDerivatives`.
    pub fn get_output_derivatives(&self, vrs: &[Vr], orders: &[c_int]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s = unsafe {
            (self.fmu.fmi2GetRealOutputDerivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> (Status, FmuState) {
        let mut st: FmuState = std::ptr::null_mut();
        // SAFETY: live component, valid out pointer.
        let s = unsafe { (self.fmu.fmi2GetFMUstate)(self.c, &mut st) };
        (s, st)
    }
    /// `fmi2GetFMUstate` overwriting an existing state.
    pub fn update_state(&self, st: &mut FmuState) -> Status {
        // SAFETY: live component, valid state.
        unsafe { (self.fmu.fmi2GetFMUstate)(self.c, st) }
    }
    /// `fmi2SetFMUstate`.
    pub fn set_state(&self, st: FmuState) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2SetFMUstate)(self.c, st) }
    }
    /// `fmi2FreeFMUstate`.
    pub fn free_state(&self, st: &mut FmuState) -> Status {
        // SAFETY: live component.
        unsafe { (self.fmu.fmi2FreeFMUstate)(self.c, st) }
    }
    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize(&self, st: FmuState) -> (Status, Vec<u8>) {
        let mut n = 0usize;
        // SAFETY: live component and state, valid out pointer.
        let s = unsafe { (self.fmu.fmi2SerializedFMUstateSize)(self.c, st, &mut n) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut buf = vec![0u8; n];
        // SAFETY: buffer of n bytes.
        let s = unsafe {
            (self.fmu.fmi2SerializeFMUstate)(self.c, st, buf.as_mut_ptr() as *mut c_char, n)
        };
        (s, buf)
    }
    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, FmuState) {
        let mut st: FmuState = std::ptr::null_mut();
        // SAFETY: buffer of the stated length, valid out pointer.
        let s = unsafe {
            (self.fmu.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut st,
            )
        };
        (s, st)
    }
    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let cs: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("cat"))
            .collect();
        let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: array of valid strings.
        unsafe { (self.fmu.fmi2SetDebugLogging)(self.c, c_int::from(on), ps.len(), ps.as_ptr()) }
    }
    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> (Status, f64) {
        let mut t = f64::NAN;
        // SAFETY: valid out pointer.
        let s = unsafe { (self.fmu.fmi2GetRealStatus)(self.c, 2, &mut t) };
        (s, t)
    }
    /// `fmi2FreeInstance` (idempotent).
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: live component, freed once.
            unsafe { (self.fmu.fmi2FreeInstance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        self.free();
    }
}

/// The directory cargo puts build artifacts in for the running test binary
/// (`target/<profile>`), derived from the test executable's path.
pub fn target_profile_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    // target/<profile>/deps/<test-binary>
    Some(exe.parent()?.parent()?.to_owned())
}

/// The built cdylib `file` (e.g. `libmtu_fmu.so`) that an FMU crate's tests load: the path
/// in the environment variable `env` if it is set, else the copy in this test binary's
/// target profile directory.
pub fn cdylib_path(env: &str, file: &str) -> PathBuf {
    if let Some(p) = std::env::var_os(env) {
        return PathBuf::from(p);
    }
    target_profile_dir().expect("target dir").join(file)
}

/// As [`cdylib_path`], but the release build's copy when it is newer than the test
/// profile's (for a model whose unoptimised build is too slow for some tests).
pub fn newest_cdylib_path(env: &str, file: &str) -> PathBuf {
    if let Some(p) = std::env::var_os(env) {
        return PathBuf::from(p);
    }
    let dir = target_profile_dir().expect("target dir");
    let own = dir.join(file);
    let release = dir.parent().map(|t| t.join("release").join(file));
    let mtime = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match release {
        Some(r) if mtime(&r).is_some() && (mtime(&own).is_none() || mtime(&r) > mtime(&own)) => r,
        _ => own,
    }
}
