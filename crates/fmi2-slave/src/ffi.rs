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

// ------------------------------------------------------------------------------------------
// Inquire platform and version
// ------------------------------------------------------------------------------------------

/// `fmi2GetTypesPlatform`: returns `"default"`.
pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

/// `fmi2GetVersion`: returns `"2.0"`.
pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

// ------------------------------------------------------------------------------------------
// Creation and destruction
// ------------------------------------------------------------------------------------------

unsafe fn opt_str(p: fmi2String) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL strings from the master are NUL-terminated (module contract).
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// `fmi2Instantiate`. Copies every string it is given. Returns NULL (after logging the reason
/// when a logger is available) on a NULL callback structure, a NULL instance name, a
/// Model-Exchange request, a GUID mismatch, an invalid variable table, or a model failure.
///
/// # Safety
/// See the module documentation.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, points to the master's callback structure; copied here.
    let callbacks = unsafe { *functions };
    // SAFETY: the strings are NUL-terminated or NULL (module contract).
    let name = unsafe { opt_str(instance_name) };
    let guid_arg = unsafe { opt_str(fmu_guid) };
    let location = unsafe { opt_str(fmu_resource_location) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        instantiate_inner::<M>(
            name.clone(),
            fmu_type,
            guid_arg,
            location,
            callbacks,
            logging_on,
        )
    }));
    match result {
        Ok(p) => p,
        Err(payload) => {
            let logger = Logger::new(callbacks, name.as_deref().unwrap_or(""), true, &[]);
            logger.log(
                Status::Fatal,
                LogCategory::StatusFatal,
                &format!(
                    "fmi2Instantiate: internal error (panic): {}",
                    panic_message(payload.as_ref())
                ),
            );
            std::ptr::null_mut()
        }
    }
}

fn instantiate_inner<M: Model>(
    name: Option<String>,
    fmu_type: fmi2Type,
    guid_arg: Option<String>,
    location: Option<String>,
    callbacks: fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let model_info = M::info();
    let mut logger = Logger::new(
        callbacks,
        name.as_deref().unwrap_or(""),
        logging_on != FMI2_FALSE,
        &model_info.log_categories,
    );
    let fail = |logger: &Logger, msg: &str| {
        logger.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("fmi2Instantiate: {msg}"),
        );
        std::ptr::null_mut()
    };
    let Some(name) = name else {
        return fail(&logger, "instanceName must not be NULL");
    };
    if fmu_type != FMI2_CO_SIMULATION {
        return fail(
            &logger,
            &format!(
                "fmuType {fmu_type} is not supported: this FMU implements Co-Simulation (fmi2CoSimulation = 1) only"
            ),
        );
    }
    let table = match VarTable::new(M::variables()) {
        Ok(t) => t,
        Err(e) => return fail(&logger, &format!("invalid variable table: {e}")),
    };
    let guid = guid::<M>();
    match guid_arg {
        None => return fail(&logger, "fmuGUID must not be NULL"),
        Some(g) if g != guid => {
            return fail(
                &logger,
                &format!("GUID mismatch: the master passed '{g}', this binary has '{guid}' (modelDescription.xml and binary do not belong together)"),
            )
        }
        Some(_) => {}
    }
    let resource_dir: Option<PathBuf> = match location.as_deref() {
        None => {
            logger.log(
                Status::Ok,
                LogCategory::Events,
                "fmi2Instantiate: no resource location given",
            );
            None
        }
        Some(uri) => match resource_location_to_path(uri) {
            Ok(p) => Some(p),
            Err(e) => {
                logger.log(
                    Status::Warning,
                    LogCategory::StatusWarning,
                    &format!("fmi2Instantiate: ignoring the resource location: {e}"),
                );
                None
            }
        },
    };
    let info = InstanceInfo {
        instance_name: name,
        resource_dir,
    };
    let model = {
        let mut ctx = Context::new(&logger, info.resource_dir.as_deref());
        match M::instantiate(&info, &mut ctx) {
            Ok(m) => m,
            Err(e) => return fail(&logger, e.message()),
        }
    };
    logger.set_debug_logging(logging_on != FMI2_FALSE, &[]);
    logger.log(
        Status::Ok,
        LogCategory::Events,
        &format!(
            "fmi2Instantiate: instance '{}' of {} created (resources: {})",
            info.instance_name,
            model_info.model_name,
            info.resource_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "none".into())
        ),
    );
    let inst = Box::new(Instance {
        magic: INSTANCE_MAGIC,
        phase: Phase::Instantiated,
        logger,
        table,
        guid,
        info,
        time: 0.0,
        start_time: 0.0,
        stop_time: None,
        terminate_requested: false,
        model,
        strings: Vec::new(),
        max_input_derivative_order: model_info.max_input_derivative_order,
        max_output_derivative_order: model_info.max_output_derivative_order,
        min_step_size: model_info.min_step_size,
        max_step_size: model_info.max_step_size,
    });
    Box::into_raw(inst) as fmi2Component
}

