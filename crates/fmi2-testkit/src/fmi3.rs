//! Test harness for FMI 3.0 Co-Simulation binaries: [`Fmu3`] loads a library and resolves
//! the FMI 3.0 functions (the C types declared here from the standard headers, independently
//! of the `fmi3-slave` crate), [`Slave3`] wraps one instance with a log book, [`Fuzz3`] is
//! the random hostile-call suite of [`crate::hostile::Fuzz`] for the FMI 3.0 API, and
//! [`compare_with_fmi2`] drives the FMI 2.0 and FMI 3.0 interfaces of one binary with the
//! same inputs and reports the first difference.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use libloading::Library;

use crate::hostile::{
    describe, forge, put_f64, real_value, within, FuzzCounts, Rng, ScalarVar, HOSTILE_REALS,
    HOSTILE_STEPS,
};
use crate::{LogBook, LogRecord, Status, ERROR, FATAL, OK, WARNING};

/// `fmi3Instance`.
pub type Instance = *mut c_void;
/// `fmi3FMUState`.
pub type FmuState3 = *mut c_void;
/// `fmi3ValueReference`.
pub type Vr3 = u32;
/// `fmi3Boolean` (C `bool`).
pub type Bool3 = bool;

/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Every function name of the FMI 3.0 API (`fmi3Functions.h`, 3.0): a binary FMU must export
/// all of them.
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

type Get<T> = unsafe extern "C" fn(Instance, *const Vr3, usize, *mut T, usize) -> Status;
type Set<T> = unsafe extern "C" fn(Instance, *const Vr3, usize, *const T, usize) -> Status;
type Unary = unsafe extern "C" fn(Instance) -> Status;

macro_rules! fmu3_functions {
    ($($name:ident : $ty:ty),* $(,)?) => {
        /// A loaded FMI 3.0 binary with the Co-Simulation functions resolved.
        #[allow(non_snake_case)]
        pub struct Fmu3 {
            lib: Library,
            /// Path of the loaded library.
            pub path: PathBuf,
            $(
                #[doc = concat!("`", stringify!($name), "`")]
                pub $name: $ty,
            )*
        }

        impl Fmu3 {
            /// Loads the library and resolves the functions (fails if one is missing).
            pub fn load(path: &Path) -> Result<Fmu3, String> {
                // SAFETY: loading an FMU binary; its initialisers are Rust statics only.
                let lib = unsafe { Library::new(path) }.map_err(|e| format!("{}: {e}", path.display()))?;
                $(
                    // SAFETY: the symbol has the signature of the FMI 3.0 headers.
                    #[allow(non_snake_case)]
                    let $name: $ty = unsafe {
                        *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes())
                            .map_err(|e| format!("missing symbol {}: {e}", stringify!($name)))?
                    };
                )*
                Ok(Fmu3 { lib, path: path.to_owned(), $($name,)* })
            }
        }
    };
}

fmu3_functions! {
    fmi3GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi3SetDebugLogging: unsafe extern "C" fn(Instance, Bool3, usize, *const *const c_char) -> Status,
    fmi3InstantiateCoSimulation: unsafe extern "C" fn(
        *const c_char, *const c_char, *const c_char, Bool3, Bool3, Bool3, Bool3,
        *const Vr3, usize, *mut c_void, Option<LogMessage>, *const c_void,
    ) -> Instance,
    fmi3InstantiateModelExchange: unsafe extern "C" fn(
        *const c_char, *const c_char, *const c_char, Bool3, Bool3, *mut c_void, Option<LogMessage>,
    ) -> Instance,
    fmi3FreeInstance: unsafe extern "C" fn(Instance),
    fmi3EnterInitializationMode: unsafe extern "C" fn(Instance, Bool3, f64, f64, Bool3, f64) -> Status,
    fmi3ExitInitializationMode: Unary,
    fmi3EnterEventMode: Unary,
    fmi3EnterStepMode: Unary,
    fmi3EnterContinuousTimeMode: Unary,
    fmi3EnterConfigurationMode: Unary,
    fmi3EvaluateDiscreteStates: Unary,
    fmi3Terminate: Unary,
    fmi3Reset: Unary,
    fmi3GetFloat64: Get<f64>,
    fmi3SetFloat64: Set<f64>,
    fmi3GetFloat32: Get<f32>,
    fmi3SetInt64: Set<i64>,
    fmi3GetInt32: Get<i32>,
    fmi3SetInt32: Set<i32>,
    fmi3GetBoolean: Get<Bool3>,
    fmi3SetBoolean: Set<u8>,
    fmi3GetString: Get<*const c_char>,
    fmi3SetString: Set<*const c_char>,
    fmi3SetTime: unsafe extern "C" fn(Instance, f64) -> Status,
    fmi3GetFMUState: unsafe extern "C" fn(Instance, *mut FmuState3) -> Status,
    fmi3SetFMUState: unsafe extern "C" fn(Instance, FmuState3) -> Status,
    fmi3FreeFMUState: unsafe extern "C" fn(Instance, *mut FmuState3) -> Status,
    fmi3SerializedFMUStateSize: unsafe extern "C" fn(Instance, FmuState3, *mut usize) -> Status,
    fmi3SerializeFMUState: unsafe extern "C" fn(Instance, FmuState3, *mut u8, usize) -> Status,
    fmi3DeserializeFMUState: unsafe extern "C" fn(Instance, *const u8, usize, *mut FmuState3) -> Status,
    fmi3GetOutputDerivatives: unsafe extern "C" fn(Instance, *const Vr3, usize, *const i32, *mut f64, usize) -> Status,
    fmi3DoStep: unsafe extern "C" fn(Instance, f64, f64, Bool3, *mut Bool3, *mut Bool3, *mut Bool3, *mut f64) -> Status,
}

