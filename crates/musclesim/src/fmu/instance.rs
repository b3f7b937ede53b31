//! One FMU instance and the FMI 2.0 Co-Simulation call sequence, with status handling.
//!
//! Every call checks its status: OK and Warning continue (warnings are kept in the log),
//! Discard, Error and Fatal become [`Error::Status`] carrying the messages the FMU logged.
//! After Error or Fatal the instance is only freed (FMI 2.0 allows little else and a master
//! gains nothing from trying); after Discard it is terminated normally.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::{Arc, Mutex};

use fmi2_import::{CallbackFunctions, Component, FmuState, LoggerEnv, Status as RawStatus, Vr};

use super::{Fmu, VarType, Variable};
use crate::error::{Error, Result};

/// `fmi2Status`.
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
    /// The C name.
    pub fn name(self) -> String {
        match self {
            Status::Ok => "fmi2OK".into(),
            Status::Warning => "fmi2Warning".into(),
            Status::Discard => "fmi2Discard".into(),
            Status::Error => "fmi2Error".into(),
            Status::Fatal => "fmi2Fatal".into(),
            Status::Pending => "fmi2Pending".into(),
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

/// A saved FMU state (`fmi2FMUstate`), freed with its instance.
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
        let uri = cstring(&fmu.resource_uri())?;
        // SAFETY: valid NUL-terminated strings and a callback structure that outlives the
        // instance (boxed in it).
        let c = unsafe {
            (fmu.api.fmi2Instantiate)(
                cname.as_ptr(),
                fmi2_import::CO_SIMULATION,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                0,
                c_int::from(echo_log),
            )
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
        };
        if c.is_null() {
            inst.broken = true;
            return Err(Error::Status {
                instance: name.to_owned(),
                call: "fmi2Instantiate".into(),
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

    fn check(&mut self, raw: RawStatus, call: impl FnOnce() -> String) -> Result<Status> {
        let s = Status::from_raw(raw);
        match s {
            Status::Ok | Status::Warning => Ok(s),
            _ => {
                if !matches!(s, Status::Discard) {
                    self.broken = true;
                }
                Err(Error::Status {
                    instance: self.name.clone(),
                    call: call(),
                    status: s.name(),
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

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tol: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<()> {
        self.live("fmi2SetupExperiment")?;
        // SAFETY: live component.
        let s = unsafe {
            (self.fmu.api.fmi2SetupExperiment)(
                self.c,
                c_int::from(tol.is_some()),
                tol.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.check(s, || "fmi2SetupExperiment".into()).map(|_| ())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.live("fmi2EnterInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { (self.fmu.api.fmi2EnterInitializationMode)(self.c) };
        self.check(s, || "fmi2EnterInitializationMode".into())
            .map(|_| ())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.live("fmi2ExitInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { (self.fmu.api.fmi2ExitInitializationMode)(self.c) };
        self.check(s, || "fmi2ExitInitializationMode".into())?;
        self.initialized = true;
        Ok(())
    }

    /// Set one variable of any type.
    pub fn set_value(&mut self, var: &Variable, value: &Value) -> Result<()> {
        self.live("fmi2Set*")?;
        let vr = [var.vr];
        let mismatch = || {
            Error::Variable(format!(
                "'{}' of {} is {}, cannot set it to {:?}",
                var.name, self.fmu.name, var.ty, value
            ))
        };
        // SAFETY (all arms): live component, arrays of length 1.
        let s = match (var.ty, value) {
            (VarType::Real, Value::Real(x)) => unsafe {
                (self.fmu.api.fmi2SetReal)(self.c, vr.as_ptr(), 1, x)
            },
            (VarType::Real, Value::Integer(i)) => unsafe {
                (self.fmu.api.fmi2SetReal)(self.c, vr.as_ptr(), 1, &f64::from(*i))
            },
            (VarType::Integer | VarType::Enumeration, Value::Integer(i)) => unsafe {
                (self.fmu.api.fmi2SetInteger)(self.c, vr.as_ptr(), 1, i)
            },
            (VarType::Boolean, Value::Boolean(b)) => unsafe {
                (self.fmu.api.fmi2SetBoolean)(self.c, vr.as_ptr(), 1, &c_int::from(*b))
            },
            (VarType::String, Value::String(t)) => {
                let cs = cstring(t)?;
                let p = [cs.as_ptr()];
                unsafe { (self.fmu.api.fmi2SetString)(self.c, vr.as_ptr(), 1, p.as_ptr()) }
            }
            _ => return Err(mismatch()),
        };
        let name = var.name.clone();
        self.check(s, || format!("fmi2Set ({name})")).map(|_| ())
    }

    /// Read one variable of any type.
    pub fn get_value(&mut self, var: &Variable) -> Result<Value> {
        self.live("fmi2Get*")?;
        let vr = [var.vr];
        let name = var.name.clone();
        // SAFETY (all arms): live component, arrays of length 1.
        match var.ty {
            VarType::Real => {
                let mut x = f64::NAN;
                let s = unsafe { (self.fmu.api.fmi2GetReal)(self.c, vr.as_ptr(), 1, &mut x) };
                self.check(s, || format!("fmi2GetReal ({name})"))?;
                Ok(Value::Real(x))
            }
            VarType::Integer | VarType::Enumeration => {
                let mut x: c_int = 0;
                let s = unsafe { (self.fmu.api.fmi2GetInteger)(self.c, vr.as_ptr(), 1, &mut x) };
                self.check(s, || format!("fmi2GetInteger ({name})"))?;
                Ok(Value::Integer(x))
            }
            VarType::Boolean => {
                let mut x: c_int = 0;
                let s = unsafe { (self.fmu.api.fmi2GetBoolean)(self.c, vr.as_ptr(), 1, &mut x) };
                self.check(s, || format!("fmi2GetBoolean ({name})"))?;
                Ok(Value::Boolean(x != 0))
            }
            VarType::String => {
                let mut p: *const c_char = std::ptr::null();
                let s = unsafe { (self.fmu.api.fmi2GetString)(self.c, vr.as_ptr(), 1, &mut p) };
                self.check(s, || format!("fmi2GetString ({name})"))?;
                Ok(Value::String(lossy(p)))
            }
        }
    }

    /// `fmi2SetReal` of several values.
    pub fn set_reals(&mut self, vrs: &[Vr], values: &[f64]) -> Result<()> {
        self.live("fmi2SetReal")?;
        debug_assert_eq!(vrs.len(), values.len());
        let n = vrs.len().min(values.len());
        // SAFETY: arrays of length n.
        let s = unsafe { (self.fmu.api.fmi2SetReal)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        self.check(s, || "fmi2SetReal".into()).map(|_| ())
    }

    /// `fmi2GetReal` of several values into `out`.
    pub fn get_reals(&mut self, vrs: &[Vr], out: &mut [f64]) -> Result<()> {
        self.live("fmi2GetReal")?;
        let n = vrs.len().min(out.len());
        // SAFETY: arrays of length n.
        let s = unsafe { (self.fmu.api.fmi2GetReal)(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) };
        self.check(s, || "fmi2GetReal".into()).map(|_| ())
    }

    /// `fmi2SetRealInputDerivatives` (all entries of one order).
    pub fn set_input_derivatives(&mut self, vrs: &[Vr], order: i32, values: &[f64]) -> Result<()> {
        self.live("fmi2SetRealInputDerivatives")?;
        let f = self.fmu.api.fmi2SetRealInputDerivatives.ok_or_else(|| {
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

    /// `fmi2GetRealOutputDerivatives` (all entries of one order).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[Vr],
        order: i32,
        out: &mut [f64],
    ) -> Result<()> {
        self.live("fmi2GetRealOutputDerivatives")?;
        let f = self.fmu.api.fmi2GetRealOutputDerivatives.ok_or_else(|| {
            Error::Config(format!(
                "{} does not export fmi2GetRealOutputDerivatives",
                self.fmu.name
            ))
        })?;
        let n = vrs.len().min(out.len());
        let orders: smallvec_orders::Orders = smallvec_orders::Orders::new(order as c_int, n);
        // SAFETY: arrays of length n.
        let s = unsafe { f(self.c, vrs.as_ptr(), n, orders.as_ptr(), out.as_mut_ptr()) };
        self.check(s, || "fmi2GetRealOutputDerivatives".into())
            .map(|_| ())
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint)`.
    pub fn do_step(&mut self, t: f64, h: f64, no_set_prior: bool) -> Result<()> {
        self.live("fmi2DoStep")?;
        // SAFETY: live component.
        let s = unsafe { (self.fmu.api.fmi2DoStep)(self.c, t, h, c_int::from(no_set_prior)) };
        if s != 0 {
            return self
                .check(s, || format!("fmi2DoStep(t = {t}, h = {h})"))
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
        self.live("fmi2GetFMUstate")?;
        let f = self
            .fmu
            .api
            .fmi2GetFMUstate
            .filter(|_| self.fmu.md.can_get_and_set_state);
        let f = f.ok_or_else(|| {
            Error::Config(format!(
                "{} cannot get and set its state (canGetAndSetFMUstate is false): the iterative scheme needs it",
                self.fmu.name
            ))
        })?;
        let was_null = st.is_null();
        // SAFETY: live component; st is NULL or a state of this instance.
        let s = unsafe { f(self.c, st) };
        self.check(s, || "fmi2GetFMUstate".into())?;
        if was_null && !st.is_null() {
            self.states.push(*st);
        }
        Ok(())
    }

    /// `fmi2SetFMUstate`.
    pub fn restore_state(&mut self, state: &SavedState) -> Result<()> {
        self.live("fmi2SetFMUstate")?;
        let f = self.fmu.api.fmi2SetFMUstate.ok_or_else(|| {
            Error::Config(format!("{} does not export fmi2SetFMUstate", self.fmu.name))
        })?;
        // SAFETY: live component, state obtained from this instance.
        let s = unsafe { f(self.c, state.0) };
        self.check(s, || "fmi2SetFMUstate".into()).map(|_| ())
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the slave asked to stop.
    pub fn terminate_requested(&mut self) -> bool {
        let Some(f) = self.fmu.api.fmi2GetBooleanStatus else {
            return false;
        };
        let mut b: c_int = 0;
        // SAFETY: live component, valid out pointer.
        let s = unsafe { f(self.c, fmi2_import::TERMINATED, &mut b) };
        s == 0 && b != 0
    }

    /// `fmi2Terminate` (once; not after an error).
    pub fn terminate(&mut self) -> Result<()> {
        if self.broken || self.terminated || !self.initialized {
            return Ok(());
        }
        self.terminated = true;
        // SAFETY: live component.
        let s = unsafe { (self.fmu.api.fmi2Terminate)(self.c) };
        self.check(s, || "fmi2Terminate".into()).map(|_| ())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.c.is_null() {
            return;
        }
        if let Some(free) = self.fmu.api.fmi2FreeFMUstate {
            for mut st in std::mem::take(&mut self.states) {
                // SAFETY: states obtained from this instance, freed once.
                unsafe { free(self.c, &mut st) };
            }
        }
        if !self.broken && self.initialized && !self.terminated {
            // SAFETY: live component.
            unsafe { (self.fmu.api.fmi2Terminate)(self.c) };
        }
        // SAFETY: live component, freed once; the logger env outlives this call.
        unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) };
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
