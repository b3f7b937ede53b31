//! The C types of the FMI 2.0 headers that cross the import boundary.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Vr = c_uint;
/// `fmi2Status` as returned by the binary.
pub type Status = c_int;
/// `fmi2String`.
pub type Str = *const c_char;

/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;
/// `fmi2Fatal`.
pub const FATAL: Status = 4;
/// `fmi2Pending`.
pub const PENDING: Status = 5;

/// `fmi2CoSimulation` (`fmi2Type`).
pub const CO_SIMULATION: c_int = 1;
/// `fmi2LastSuccessfulTime` (`fmi2StatusKind`).
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
/// `fmi2Terminated` (`fmi2StatusKind`).
pub const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger` (variadic, printf-style).
pub type Logger = unsafe extern "C" fn(*mut c_void, Str, c_int, Str, Str, ...);

/// `fmi2CallbackFunctions`, field for field as in `fmi2FunctionTypes.h`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct CallbackFunctions {
    /// `logger`.
    pub logger: Option<Logger>,
    /// `allocateMemory`.
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory`.
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished`.
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    /// `componentEnvironment`.
    pub component_environment: *mut c_void,
}
