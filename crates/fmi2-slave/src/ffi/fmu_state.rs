//! FMU state: get, set, free, serialize and deserialize (`fmi2GetFMUstate` ... `fmi2DeSerializeFMUstate`), and `fmi2GetDirectionalDerivative`.
//!
//! # Safety
//! See the [`crate::ffi`] module documentation.

use super::access::check_restored;
use super::*;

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
