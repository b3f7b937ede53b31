//! One FMU instance and the Co-Simulation call sequence, with status handling, for FMI 2.0
//! and FMI 3.0 binaries alike: every method matches on the binary's [`Api`] and makes the
//! call of its version (`fmi2SetReal` or `fmi3SetFloat64`, `fmi2SetupExperiment` or the
//! experiment arguments of `fmi3EnterInitializationMode`, ...), so the coupling code talks
//! to one type. FMI 3.0 Co-Simulation has no input derivatives; an FMI 3.0 model
//! description never declares `canInterpolateInputs`, so the master holds its inputs.
//!
//! Every call checks its status: OK and Warning continue (warnings are kept in the log),
//! Discard, Error and Fatal become [`Error::Status`] carrying the messages the FMU logged.
//! After Error or Fatal the instance is only freed (FMI 2.0 allows little else and a master
//! gains nothing from trying); after Discard it is terminated normally.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::{Arc, Mutex};

use fmi2_import::{CallbackFunctions, Component, FmuState, LoggerEnv, Status as RawStatus, Vr};

use super::{Api, Fmu, VarType, Variable};
use crate::error::{Error, Result};

/// `fmi2Status` / `fmi3Status` (the same values; FMI 3.0 has no Pending).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK
    Ok,
    /// fmi2Warning
    Warning,
    /// fmi2Discard
    Discard,
    /// fmi2Error
    Error,
    /// fmi2Fatal
    Fatal,
    /// fmi2Pending (never expected: steps are synchronous)
    Pending,
    /// Not a valid status value.
    Invalid(i32),
}

impl Status {
    fn from_raw(s: RawStatus) -> Status {
        match s {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            x => Status::Invalid(x),
        }
    }
    /// The C name (FMI 2.0 spelling).
    pub fn name(self) -> String {
        self.name_in("fmi2")
    }
    fn name_in(self, prefix: &str) -> String {
        match self {
            Status::Ok => format!("{prefix}OK"),
            Status::Warning => format!("{prefix}Warning"),
            Status::Discard => format!("{prefix}Discard"),
            Status::Error => format!("{prefix}Error"),
            Status::Fatal => format!("{prefix}Fatal"),
            Status::Pending => format!("{prefix}Pending"),
            Status::Invalid(x) => format!("an invalid status ({x})"),
        }
    }
}

/// A value to set or read, by type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Real.
    Real(f64),
    /// Integer or enumeration.
    Integer(i32),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

/// One message the FMU sent to the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// Status argument.
    pub status: Status,
    /// Category.
    pub category: String,
    /// Formatted text.
    pub message: String,
}

const LOG_KEEP: usize = 64;

struct LogBook {
    records: Mutex<VecDeque<LogRecord>>,
    echo: bool,
    instance: String,
}

fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the logger passes NUL-terminated strings or NULL (handled above).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

extern "C" fn sink(
    ctx: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    // No panic may cross back into C.
    let _ = std::panic::catch_unwind(|| {
        if ctx.is_null() {
            return;
        }
        // SAFETY: ctx is the LogBook owned by the Instance, alive while the instance lives.
        let book = unsafe { &*(ctx as *const LogBook) };
        let rec = LogRecord {
            status: Status::from_raw(status),
            category: lossy(category),
            message: lossy(message),
        };
        if book.echo {
            eprintln!(
                "[{}] {} {}: {}",
                rec.status.name(),
                book.instance,
                rec.category,
                rec.message
            );
        }
        if let Ok(mut r) = book.records.lock() {
            if r.len() == LOG_KEEP {
                r.pop_front();
            }
            r.push_back(rec);
        }
    });
}

/// The FMI 3.0 `logMessage` callback: the message arrives formatted, `env` is the
/// [`LogBook`].
unsafe extern "C" fn sink3(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    sink(
        env,
        std::ptr::null(),
        status,
        category,
        std::ptr::null(),
        message,
    );
}

/// A saved FMU state (`fmi2FMUstate` / `fmi3FMUState`), freed with its instance.
#[derive(Debug)]
pub struct SavedState(FmuState);

