//! Co-Simulation: input and output derivatives, `fmi2DoStep`, `fmi2CancelStep` and the status queries.
//!
//! # Safety
//! See the [`crate::ffi`] module documentation.

use super::*;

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