impl Fmu3 {
    /// The names of [`FMI3_FUNCTIONS`] the binary does not export.
    pub fn missing_functions(&self) -> Vec<&'static str> {
        FMI3_FUNCTIONS
            .iter()
            .copied()
            .filter(|n| {
                // SAFETY: only the presence of the symbol is checked; it is not called.
                unsafe { self.lib.get::<*const c_void>(format!("{n}\0").as_bytes()) }.is_err()
            })
            .collect()
    }

    /// Calls a non-FMI helper `const char* name(void)` (e.g. `fmi3slave_model_description`).
    pub fn helper_string(&self, name: &str) -> Option<String> {
        // SAFETY: helpers take no arguments and return a NUL-terminated string owned by the
        // library.
        unsafe {
            let f = self
                .lib
                .get::<unsafe extern "C" fn() -> *const c_char>(format!("{name}\0").as_bytes())
                .ok()?;
            let p = f();
            (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned())
        }
    }

    /// The FMI 3.0 model description generated by the binary.
    pub fn model_description(&self) -> String {
        self.helper_string("fmi3slave_model_description")
            .unwrap_or_default()
    }
}

/// The attribute `key` of the first element of `xml` that has it.
pub fn xml_attr(xml: &str, key: &str) -> Option<String> {
    let k = format!(" {key}=\"");
    let s = xml.find(&k)? + k.len();
    let e = xml[s..].find('"')? + s;
    Some(xml[s..e].to_owned())
}

/// The variables of an FMI 3.0 model description, with the FMI 2.0 type names of
/// [`ScalarVar`] (Float64 is `Real`, Int32 is `Integer`).
pub fn variables3(xml: &str) -> Vec<ScalarVar> {
    let body = match (xml.find("<ModelVariables>"), xml.find("</ModelVariables>")) {
        (Some(a), Some(b)) => &xml[a..b],
        _ => return Vec::new(),
    };
    let mut out = Vec::new();
    for (i, _) in body.match_indices("\n    <") {
        let part = &body[i + 6..];
        let part = &part[..part.find('>').unwrap_or(part.len())];
        let (tag, rest) = part.split_once(' ').unwrap_or((part, ""));
        let var_type = match tag {
            "Float64" => "Real",
            "Int32" => "Integer",
            "Boolean" => "Boolean",
            "String" => "String",
            _ => continue,
        };
        let rest = format!(" {rest}");
        let (Some(name), Some(vr)) = (xml_attr(&rest, "name"), xml_attr(&rest, "valueReference"))
        else {
            continue;
        };
        let Ok(vr) = vr.parse() else { continue };
        out.push(ScalarVar {
            name,
            vr,
            var_type: var_type.to_owned(),
            causality: xml_attr(&rest, "causality").unwrap_or_else(|| "local".into()),
            variability: xml_attr(&rest, "variability").unwrap_or_else(|| "continuous".into()),
            min: xml_attr(&rest, "min").and_then(|x| x.parse().ok()),
            max: xml_attr(&rest, "max").and_then(|x| x.parse().ok()),
            start: xml_attr(&rest, "start"),
        });
    }
    out
}