/// `fmi2FreeInstance`. Allowed in every state (also fatal, to release memory). NULL is
/// ignored.
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let ptr = c as *mut Instance<M>;
    if ptr.is_null() {
        return;
    }
    // SAFETY: module contract: a live instance of this model.
    if unsafe { (*ptr).magic } != INSTANCE_MAGIC {
        return;
    }
    // SAFETY: as above; the magic is cleared so a double free is detected while the memory
    // is still mapped, and ownership returns to a Box that is dropped here.
    unsafe { (*ptr).magic = 0 };
    let boxed = unsafe { Box::from_raw(ptr) };
    // A panicking Drop must not unwind into the master.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi2SetDebugLogging`. Unknown category names are ignored with a warning.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetDebugLogging", masks::SET_DEBUG_LOGGING, |inst| {
            let cats = try_status!(slice(
                inst,
                "fmi2SetDebugLogging",
                "categories",
                categories,
                n_categories,
            ));
            let mut names = Vec::with_capacity(cats.len());
            for &p in cats {
                match opt_str(p) {
                    Some(s) => names.push(s),
                    None => return inst.fail("fmi2SetDebugLogging", "a category name is NULL"),
                }
            }
            let unknown = inst
                .logger
                .set_debug_logging(logging_on != FMI2_FALSE, &names);
            if unknown.is_empty() {
                Status::Ok
            } else {
                inst.logger.log(
                    Status::Warning,
                    LogCategory::StatusWarning,
                    &format!(
                        "fmi2SetDebugLogging: ignoring unknown log categories: {}",
                        unknown.join(", ")
                    ),
                );
                Status::Warning
            }
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    unsafe {
        call::<M>(c, F, masks::SETUP_EXPERIMENT, |inst| {
            if !start_time.is_finite() {
                return inst.fail(F, &format!("startTime must be finite (got {start_time})"));
            }
            let tol = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
            if let Some(t) = tol {
                if !(t.is_finite() && t > 0.0) {
                    return inst.fail(F, &format!("tolerance must be finite and > 0 (got {t})"));
                }
            }
            let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
            if let Some(s) = stop {
                if !s.is_finite() || s < start_time {
                    return inst.fail(
                        F,
                        &format!("stopTime must be finite and >= startTime {start_time} (got {s})"),
                    );
                }
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let r = model.setup_experiment(start_time, stop, tol, &mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.start_time = start_time;
                inst.time = start_time;
                inst.stop_time = stop;
            }
            status
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    unsafe {
        call::<M>(c, F, masks::ENTER_INITIALIZATION_MODE, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let r = model.enter_initialization_mode(&mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.phase = Phase::InitializationMode;
                inst.time = inst.start_time;
            }
            status
        })
    }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    unsafe {
        call::<M>(c, F, masks::EXIT_INITIALIZATION_MODE, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let r = model.exit_initialization_mode(&mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.phase = Phase::StepComplete;
                inst.logger
                    .log(Status::Ok, LogCategory::Events, "initialization finished");
            }
            status
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Terminate";
    unsafe {
        call::<M>(c, F, masks::TERMINATE, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let r = model.terminate(&mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.phase = Phase::Terminated;
            }
            status
        })
    }
}

/// `fmi2Reset`: back to the instantiated state with start values (the model is rebuilt with
/// [`Model::instantiate`]); debug-logging settings are kept.
///
/// # Safety
/// See the module documentation.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Reset";
    unsafe {
        call::<M>(c, F, masks::RESET, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            match M::instantiate(&inst.info, &mut ctx) {
                Ok(m) => {
                    let status = ctx.status();
                    inst.model = m;
                    inst.phase = Phase::Instantiated;
                    inst.time = 0.0;
                    inst.start_time = 0.0;
                    inst.stop_time = None;
                    inst.terminate_requested = false;
                    inst.strings.clear();
                    inst.logger
                        .log(Status::Ok, LogCategory::Events, "instance reset");
                    status
                }
                Err(e) => {
                    let s = ctx.status();
                    model_status(&inst.logger, F, s, Err(e))
                }
            }
        })
    }
}

// ------------------------------------------------------------------------------------------
// Getters and setters
// ------------------------------------------------------------------------------------------

macro_rules! getter {
    ($(#[$doc:meta])* $fn:ident, $fname:literal, $ty:ty, $vt:expr, |$m:ident, $vr:ident| $get:expr) => {
        getter!($(#[$doc])* $fn, $fname, $ty, $vt, |$m, $vr| $get, |_t, _m, _r, _x| Ok(()));
    };
    ($(#[$doc:meta])* $fn:ident, $fname:literal, $ty:ty, $vt:expr, |$m:ident, $vr:ident| $get:expr, $post:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the module documentation.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $ty,
        ) -> fmi2Status {
            const F: &str = $fname;
            unsafe {
                call::<M>(c, F, masks::GET, |inst| {
                    let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
                    let out = try_status!(slice_mut(inst, F, "value", value, nvr));
                    for (i, &$vr) in vrs.iter().enumerate() {
                        if let Err(msg) = lookup(&inst.table, F, $vr, $vt) {
                            return inst.fail_msg(&msg);
                        }
                        let $m = &mut inst.model;
                        match $get {
                            Ok(x) => {
                                let post: fn(&VarTable, &M, u32, $ty) -> Result<(), String> = $post;
                                if let Err(msg) = post(&inst.table, &inst.model, $vr, x) {
                                    return inst.fail(F, &msg);
                                }
                                out[i] = x
                            }
                            Err(e) => return model_status(&inst.logger, F, Status::Ok, Err(e)),
                        }
                    }
                    Status::Ok
                })
            }
        }
    };
}

getter!(
    /// `fmi2GetReal`. A non-finite value of an output (unless the model documents it as not
    /// computed, [`Model::output_not_computed`]) is never returned with fmi2OK: the call fails
    /// with a logged reason.
    get_real, "fmi2GetReal", fmi2Real, VarType::Real, |m, vr| m.get_real(vr),
    |table, m, vr, x| {
        if x.is_finite() || m.output_not_computed(vr) {
            return Ok(());
        }
        match table.get(vr) {
            Some(v) if v.causality == Causality::Output => Err(format!(
                "output '{}' (vr {vr}) is {x}; the model state does not define it (restore a saved FMU state or reset)",
                v.name
            )),
            _ => Ok(()),
        }
    }
);
getter!(
    /// `fmi2GetInteger`.
    get_integer, "fmi2GetInteger", fmi2Integer, VarType::Integer, |m, vr| m.get_integer(vr)
);
getter!(
    /// `fmi2GetBoolean` (writes 1 for true, 0 for false).
    get_boolean, "fmi2GetBoolean", fmi2Boolean, VarType::Boolean,
    |m, vr| m.get_boolean(vr).map(|b| if b { FMI2_TRUE } else { FMI2_FALSE })
);

/// `fmi2GetString`. The returned pointers stay valid until the next `fmi2GetString`,
/// `fmi2Reset` or `fmi2FreeInstance` of this instance.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    unsafe {
        call::<M>(c, F, masks::GET, |inst| {
            let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
            let out = try_status!(slice_mut(inst, F, "value", value, nvr));
            inst.strings.clear();
            for (i, &r) in vrs.iter().enumerate() {
                if let Err(msg) = lookup(&inst.table, F, r, VarType::String) {
                    return inst.fail_msg(&msg);
                }
                match inst.model.get_string(r) {
                    Ok(s) => {
                        let cs = to_cstring(&s);
                        out[i] = cs.as_ptr();
                        inst.strings.push(cs);
                    }
                    Err(e) => return model_status(&inst.logger, F, Status::Ok, Err(e)),
                }
            }
            Status::Ok
        })
    }
}

/// Why `x` lies outside the declared `[min, max]` of `v` (message naming the variable and the
/// range), or `None`.
fn out_of_bounds(v: &Variable, x: f64) -> Option<String> {
    if v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        return Some(format!(
            "value {} for '{}' (vr {}) is outside [{}, {}]",
            fmt_num(x),
            v.name,
            v.vr,
            v.min.map_or("-inf".into(), fmt_num),
            v.max.map_or("inf".into(), fmt_num)
        ));
    }
    None
}

/// Checks the parameters (finite, normal, within `[min, max]`) and inputs (finite) of a
/// model restored from a serialized state, through its getters: a forged payload with a
/// valid envelope is rejected like the same values passed to `fmi2SetXXX`.
fn check_restored<M: Model>(table: &VarTable, model: &mut M) -> Result<(), String> {
    for v in table.variables() {
        let param = v.causality == Causality::Parameter;
        if !(param || v.causality == Causality::Input) {
            continue;
        }
        let x = match v.var_type {
            VarType::Real => model.get_real(v.vr).map_err(|e| e.message().to_owned())?,
            VarType::Integer => f64::from(
                model
                    .get_integer(v.vr)
                    .map_err(|e| e.message().to_owned())?,
            ),
            _ => continue,
        };
        let why = if !x.is_finite() || param {
            unusable(x).map(|w| format!("'{}' (vr {}) = {} is {w}", v.name, v.vr, fmt_num(x)))
        } else {
            None
        };
        if let Some(w) = why.or_else(|| if param { out_of_bounds(v, x) } else { None }) {
            return Err(w);
        }
    }
    Ok(())
}

/// Checks that `v` may be set now and that `x` (if numeric) is finite, not subnormal and
/// within [min, max].
fn check_set(
    inst: &Instance<impl Model>,
    func: &str,
    v: &Variable,
    x: Option<f64>,
) -> Result<(), String> {
    let Some(phase) = inst.phase.set_phase() else {
        return Err(format!("{func}: illegal call sequence"));
    };
    if let Some(reason) = v.set_forbidden_reason(phase) {
        return Err(format!("{func}: {reason} (state {})", inst.phase.name()));
    }
    if let Some(x) = x {
        if !x.is_finite() {
            return Err(format!(
                "{func}: value {x} for '{}' (vr {}) is not finite; NaN and infinite values are rejected",
                v.name, v.vr
            ));
        }
        if let Some(why) = unusable(x) {
            return Err(format!(
                "{func}: value {} for '{}' (vr {}) is {why}; subnormal numbers are rejected (no physical quantity of this model is that small, and they make the arithmetic slow or unbounded)",
                fmt_num(x),
                v.name,
                v.vr
            ));
        }
        if let Some(why) = out_of_bounds(v, x) {
            return Err(format!("{func}: {why}"));
        }
    }
    Ok(())
}

macro_rules! setter {
    ($(#[$doc:meta])* $fn:ident, $fname:literal, $ty:ty, $vt:expr, $num:expr, |$m:ident, $vr:ident, $x:ident, $ctx:ident| $set:expr) => {
        $(#[$doc])*
        ///
        /// All values are checked (value reference, type, causality/variability rules of the
        /// current state, NaN/inf, min/max) before any is applied, so a rejected call changes
        /// nothing.
        ///
        /// # Safety
        /// See the module documentation.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> fmi2Status {
            const F: &str = $fname;
            unsafe {
                call::<M>(c, F, masks::SET, |inst| {
                    let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
                    let vals = try_status!(slice(inst, F, "value", value, nvr));
                    let num: fn($ty) -> Option<f64> = $num;
                    for (&r, &x) in vrs.iter().zip(vals) {
                        let check = lookup(&inst.table, F, r, $vt)
                            .and_then(|v| check_set(inst, F, v, num(x)));
                        if let Err(msg) = check {
                            return inst.fail_msg(&msg);
                        }
                    }
                    let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
                    let mut result = Ok(());
                    for (&$vr, &$x) in vrs.iter().zip(vals) {
                        let $m = &mut *model;
                        let $ctx = &mut ctx;
                        result = $set;
                        if result.is_err() {
                            break;
                        }
                    }
                    let s = ctx.status();
                    model_status(&inst.logger, F, s, result)
                })
            }
        }
    };
}

setter!(
    /// `fmi2SetReal`.
    set_real, "fmi2SetReal", fmi2Real, VarType::Real, |x| Some(x),
    |m, vr, x, ctx| m.set_real(vr, x, ctx)
);
setter!(
    /// `fmi2SetInteger`.
    set_integer, "fmi2SetInteger", fmi2Integer, VarType::Integer, |x| Some(f64::from(x)),
    |m, vr, x, ctx| m.set_integer(vr, x, ctx)
);
setter!(
    /// `fmi2SetBoolean` (any non-zero value is true).
    set_boolean, "fmi2SetBoolean", fmi2Boolean, VarType::Boolean, |_| None,
    |m, vr, x, ctx| m.set_boolean(vr, x != FMI2_FALSE, ctx)
);

/// `fmi2SetString`. The strings are copied; NULL strings and invalid UTF-8 are rejected.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    unsafe {
        call::<M>(c, F, masks::SET, |inst| {
            let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
            let vals = try_status!(slice(inst, F, "value", value, nvr));
            let mut owned = Vec::with_capacity(nvr);
            for (&r, &p) in vrs.iter().zip(vals) {
                if let Err(msg) = lookup(&inst.table, F, r, VarType::String)
                    .and_then(|v| check_set(inst, F, v, None))
                {
                    return inst.fail_msg(&msg);
                }
                if p.is_null() {
                    return inst.fail(F, &format!("string value for vr {r} is NULL"));
                }
                // SAFETY: non-NULL and NUL-terminated (module contract).
                match CStr::from_ptr(p).to_str() {
                    Ok(s) => owned.push(s.to_owned()),
                    Err(_) => {
                        return inst.fail(F, &format!("string value for vr {r} is not valid UTF-8"))
                    }
                }
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let mut result = Ok(());
            for (&r, s) in vrs.iter().zip(&owned) {
                result = model.set_string(r, s, &mut ctx);
                if result.is_err() {
                    break;
                }
            }
            let s = ctx.status();
            model_status(&inst.logger, F, s, result)
        })
    }
}

// ------------------------------------------------------------------------------------------
// FMU state
// ------------------------------------------------------------------------------------------

unsafe fn snapshot_ref<'a, M: Model>(
    inst: &Instance<M>,
    func: &str,
    s: fmi2FMUstate,
) -> Result<&'a mut Snapshot<M>, Status> {
    let p = s as *mut Snapshot<M>;
    if p.is_null() {
        return Err(inst.fail(func, "FMUstate must not be NULL"));
    }
    // SAFETY: module contract: a live FMU state of this model.
    let snap = unsafe { &mut *p };
    if snap.magic != STATE_MAGIC {
        return Err(inst.fail(
            func,
            "FMUstate is not a valid FMU state of this FMU (freed?)",
        ));
    }
    Ok(snap)
}

