//! Generic FMI 2.0 Co-Simulation export glue (no physics).
//!
//! A model implements [`Model`] (a variable table plus get/set/step/state functions); the
//! [`export_fmi2!`] macro then emits the 34 C entry points of the FMI 2.0 Common and
//! Co-Simulation API in the `cdylib`. The glue owns:
//!
//! - the state machine of the standard (illegal call sequences are logged and return
//!   `fmi2Error`; after `fmi2Error` only the functions the standard allows in the error state
//!   work; after `fmi2Fatal` only `fmi2FreeInstance`/`fmi2FreeFMUstate`);
//! - argument checks: NULL pointers, unknown value references, base types, causality /
//!   variability rules per state, NaN/inf and min/max of every value set;
//! - logging through the master's variadic logger (always `"%s"` + message), filtered by the
//!   log categories of [`log::LogCategory`], with status escalation;
//! - panics: every entry point catches them; a panic becomes `fmi2Fatal` and a message;
//! - FMU states: snapshots (`Clone` of the model) and a versioned, checked byte format
//!   ([`state`]);
//! - `modelDescription.xml`, the GUID and `documentation/index.html` ([`xml`]).
//!
//! See `docs/fmi.md` in the repository for the design and how to add a model.

#![warn(missing_docs)]

pub mod ffi;
pub mod instance;
pub mod log;
pub mod model;
pub mod num;
pub mod payload;
pub mod state;
pub mod types;
pub mod uri;
pub mod variables;
pub mod xml;

pub use model::{
    Context, DefaultExperiment, InstanceInfo, Model, ModelError, ModelInfo, ModelResult,
};
pub use num::fmt_num;
pub use types::Status;
pub use variables::{Causality, Initial, Value, VarTable, VarType, Variability, Variable};
pub use xml::{documentation_html, guid, model_description};

/// Exports the 34 FMI 2.0 Common + Co-Simulation functions (unprefixed, as a binary FMU
/// needs them) for the model type `$model`, plus two helper symbols used by the packaging
/// tool: `fmi2slave_model_description` and `fmi2slave_documentation_html` (each returns a
/// NUL-terminated string owned by the library).
///
/// Use it once per `cdylib`: `fmi2_slave::export_fmi2!(MyModel);`
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use ::std::ffi::c_char;
            use $crate::types::*;
            type M = $model;

            /// FMI 2.0 `fmi2GetTypesPlatform`.
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                $crate::ffi::get_types_platform()
            }
            /// FMI 2.0 `fmi2GetVersion`.
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                $crate::ffi::get_version()
            }
            /// FMI 2.0 `fmi2SetDebugLogging`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                logging_on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_debug_logging::<M>(c, logging_on, n, categories) }
            }
            /// FMI 2.0 `fmi2Instantiate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    $crate::ffi::instantiate::<M>(
                        instance_name,
                        fmu_type,
                        guid,
                        resource_location,
                        functions,
                        visible,
                        logging_on,
                    )
                }
            }
            /// FMI 2.0 `fmi2FreeInstance`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { $crate::ffi::free_instance::<M>(c) }
            }
            /// FMI 2.0 `fmi2SetupExperiment`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start_time: fmi2Real,
                stop_time_defined: fmi2Boolean,
                stop_time: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    $crate::ffi::setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }
            /// FMI 2.0 `fmi2EnterInitializationMode`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { $crate::ffi::enter_initialization_mode::<M>(c) }
            }
            /// FMI 2.0 `fmi2ExitInitializationMode`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { $crate::ffi::exit_initialization_mode::<M>(c) }
            }
            /// FMI 2.0 `fmi2Terminate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { $crate::ffi::terminate::<M>(c) }
            }
            /// FMI 2.0 `fmi2Reset`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { $crate::ffi::reset::<M>(c) }
            }
            /// FMI 2.0 `fmi2GetReal`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_real::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2GetInteger`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2GetBoolean`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_boolean::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2GetString`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_string::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2SetReal`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_real::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2SetInteger`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2SetBoolean`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_boolean::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2SetString`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_string::<M>(c, vr, nvr, value) }
            }
            /// FMI 2.0 `fmi2GetFMUstate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_fmu_state::<M>(c, state) }
            }
            /// FMI 2.0 `fmi2SetFMUstate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_fmu_state::<M>(c, state) }
            }
            /// FMI 2.0 `fmi2FreeFMUstate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { $crate::ffi::free_fmu_state::<M>(c, state) }
            }
            /// FMI 2.0 `fmi2SerializedFMUstateSize`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { $crate::ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            /// FMI 2.0 `fmi2SerializeFMUstate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                serialized: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { $crate::ffi::serialize_fmu_state::<M>(c, state, serialized, size) }
            }
            /// FMI 2.0 `fmi2DeSerializeFMUstate`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serialized: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { $crate::ffi::deserialize_fmu_state::<M>(c, serialized, size, state) }
            }
            /// FMI 2.0 `fmi2GetDirectionalDerivative`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                v_unknown: *const fmi2ValueReference,
                n_unknown: usize,
                v_known: *const fmi2ValueReference,
                n_known: usize,
                dv_known: *const fmi2Real,
                dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    $crate::ffi::get_directional_derivative::<M>(
                        c, v_unknown, n_unknown, v_known, n_known, dv_known, dv_unknown,
                    )
                }
            }
            /// FMI 2.0 `fmi2SetRealInputDerivatives`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { $crate::ffi::set_real_input_derivatives::<M>(c, vr, nvr, order, value) }
            }
            /// FMI 2.0 `fmi2GetRealOutputDerivatives`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_real_output_derivatives::<M>(c, vr, nvr, order, value) }
            }
            /// FMI 2.0 `fmi2DoStep`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                current_communication_point: fmi2Real,
                communication_step_size: fmi2Real,
                no_set_fmu_state_prior_to_current_point: fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    $crate::ffi::do_step::<M>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior_to_current_point,
                    )
                }
            }
            /// FMI 2.0 `fmi2CancelStep`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { $crate::ffi::cancel_step::<M>(c) }
            }
            /// FMI 2.0 `fmi2GetStatus`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_status::<M>(c, kind, value) }
            }
            /// FMI 2.0 `fmi2GetRealStatus`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_real_status::<M>(c, kind, value) }
            }
            /// FMI 2.0 `fmi2GetIntegerStatus`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_integer_status::<M>(c, kind, value) }
            }
            /// FMI 2.0 `fmi2GetBooleanStatus`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_boolean_status::<M>(c, kind, value) }
            }
            /// FMI 2.0 `fmi2GetStringStatus`.
            ///
            /// # Safety
            /// FMI 2.0 C API contract.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { $crate::ffi::get_string_status::<M>(c, kind, value) }
            }

            /// Packaging helper (not part of FMI): the generated `modelDescription.xml`.
            #[no_mangle]
            pub extern "C" fn fmi2slave_model_description() -> *const c_char {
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
            /// Packaging helper (not part of FMI): the generated `documentation/index.html`.
            #[no_mangle]
            pub extern "C" fn fmi2slave_documentation_html() -> *const c_char {
                static HTML: ::std::sync::OnceLock<::std::ffi::CString> =
                    ::std::sync::OnceLock::new();
                HTML.get_or_init(|| {
                    let text = ::std::panic::catch_unwind(|| $crate::documentation_html::<M>())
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
