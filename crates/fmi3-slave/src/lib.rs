//! Generic FMI 3.0 Co-Simulation export glue (no physics) over the model trait of
//! [`fmi2_slave`]: a model implements [`fmi2_slave::Model`] once and is exported as FMI 2.0
//! ([`fmi2_slave::export_fmi2!`]) and FMI 3.0 ([`export_fmi3!`]) from the same library.
//!
//! The glue owns, as its FMI 2.0 sibling does:
//!
//! - the FMI 3.0 Co-Simulation state machine without Event Mode (Instantiated,
//!   Initialization Mode, Step Mode, Step Discarded, Terminated, Error, Fatal; [`instance`]);
//!   illegal call sequences are logged and return `fmi3Error`;
//! - argument checks: NULL pointers, unknown value references, base types (FMI 2.0 Real is
//!   Float64, Integer is Int32), `nValues`, causality / variability rules per state, NaN/inf
//!   and min/max of every value set;
//! - logging through `fmi3LogMessageCallback`, filtered by the same log categories;
//! - panics: every entry point catches them; a panic becomes `fmi3Fatal` and a message;
//! - FMU states: snapshots (`Clone` of the model) and the versioned, checked byte format of
//!   [`fmi2_slave::state`], keyed to the instantiation token;
//! - the FMI 3.0 `modelDescription.xml` ([`xml`]).
//!
//! See `docs/fmi.md` in the repository for the differences between the two exports.

#![warn(missing_docs)]

pub mod ffi;
pub mod instance;
pub mod types;
pub mod xml;

pub use xml::{instantiation_token, model_description};

/// The names of all C functions [`export_fmi3!`] emits: the whole FMI 3.0 API (Co-Simulation
/// implemented; Model Exchange, Scheduled Execution, Event Mode, clocks, Configuration Mode,
/// dependencies and partial derivatives as stubs that log and return `fmi3Error`).
pub const EXPORTED_FUNCTIONS: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetInt32",
    "fmi3SetInt32",
    "fmi3GetBoolean",
    "fmi3SetBoolean",
    "fmi3GetString",
    "fmi3SetString",
    "fmi3GetFloat32",
    "fmi3SetFloat32",
    "fmi3GetInt8",
    "fmi3SetInt8",
    "fmi3GetUInt8",
    "fmi3SetUInt8",
    "fmi3GetInt16",
    "fmi3SetInt16",
    "fmi3GetUInt16",
    "fmi3SetUInt16",
    "fmi3GetUInt32",
    "fmi3SetUInt32",
    "fmi3GetInt64",
    "fmi3SetInt64",
    "fmi3GetUInt64",
    "fmi3SetUInt64",
    "fmi3GetBinary",
    "fmi3SetBinary",
    "fmi3GetClock",
    "fmi3SetClock",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3EnterStepMode",
    "fmi3EnterEventMode",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3ActivateModelPartition",
];