/// `fmi2GetFMUstate`: a new state if `*FMUstate` is NULL, else overwrites that state.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail(F, "argument FMUstate must not be NULL");
            }
            let snap = Snapshot::of(inst);
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *try_status!(snapshot_ref::<M>(inst, F, *state)) = snap
            }
            Status::Ok
        })
    }
}

/// `fmi2SetFMUstate`: restores model, time and the state-machine phase of the snapshot (so it
/// also recovers an instance from the error state).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            let snap = try_status!(snapshot_ref::<M>(inst, F, state));
            inst.model = snap.model.clone();
            inst.phase = snap.phase;
            inst.time = snap.time;
            inst.start_time = snap.start_time;
            inst.stop_time = snap.stop_time;
            inst.terminate_requested = snap.terminate_requested;
            inst.logger.log(
                Status::Ok,
                LogCategory::Events,
                &format!(
                    "FMU state restored (t = {}, state {})",
                    snap.time,
                    snap.phase.name()
                ),
            );
            // A restored error/fatal phase keeps its meaning, but this call itself succeeded.
            Status::Ok
        })
    }
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL (NULL is a no-op).
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    let ptr = c as *mut Instance<M>;
    // Also allowed in the fatal state (releasing memory only).
    // SAFETY: module contract for a non-NULL component.
    if !ptr.is_null()
        && unsafe { (*ptr).magic } == INSTANCE_MAGIC
        && unsafe { (*ptr).phase } == Phase::Fatal
    {
        if !state.is_null() {
            // SAFETY: module contract for a non-NULL state.
            let p = unsafe { *state } as *mut Snapshot<M>;
            if !p.is_null() && unsafe { (*p).magic } == STATE_MAGIC {
                unsafe { (*p).magic = 0 };
                let b = unsafe { Box::from_raw(p) };
                let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
                unsafe { *state = std::ptr::null_mut() };
            }
        }
        return Status::Ok.raw();
    }
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail(F, "argument FMUstate must not be NULL");
            }
            if (*state).is_null() {
                return Status::Ok;
            }
            let snap = try_status!(snapshot_ref::<M>(inst, F, *state));
            snap.magic = 0;
            drop(Box::from_raw(snap as *mut Snapshot<M>));
            *state = std::ptr::null_mut();
            Status::Ok
        })
    }
}

