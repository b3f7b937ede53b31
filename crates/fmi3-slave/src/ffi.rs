//! Generic implementations of the FMI 3.0 Co-Simulation functions.
//!
//! [`crate::export_fmi3!`] emits `#[no_mangle] extern "C"` wrappers that forward to these.
//! Every function here catches panics (a panic becomes `fmi3Fatal` and a logged message, and
//! the instance moves to the Fatal state), checks the state machine, and checks its pointer
//! arguments for NULL before use.
//!
//! # Safety (applies to every function of this module)
//!
//! The caller (the importer) must respect the FMI 3.0 C API contract: a non-NULL
//! `fmi3Instance` is one returned by `fmi3InstantiateCoSimulation` of this library and not
//! yet freed; a non-NULL `fmi3FMUState` was returned by this library for an instance of the
//! same model and not yet freed; arrays have at least the stated number of elements; strings
//! are NUL-terminated. NULL pointers are detected and reported with `fmi3Error`.

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use fmi2_slave::log::{LogCategory, Logger};
use fmi2_slave::num::{fmt_num, unusable};
use fmi2_slave::variables::{Causality, VarTable, VarType, Variable};
use fmi2_slave::{Context, InstanceInfo, Model, ModelError, Status};

use crate::instance::{masks, Instance, Phase, Snapshot, INSTANCE_MAGIC, STATE_MAGIC};
use crate::types::*;
use crate::xml::{instantiation_token, table};

/// Upper bound for array lengths accepted from the importer (guards slice construction).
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

/// `?` for entry-point bodies that return a bare [`Status`].
macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(status) => return status,
        }
    };
}

/// A C string from arbitrary text (interior NULs replaced by U+FFFD).
fn to_cstring(s: &str) -> CString {
    match CString::new(s) {
        Ok(c) => c,
        Err(_) => CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default(),
    }
}

/// A logger that forwards to the importer's `fmi3LogMessageCallback` (none: messages are
/// dropped).
fn logger_for(
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
    name: &str,
    logging_on: bool,
    categories: &[(String, String)],
) -> Logger {
    let sink = move |status: Status, category: &str, message: &str| {
        let Some(cb) = callback else { return };
        let cat = to_cstring(category);
        let msg = to_cstring(message);
        // SAFETY: the importer passed a valid callback and environment in
        // fmi3InstantiateCoSimulation; both strings are NUL-terminated and outlive the call.
        unsafe { cb(env, status.raw(), cat.as_ptr(), msg.as_ptr()) };
    };
    Logger::with_sink(Box::new(sink), name, logging_on, categories)
}

/// Runs `body` on the instance if `c` is valid and the phase is in `mask`.
///
/// - NULL or freed `c`: `fmi3Error` (nothing can be logged).
/// - Fatal phase: `fmi3Fatal`, logged.
/// - phase not in `mask`: "illegal call sequence" logged, `fmi3Error`, phase unchanged.
/// - `body` returns `Error`: the instance enters the Error state; `Fatal`: the Fatal state.
/// - `body` panics: logged, Fatal state, `fmi3Fatal`.
unsafe fn call<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    mask: u16,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    let ptr = c as *mut Instance<M>;
    if ptr.is_null() {
        return Status::Error.raw();
    }
    // SAFETY: by the module contract a non-NULL instance is a live instance of this model.
    let inst = unsafe { &mut *ptr };
    if inst.magic != INSTANCE_MAGIC {
        return Status::Error.raw();
    }
    if inst.phase == Phase::Fatal {
        inst.logger.log(
            Status::Fatal,
            LogCategory::StatusFatal,
            &format!(
                "{func}: the instance is in the Fatal state; only fmi3FreeInstance is allowed"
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

/// Builds a slice from an importer array after NULL / size checks.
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
    // SAFETY: non-NULL, and the importer guarantees `n` elements (module contract).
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
    // SAFETY: non-NULL, and the importer guarantees `n` elements (module contract).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// `nValues` must equal `nValueReferences`: every variable of these models is a scalar.
fn check_n_values(
    inst: &Instance<impl Model>,
    func: &str,
    nvr: usize,
    nv: usize,
) -> Result<(), Status> {
    if nv != nvr {
        return Err(inst.fail(
            func,
            &format!(
                "nValues {nv} differs from nValueReferences {nvr} (all variables are scalars)"
            ),
        ));
    }
    Ok(())
}

/// The FMI 3.0 name of a base type.
fn type3(t: VarType) -> &'static str {
    crate::xml::type_name(t)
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
            "{func}: value reference {vr} ('{}') is of type {}, not {}",
            v.name,
            type3(v.var_type),
            type3(ty)
        )),
        Some(v) => Ok(v),
    }
}