unsafe extern "C" fn log3(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "(null)".to_owned()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let rec = LogRecord {
        instance: String::new(),
        status,
        category: text(category),
        format: String::new(),
        message: text(message),
    };
    if std::env::var_os("FMI2_TESTKIT_PRINT_LOG").is_some() {
        eprintln!("[{}] {}: {}", rec.status, rec.category, rec.message);
    }
    // SAFETY: env is the Mutex of the Slave3's log book, alive as long as the instance.
    let m = unsafe { &*(env as *const Mutex<Vec<LogRecord>>) };
    if let Ok(mut v) = m.lock() {
        v.push(rec);
    }
}

/// The output arguments of `fmi3DoStep`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepResult {
    /// Returned status.
    pub status: Status,
    /// `eventHandlingNeeded`.
    pub event_handling_needed: bool,
    /// `terminateSimulation`.
    pub terminate_simulation: bool,
    /// `earlyReturn`.
    pub early_return: bool,
    /// `lastSuccessfulTime`.
    pub last_successful_time: f64,
}

/// One FMI 3.0 Co-Simulation instance with its own log book. Frees itself on drop.
pub struct Slave3<'a> {
    /// The loaded binary.
    pub fmu: &'a Fmu3,
    /// The raw instance (NULL after [`Slave3::free`]).
    pub c: Instance,
    book: LogBook,
}