fn serialize_snapshot<'s, M: Model>(guid: &str, snap: &'s mut Snapshot<M>) -> &'s [u8] {
    if snap.serialized.is_none() {
        let mut payload = Vec::new();
        snap.model.serialize_state(&mut payload);
        let env = crate::state::Envelope {
            phase: snap.phase as u8,
            time: snap.time,
            start_time: snap.start_time,
            stop_time: snap.stop_time,
            terminate_requested: snap.terminate_requested,
        };
        snap.serialized = Some(crate::state::encode(guid, &env, &payload));
    }
    snap.serialized.as_deref().unwrap_or(&[])
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if size.is_null() {
                return inst.fail(F, "argument size must not be NULL");
            }
            let snap = try_status!(snapshot_ref::<M>(inst, F, state));
            *size = serialize_snapshot(&inst.guid, snap).len();
            Status::Ok
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be the value from `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serialized: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            let snap = try_status!(snapshot_ref::<M>(inst, F, state));
            let guid = inst.guid.clone();
            let bytes = serialize_snapshot(&guid, snap);
            if size != bytes.len() {
                return inst.fail(
                    F,
                    &format!(
                        "size {size} does not match the serialized size {} (call fmi2SerializedFMUstateSize)",
                        bytes.len()
                    ),
                );
            }
            let out = try_status!(slice_mut(
                inst,
                F,
                "serializedState",
                serialized as *mut u8,
                size
            ));
            out.copy_from_slice(bytes);
            Status::Ok
        })
    }
}

/// `fmi2DeSerializeFMUstate`: checks the buffer (format, version, length, model, checksum,
/// model payload) and creates a state (or overwrites `*FMUstate` if non-NULL).
///
/// # Safety
/// See the module documentation.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serialized: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail(F, "argument FMUstate must not be NULL");
            }
            if size == 0 {
                return inst.fail(F, "the serialized state is empty");
            }
            let buf = try_status!(slice(
                inst,
                F,
                "serializedState",
                serialized as *const u8,
                size
            ));
            let (env, payload) = match crate::state::decode(&inst.guid, buf) {
                Ok(x) => x,
                Err(e) => return inst.fail(F, &e.to_string()),
            };
            let Some(phase) = Phase::from_u8(env.phase) else {
                return inst.fail(F, &format!("invalid state-machine phase {}", env.phase));
            };
            let mut model = inst.model.clone();
            if let Err(e) = model.deserialize_state(payload) {
                return inst.fail(F, &format!("model payload rejected: {}", e.message()));
            }
            if let Err(e) = check_restored(&inst.table, &mut model) {
                return inst.fail(F, &format!("model payload rejected: {e}"));
            }
            let snap = Snapshot {
                magic: STATE_MAGIC,
                phase,
                time: env.time,
                start_time: env.start_time,
                stop_time: env.stop_time,
                terminate_requested: env.terminate_requested,
                model,
                serialized: None,
            };
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *try_status!(snapshot_ref::<M>(inst, F, *state)) = snap
            }
            Status::Ok
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`);
/// returns `fmi2Error` with a message.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    _v_unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    unsafe {
        call::<M>(c, F, masks::GET_DIRECTIONAL_DERIVATIVE, |inst| {
            inst.fail(F, "not supported (providesDirectionalDerivative is false)")
        })
    }
}