// ------------------------------------------------------------------------------------------
// Version, creation and destruction
// ------------------------------------------------------------------------------------------

/// `fmi3GetVersion`: returns `"3.0"`.
pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

unsafe fn opt_str(p: fmi3String) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL strings from the importer are NUL-terminated (module contract).
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// `fmi3InstantiateCoSimulation`. Copies every string it is given. Returns NULL (after
/// logging the reason when a callback is available) on a NULL instance name, a token
/// mismatch, `eventModeUsed = true` (no Event Mode), an invalid variable table, or a model
/// failure. `earlyReturnAllowed` is accepted and has no effect (the FMU never returns early);
/// the intermediate-update callback is never called.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    instantiation_token_arg: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    _n_required_intermediate_variables: usize,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // SAFETY: the strings are NUL-terminated or NULL (module contract).
    let name = unsafe { opt_str(instance_name) };
    let token_arg = unsafe { opt_str(instantiation_token_arg) };
    let location = unsafe { opt_str(resource_path) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        instantiate_inner::<M>(
            name.clone(),
            token_arg,
            location,
            is_true(logging_on),
            is_true(event_mode_used),
            env,
            log_message,
        )
    }));
    match result {
        Ok(p) => p,
        Err(payload) => {
            let logger = logger_for(env, log_message, name.as_deref().unwrap_or(""), true, &[]);
            logger.log(
                Status::Fatal,
                LogCategory::StatusFatal,
                &format!(
                    "fmi3InstantiateCoSimulation: internal error (panic): {}",
                    panic_message(payload.as_ref())
                ),
            );
            std::ptr::null_mut()
        }
    }
}