impl<'a> Slave3<'a> {
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return); the logs in the error
    /// when it returned NULL.
    pub fn instantiate(
        fmu: &'a Fmu3,
        name: &str,
        token: &str,
        resource_path: Option<&str>,
        logging_on: bool,
    ) -> Result<Slave3<'a>, Vec<LogRecord>> {
        Self::instantiate_with(fmu, name, token, resource_path, logging_on, false)
    }

    /// As [`Slave3::instantiate`] with a chosen `eventModeUsed`.
    pub fn instantiate_with(
        fmu: &'a Fmu3,
        name: &str,
        token: &str,
        resource_path: Option<&str>,
        logging_on: bool,
        event_mode_used: bool,
    ) -> Result<Slave3<'a>, Vec<LogRecord>> {
        let book: LogBook = Default::default();
        let env = std::sync::Arc::as_ptr(&book) as *mut c_void;
        let name = CString::new(name).expect("name");
        let token = CString::new(token).expect("token");
        let res = resource_path.map(|r| CString::new(r).expect("path"));
        // SAFETY: valid strings, callback and environment for the duration of the call.
        let c = unsafe {
            (fmu.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                false,
                logging_on,
                event_mode_used,
                false,
                std::ptr::null(),
                0,
                env,
                Some(log3),
                std::ptr::null(),
            )
        };
        if c.is_null() {
            let logs = book.lock().map(|v| v.clone()).unwrap_or_default();
            return Err(logs);
        }
        Ok(Slave3 { fmu, c, book })
    }

    /// Removes and returns all messages logged so far.
    pub fn take_logs(&self) -> Vec<LogRecord> {
        self.book
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }
    /// `fmi3EnterInitializationMode` without tolerance.
    pub fn enter_init(&self, start: f64, stop: Option<f64>) -> Status {
        // SAFETY: live instance.
        unsafe {
            (self.fmu.fmi3EnterInitializationMode)(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }
    /// `fmi3ExitInitializationMode`.
    pub fn exit_init(&self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.fmu.fmi3ExitInitializationMode)(self.c) }
    }
    /// `fmi3DoStep` and its output arguments.
    pub fn do_step(&self, t: f64, h: f64) -> StepResult {
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: live instance, valid out pointers.
        let status = unsafe {
            (self.fmu.fmi3DoStep)(
                self.c, t, h, false, &mut e, &mut term, &mut early, &mut last,
            )
        };
        StepResult {
            status,
            event_handling_needed: e,
            terminate_simulation: term,
            early_return: early,
            last_successful_time: last,
        }
    }
    /// `fmi3Terminate`.
    pub fn terminate(&self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.fmu.fmi3Terminate)(self.c) }
    }
    /// `fmi3Reset`.
    pub fn reset(&self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.fmu.fmi3Reset)(self.c) }
    }
    /// `fmi3GetFloat64`.
    pub fn get_f64(&self, vrs: &[Vr3]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s = unsafe {
            (self.fmu.fmi3GetFloat64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }
    /// `fmi3SetFloat64`.
    pub fn set_f64(&self, vrs: &[Vr3], values: &[f64]) -> Status {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            (self.fmu.fmi3SetFloat64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }
    /// `fmi3GetInt32`.
    pub fn get_i32(&self, vrs: &[Vr3]) -> (Status, Vec<i32>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s = unsafe {
            (self.fmu.fmi3GetInt32)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }
    /// `fmi3SetInt32`.
    pub fn set_i32(&self, vrs: &[Vr3], values: &[i32]) -> Status {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            (self.fmu.fmi3SetInt32)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }
    /// `fmi3GetBoolean`.
    pub fn get_bool(&self, vrs: &[Vr3]) -> (Status, Vec<bool>) {
        let mut out = vec![false; vrs.len()];
        // SAFETY: arrays of the stated length.
        let s = unsafe {
            (self.fmu.fmi3GetBoolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }
    /// `fmi3SetBoolean` with raw bytes (any non-zero byte means true).
    pub fn set_bool(&self, vrs: &[Vr3], values: &[u8]) -> Status {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            (self.fmu.fmi3SetBoolean)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }
    /// `fmi3GetString` (copied).
    pub fn get_string(&self, vrs: &[Vr3]) -> (Status, Vec<String>) {
        let mut out = vec![std::ptr::null(); vrs.len()];
        // SAFETY: arrays of the stated length.
        let s = unsafe {
            (self.fmu.fmi3GetString)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        let text = out
            .iter()
            .map(|&p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: NUL-terminated, valid until the next call.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect();
        (s, text)
    }
    /// `fmi3SetString`.
    pub fn set_string(&self, vrs: &[Vr3], values: &[&str]) -> Status {
        let cs: Vec<CString> = values
            .iter()
            .map(|v| CString::new(*v).unwrap_or_default())
            .collect();
        let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: arrays of the stated lengths.
        unsafe { (self.fmu.fmi3SetString)(self.c, vrs.as_ptr(), vrs.len(), ps.as_ptr(), ps.len()) }
    }
    /// `fmi3GetFMUState` into a new state.
    pub fn get_state(&self) -> (Status, FmuState3) {
        let mut st: FmuState3 = std::ptr::null_mut();
        // SAFETY: valid out pointer.
        let s = unsafe { (self.fmu.fmi3GetFMUState)(self.c, &mut st) };
        (s, st)
    }
    /// `fmi3SetFMUState`.
    pub fn set_state(&self, st: FmuState3) -> Status {
        // SAFETY: the FMU validates the handle.
        unsafe { (self.fmu.fmi3SetFMUState)(self.c, st) }
    }
    /// `fmi3FreeFMUState`.
    pub fn free_state(&self, st: &mut FmuState3) -> Status {
        // SAFETY: valid pointer to a handle.
        unsafe { (self.fmu.fmi3FreeFMUState)(self.c, st) }
    }
    /// `fmi3SerializedFMUStateSize` + `fmi3SerializeFMUState`.
    pub fn serialize(&self, st: FmuState3) -> (Status, Vec<u8>) {
        let mut n = 0usize;
        // SAFETY: valid out pointer.
        let s = unsafe { (self.fmu.fmi3SerializedFMUStateSize)(self.c, st, &mut n) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut buf = vec![0u8; n];
        // SAFETY: buffer of n bytes.
        let s = unsafe { (self.fmu.fmi3SerializeFMUState)(self.c, st, buf.as_mut_ptr(), n) };
        (s, buf)
    }
    /// `fmi3DeserializeFMUState` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, FmuState3) {
        let mut st: FmuState3 = std::ptr::null_mut();
        // SAFETY: buffer of the stated length, valid out pointer.
        let s = unsafe {
            (self.fmu.fmi3DeserializeFMUState)(self.c, bytes.as_ptr(), bytes.len(), &mut st)
        };
        (s, st)
    }
    /// `fmi3FreeInstance` (idempotent).
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: live instance, freed once.
            unsafe { (self.fmu.fmi3FreeInstance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }
}

impl Drop for Slave3<'_> {
    fn drop(&mut self) {
        self.free();
    }
}

/// The FMI 3.0 random hostile-call suite (the counterpart of [`crate::hostile::Fuzz`]).
pub struct Fuzz3<'a> {
    /// The loaded FMU.
    pub fmu: &'a Fmu3,
    /// A fresh instance.
    pub fresh: &'a (dyn Fn() -> Slave3<'a> + Sync),
    /// Called on each new instance before anything else.
    pub prepare: &'a (dyn Fn(&Slave3<'a>, &mut Rng) + Sync),
    /// True when a NaN in this Float64 output is documented for the instance's configuration.
    pub nan_allowed: &'a (dyn Fn(&Slave3<'a>, &ScalarVar) -> bool + Sync),
    /// Typical communication steps (s) besides the hostile ones.
    pub steps: &'a [f64],
    /// Values tried for String variables.
    pub strings: &'a [&'a str],
    /// Wall-clock limit per call.
    pub limit: Duration,
    /// Names of variables the fuzzer never sets.
    pub never_set: &'a [&'a str],
}