// ------------------------------------------------------------------------------------------
// Co-Simulation
// ------------------------------------------------------------------------------------------

/// `fmi2SetRealInputDerivatives` (orders `1..=max_input_derivative_order`, Real inputs only).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        call::<M>(c, F, masks::SET_REAL_INPUT_DERIVATIVES, |inst| {
            let max = inst.max_input_derivative_order;
            if max == 0 {
                return inst.fail(F, "not supported (canInterpolateInputs is false)");
            }
            let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
            let orders = try_status!(slice(inst, F, "order", order, nvr));
            let vals = try_status!(slice(inst, F, "value", value, nvr));
            for i in 0..nvr {
                let check =
                    derivative_variable(&inst.table, F, vrs[i], orders[i], max, Causality::Input)
                        .and_then(|v| {
                            if !vals[i].is_finite() {
                                Err(format!(
                                    "{F}: derivative {} for '{}' is not finite",
                                    vals[i], v.name
                                ))
                            } else {
                                Ok(())
                            }
                        });
                if let Err(msg) = check {
                    return inst.fail_msg(&msg);
                }
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let mut result = Ok(());
            for i in 0..nvr {
                result =
                    model.set_real_input_derivative(vrs[i], orders[i] as u32, vals[i], &mut ctx);
                if result.is_err() {
                    break;
                }
            }
            let s = ctx.status();
            model_status(&inst.logger, F, s, result)
        })
    }
}