fn instantiate_inner<M: Model>(
    name: Option<String>,
    token_arg: Option<String>,
    location: Option<String>,
    logging_on: bool,
    event_mode_used: bool,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let model_info = M::info();
    let mut logger = logger_for(
        env,
        log_message,
        name.as_deref().unwrap_or(""),
        logging_on,
        &model_info.log_categories,
    );
    let fail = |logger: &Logger, msg: &str| {
        logger.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("fmi3InstantiateCoSimulation: {msg}"),
        );
        std::ptr::null_mut()
    };
    let Some(name) = name else {
        return fail(&logger, "instanceName must not be NULL");
    };
    if event_mode_used {
        return fail(
            &logger,
            "eventModeUsed = true is not supported: this FMU has no Event Mode (hasEventMode=\"false\")",
        );
    }
    let table = match table::<M>() {
        Ok(t) => t,
        Err(e) => return fail(&logger, &format!("invalid variable table: {e}")),
    };
    let token = instantiation_token::<M>();
    match token_arg {
        None => return fail(&logger, "instantiationToken must not be NULL"),
        Some(g) if g != token => {
            return fail(
                &logger,
                &format!("instantiationToken mismatch: the importer passed '{g}', this binary has '{token}' (modelDescription.xml and binary do not belong together)"),
            )
        }
        Some(_) => {}
    }
    // FMI 3.0 passes the resource folder as a native path (with a trailing separator).
    let resource_dir: Option<PathBuf> = match location.as_deref() {
        None | Some("") => {
            logger.log(
                Status::Ok,
                LogCategory::Events,
                "fmi3InstantiateCoSimulation: no resource path given",
            );
            None
        }
        Some(p) => Some(PathBuf::from(p)),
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
    logger.set_debug_logging(logging_on, &[]);
    logger.log(
        Status::Ok,
        LogCategory::Events,
        &format!(
            "fmi3InstantiateCoSimulation: instance '{}' of {} created (resources: {})",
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
        token,
        info,
        time: 0.0,
        start_time: 0.0,
        stop_time: None,
        terminate_requested: false,
        model,
        strings: Vec::new(),
        max_output_derivative_order: model_info.max_output_derivative_order,
        min_step_size: model_info.min_step_size,
        max_step_size: model_info.max_step_size,
    });
    Box::into_raw(inst) as fmi3Instance
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateScheduledExecution`: not provided (the
/// model description declares Co-Simulation only). Logs the reason through the callback and
/// returns NULL.
///
/// # Safety
/// See the module documentation.
pub unsafe fn instantiate_unsupported(
    func: &str,
    instance_name: fmi3String,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: NUL-terminated or NULL (module contract).
    let name = unsafe { opt_str(instance_name) }.unwrap_or_default();
    let _ = catch_unwind(AssertUnwindSafe(|| {
        logger_for(env, log_message, &name, true, &[]).log(
            Status::Error,
            LogCategory::StatusError,
            &format!("{func}: not supported: this FMU implements FMI 3.0 Co-Simulation only"),
        );
    }));
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`. Allowed in every state (also Fatal, to release memory). NULL is
/// ignored.
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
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
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi3SetDebugLogging`. Unknown category names are ignored with a warning.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n_categories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    unsafe {
        call::<M>(c, F, masks::SET_DEBUG_LOGGING, |inst| {
            let cats = try_status!(slice(inst, F, "categories", categories, n_categories));
            let mut names = Vec::with_capacity(cats.len());
            for &p in cats {
                match opt_str(p) {
                    Some(s) => names.push(s),
                    None => return inst.fail(F, "a category name is NULL"),
                }
            }
            let unknown = inst.logger.set_debug_logging(is_true(logging_on), &names);
            if unknown.is_empty() {
                Status::Ok
            } else {
                inst.logger.log(
                    Status::Warning,
                    LogCategory::StatusWarning,
                    &format!(
                        "{F}: ignoring unknown log categories: {}",
                        unknown.join(", ")
                    ),
                );
                Status::Warning
            }
        })
    }
}

// ------------------------------------------------------------------------------------------
// Initialization, termination, reset
// ------------------------------------------------------------------------------------------

/// `fmi3EnterInitializationMode`: the experiment setup of FMI 3.0 (tolerance, start and
/// stop time) is checked and handed to [`Model::setup_experiment`], then
/// [`Model::enter_initialization_mode`] runs.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    unsafe {
        call::<M>(c, F, masks::ENTER_INITIALIZATION_MODE, |inst| {
            if !start_time.is_finite() {
                return inst.fail(F, &format!("startTime must be finite (got {start_time})"));
            }
            let tol = is_true(tolerance_defined).then_some(tolerance);
            if let Some(t) = tol {
                if !(t.is_finite() && t > 0.0) {
                    return inst.fail(F, &format!("tolerance must be finite and > 0 (got {t})"));
                }
            }
            let stop = is_true(stop_time_defined).then_some(stop_time);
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
            let mut r = model.setup_experiment(start_time, stop, tol, &mut ctx);
            if r.is_ok() {
                r = model.enter_initialization_mode(&mut ctx);
            }
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.start_time = start_time;
                inst.time = start_time;
                inst.stop_time = stop;
                inst.phase = Phase::InitializationMode;
            }
            status
        })
    }
}

/// `fmi3ExitInitializationMode`: enters Step Mode (there is no Event Mode).
///
/// # Safety
/// See the module documentation.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    unsafe {
        call::<M>(c, F, masks::EXIT_INITIALIZATION_MODE, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let r = inst.model.exit_initialization_mode(&mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.phase = Phase::StepMode;
                inst.logger
                    .log(Status::Ok, LogCategory::Events, "initialization finished");
            }
            status
        })
    }
}

/// `fmi3Terminate`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    unsafe {
        call::<M>(c, F, masks::TERMINATE, |inst| {
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let r = inst.model.terminate(&mut ctx);
            let status = model_status(&inst.logger, F, ctx.status(), r);
            if status < Status::Error {
                inst.phase = Phase::Terminated;
            }
            status
        })
    }
}

/// `fmi3Reset`: back to Instantiated with start values (the model is rebuilt with
/// [`Model::instantiate`]); debug-logging settings are kept.
///
/// # Safety
/// See the module documentation.
pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Reset";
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

/// Reads one value of the model (or the instance time for the independent variable).
trait Get3: Copy {
    const TYPE: VarType;
    fn get<M: Model>(inst: &mut Instance<M>, v: &Variable) -> Result<Self, ModelError>;
}

impl Get3 for f64 {
    const TYPE: VarType = VarType::Real;
    fn get<M: Model>(inst: &mut Instance<M>, v: &Variable) -> Result<Self, ModelError> {
        if v.causality == Causality::Independent {
            return Ok(inst.time);
        }
        let x = inst.model.get_real(v.vr)?;
        if !x.is_finite()
            && v.causality == Causality::Output
            && !inst.model.output_not_computed(v.vr)
        {
            return Err(ModelError::error(format!(
                "output '{}' (vr {}) is {x}; the model state does not define it (restore a saved FMU state or reset)",
                v.name, v.vr
            )));
        }
        Ok(x)
    }
}

impl Get3 for i32 {
    const TYPE: VarType = VarType::Integer;
    fn get<M: Model>(inst: &mut Instance<M>, v: &Variable) -> Result<Self, ModelError> {
        inst.model.get_integer(v.vr)
    }
}

impl Get3 for u8 {
    const TYPE: VarType = VarType::Boolean;
    fn get<M: Model>(inst: &mut Instance<M>, v: &Variable) -> Result<Self, ModelError> {
        inst.model
            .get_boolean(v.vr)
            .map(|b| if b { FMI3_TRUE } else { FMI3_FALSE })
    }
}

unsafe fn get_values<M: Model, T: Get3>(
    c: fmi3Instance,
    func: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(c, func, masks::GET, |inst| {
            try_status!(check_n_values(inst, func, nvr, n_values));
            let vrs = try_status!(slice(inst, func, "valueReferences", vr, nvr));
            let out = try_status!(slice_mut(inst, func, "values", value, nvr));
            for (i, &r) in vrs.iter().enumerate() {
                let v = match lookup(&inst.table, func, r, T::TYPE) {
                    Ok(v) => v.clone(),
                    Err(msg) => return inst.fail_msg(&msg),
                };
                match T::get(inst, &v) {
                    Ok(x) => out[i] = x,
                    Err(e) => return model_status(&inst.logger, func, Status::Ok, Err(e)),
                }
            }
            Status::Ok
        })
    }
}

/// `fmi3GetFloat64` (FMI 2.0 Real variables, and `time`). A non-finite value of an output
/// (unless the model documents it as not computed) is never returned with fmi3OK.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe { get_values::<M, f64>(c, "fmi3GetFloat64", vr, nvr, value, n_values) }
}

/// `fmi3GetInt32` (FMI 2.0 Integer variables).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe { get_values::<M, i32>(c, "fmi3GetInt32", vr, nvr, value, n_values) }
}

/// `fmi3GetBoolean` (writes 1 for true, 0 for false).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe { get_values::<M, u8>(c, "fmi3GetBoolean", vr, nvr, value, n_values) }
}

/// `fmi3GetString`. The returned pointers stay valid until the next `fmi3GetString`,
/// `fmi3Reset` or `fmi3FreeInstance` of this instance.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3String,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetString";
    unsafe {
        call::<M>(c, F, masks::GET, |inst| {
            try_status!(check_n_values(inst, F, nvr, n_values));
            let vrs = try_status!(slice(inst, F, "valueReferences", vr, nvr));
            let out = try_status!(slice_mut(inst, F, "values", value, nvr));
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

/// Why `x` lies outside the declared `[min, max]` of `v`, or `None`.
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
        return Err(format!(
            "{func}: {} (state {})",
            reason.replace("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
            inst.phase.name()
        ));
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
                "{func}: value {} for '{}' (vr {}) is {why}; subnormal numbers are rejected",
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

/// Writes one value into the model.
trait Set3: Copy {
    const TYPE: VarType;
    fn num(self) -> Option<f64>;
    fn set<M: Model>(self, model: &mut M, vr: u32, ctx: &mut Context) -> Result<(), ModelError>;
}

impl Set3 for f64 {
    const TYPE: VarType = VarType::Real;
    fn num(self) -> Option<f64> {
        Some(self)
    }
    fn set<M: Model>(self, model: &mut M, vr: u32, ctx: &mut Context) -> Result<(), ModelError> {
        model.set_real(vr, self, ctx)
    }
}

impl Set3 for i32 {
    const TYPE: VarType = VarType::Integer;
    fn num(self) -> Option<f64> {
        Some(f64::from(self))
    }
    fn set<M: Model>(self, model: &mut M, vr: u32, ctx: &mut Context) -> Result<(), ModelError> {
        model.set_integer(vr, self, ctx)
    }
}

impl Set3 for u8 {
    const TYPE: VarType = VarType::Boolean;
    fn num(self) -> Option<f64> {
        None
    }
    fn set<M: Model>(self, model: &mut M, vr: u32, ctx: &mut Context) -> Result<(), ModelError> {
        model.set_boolean(vr, is_true(self), ctx)
    }
}

unsafe fn set_values<M: Model, T: Set3>(
    c: fmi3Instance,
    func: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(c, func, masks::SET, |inst| {
            try_status!(check_n_values(inst, func, nvr, n_values));
            let vrs = try_status!(slice(inst, func, "valueReferences", vr, nvr));
            let vals = try_status!(slice(inst, func, "values", value, nvr));
            for (&r, &x) in vrs.iter().zip(vals) {
                let check = lookup(&inst.table, func, r, T::TYPE)
                    .and_then(|v| check_set(inst, func, v, x.num()));
                if let Err(msg) = check {
                    return inst.fail_msg(&msg);
                }
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let mut result = Ok(());
            for (&r, &x) in vrs.iter().zip(vals) {
                result = x.set(&mut inst.model, r, &mut ctx);
                if result.is_err() {
                    break;
                }
            }
            let s = ctx.status();
            model_status(&inst.logger, func, s, result)
        })
    }
}

/// `fmi3SetFloat64`. All values are checked (value reference, type, causality/variability
/// rules of the current state, NaN/inf/subnormal, min/max) before any is applied, so a
/// rejected call changes nothing.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe { set_values::<M, f64>(c, "fmi3SetFloat64", vr, nvr, value, n_values) }
}

/// `fmi3SetInt32` (checked like [`set_float64`]).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe { set_values::<M, i32>(c, "fmi3SetInt32", vr, nvr, value, n_values) }
}

/// `fmi3SetBoolean` (any non-zero byte is true).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe { set_values::<M, u8>(c, "fmi3SetBoolean", vr, nvr, value, n_values) }
}

/// `fmi3SetString`. The strings are copied; NULL strings and invalid UTF-8 are rejected.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    unsafe {
        call::<M>(c, F, masks::SET, |inst| {
            try_status!(check_n_values(inst, F, nvr, n_values));
            let vrs = try_status!(slice(inst, F, "valueReferences", vr, nvr));
            let vals = try_status!(slice(inst, F, "values", value, nvr));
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
            let mut result = Ok(());
            for (&r, s) in vrs.iter().zip(&owned) {
                result = inst.model.set_string(r, s, &mut ctx);
                if result.is_err() {
                    break;
                }
            }
            let s = ctx.status();
            model_status(&inst.logger, F, s, result)
        })
    }
}

/// `fmi3Get/Set` of a base type no variable of this FMU has (Float32, Int8, UInt8, Int16,
/// UInt16, UInt32, Int64, UInt64, Binary, Clock): legal in the states of `mask`; any value
/// reference is an error naming its actual type (an empty call succeeds).
///
/// # Safety
/// See the module documentation.
pub unsafe fn absent_type<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    type_name: &'static str,
    mask: u16,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(c, func, mask, |inst| {
            let vrs = try_status!(slice(inst, func, "valueReferences", vr, nvr));
            match vrs.first() {
                None => Status::Ok,
                Some(&r) => match inst.table.get(r) {
                    None => inst.fail(func, &format!("unknown value reference {r}")),
                    Some(v) => inst.fail(
                        func,
                        &format!(
                            "value reference {r} ('{}') is of type {}, not {type_name}",
                            v.name,
                            type3(v.var_type)
                        ),
                    ),
                },
            }
        })
    }
}

// ------------------------------------------------------------------------------------------
// FMU state
// ------------------------------------------------------------------------------------------

unsafe fn snapshot_ref<'a, M: Model>(
    inst: &Instance<M>,
    func: &str,
    s: fmi3FMUState,
) -> Result<&'a mut Snapshot<M>, Status> {
    let p = s as *mut Snapshot<M>;
    if p.is_null() {
        return Err(inst.fail(func, "FMUState must not be NULL"));
    }
    // SAFETY: module contract: a live FMU state of this model.
    let snap = unsafe { &mut *p };
    if snap.magic != STATE_MAGIC {
        return Err(inst.fail(
            func,
            "FMUState is not a valid FMU state of this FMU (freed?)",
        ));
    }
    Ok(snap)
}

/// `fmi3GetFMUState`: a new state if `*FMUState` is NULL, else overwrites that state.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail(F, "argument FMUState must not be NULL");
            }
            let snap = Snapshot::of(inst);
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi3FMUState;
            } else {
                *try_status!(snapshot_ref::<M>(inst, F, *state)) = snap
            }
            Status::Ok
        })
    }
}

/// `fmi3SetFMUState`: restores model, time and the state-machine phase of the snapshot (so
/// it also recovers an instance from the Error state).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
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
            Status::Ok
        })
    }
}

/// `fmi3FreeFMUState`: frees `*FMUState` and sets it to NULL (NULL is a no-op).
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    let ptr = c as *mut Instance<M>;
    // Also allowed in the Fatal state (releasing memory only).
    // SAFETY: module contract for a non-NULL instance.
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
                return inst.fail(F, "argument FMUState must not be NULL");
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

fn serialize_snapshot<'s, M: Model>(token: &str, snap: &'s mut Snapshot<M>) -> &'s [u8] {
    if snap.serialized.is_none() {
        let mut payload = Vec::new();
        snap.model.serialize_state(&mut payload);
        let env = fmi2_slave::state::Envelope {
            phase: snap.phase as u8,
            time: snap.time,
            start_time: snap.start_time,
            stop_time: snap.stop_time,
            terminate_requested: snap.terminate_requested,
        };
        snap.serialized = Some(fmi2_slave::state::encode(token, &env, &payload));
    }
    snap.serialized.as_deref().unwrap_or(&[])
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if size.is_null() {
                return inst.fail(F, "argument size must not be NULL");
            }
            let snap = try_status!(snapshot_ref::<M>(inst, F, state));
            *size = serialize_snapshot(&inst.token, snap).len();
            Status::Ok
        })
    }
}

/// `fmi3SerializeFMUState`: `size` must be the value from `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    serialized: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            let snap = try_status!(snapshot_ref::<M>(inst, F, state));
            let token = inst.token.clone();
            let bytes = serialize_snapshot(&token, snap);
            if size != bytes.len() {
                return inst.fail(
                    F,
                    &format!(
                        "size {size} does not match the serialized size {} (call fmi3SerializedFMUStateSize)",
                        bytes.len()
                    ),
                );
            }
            let out = try_status!(slice_mut(inst, F, "serializedState", serialized, size));
            out.copy_from_slice(bytes);
            Status::Ok
        })
    }
}