impl Fuzz3<'_> {
    /// `calls` random FMI 3.0 calls from `seed` on up to three instances.
    pub fn run(&self, seed: u64, calls: u64) -> FuzzCounts {
        let xml = self.fmu.model_description();
        let vars = variables3(&xml);
        let time_vr = vars
            .iter()
            .find(|v| v.causality == "independent")
            .map_or(u32::MAX, |v| v.vr);
        let outputs: Vec<&ScalarVar> = vars
            .iter()
            .filter(|v| v.causality == "output" && v.var_type == "Real")
            .collect();
        let of_type = |t: &str| -> Vec<&ScalarVar> {
            vars.iter()
                .filter(|v| v.var_type == t && !self.never_set.contains(&v.name.as_str()))
                .collect()
        };
        let (reals, ints, bools, strs) = (
            of_type("Real"),
            of_type("Integer"),
            of_type("Boolean"),
            of_type("String"),
        );
        let mut rng = Rng(seed | 1);
        let mut c = FuzzCounts::default();
        let mut slaves: Vec<Slave3> = Vec::new();
        let mut states: Vec<FmuState3> = Vec::new();
        let mut buffers: Vec<Vec<u8>> = Vec::new();
        let mut last: Vec<i32> = Vec::new();
        const FRESH: i32 = -1;
        let pick_vr = |rng: &mut Rng, pool: &[&ScalarVar]| -> (u32, Option<ScalarVar>) {
            if pool.is_empty() || rng.below(12) == 0 {
                (rng.next_u64() as u32 % 1000, None)
            } else {
                let v = *rng.pick(pool);
                (v.vr, Some(v.clone()))
            }
        };
        while c.calls < calls {
            if slaves.is_empty() || (slaves.len() < 3 && rng.below(80) == 0) {
                let s = (self.fresh)();
                (self.prepare)(&s, &mut rng);
                slaves.push(s);
                last.push(FRESH);
                continue;
            }
            let i = rng.below(slaves.len() as u64) as usize;
            let s = &slaves[i];
            s.take_logs();
            let op = if last[i] == ERROR && rng.below(2) == 0 {
                17
            } else if last[i] == FRESH && rng.below(2) == 0 {
                32
            } else {
                rng.below(44)
            };
            let t0 = Instant::now();
            let mut what = format!("op {op}");
            let mut stepped = false;
            let mut step_out = StepResult::default();
            let status = within(self.limit, "a fuzz call", || match op {
                0..=2 => s.enter_init(
                    0.0,
                    if rng.below(2) == 0 {
                        Some(*rng.pick(&[1.0, 10.0, 1e300]))
                    } else {
                        None
                    },
                ),
                3 | 4 => {
                    describe("fmi3ExitInitializationMode");
                    s.exit_init()
                }
                5..=9 | 36..=39 => {
                    let t = s.get_f64(&[time_vr]).1[0];
                    let t = if rng.below(8) == 0 {
                        *rng.pick(&[0.0, -1.0, 1e300, f64::NAN])
                    } else {
                        t
                    };
                    let h = if rng.below(4) == 0 {
                        *rng.pick(&HOSTILE_STEPS)
                    } else {
                        *rng.pick(self.steps)
                    };
                    what = format!("fmi3DoStep({t:e}, {h:e})");
                    describe(&what);
                    stepped = true;
                    step_out = s.do_step(t, h);
                    step_out.status
                }
                10 | 11 => {
                    let n = rng.below(4) as usize;
                    let vrs: Vec<u32> = (0..n).map(|_| pick_vr(&mut rng, &reals).0).collect();
                    s.get_f64(&vrs).0
                }
                12..=14 | 40 | 41 => {
                    let n = 1 + rng.below(2) as usize;
                    let picked: Vec<(u32, Option<ScalarVar>)> =
                        (0..n).map(|_| pick_vr(&mut rng, &reals)).collect();
                    let vrs: Vec<u32> = picked.iter().map(|p| p.0).collect();
                    let vals: Vec<f64> = picked
                        .iter()
                        .map(|p| real_value(&mut rng, p.1.as_ref()))
                        .collect();
                    what = format!("fmi3SetFloat64({vrs:?}, {vals:?})");
                    describe(&what);
                    s.set_f64(&vrs, &vals)
                }
                15 => s.set_bool(
                    &[pick_vr(&mut rng, &bools).0],
                    &[*rng.pick(&[0u8, 1, 2, 255])],
                ),
                16 => s.get_bool(&[pick_vr(&mut rng, &bools).0]).0,
                17 => s.reset(),
                18 => s.terminate(),
                19 => {
                    let (st, p) = s.get_state();
                    if !p.is_null() {
                        states.push(p);
                    }
                    st
                }
                20 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    s.set_state(states[k])
                }
                21 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    let mut p = states.swap_remove(k);
                    s.free_state(&mut p)
                }
                22 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    let (st, bytes) = s.serialize(states[k]);
                    if st == OK {
                        buffers.push(bytes);
                        if buffers.len() > 8 {
                            buffers.remove(0);
                        }
                    }
                    st
                }
                23 if !buffers.is_empty() => {
                    // valid envelope (lengths, token hash, checksum), corrupted payload
                    let k = rng.below(buffers.len() as u64) as usize;
                    let src = buffers[k].clone();
                    let x = *rng.pick(&HOSTILE_REALS);
                    let mode = rng.below(4);
                    let r1 = rng.next_u64();
                    let b = forge(&src, |p| {
                        if p.is_empty() {
                            return;
                        }
                        let j = (r1 % p.len() as u64) as usize;
                        match mode {
                            0 => p[j] ^= 1 << (r1 % 8),
                            1 if p.len() >= 8 => {
                                let j = j.min(p.len() - 8);
                                put_f64(p, j, x)
                            }
                            2 => p.truncate(j),
                            _ => p.push((r1 >> 8) as u8),
                        }
                    });
                    c.forged_states += 1;
                    let (st, p) = s.deserialize(&b);
                    if st == OK {
                        c.forged_accepted += 1;
                    }
                    if !p.is_null() {
                        states.push(p);
                    }
                    st
                }
                24 => {
                    // nValues differing from nValueReferences
                    let r = pick_vr(&mut rng, &reals).0;
                    let v = [1.0, 2.0];
                    // SAFETY: arrays of at least the stated lengths.
                    unsafe { (s.fmu.fmi3SetFloat64)(s.c, &r, 1, v.as_ptr(), 2) }
                }
                25 => {
                    let r = pick_vr(&mut rng, &reals).0;
                    let o = rng.below(3) as i32;
                    let mut y = 0.0;
                    // SAFETY: one value reference, one order, one out value.
                    unsafe { (s.fmu.fmi3GetOutputDerivatives)(s.c, &r, 1, &o, &mut y, 1) }
                }
                26 => {
                    let (r, _) = pick_vr(&mut rng, &ints);
                    let x = *rng.pick(&[-1, 0, 1, 2, 3, 4, 6, 7, 16, 257, i32::MAX, i32::MIN]);
                    what = format!("fmi3SetInt32({r}, {x})");
                    describe(&what);
                    s.set_i32(&[r], &[x])
                }
                27 => s.get_i32(&[pick_vr(&mut rng, &ints).0]).0,
                28 if !self.strings.is_empty() => {
                    let r = pick_vr(&mut rng, &strs).0;
                    s.set_string(&[r], &[*rng.pick(self.strings)])
                }
                29 => s.get_string(&[pick_vr(&mut rng, &strs).0]).0,
                30 => {
                    // functions of interface types and modes this FMU does not provide
                    // SAFETY: live instance; the stubs read no further arguments.
                    unsafe {
                        match rng.below(6) {
                            0 => (s.fmu.fmi3EnterEventMode)(s.c),
                            1 => (s.fmu.fmi3EnterStepMode)(s.c),
                            2 => (s.fmu.fmi3EnterContinuousTimeMode)(s.c),
                            3 => (s.fmu.fmi3EnterConfigurationMode)(s.c),
                            4 => (s.fmu.fmi3SetTime)(s.c, 1.0),
                            _ => {
                                let r = pick_vr(&mut rng, &reals).0;
                                let mut y = 0.0f32;
                                (s.fmu.fmi3GetFloat32)(s.c, &r, 1, &mut y, 1)
                            }
                        }
                    }
                }
                32..=35 => {
                    describe("enter + exit initialization");
                    let a = s.enter_init(0.0, None);
                    let b = s.exit_init();
                    a.max(b)
                }
                42 | 43 if !buffers.is_empty() => {
                    // a corrupted envelope: flipped byte or truncation anywhere
                    let k = rng.below(buffers.len() as u64) as usize;
                    let mut b = buffers[k].clone();
                    let j = rng.below(b.len() as u64) as usize;
                    if op == 42 {
                        b[j] ^= 1 << rng.below(8);
                    } else {
                        b.truncate(j);
                    }
                    c.forged_states += 1;
                    let (st, p) = s.deserialize(&b);
                    if st == OK {
                        c.forged_accepted += 1;
                    }
                    if !p.is_null() {
                        states.push(p);
                    }
                    st
                }
                _ => i32::MIN,
            });
            if status == i32::MIN {
                if op == 31 && slaves.len() > 1 && rng.below(10) == 0 {
                    let mut gone = slaves.swap_remove(i);
                    last.swap_remove(i);
                    gone.free();
                }
                continue;
            }
            c.calls += 1;
            let took = t0.elapsed().as_secs_f64();
            if took > c.slowest_call_s {
                c.slowest_call_s = took;
                c.slowest_call = what.clone();
            }
            c.status[status.clamp(OK, FATAL) as usize] += 1;
            if status >= ERROR {
                let logs = s.take_logs();
                if !logs
                    .iter()
                    .any(|r| r.status >= ERROR && !r.message.is_empty())
                {
                    c.error_without_reason += 1;
                }
            }
            if stepped
                && status <= crate::DISCARD
                && (step_out.event_handling_needed || step_out.early_return)
            {
                // never allowed: no Event Mode, no early return (the output arguments are
                // defined for OK, Warning and Discard)
                c.error_without_reason += 1;
            }
            if stepped && (status == OK || status == WARNING) {
                c.steps_ok += 1;
                let vrs: Vec<u32> = outputs.iter().map(|v| v.vr).collect();
                let (gs, y) = s.get_f64(&vrs);
                if gs == OK
                    && outputs
                        .iter()
                        .zip(&y)
                        .any(|(v, x)| !x.is_finite() && !(self.nan_allowed)(s, v))
                {
                    c.ok_non_finite += 1;
                    let _ = writeln!(std::io::stderr().lock(), "non-finite output after {what}");
                }
            }
            last[i] = if op == 17 && status == OK {
                FRESH
            } else {
                status
            };
        }
        if let Some(s) = slaves.first() {
            for mut p in states {
                let _ = s.free_state(&mut p);
            }
        }
        c
    }

    /// [`Fuzz3::run`] on `threads` threads at once (each with its own instances and seed).
    pub fn run_concurrently(&self, seed: u64, calls: u64, threads: u64) -> FuzzCounts {
        let mut total = FuzzCounts::default();
        std::thread::scope(|sc| {
            let hs: Vec<_> = (0..threads)
                .map(|k| {
                    let per = calls / threads + u64::from(k < calls % threads);
                    sc.spawn(move || self.run(seed.wrapping_add(0x9e37_79b9 * (k + 1)), per))
                })
                .collect();
            for h in hs {
                match h.join() {
                    Ok(c) => total.merge(&c),
                    Err(_) => panic!("a fuzz thread panicked"),
                }
            }
        });
        total
    }
}