/// `fmi2GetRealOutputDerivatives` (orders `1..=max_output_derivative_order`, Real outputs).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    unsafe {
        call::<M>(c, F, masks::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
            let max = inst.max_output_derivative_order;
            if max == 0 {
                return inst.fail(F, "not supported (maxOutputDerivativeOrder is 0)");
            }
            let vrs = try_status!(slice(inst, F, "vr", vr, nvr));
            let orders = try_status!(slice(inst, F, "order", order, nvr));
            let out = try_status!(slice_mut(inst, F, "value", value, nvr));
            for i in 0..nvr {
                let check =
                    derivative_variable(&inst.table, F, vrs[i], orders[i], max, Causality::Output);
                if let Err(msg) = check {
                    return inst.fail_msg(&msg);
                }
                match inst
                    .model
                    .get_real_output_derivative(vrs[i], orders[i] as u32)
                {
                    Ok(x) => out[i] = x,
                    Err(e) => return model_status(&inst.logger, F, Status::Ok, Err(e)),
                }
            }
            Status::Ok
        })
    }
}

/// `fmi2DoStep` (synchronous). Checks `h > 0`, finite arguments, that
/// `currentCommunicationPoint` matches the FMU's time (relative tolerance 1e-9) and that the
/// step does not pass a defined stop time.
///
/// # Safety
/// See the module documentation.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    let t = current_communication_point;
    let h = communication_step_size;
    unsafe {
        call::<M>(c, F, masks::DO_STEP, |inst| {
            if !t.is_finite() {
                return inst.fail(
                    F,
                    &format!("currentCommunicationPoint must be finite (got {t})"),
                );
            }
            if !(h.is_finite() && h > 0.0) {
                return inst.fail(
                    F,
                    &format!("communicationStepSize must be finite and > 0 (got {h})"),
                );
            }
            let tol = 1e-9 * (1.0 + inst.time.abs());
            if (t - inst.time).abs() > tol {
                return inst.fail(
                    F,
                    &format!(
                        "currentCommunicationPoint {t} does not match the FMU time {} (use fmi2SetFMUstate to go back)",
                        inst.time
                    ),
                );
            }
            if let Some(stop) = inst.stop_time {
                if t + h > stop + 1e-9 * (1.0 + stop.abs()) {
                    return inst.fail(
                        F,
                        &format!("the step to {} would pass the stop time {stop}", t + h),
                    );
                }
            }
            if h < inst.min_step_size || h > inst.max_step_size {
                inst.logger.log(
                    Status::Discard,
                    LogCategory::StatusDiscard,
                    &format!(
                        "{F}: communicationStepSize {} s is outside the accepted range [{}, {}] s (docs/fmi.md); the model is unchanged at t = {}",
                        fmt_num(h),
                        fmt_num(inst.min_step_size),
                        fmt_num(inst.max_step_size),
                        fmt_num(t)
                    ),
                );
                inst.phase = Phase::StepFailed;
                return Status::Discard;
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let model = &mut inst.model;
            let r = model.do_step(t, h, &mut ctx);
            let terminate = ctx.terminate_requested();
            let status = model_status(&inst.logger, F, ctx.status(), r);
            match status {
                Status::Ok | Status::Warning => {
                    inst.time = t + h;
                    let scan = !inst.model.outputs_checked_by_model();
                    if let Some(why) = scan
                        .then(|| non_finite_output(&inst.table, &mut inst.model))
                        .flatten()
                    {
                        inst.phase = Phase::Error;
                        return inst.fail(
                            F,
                            &format!(
                                "after the step to t = {}: {why}; the instance is in the error state (restore a saved FMU state or reset)",
                                fmt_num(t + h)
                            ),
                        );
                    }
                    if terminate {
                        inst.terminate_requested = true;
                        inst.phase = Phase::StepFailed;
                        inst.logger.log(
                            Status::Discard,
                            LogCategory::StatusDiscard,
                            &format!("{F}: the model requests termination at t = {}", t + h),
                        );
                        return Status::Discard;
                    }
                    status
                }
                Status::Discard => {
                    inst.time = t;
                    inst.terminate_requested = terminate;
                    inst.phase = Phase::StepFailed;
                    status
                }
                _ => status,
            }
        })
    }
}