/// Checks the parameters (finite, normal, within `[min, max]`) and inputs (finite) of a model
/// restored from a serialized state, through its getters.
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

/// `fmi3DeserializeFMUState`: checks the buffer (format, version, length, model, checksum,
/// phase, model payload, restored parameters) and creates a state (or overwrites
/// `*FMUState` if non-NULL).
///
/// # Safety
/// See the module documentation.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    serialized: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    unsafe {
        call::<M>(c, F, masks::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail(F, "argument FMUState must not be NULL");
            }
            if size == 0 {
                return inst.fail(F, "the serialized state is empty");
            }
            let buf = try_status!(slice(inst, F, "serializedState", serialized, size));
            let (env, payload) = match fmi2_slave::state::decode(&inst.token, buf) {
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
                *state = Box::into_raw(Box::new(snap)) as fmi3FMUState;
            } else {
                *try_status!(snapshot_ref::<M>(inst, F, *state)) = snap
            }
            Status::Ok
        })
    }
}

// ------------------------------------------------------------------------------------------
// Co-Simulation
// ------------------------------------------------------------------------------------------

/// `fmi3GetOutputDerivatives` (orders `1..=maxOutputDerivativeOrder`, Float64 outputs).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_output_derivatives<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    order: *const fmi3Int32,
    value: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetOutputDerivatives";
    unsafe {
        call::<M>(c, F, masks::GET_OUTPUT_DERIVATIVES, |inst| {
            let max = inst.max_output_derivative_order;
            if max == 0 {
                return inst.fail(F, "not supported (maxOutputDerivativeOrder is 0)");
            }
            try_status!(check_n_values(inst, F, nvr, n_values));
            let vrs = try_status!(slice(inst, F, "valueReferences", vr, nvr));
            let orders = try_status!(slice(inst, F, "orders", order, nvr));
            let out = try_status!(slice_mut(inst, F, "values", value, nvr));
            for i in 0..nvr {
                let v = match lookup(&inst.table, F, vrs[i], VarType::Real) {
                    Ok(v) => v,
                    Err(msg) => return inst.fail_msg(&msg),
                };
                if v.causality != Causality::Output {
                    return inst.fail(F, &format!("'{}' (vr {}) is not an output", v.name, v.vr));
                }
                if orders[i] < 1 || i64::from(orders[i]) > i64::from(max) {
                    return inst.fail(
                        F,
                        &format!("order {} for '{}' is outside 1..={max}", orders[i], v.name),
                    );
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

/// The output arguments of `fmi3DoStep`.
struct StepOutputs {
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
}

impl StepOutputs {
    /// Writes all four (the pointers were checked for NULL).
    unsafe fn write(&self, terminate: bool, last_successful_time: f64) {
        // SAFETY: checked non-NULL by the caller; the importer owns the storage.
        unsafe {
            *self.event_handling_needed = FMI3_FALSE;
            *self.early_return = FMI3_FALSE;
            *self.terminate_simulation = if terminate { FMI3_TRUE } else { FMI3_FALSE };
            *self.last_successful_time = last_successful_time;
        }
    }
}

/// `fmi3DoStep` (synchronous, never returns early). Checks `h > 0`, finite arguments, that
/// `currentCommunicationPoint` matches the FMU's time (relative tolerance 1e-9) and that the
/// step does not pass a defined stop time. Outputs: `eventHandlingNeeded = false` (no Event
/// Mode), `earlyReturn = false`, `terminateSimulation` = the model asked to stop,
/// `lastSuccessfulTime` = the time the FMU is at when the call returns.
///
/// A model's termination request completes the step with its own status and
/// `terminateSimulation = true` (FMI 2.0 reports it with `fmi2Discard`); a further
/// `fmi3DoStep` is refused, the importer must call `fmi3Terminate`.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    let t = current_communication_point;
    let h = communication_step_size;
    let outs = StepOutputs {
        event_handling_needed,
        terminate_simulation,
        early_return,
        last_successful_time,
    };
    unsafe {
        call::<M>(c, F, masks::DO_STEP, |inst| {
            for (p, name) in [
                (outs.event_handling_needed.is_null(), "eventHandlingNeeded"),
                (outs.terminate_simulation.is_null(), "terminateSimulation"),
                (outs.early_return.is_null(), "earlyReturn"),
                (outs.last_successful_time.is_null(), "lastSuccessfulTime"),
            ] {
                if p {
                    return inst.fail(F, &format!("argument {name} must not be NULL"));
                }
            }
            outs.write(inst.terminate_requested, inst.time);
            if inst.terminate_requested {
                return inst.fail(
                    F,
                    &format!(
                        "the model requested termination at t = {}; call fmi3Terminate",
                        fmt_num(inst.time)
                    ),
                );
            }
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
                        "currentCommunicationPoint {t} does not match the FMU time {} (use fmi3SetFMUState to go back)",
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
                inst.phase = Phase::StepDiscarded;
                return Status::Discard;
            }
            let mut ctx = Context::new(&inst.logger, inst.info.resource_dir.as_deref());
            let r = inst.model.do_step(t, h, &mut ctx);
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
                        return inst.fail(
                            F,
                            &format!(
                                "after the step to t = {}: {why}; the instance is in the Error state (restore a saved FMU state or reset)",
                                fmt_num(t + h)
                            ),
                        );
                    }
                    if terminate {
                        inst.terminate_requested = true;
                        inst.logger.log(
                            Status::Ok,
                            LogCategory::Events,
                            &format!(
                                "{F}: the model requests termination at t = {}",
                                fmt_num(t + h)
                            ),
                        );
                    }
                    outs.write(terminate, inst.time);
                    status
                }
                Status::Discard => {
                    inst.time = t;
                    inst.terminate_requested = terminate;
                    inst.phase = Phase::StepDiscarded;
                    outs.write(terminate, t);
                    status
                }
                _ => status,
            }
        })
    }
}

// ------------------------------------------------------------------------------------------
// Functions of other interface types and capabilities this FMU does not declare
// ------------------------------------------------------------------------------------------

/// An entry point of Model Exchange, Scheduled Execution, Event Mode, Configuration Mode,
/// clocks, dependencies or partial derivatives: this FMU declares none of them, so the call
/// is logged and returns `fmi3Error` (the instance enters the Error state, as after any
/// error). A NULL or unknown instance gives `fmi3Error` without a message.
///
/// # Safety
/// See the module documentation.
pub unsafe fn unsupported<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    why: &'static str,
) -> fmi3Status {
    unsafe {
        call::<M>(c, func, masks::ANY, |inst| {
            inst.fail(func, &format!("not supported: {why}"))
        })
    }
}

/// `fmi3EnterStepMode`: only legal after Event Mode, which this FMU never enters
/// (`hasEventMode="false"`; `fmi3ExitInitializationMode` already enters Step Mode), so it
/// always reports an illegal call sequence.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        call::<M>(c, "fmi3EnterStepMode", masks::ENTER_STEP_MODE, |_| {
            Status::Ok
        })
    }
}
