//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).
//!
//! Everything that crosses the boundary is declared here with the exact layout of the official
//! headers. Enumerations (`fmi2Status`, `fmi2Type`, `fmi2StatusKind`) are plain `c_int`s on the
//! wire so that an out-of-range value passed by a master is never undefined behaviour in Rust;
//! [`Status`] is the Rust-side view of `fmi2Status`.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: opaque pointer to an instance.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: opaque pointer owned by the master, passed back to callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: opaque pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference` (`unsigned int`).
pub type fmi2ValueReference = c_uint;
/// `fmi2Real` (`double`).
pub type fmi2Real = f64;
/// `fmi2Integer` (`int`).
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (`int`; 0 is false, anything else is read as true, 1 is written for true).
pub type fmi2Boolean = c_int;
/// `fmi2Char` (`char`).
pub type fmi2Char = c_char;
/// `fmi2String` (`const char*`).
pub type fmi2String = *const c_char;
/// `fmi2Byte` (`char`).
pub type fmi2Byte = c_char;
/// `fmi2Status` as it travels over the C ABI (an `int`-sized enum).
pub type fmi2Status = c_int;
/// `fmi2Type` as it travels over the C ABI.
pub type fmi2Type = c_int;
/// `fmi2StatusKind` as it travels over the C ABI.
pub type fmi2StatusKind = c_int;

/// `fmi2True`.
pub const FMI2_TRUE: fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: fmi2Boolean = 0;

/// `fmi2ModelExchange`.
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const FMI2_CO_SIMULATION: fmi2Type = 1;

/// `fmi2DoStepStatus`.
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: `void (*)(fmi2ComponentEnvironment, fmi2String instanceName,
/// fmi2Status, fmi2String category, fmi2String message, ...)`. The glue always calls it with
/// the format `"%s"` and the message as the single variadic argument, so a message containing
/// `%` is never interpreted by the master's `printf`.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// `fmi2CallbackAllocateMemory`: `void* (*)(size_t nobj, size_t size)`.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: `void (*)(void* obj)`.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`: `void (*)(fmi2ComponentEnvironment, fmi2Status)`.
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`, field for field as in `fmi2FunctionTypes.h`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Logger (variadic, printf-like).
    pub logger: fmi2CallbackLogger,
    /// Memory allocation (calloc-like). Not used by this glue (it declares
    /// `canNotUseMemoryManagementFunctions="true"`).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release. Not used by this glue.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous step notification. Not used (no asynchronous `fmi2DoStep`).
    pub stepFinished: fmi2StepFinished,
    /// Opaque pointer handed back to every callback.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The Rust view of `fmi2Status`. The order is the severity order used for status escalation
/// (the status of a call is the most severe status of everything that happened in it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(i32)]
pub enum Status {
    /// `fmi2OK`.
    Ok = 0,
    /// `fmi2Warning`.
    Warning = 1,
    /// `fmi2Discard`.
    Discard = 2,
    /// `fmi2Error`.
    Error = 3,
    /// `fmi2Fatal`.
    Fatal = 4,
    /// `fmi2Pending` (never produced by this glue: steps are synchronous).
    Pending = 5,
}

impl Status {
    /// The C value.
    pub fn raw(self) -> fmi2Status {
        self as fmi2Status
    }

    /// The more severe of two statuses (`Pending` is treated as less severe than `Warning`,
    /// though the glue never produces it).
    pub fn escalate(self, other: Status) -> Status {
        fn rank(s: Status) -> u8 {
            match s {
                Status::Ok => 0,
                Status::Pending => 1,
                Status::Warning => 2,
                Status::Discard => 3,
                Status::Error => 4,
                Status::Fatal => 5,
            }
        }
        if rank(other) > rank(self) {
            other
        } else {
            self
        }
    }

    /// Converts a C value; `None` when out of range.
    pub fn from_raw(raw: fmi2Status) -> Option<Status> {
        Some(match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            _ => return None,
        })
    }

    /// The name used in the headers, e.g. `"fmi2Error"`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }
}

/// `fmi2TypesPlatform` of the standard headers.
pub const TYPES_PLATFORM: &std::ffi::CStr = c"default";
/// `fmi2Version`.
pub const VERSION: &std::ffi::CStr = c"2.0";
