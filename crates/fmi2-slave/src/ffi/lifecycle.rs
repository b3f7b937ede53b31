//! Inquire platform and version; creation, destruction, experiment setup, initialization, termination and reset.
//!
//! # Safety
//! See the [`crate::ffi`] module documentation.

use super::*;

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
