//! The C types of the FMI 3.0 headers that cross the import boundary.

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`.
pub type Instance = *mut c_void;
/// `fmi3InstanceEnvironment`.
pub type InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type Vr = u32;
/// `fmi3Boolean` (C99 `bool`).
pub type Boolean = bool;
/// `fmi3Status` as returned by the binary.
pub type Status = c_int;
/// `fmi3String`.
pub type Str = *const c_char;

/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Warning`.
pub const WARNING: Status = 1;
/// `fmi3Discard`.
pub const DISCARD: Status = 2;
/// `fmi3Error`.
pub const ERROR: Status = 3;
/// `fmi3Fatal`.
pub const FATAL: Status = 4;

/// `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`.
pub type LogMessage = unsafe extern "C" fn(InstanceEnvironment, Status, Str, Str);

/// `fmi3IntermediateUpdateCallback` (never passed by a master that does not use
/// intermediate updates; declared for the instantiate signature).
pub type IntermediateUpdate = unsafe extern "C" fn(
    InstanceEnvironment,
    f64,
    Boolean,
    Boolean,
    Boolean,
    Boolean,
    *mut Boolean,
    *mut f64,
);