/// The first Real output that is not finite after a step (unless the model documents it as
/// not computed), as a message.
fn non_finite_output<M: Model>(table: &VarTable, model: &mut M) -> Option<String> {
    for v in table.variables() {
        if v.causality != Causality::Output || v.var_type != VarType::Real {
            continue;
        }
        match model.get_real(v.vr) {
            Ok(x) if x.is_finite() || model.output_not_computed(v.vr) => {}
            Ok(x) => return Some(format!("output '{}' (vr {}) is {x}", v.name, v.vr)),
            Err(e) => {
                return Some(format!(
                    "output '{}' (vr {}): {}",
                    v.name,
                    v.vr,
                    e.message()
                ))
            }
        }
    }
    None
}

/// `fmi2CancelStep`: only legal during an asynchronous step, which never happens here, so it
/// always reports an illegal call sequence.
///
/// # Safety
/// See the module documentation.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2CancelStep", masks::CANCEL_STEP, |_| Status::Ok) }
}

fn kind_name(kind: fmi2StatusKind) -> String {
    match kind {
        FMI2_DO_STEP_STATUS => "fmi2DoStepStatus".into(),
        FMI2_PENDING_STATUS => "fmi2PendingStatus".into(),
        FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime".into(),
        FMI2_TERMINATED => "fmi2Terminated".into(),
        k => format!("unknown status kind {k}"),
    }
}

unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    func: &'static str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        call::<M>(c, func, masks::GET_STATUS, |inst| {
            if value.is_null() {
                return inst.fail(func, "argument value must not be NULL");
            }
            match answer(inst, kind) {
                Some(v) => {
                    *value = v;
                    Status::Ok
                }
                None => {
                    inst.logger.log(
                        Status::Discard,
                        LogCategory::StatusDiscard,
                        &format!(
                            "{func}: {} is not available through this function (no asynchronous steps)",
                            kind_name(kind)
                        ),
                    );
                    Status::Discard
                }
            }
        })
    }
}

/// `fmi2GetStatus`: `fmi2Discard` for every kind (there is never a pending step).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { status_query::<M, fmi2Status>(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` gives the time reached by the last step.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        status_query::<M, fmi2Real>(c, "fmi2GetRealStatus", kind, value, |inst, k| {
            (k == FMI2_LAST_SUCCESSFUL_TIME).then_some(inst.time)
        })
    }
}

/// `fmi2GetIntegerStatus`: no integer status is defined; `fmi2Discard`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_query::<M, fmi2Integer>(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` tells whether the model asked to stop.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        status_query::<M, fmi2Boolean>(c, "fmi2GetBooleanStatus", kind, value, |inst, k| {
            (k == FMI2_TERMINATED).then_some(if inst.terminate_requested {
                FMI2_TRUE
            } else {
                FMI2_FALSE
            })
        })
    }
}

/// `fmi2GetStringStatus`: `fmi2PendingStatus` is meaningless without asynchronous steps;
/// `fmi2Discard`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_query::<M, fmi2String>(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}