/// Exports every function of the FMI 3.0 API (unprefixed, as a binary FMU needs them) for
/// the model type `$model`, plus the packaging helper symbol `fmi3slave_model_description`
/// (returns the FMI 3.0 `modelDescription.xml` as a NUL-terminated string owned by the
/// library). The symbol names do not collide with the FMI 2.0 ones, so one `cdylib` can use
/// both macros:
///
/// ```ignore
/// fmi2_slave::export_fmi2!(MyModel);
/// fmi3_slave::export_fmi3!(MyModel);
/// ```
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use ::std::ffi::c_char;
            use $crate::types::*;
            type M = $model;

            /// FMI 3.0 `fmi3GetVersion`.
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion(

            ) -> *const c_char {
                $crate::ffi::get_version()
            }
            /// FMI 3.0 `fmi3SetDebugLogging`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                logging_on: fmi3Boolean,
                n: usize,
                categories: *const fmi3String
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_debug_logging::<M>(c, logging_on, n, categories) }
            }
            /// FMI 3.0 `fmi3InstantiateModelExchange`: not supported (returns NULL).
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instance_name: fmi3String,
                _token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback
            ) -> fmi3Instance {
                unsafe { $crate::ffi::instantiate_unsupported("fmi3InstantiateModelExchange", instance_name, env, log_message) }
            }
            /// FMI 3.0 `fmi3InstantiateCoSimulation`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instance_name: fmi3String,
                token: fmi3String,
                resource_path: fmi3String,
                visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required: *const fmi3ValueReference,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                intermediate_update: fmi3IntermediateUpdateCallback
            ) -> fmi3Instance {
                unsafe {
                    $crate::ffi::instantiate_co_simulation::<M>(
                        instance_name, token, resource_path, visible, logging_on, event_mode_used,
                        early_return_allowed, required, n_required, env, log_message,
                        intermediate_update,
                    )
                }
            }
            /// FMI 3.0 `fmi3InstantiateScheduledExecution`: not supported (returns NULL).
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                instance_name: fmi3String,
                _token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback,
                _unlock: fmi3UnlockPreemptionCallback
            ) -> fmi3Instance {
                unsafe { $crate::ffi::instantiate_unsupported("fmi3InstantiateScheduledExecution", instance_name, env, log_message) }
            }
            /// FMI 3.0 `fmi3FreeInstance`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(
                c: fmi3Instance
            ) {
                unsafe { $crate::ffi::free_instance::<M>(c) }
            }
            /// FMI 3.0 `fmi3EnterInitializationMode`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                tolerance_defined: fmi3Boolean,
                tolerance: fmi3Float64,
                start_time: fmi3Float64,
                stop_time_defined: fmi3Boolean,
                stop_time: fmi3Float64
            ) -> fmi3Status {
                unsafe {
                    $crate::ffi::enter_initialization_mode::<M>(
                        c, tolerance_defined, tolerance, start_time, stop_time_defined, stop_time,
                    )
                }
            }
            /// FMI 3.0 `fmi3ExitInitializationMode`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::exit_initialization_mode::<M>(c) }
            }
            /// FMI 3.0 `fmi3Terminate`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::terminate::<M>(c) }
            }
            /// FMI 3.0 `fmi3Reset`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::reset::<M>(c) }
            }
            /// FMI 3.0 `fmi3GetFloat64`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Float64,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_float64::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3SetFloat64`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Float64,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_float64::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3GetInt32`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Int32,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_int32::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3SetInt32`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Int32,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_int32::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3GetBoolean`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Boolean,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_boolean::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3SetBoolean`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Boolean,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_boolean::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3GetString`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3String,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_string::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3SetString`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3String,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_string::<M>(c, vr, nvr, values, n_values) }
            }
            /// FMI 3.0 `fmi3GetFloat32`: the FMU has no Float32 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3Float32,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetFloat32", "Float32", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetFloat32`: the FMU has no Float32 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3Float32,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetFloat32", "Float32", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetInt8`: the FMU has no Int8 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3Int8,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetInt8", "Int8", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetInt8`: the FMU has no Int8 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3Int8,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetInt8", "Int8", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetUInt8`: the FMU has no UInt8 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3UInt8,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetUInt8", "UInt8", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetUInt8`: the FMU has no UInt8 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3UInt8,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetUInt8", "UInt8", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetInt16`: the FMU has no Int16 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3Int16,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetInt16", "Int16", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetInt16`: the FMU has no Int16 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3Int16,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetInt16", "Int16", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetUInt16`: the FMU has no UInt16 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3UInt16,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetUInt16", "UInt16", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetUInt16`: the FMU has no UInt16 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3UInt16,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetUInt16", "UInt16", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetUInt32`: the FMU has no UInt32 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3UInt32,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetUInt32", "UInt32", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetUInt32`: the FMU has no UInt32 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3UInt32,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetUInt32", "UInt32", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetInt64`: the FMU has no Int64 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3Int64,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetInt64", "Int64", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetInt64`: the FMU has no Int64 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3Int64,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetInt64", "Int64", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetUInt64`: the FMU has no UInt64 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3UInt64,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetUInt64", "UInt64", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetUInt64`: the FMU has no UInt64 variable; any value reference is an error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3UInt64,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetUInt64", "UInt64", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetBinary`: the FMU has no Binary variable.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                _values: *mut fmi3Binary,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetBinary", "Binary", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetBinary`: the FMU has no Binary variable.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                _values: *const fmi3Binary,
                _n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetBinary", "Binary", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetClock`: the FMU has no Clock variable.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *mut fmi3Clock
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3GetClock", "Clock", $crate::instance::masks::GET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3SetClock`: the FMU has no Clock variable.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _values: *const fmi3Clock
            ) -> fmi3Status {
                unsafe { $crate::ffi::absent_type::<M>(c, "fmi3SetClock", "Clock", $crate::instance::masks::SET, vr, nvr) }
            }
            /// FMI 3.0 `fmi3GetFMUState`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: fmi3Instance,
                state: *mut fmi3FMUState
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_fmu_state::<M>(c, state) }
            }
            /// FMI 3.0 `fmi3SetFMUState`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                c: fmi3Instance,
                state: fmi3FMUState
            ) -> fmi3Status {
                unsafe { $crate::ffi::set_fmu_state::<M>(c, state) }
            }
            /// FMI 3.0 `fmi3FreeFMUState`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: fmi3Instance,
                state: *mut fmi3FMUState
            ) -> fmi3Status {
                unsafe { $crate::ffi::free_fmu_state::<M>(c, state) }
            }
            /// FMI 3.0 `fmi3SerializedFMUStateSize`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                state: fmi3FMUState,
                size: *mut usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            /// FMI 3.0 `fmi3SerializeFMUState`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                state: fmi3FMUState,
                serialized: *mut fmi3Byte,
                size: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::serialize_fmu_state::<M>(c, state, serialized, size) }
            }
            /// FMI 3.0 `fmi3DeserializeFMUState`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                serialized: *const fmi3Byte,
                size: usize,
                state: *mut fmi3FMUState
            ) -> fmi3Status {
                unsafe { $crate::ffi::deserialize_fmu_state::<M>(c, serialized, size, state) }
            }
            /// FMI 3.0 `fmi3GetOutputDerivatives`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                orders: *const fmi3Int32,
                values: *mut fmi3Float64,
                n_values: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::get_output_derivatives::<M>(c, vr, nvr, orders, values, n_values) }
            }
            /// FMI 3.0 `fmi3DoStep`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                no_set_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64
            ) -> fmi3Status {
                unsafe {
                    $crate::ffi::do_step::<M>(
                        c, t, h, no_set_prior, event_handling_needed, terminate_simulation,
                        early_return, last_successful_time,
                    )
                }
            }
            /// FMI 3.0 `fmi3EnterStepMode`.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::enter_step_mode::<M>(c) }
            }
            /// FMI 3.0 `fmi3EnterEventMode`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3EnterEventMode", "this FMU has no Event Mode (hasEventMode=\"false\")") }
            }
            /// FMI 3.0 `fmi3EnterConfigurationMode`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3EnterConfigurationMode", "this FMU has no structural parameters that need Configuration Mode") }
            }
            /// FMI 3.0 `fmi3ExitConfigurationMode`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3ExitConfigurationMode", "this FMU has no structural parameters that need Configuration Mode") }
            }
            /// FMI 3.0 `fmi3GetNumberOfVariableDependencies`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                _vr: fmi3ValueReference,
                _n: *mut usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", "per-element dependencies are not provided (providesPerElementDependencies=\"false\")") }
            }
            /// FMI 3.0 `fmi3GetVariableDependencies`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetVariableDependencies", "per-element dependencies are not provided (providesPerElementDependencies=\"false\")") }
            }
            /// FMI 3.0 `fmi3GetDirectionalDerivative`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetDirectionalDerivative", "partial derivatives are not provided (providesDirectionalDerivatives/providesAdjointDerivatives are false)") }
            }
            /// FMI 3.0 `fmi3GetAdjointDerivative`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetAdjointDerivative", "partial derivatives are not provided (providesDirectionalDerivatives/providesAdjointDerivatives are false)") }
            }
            /// FMI 3.0 `fmi3GetIntervalDecimal`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetIntervalDecimal", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3GetIntervalFraction`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetIntervalFraction", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3GetShiftDecimal`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *mut fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetShiftDecimal", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3GetShiftFraction`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetShiftFraction", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3SetIntervalDecimal`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *const fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetIntervalDecimal", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3SetIntervalFraction`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetIntervalFraction", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3SetShiftDecimal`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *const fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetShiftDecimal", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3SetShiftFraction`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetShiftFraction", "this FMU has no clocks") }
            }
            /// FMI 3.0 `fmi3EvaluateDiscreteStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false") }
            }
            /// FMI 3.0 `fmi3UpdateDiscreteStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                _discrete_states_need_update: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean,
                _nominals_changed: *mut fmi3Boolean,
                _values_changed: *mut fmi3Boolean,
                _next_event_time_defined: *mut fmi3Boolean,
                _next_event_time: *mut fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3UpdateDiscreteStates", "this FMU has no Event Mode (hasEventMode=\"false\")") }
            }
            /// FMI 3.0 `fmi3EnterContinuousTimeMode`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
                c: fmi3Instance
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3EnterContinuousTimeMode", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3CompletedIntegratorStep`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                _no_set_prior: fmi3Boolean,
                _enter_event_mode: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3CompletedIntegratorStep", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3SetTime`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(
                c: fmi3Instance,
                _time: fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetTime", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3SetContinuousStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                _x: *const fmi3Float64,
                _nx: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3SetContinuousStates", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetContinuousStateDerivatives`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                _dx: *mut fmi3Float64,
                _nx: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetContinuousStateDerivatives", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetEventIndicators`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                _z: *mut fmi3Float64,
                _nz: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetEventIndicators", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetContinuousStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                _x: *mut fmi3Float64,
                _nx: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetContinuousStates", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetNominalsOfContinuousStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                _nominals: *mut fmi3Float64,
                _nx: usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetNominalsOfContinuousStates", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetNumberOfEventIndicators`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: fmi3Instance,
                _n: *mut usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetNumberOfEventIndicators", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3GetNumberOfContinuousStates`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: fmi3Instance,
                _n: *mut usize
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3GetNumberOfContinuousStates", "Model Exchange is not provided (Co-Simulation only)") }
            }
            /// FMI 3.0 `fmi3ActivateModelPartition`: not supported; logs the reason and returns fmi3Error.
            ///
            /// # Safety
            /// FMI 3.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _activation_time: fmi3Float64
            ) -> fmi3Status {
                unsafe { $crate::ffi::unsupported::<M>(c, "fmi3ActivateModelPartition", "Scheduled Execution is not provided (Co-Simulation only)") }
            }

            /// Packaging helper (not part of FMI): the generated FMI 3.0 `modelDescription.xml`.
            #[no_mangle]
            pub extern "C" fn fmi3slave_model_description() -> *const c_char {
                static XML: ::std::sync::OnceLock<::std::ffi::CString> =
                    ::std::sync::OnceLock::new();
                XML.get_or_init(|| {
                    let text = ::std::panic::catch_unwind(|| $crate::model_description::<M>())
                        .ok()
                        .and_then(|r| r.ok())
                        .unwrap_or_default();
                    ::std::ffi::CString::new(text).unwrap_or_default()
                })
                .as_ptr()
            }
        };
    };
}