/// Drives the FMI 2.0 instance `s2` and the FMI 3.0 instance `s3` of the same binary with
/// the same input sequence: both initialized (start 0, no stop time), then `n_steps` steps
/// of `h`; before each step every Real input gets `start * (1 + 0.05 sin(0.3 k))` (or
/// `0.01 sin(0.3 k)` for a zero start), clamped into its declared range. After
/// initialization and after each step, the statuses and every Real, Integer and Boolean
/// output must agree bit for bit. Returns the number of compared values, or the first
/// difference.
pub fn compare_with_fmi2(
    s2: &crate::Slave,
    s3: &Slave3,
    n_steps: usize,
    h: f64,
) -> Result<usize, String> {
    let xml2 = s2
        .fmu
        .helper_string("fmi2slave_model_description")
        .unwrap_or_default();
    let vars = crate::hostile::variables(&xml2);
    let inputs: Vec<&ScalarVar> = vars
        .iter()
        .filter(|v| v.causality == "input" && v.var_type == "Real")
        .collect();
    let outs = |t: &str| -> Vec<u32> {
        vars.iter()
            .filter(|v| v.causality == "output" && v.var_type == t)
            .map(|v| v.vr)
            .collect()
    };
    let (reals, ints, bools) = (outs("Real"), outs("Integer"), outs("Boolean"));
    let mut compared = 0;
    let mut check = |when: &str| -> Result<(), String> {
        let (a, x) = s2.get_real(&reals);
        let (b, y) = s3.get_f64(&reals);
        if a != b {
            return Err(format!("{when}: get status FMI 2.0 {a}, FMI 3.0 {b}"));
        }
        for ((vr, p), q) in reals.iter().zip(&x).zip(&y) {
            if p.to_bits() != q.to_bits() {
                return Err(format!(
                    "{when}: Real output vr {vr}: FMI 2.0 {p:e}, FMI 3.0 {q:e}"
                ));
            }
        }
        compared += reals.len();
        for &vr in &ints {
            let mut p = 0;
            // SAFETY: live component, one value reference, one out value.
            let a = unsafe { (s2.fmu.fmi2GetInteger)(s2.c, &vr, 1, &mut p) };
            let (b, q) = s3.get_i32(&[vr]);
            if a != b || p != q[0] {
                return Err(format!(
                    "{when}: Integer output vr {vr}: FMI 2.0 {p} ({a}), FMI 3.0 {} ({b})",
                    q[0]
                ));
            }
            compared += 1;
        }
        for &vr in &bools {
            let (a, p) = s2.get_boolean(&[vr]);
            let (b, q) = s3.get_bool(&[vr]);
            if a != b || (p[0] != 0) != q[0] {
                return Err(format!("{when}: Boolean output vr {vr} differs"));
            }
            compared += 1;
        }
        Ok(())
    };
    let a = (s2.setup(0.0, None), s2.enter_init(), s2.exit_init());
    let b = (s3.enter_init(0.0, None), s3.exit_init());
    if (a.1, a.2) != b {
        return Err(format!("initialization: FMI 2.0 {a:?}, FMI 3.0 {b:?}"));
    }
    check("after initialization")?;
    for k in 0..n_steps {
        let t = k as f64 * h;
        for v in &inputs {
            let start: f64 = v
                .start
                .as_deref()
                .and_then(|s| s.parse().ok())
                .unwrap_or(0.0);
            let w = (0.3 * k as f64).sin();
            let mut x = if start == 0.0 {
                0.01 * w
            } else {
                start * (1.0 + 0.05 * w)
            };
            if let Some(m) = v.min {
                x = x.max(m);
            }
            if let Some(m) = v.max {
                x = x.min(m);
            }
            let a = s2.set_real(&[v.vr], &[x]);
            let b = s3.set_f64(&[v.vr], &[x]);
            if a != b {
                return Err(format!(
                    "step {k}: setting '{}' = {x:e}: FMI 2.0 {a}, FMI 3.0 {b}",
                    v.name
                ));
            }
        }
        let a = s2.do_step(t, h);
        let r = s3.do_step(t, h);
        // a termination request is fmi2Discard in FMI 2.0, terminateSimulation in FMI 3.0
        let same =
            a == r.status || (a == crate::DISCARD && r.terminate_simulation && r.status <= WARNING);
        if !same {
            return Err(format!(
                "step {k} at t = {t}: FMI 2.0 {a}, FMI 3.0 {}",
                r.status
            ));
        }
        check(&format!("after step {k} (t = {})", t + h))?;
        if a != OK && a != WARNING {
            break;
        }
    }
    Ok(compared)
}
