//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).
//!
//! `fmi3Boolean` is a C `bool` (one byte). It travels as `u8` here so that a byte other than
//! 0 or 1 from a master is data (read as true), never undefined behaviour in Rust; the enums
//! (`fmi3Status`, `fmi3DependencyKind`, `fmi3IntervalQualifier`) travel as `c_int`.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: opaque pointer to an instance.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: opaque pointer owned by the importer, passed back to callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: opaque pointer to a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference` (`uint32_t`).
pub type fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
/// `fmi3Int8`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean` (C `bool`, read as a byte: 0 is false, anything else true; 1 is written).
pub type fmi3Boolean = u8;
/// `fmi3Char`.
pub type fmi3Char = c_char;
/// `fmi3String` (`const char*`).
pub type fmi3String = *const c_char;
/// `fmi3Byte` (`uint8_t`).
pub type fmi3Byte = u8;
/// `fmi3Binary` (`const uint8_t*`).
pub type fmi3Binary = *const u8;
/// `fmi3Clock` (C `bool`, as a byte).
pub type fmi3Clock = u8;
/// `fmi3Status` as it travels over the C ABI.
pub type fmi3Status = c_int;
/// `fmi3DependencyKind` as it travels over the C ABI.
pub type fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier` as it travels over the C ABI.
pub type fmi3IntervalQualifier = c_int;

/// `fmi3True`.
pub const FMI3_TRUE: fmi3Boolean = 1;
/// `fmi3False`.
pub const FMI3_FALSE: fmi3Boolean = 0;

/// `fmi3LogMessageCallback`: `void (*)(fmi3InstanceEnvironment, fmi3Status, fmi3String
/// category, fmi3String message)` (not variadic, unlike FMI 2.0).
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not supported).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` (Scheduled Execution, not supported).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution, not supported).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// `fmi3Version`.
pub const VERSION: &std::ffi::CStr = c"3.0";

/// Reads an `fmi3Boolean` byte.
pub fn is_true(b: fmi3Boolean) -> bool {
    b != FMI3_FALSE
}
