//! Generic implementations of the 34 FMI 2.0 Common + Co-Simulation functions.
//!
//! [`crate::export_fmi2!`] emits `#[no_mangle] extern "C"` wrappers that forward to these.
//! Every function here catches panics (a panic becomes `fmi2Fatal` and a logged message, and
//! the instance moves to the fatal state), checks the state machine, and checks its pointer
//! arguments for NULL before use.
//!
//! # Safety (applies to every function of this module)
//!
//! The caller (the master) must respect the FMI 2.0 C API contract: a non-NULL
//! `fmi2Component` is one returned by `fmi2Instantiate` of this library and not yet freed; a
//! non-NULL `fmi2FMUstate` was returned by this library for an instance of the same model
//! and not yet freed; arrays have at least the stated number of elements; strings are
//! NUL-terminated. NULL pointers are detected and reported with `fmi2Error`.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::instance::{masks, Instance, Phase, Snapshot, INSTANCE_MAGIC, STATE_MAGIC};
use crate::log::{to_cstring, LogCategory, Logger};
use crate::model::{Context, InstanceInfo, Model, ModelError};
use crate::num::{fmt_num, unusable};
use crate::types::*;
use crate::uri::resource_location_to_path;
use crate::variables::{Causality, VarTable, VarType, Variable};
use crate::xml::guid;

/// Upper bound for array lengths accepted from the master (guards slice construction).
const MAX_ARRAY_LEN: usize = 1 << 28;

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_owned()
    }
}

/// `?` for entry-point bodies that return a bare [`Status`]: unwraps `Ok`, returns the
/// (already logged) error status.
macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(status) => return status,
        }
    };
}

/// Runs `body` on the instance if `c` is valid and the phase is in `mask`.
///
/// - NULL or freed `c`: `fmi2Error` (nothing can be logged).
/// - fatal phase: `fmi2Fatal`, logged.
/// - phase not in `mask`: "illegal call sequence" logged, `fmi2Error`, phase unchanged.
/// - `body` returns `Error`: the instance enters the error state; `Fatal`: the fatal state.
/// - `body` panics: logged, fatal state, `fmi2Fatal`.
unsafe fn call<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u16,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    let ptr = c as *mut Instance<M>;
    if ptr.is_null() {
        return Status::Error.raw();
    }
    // SAFETY: by the module contract a non-NULL component is a live instance of this model.
    let inst = unsafe { &mut *ptr };
    if inst.magic != INSTANCE_MAGIC {
        return Status::Error.raw();
    }
    if inst.phase == Phase::Fatal {
        inst.logger.log(
            Status::Fatal,
            LogCategory::StatusFatal,
            &format!(
                "{func}: the instance is in the fatal state; only fmi2FreeInstance is allowed"
            ),
        );
        return Status::Fatal.raw();
    }
    if inst.phase.bit() & mask == 0 {
        let msg = format!(
            "{func}: illegal call sequence (not allowed in state {})",
            inst.phase.name()
        );
        inst.logger
            .log(Status::Error, LogCategory::StatusError, &msg);
        return Status::Error.raw();
    }
    if inst
        .logger
        .is_enabled(Status::Ok, LogCategory::Calls.name())
    {
        inst.logger.log(Status::Ok, LogCategory::Calls, func);
    }
    let result = catch_unwind(AssertUnwindSafe(|| body(&mut *inst)));
    // SAFETY: same instance as above; the closure's borrow has ended.
    let inst = unsafe { &mut *ptr };
    match result {
        Ok(status) => {
            match status {
                Status::Error => inst.phase = Phase::Error,
                Status::Fatal => inst.phase = Phase::Fatal,
                _ => {}
            }
            status.raw()
        }
        Err(payload) => {
            inst.phase = Phase::Fatal;
            let msg = format!(
                "{func}: internal error (panic): {}; the instance is now unusable",
                panic_message(payload.as_ref())
            );
            inst.logger
                .log(Status::Fatal, LogCategory::StatusFatal, &msg);
            Status::Fatal.raw()
        }
    }
}

/// Maps a model result, logging the message under the status' category.
fn model_status(
    logger: &Logger,
    func: &str,
    ctx_status: Status,
    r: Result<(), ModelError>,
) -> Status {
    match r {
        Ok(()) => ctx_status,
        Err(e) => {
            let s = e.status();
            logger.log(
                s,
                LogCategory::for_status(s),
                &format!("{func}: {}", e.message()),
            );
            ctx_status.escalate(s)
        }
    }
}

/// Builds a slice from a master array after NULL / size checks.
unsafe fn slice<'a, T>(
    inst: &Instance<impl Model>,
    func: &str,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(inst.fail(func, &format!("argument {what} must not be NULL")));
    }
    if n > MAX_ARRAY_LEN {
        return Err(inst.fail(func, &format!("array length {n} is implausibly large")));
    }
    // SAFETY: non-NULL, and the master guarantees `n` elements (module contract).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(
    inst: &Instance<impl Model>,
    func: &str,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(inst.fail(func, &format!("argument {what} must not be NULL")));
    }
    if n > MAX_ARRAY_LEN {
        return Err(inst.fail(func, &format!("array length {n} is implausibly large")));
    }
    // SAFETY: non-NULL, and the master guarantees `n` elements (module contract).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The Real variable `vr` for a derivative call: it must have `causality` (input for
/// `fmi2SetRealInputDerivatives`, output for `fmi2GetRealOutputDerivatives`) and `order`
/// must lie in `1..=max`.
fn derivative_variable<'t>(
    table: &'t VarTable,
    func: &str,
    vr: u32,
    order: fmi2Integer,
    max: u32,
    causality: Causality,
) -> Result<&'t Variable, String> {
    let v = lookup(table, func, vr, VarType::Real)?;
    if v.causality != causality {
        let what = if causality == Causality::Input {
            "an input"
        } else {
            "an output"
        };
        Err(format!("{func}: '{}' (vr {}) is not {what}", v.name, v.vr))
    } else if order < 1 || i64::from(order) > i64::from(max) {
        Err(format!(
            "{func}: order {order} for '{}' is outside 1..={max}",
            v.name
        ))
    } else {
        Ok(v)
    }
}

fn lookup<'t>(
    table: &'t VarTable,
    func: &str,
    vr: u32,
    ty: VarType,
) -> Result<&'t Variable, String> {
    match table.get(vr) {
        None => Err(format!("{func}: unknown value reference {vr}")),
        Some(v) if v.var_type != ty => Err(format!(
            "{func}: value reference {vr} ('{}') is of type {}, not {ty}",
            v.name, v.var_type
        )),
        Some(v) => Ok(v),
    }
}

// The entry points, one file per group of the standard (after the helpers and `try_status!`
// above, which they use).
mod access;
mod cosim;
mod fmu_state;
mod lifecycle;
pub use access::*;
pub use cosim::*;
pub use fmu_state::*;
pub use lifecycle::*;
