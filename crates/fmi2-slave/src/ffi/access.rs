//! Getters and setters: `fmi2Get/SetReal/Integer/Boolean/String`, with the glue's checks of value references, base types, causality/variability rules and declared ranges.
//!
//! # Safety
//! See the [`crate::ffi`] module documentation.

use super::*;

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
pub(super) fn check_restored<M: Model>(table: &VarTable, model: &mut M) -> Result<(), String> {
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