/// A live FMU instance. Frees itself on drop.
pub struct Instance {
    fmu: Arc<Fmu>,
    c: Component,
    name: String,
    // Boxed so that their addresses stay fixed while the FMU holds them.
    book: Box<LogBook>,
    env: Box<LoggerEnv>,
    _callbacks: Box<CallbackFunctions>,
    broken: bool,
    initialized: bool,
    terminated: bool,
    states: Vec<FmuState>,
    /// FMI 3.0: the experiment of `setup_experiment`, passed to
    /// `fmi3EnterInitializationMode` (tolerance, start, stop).
    experiment: (Option<f64>, f64, Option<f64>),
    /// FMI 3.0: `terminateSimulation` of the last `fmi3DoStep`.
    stop_requested: bool,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .finish()
    }
}

impl Instance {
    /// `fmi2Instantiate` as a Co-Simulation slave. `echo_log` prints every message the FMU
    /// logs to stderr (debug logging is switched on in the FMU too).
    pub fn new(fmu: Arc<Fmu>, name: &str, echo_log: bool) -> Result<Instance> {
        let book = Box::new(LogBook {
            records: Mutex::new(VecDeque::new()),
            echo: echo_log,
            instance: name.to_owned(),
        });
        let env = Box::new(LoggerEnv {
            sink,
            ctx: &*book as *const LogBook as *const c_void,
        });
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(fmi2_import::fmi2_import_logger),
            allocate_memory: Some(fmi2_import::alloc_memory),
            free_memory: Some(fmi2_import::free_memory),
            step_finished: None,
            component_environment: &*env as *const LoggerEnv as *mut c_void,
        });
        let cname = cstring(name)?;
        let guid = cstring(&fmu.md.guid)?;
        let c = match &fmu.api {
            Api::V2(api) => {
                let uri = cstring(&fmu.resource_uri())?;
                // SAFETY: valid NUL-terminated strings and a callback structure that
                // outlives the instance (boxed in it).
                unsafe {
                    (api.fmi2Instantiate)(
                        cname.as_ptr(),
                        fmi2_import::CO_SIMULATION,
                        guid.as_ptr(),
                        uri.as_ptr(),
                        &*callbacks,
                        0,
                        c_int::from(echo_log),
                    )
                }
            }
            Api::V3(api) => {
                let res = cstring(&fmu.resource_path())?;
                // SAFETY: valid NUL-terminated strings; the log book passed as the instance
                // environment is boxed in the instance and outlives it; no intermediate
                // variables, no early return, no event mode.
                unsafe {
                    (api.fmi3InstantiateCoSimulation)(
                        cname.as_ptr(),
                        guid.as_ptr(),
                        res.as_ptr(),
                        false,
                        echo_log,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        &*book as *const LogBook as *mut c_void,
                        Some(sink3),
                        None,
                    )
                }
            }
        };
        let mut inst = Instance {
            fmu,
            c,
            name: name.to_owned(),
            book,
            env,
            _callbacks: callbacks,
            broken: false,
            initialized: false,
            terminated: false,
            states: Vec::new(),
            experiment: (None, 0.0, None),
            stop_requested: false,
        };
        if c.is_null() {
            inst.broken = true;
            return Err(Error::Status {
                instance: name.to_owned(),
                call: inst.call_name("Instantiate"),
                status: "NULL".into(),
                messages: inst.take_messages(),
            });
        }
        Ok(inst)
    }

    /// Instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU.
    pub fn fmu(&self) -> &Arc<Fmu> {
        &self.fmu
    }

    /// Messages logged so far (oldest first), emptying the log.
    pub fn take_messages(&self) -> Vec<String> {
        self.book
            .records
            .lock()
            .map(|mut r| {
                r.drain(..)
                    .map(|m| format!("[{}] {}", m.category, m.message))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// All log records kept (at most the last 64), without emptying the log.
    pub fn log(&self) -> Vec<LogRecord> {
        self.book
            .records
            .lock()
            .map(|r| r.iter().cloned().collect())
            .unwrap_or_default()
    }

    /// The FMI version's prefix of a call (`fmi2` or `fmi3`).
    fn prefix(&self) -> &'static str {
        match self.fmu.api {
            Api::V2(_) => "fmi2",
            Api::V3(_) => "fmi3",
        }
    }

    /// The C name of `call` in this instance's FMI version (`fmi2DoStep`, `fmi3DoStep`);
    /// FMI 3.0 instantiates Co-Simulation with its own function.
    fn call_name(&self, call: &str) -> String {
        match (&self.fmu.api, call) {
            (Api::V3(_), "Instantiate") => "fmi3InstantiateCoSimulation".into(),
            _ => format!("{}{call}", self.prefix()),
        }
    }

    fn check(&mut self, raw: RawStatus, call: impl FnOnce() -> String) -> Result<Status> {
        let s = Status::from_raw(raw);
        let prefix = self.prefix();
        match s {
            Status::Ok | Status::Warning => Ok(s),
            _ => {
                if !matches!(s, Status::Discard) {
                    self.broken = true;
                }
                Err(Error::Status {
                    instance: self.name.clone(),
                    call: call(),
                    status: s.name_in(prefix),
                    messages: self.take_messages(),
                })
            }
        }
    }

    fn live(&self, call: &str) -> Result<()> {
        if self.broken {
            return Err(Error::Status {
                instance: self.name.clone(),
                call: call.into(),
                status: "not attempted".into(),
                messages: vec!["the instance failed earlier".into()],
            });
        }
        Ok(())
    }

    /// `fmi2SetupExperiment`; for FMI 3.0 the experiment is kept and passed to
    /// `fmi3EnterInitializationMode`.
    pub fn setup_experiment(
        &mut self,
        tol: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<()> {
        let call = self.call_name("SetupExperiment");
        self.live(&call)?;
        let s = match &self.fmu.api {
            // SAFETY: live component.
            Api::V2(api) => unsafe {
                (api.fmi2SetupExperiment)(
                    self.c,
                    c_int::from(tol.is_some()),
                    tol.unwrap_or(0.0),
                    start,
                    c_int::from(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            },
            Api::V3(_) => {
                self.experiment = (tol, start, stop);
                return Ok(());
            }
        };
        self.check(s, || call).map(|_| ())
    }

    /// `fmi2EnterInitializationMode` / `fmi3EnterInitializationMode` (with the experiment).
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        let call = self.call_name("EnterInitializationMode");
        self.live(&call)?;
        let (tol, start, stop) = self.experiment;
        let s = match &self.fmu.api {
            // SAFETY: live component.
            Api::V2(api) => unsafe { (api.fmi2EnterInitializationMode)(self.c) },
            // SAFETY: live instance.
            Api::V3(api) => unsafe {
                (api.fmi3EnterInitializationMode)(
                    self.c,
                    tol.is_some(),
                    tol.unwrap_or(0.0),
                    start,
                    stop.is_some(),
                    stop.unwrap_or(0.0),
                )
            },
        };
        self.check(s, || call).map(|_| ())
    }

    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        let call = self.call_name("ExitInitializationMode");
        self.live(&call)?;
        let s = match &self.fmu.api {
            // SAFETY: live component.
            Api::V2(api) => unsafe { (api.fmi2ExitInitializationMode)(self.c) },
            // SAFETY: live instance.
            Api::V3(api) => unsafe { (api.fmi3ExitInitializationMode)(self.c) },
        };
        self.check(s, || call)?;
        self.initialized = true;
        Ok(())
    }

    /// Set one variable of any type.
    pub fn set_value(&mut self, var: &Variable, value: &Value) -> Result<()> {
        let p = self.prefix();
        self.live(&format!("{p}Set*"))?;
        let vr = [var.vr];
        let mismatch = || {
            Error::Variable(format!(
                "'{}' of {} is {}, cannot set it to {:?}",
                var.name, self.fmu.name, var.ty, value
            ))
        };
        let s = match &self.fmu.api {
            // SAFETY (all arms): live component, arrays of length 1.
            Api::V2(api) => match (var.ty, value) {
                (VarType::Real, Value::Real(x)) => unsafe {
                    (api.fmi2SetReal)(self.c, vr.as_ptr(), 1, x)
                },
                (VarType::Real, Value::Integer(i)) => unsafe {
                    (api.fmi2SetReal)(self.c, vr.as_ptr(), 1, &f64::from(*i))
                },
                (VarType::Integer | VarType::Enumeration, Value::Integer(i)) => unsafe {
                    (api.fmi2SetInteger)(self.c, vr.as_ptr(), 1, i)
                },
                (VarType::Boolean, Value::Boolean(b)) => unsafe {
                    (api.fmi2SetBoolean)(self.c, vr.as_ptr(), 1, &c_int::from(*b))
                },
                (VarType::String, Value::String(t)) => {
                    let cs = cstring(t)?;
                    let p = [cs.as_ptr()];
                    unsafe { (api.fmi2SetString)(self.c, vr.as_ptr(), 1, p.as_ptr()) }
                }
                _ => return Err(mismatch()),
            },
            // SAFETY (all arms): live instance, arrays of length 1 (scalar variables).
            Api::V3(api) => match (var.ty, value) {
                (VarType::Real, Value::Real(x)) => unsafe {
                    (api.fmi3SetFloat64)(self.c, vr.as_ptr(), 1, x, 1)
                },
                (VarType::Real, Value::Integer(i)) => unsafe {
                    (api.fmi3SetFloat64)(self.c, vr.as_ptr(), 1, &f64::from(*i), 1)
                },
                (VarType::Integer | VarType::Enumeration, Value::Integer(i)) => unsafe {
                    (api.fmi3SetInt32)(self.c, vr.as_ptr(), 1, i, 1)
                },
                (VarType::Boolean, Value::Boolean(b)) => unsafe {
                    (api.fmi3SetBoolean)(self.c, vr.as_ptr(), 1, b, 1)
                },
                (VarType::String, Value::String(t)) => {
                    let cs = cstring(t)?;
                    let p = [cs.as_ptr()];
                    unsafe { (api.fmi3SetString)(self.c, vr.as_ptr(), 1, p.as_ptr(), 1) }
                }
                _ => return Err(mismatch()),
            },
        };
        let name = var.name.clone();
        self.check(s, || format!("{p}Set ({name})")).map(|_| ())
    }

    /// Read one variable of any type.
    pub fn get_value(&mut self, var: &Variable) -> Result<Value> {
        let p = self.prefix();
        self.live(&format!("{p}Get*"))?;
        let vr = [var.vr];
        let name = var.name.clone();
        let (s, v, call) = match &self.fmu.api {
            // SAFETY (all arms): live component, arrays of length 1.
            Api::V2(api) => match var.ty {
                VarType::Real => {
                    let mut x = f64::NAN;
                    let s = unsafe { (api.fmi2GetReal)(self.c, vr.as_ptr(), 1, &mut x) };
                    (s, Value::Real(x), "fmi2GetReal")
                }
                VarType::Integer | VarType::Enumeration => {
                    let mut x: c_int = 0;
                    let s = unsafe { (api.fmi2GetInteger)(self.c, vr.as_ptr(), 1, &mut x) };
                    (s, Value::Integer(x), "fmi2GetInteger")
                }
                VarType::Boolean => {
                    let mut x: c_int = 0;
                    let s = unsafe { (api.fmi2GetBoolean)(self.c, vr.as_ptr(), 1, &mut x) };
                    (s, Value::Boolean(x != 0), "fmi2GetBoolean")
                }
                VarType::String => {
                    let mut x: *const c_char = std::ptr::null();
                    let s = unsafe { (api.fmi2GetString)(self.c, vr.as_ptr(), 1, &mut x) };
                    (s, Value::String(lossy(x)), "fmi2GetString")
                }
            },
            // SAFETY (all arms): live instance, arrays of length 1 (scalar variables).
            Api::V3(api) => match var.ty {
                VarType::Real => {
                    let mut x = f64::NAN;
                    let s = unsafe { (api.fmi3GetFloat64)(self.c, vr.as_ptr(), 1, &mut x, 1) };
                    (s, Value::Real(x), "fmi3GetFloat64")
                }
                VarType::Integer | VarType::Enumeration => {
                    let mut x: i32 = 0;
                    let s = unsafe { (api.fmi3GetInt32)(self.c, vr.as_ptr(), 1, &mut x, 1) };
                    (s, Value::Integer(x), "fmi3GetInt32")
                }
                VarType::Boolean => {
                    let mut x = false;
                    let s = unsafe { (api.fmi3GetBoolean)(self.c, vr.as_ptr(), 1, &mut x, 1) };
                    (s, Value::Boolean(x), "fmi3GetBoolean")
                }
                VarType::String => {
                    let mut x: *const c_char = std::ptr::null();
                    let s = unsafe { (api.fmi3GetString)(self.c, vr.as_ptr(), 1, &mut x, 1) };
                    (s, Value::String(lossy(x)), "fmi3GetString")
                }
            },
        };
        self.check(s, || format!("{call} ({name})"))?;
        Ok(v)
    }

    /// `fmi2SetReal` / `fmi3SetFloat64` of several scalar values.
    pub fn set_reals(&mut self, vrs: &[Vr], values: &[f64]) -> Result<()> {
        let call = self
            .call_name("SetReal")
            .replace("fmi3SetReal", "fmi3SetFloat64");
        self.live(&call)?;
        debug_assert_eq!(vrs.len(), values.len());
        let n = vrs.len().min(values.len());
        let s = match &self.fmu.api {
            // SAFETY: arrays of length n.
            Api::V2(api) => unsafe { (api.fmi2SetReal)(self.c, vrs.as_ptr(), n, values.as_ptr()) },
            // SAFETY: arrays of length n, scalar variables (one value each).
            Api::V3(api) => unsafe {
                (api.fmi3SetFloat64)(self.c, vrs.as_ptr(), n, values.as_ptr(), n)
            },
        };
        self.check(s, || call).map(|_| ())
    }

    /// `fmi2GetReal` / `fmi3GetFloat64` of several scalar values into `out`.
    pub fn get_reals(&mut self, vrs: &[Vr], out: &mut [f64]) -> Result<()> {
        let call = self
            .call_name("GetReal")
            .replace("fmi3GetReal", "fmi3GetFloat64");
        self.live(&call)?;
        let n = vrs.len().min(out.len());
        let s = match &self.fmu.api {
            // SAFETY: arrays of length n.
            Api::V2(api) => unsafe { (api.fmi2GetReal)(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) },
            // SAFETY: arrays of length n, scalar variables (one value each).
            Api::V3(api) => unsafe {
                (api.fmi3GetFloat64)(self.c, vrs.as_ptr(), n, out.as_mut_ptr(), n)
            },
        };
        self.check(s, || call).map(|_| ())
    }

    /// `fmi2SetRealInputDerivatives` (all entries of one order). FMI 3.0 Co-Simulation has
    /// no input derivatives: an error.
    pub fn set_input_derivatives(&mut self, vrs: &[Vr], order: i32, values: &[f64]) -> Result<()> {
        self.live("fmi2SetRealInputDerivatives")?;
        let f = match &self.fmu.api {
            Api::V2(api) => api.fmi2SetRealInputDerivatives,
            Api::V3(_) => None,
        };
        let f = f.ok_or_else(|| {
            Error::Config(format!(
                "{} does not export fmi2SetRealInputDerivatives",
                self.fmu.name
            ))
        })?;
        let n = vrs.len().min(values.len());
        let orders: smallvec_orders::Orders = smallvec_orders::Orders::new(order as c_int, n);
        // SAFETY: arrays of length n.
        let s = unsafe { f(self.c, vrs.as_ptr(), n, orders.as_ptr(), values.as_ptr()) };
        self.check(s, || "fmi2SetRealInputDerivatives".into())
            .map(|_| ())
    }

    /// `fmi2GetRealOutputDerivatives` / `fmi3GetOutputDerivatives` (all entries of one
    /// order).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[Vr],
        order: i32,
        out: &mut [f64],
    ) -> Result<()> {
        let call = match self.fmu.api {
            Api::V2(_) => "fmi2GetRealOutputDerivatives",
            Api::V3(_) => "fmi3GetOutputDerivatives",
        };
        self.live(call)?;
        let missing = || Error::Config(format!("{} does not export {call}", self.fmu.name));
        let n = vrs.len().min(out.len());
        let orders: smallvec_orders::Orders = smallvec_orders::Orders::new(order as c_int, n);
        let s = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2GetRealOutputDerivatives.ok_or_else(missing)?;
                // SAFETY: arrays of length n.
                unsafe { f(self.c, vrs.as_ptr(), n, orders.as_ptr(), out.as_mut_ptr()) }
            }
            Api::V3(api) => {
                let f = api.fmi3GetOutputDerivatives.ok_or_else(missing)?;
                // SAFETY: arrays of length n, scalar variables (one value each).
                unsafe {
                    f(
                        self.c,
                        vrs.as_ptr(),
                        n,
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                        n,
                    )
                }
            }
        };
        self.check(s, || call.into()).map(|_| ())
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint)` / `fmi3DoStep` (early return
    /// not allowed; `terminateSimulation` is kept for [`Instance::terminate_requested`]).
    pub fn do_step(&mut self, t: f64, h: f64, no_set_prior: bool) -> Result<()> {
        let call = self.call_name("DoStep");
        self.live(&call)?;
        let s = match &self.fmu.api {
            // SAFETY: live component.
            Api::V2(api) => unsafe { (api.fmi2DoStep)(self.c, t, h, c_int::from(no_set_prior)) },
            Api::V3(api) => {
                let (mut event, mut stop, mut early, mut last) = (false, false, false, t);
                // SAFETY: live instance, valid out pointers.
                let s = unsafe {
                    (api.fmi3DoStep)(
                        self.c,
                        t,
                        h,
                        no_set_prior,
                        &mut event,
                        &mut stop,
                        &mut early,
                        &mut last,
                    )
                };
                self.stop_requested = stop;
                s
            }
        };
        if s != 0 {
            return self
                .check(s, || format!("{call}(t = {t}, h = {h})"))
                .map(|_| ());
        }
        Ok(())
    }

    /// `fmi2GetFMUstate` into a new saved state.
    pub fn save_state(&mut self) -> Result<SavedState> {
        let mut st: FmuState = std::ptr::null_mut();
        self.update_state(&mut st)?;
        Ok(SavedState(st))
    }

    /// `fmi2GetFMUstate` overwriting `state` (allocated by the FMU on first use).
    pub fn update_saved_state(&mut self, state: &mut SavedState) -> Result<()> {
        self.update_state(&mut state.0)
    }

    fn update_state(&mut self, st: &mut FmuState) -> Result<()> {
        let call = match self.fmu.api {
            Api::V2(_) => "fmi2GetFMUstate",
            Api::V3(_) => "fmi3GetFMUState",
        };
        self.live(call)?;
        let no_state = || {
            Error::Config(format!(
                "{} cannot get and set its state (canGetAndSetFMUstate is false): the iterative scheme needs it",
                self.fmu.name
            ))
        };
        if !self.fmu.md.can_get_and_set_state {
            return Err(no_state());
        }
        let was_null = st.is_null();
        let s = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2GetFMUstate.ok_or_else(no_state)?;
                // SAFETY: live component; st is NULL or a state of this instance.
                unsafe { f(self.c, st) }
            }
            Api::V3(api) => {
                let f = api.fmi3GetFMUState.ok_or_else(no_state)?;
                // SAFETY: live instance; st is NULL or a state of this instance.
                unsafe { f(self.c, st) }
            }
        };
        self.check(s, || call.into())?;
        if was_null && !st.is_null() {
            self.states.push(*st);
        }
        Ok(())
    }

    /// `fmi2SetFMUstate` / `fmi3SetFMUState`.
    pub fn restore_state(&mut self, state: &SavedState) -> Result<()> {
        let call = match self.fmu.api {
            Api::V2(_) => "fmi2SetFMUstate",
            Api::V3(_) => "fmi3SetFMUState",
        };
        self.live(call)?;
        let missing = || Error::Config(format!("{} does not export {call}", self.fmu.name));
        let s = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2SetFMUstate.ok_or_else(missing)?;
                // SAFETY: live component, state obtained from this instance.
                unsafe { f(self.c, state.0) }
            }
            Api::V3(api) => {
                let f = api.fmi3SetFMUState.ok_or_else(missing)?;
                // SAFETY: live instance, state obtained from this instance.
                unsafe { f(self.c, state.0) }
            }
        };
        self.check(s, || call.into()).map(|_| ())
    }

    /// `fmi3SerializeFMUState` of a saved state: the bytes an FMU can resume from in
    /// another process (FMI 3.0 binaries that declare `canSerializeFMUState`).
    pub fn serialize_state(&mut self, state: &SavedState) -> Result<Vec<u8>> {
        self.live("fmi3SerializeFMUState")?;
        let missing = || {
            Error::Config(format!(
                "{} cannot serialize its state (an FMI 3.0 binary with canSerializeFMUState is needed)",
                self.fmu.name
            ))
        };
        let Api::V3(api) = &self.fmu.api else {
            return Err(missing());
        };
        if !self.fmu.md.can_serialize_state {
            return Err(missing());
        }
        let (size_f, ser_f) = match (api.fmi3SerializedFMUStateSize, api.fmi3SerializeFMUState) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err(missing()),
        };
        let mut n = 0usize;
        // SAFETY: live instance, state of this instance, valid out pointer.
        let s = unsafe { size_f(self.c, state.0, &mut n) };
        self.check(s, || "fmi3SerializedFMUStateSize".into())?;
        let mut buf = vec![0u8; n];
        // SAFETY: buffer of the size the FMU asked for.
        let s = unsafe { ser_f(self.c, state.0, buf.as_mut_ptr(), n) };
        self.check(s, || "fmi3SerializeFMUState".into())?;
        Ok(buf)
    }

    /// `fmi3DeserializeFMUState`: a saved state of this instance from serialized bytes.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<SavedState> {
        self.live("fmi3DeserializeFMUState")?;
        let f = match &self.fmu.api {
            Api::V3(api) => api.fmi3DeserializeFMUState,
            Api::V2(_) => None,
        };
        let f = f.ok_or_else(|| {
            Error::Config(format!(
                "{} cannot deserialize a state (an FMI 3.0 binary is needed)",
                self.fmu.name
            ))
        })?;
        let mut st: FmuState = std::ptr::null_mut();
        // SAFETY: live instance, buffer of bytes.len() bytes, valid out pointer.
        let s = unsafe { f(self.c, bytes.as_ptr(), bytes.len(), &mut st) };
        self.check(s, || "fmi3DeserializeFMUState".into())?;
        if !st.is_null() {
            self.states.push(st);
        }
        Ok(SavedState(st))
    }

    /// Whether the slave asked to stop: `fmi2GetBooleanStatus(fmi2Terminated)`, or the
    /// `terminateSimulation` flag of the last `fmi3DoStep`.
    pub fn terminate_requested(&mut self) -> bool {
        let api = match &self.fmu.api {
            Api::V2(api) => api,
            Api::V3(_) => return self.stop_requested,
        };
        let Some(f) = api.fmi2GetBooleanStatus else {
            return false;
        };
        let mut b: c_int = 0;
        // SAFETY: live component, valid out pointer.
        let s = unsafe { f(self.c, fmi2_import::TERMINATED, &mut b) };
        s == 0 && b != 0
    }

    /// `fmi2Terminate` / `fmi3Terminate` (once; not after an error).
    pub fn terminate(&mut self) -> Result<()> {
        if self.broken || self.terminated || !self.initialized {
            return Ok(());
        }
        self.terminated = true;
        let call = self.call_name("Terminate");
        let s = match &self.fmu.api {
            // SAFETY: live component.
            Api::V2(api) => unsafe { (api.fmi2Terminate)(self.c) },
            // SAFETY: live instance.
            Api::V3(api) => unsafe { (api.fmi3Terminate)(self.c) },
        };
        self.check(s, || call).map(|_| ())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.c.is_null() {
            return;
        }
        let states = std::mem::take(&mut self.states);
        let end = !self.broken && self.initialized && !self.terminated;
        match &self.fmu.api {
            Api::V2(api) => {
                if let Some(free) = api.fmi2FreeFMUstate {
                    for mut st in states {
                        // SAFETY: states obtained from this instance, freed once.
                        unsafe { free(self.c, &mut st) };
                    }
                }
                if end {
                    // SAFETY: live component.
                    unsafe { (api.fmi2Terminate)(self.c) };
                }
                // SAFETY: live component, freed once; the logger env outlives this call.
                unsafe { (api.fmi2FreeInstance)(self.c) };
            }
            Api::V3(api) => {
                if let Some(free) = api.fmi3FreeFMUState {
                    for mut st in states {
                        // SAFETY: states obtained from this instance, freed once.
                        unsafe { free(self.c, &mut st) };
                    }
                }
                if end {
                    // SAFETY: live instance.
                    unsafe { (api.fmi3Terminate)(self.c) };
                }
                // SAFETY: live instance, freed once; the log book outlives this call.
                unsafe { (api.fmi3FreeInstance)(self.c) };
            }
        }
        self.c = std::ptr::null_mut();
        let _ = &self.env;
    }
}

mod smallvec_orders {
    //! The `order` array of the derivative calls without a heap allocation for small calls.
    use std::ffi::c_int;

    pub enum Orders {
        Stack([c_int; 16]),
        Heap(Vec<c_int>),
    }

    impl Orders {
        pub fn new(order: c_int, n: usize) -> Orders {
            if n <= 16 {
                Orders::Stack([order; 16])
            } else {
                Orders::Heap(vec![order; n])
            }
        }
        pub fn as_ptr(&self) -> *const c_int {
            match self {
                Orders::Stack(a) => a.as_ptr(),
                Orders::Heap(v) => v.as_ptr(),
            }
        }
    }
}

fn cstring(s: &str) -> Result<CString> {
    CString::new(s).map_err(|_| Error::Config(format!("string contains a NUL byte: {s:?}")))
}
