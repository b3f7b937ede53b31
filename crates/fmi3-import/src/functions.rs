//! The FMI 3.0 Common + Co-Simulation functions a master calls, declared once from
//! `fmi3FunctionTypes.h` and resolved from a shared library.

use std::ffi::{c_char, CStr};
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::types::{
    Boolean, FmuState, Instance, InstanceEnvironment, IntermediateUpdate, LogMessage, Status, Str,
    Vr,
};

/// `fmi3Get<Type>(instance, vrs, nvr, values, nValues)`.
pub type Get<T> = unsafe extern "C" fn(Instance, *const Vr, usize, *mut T, usize) -> Status;
/// `fmi3Set<Type>(instance, vrs, nvr, values, nValues)`.
pub type Set<T> = unsafe extern "C" fn(Instance, *const Vr, usize, *const T, usize) -> Status;
/// A function of the instance alone (`fmi3Terminate`, `fmi3ExitInitializationMode`, ...).
pub type Unary = unsafe extern "C" fn(Instance) -> Status;

macro_rules! function_table {
    (required { $($r:ident : $rt:ty),* $(,)? } optional { $($o:ident : $ot:ty),* $(,)? }) => {
        /// The functions a co-simulation master resolves: those it cannot run without are
        /// plain fields, the rest (FMU state, output derivatives) are `Option`s, `None` when
        /// the binary does not export them. The library stays loaded as long as this value
        /// lives.
        pub struct Api {
            _lib: Library,
            /// Path of the loaded library.
            pub path: PathBuf,
            $(
                #[doc = concat!("`", stringify!($r), "`")]
                pub $r: $rt,
            )*
            $(
                #[doc = concat!("`", stringify!($o), "`, if exported")]
                pub $o: Option<$ot>,
            )*
        }

        impl Api {
            /// Loads the library; fails with the loader's message, or naming the first
            /// required function it does not export.
            pub fn load(path: &Path) -> Result<Api, String> {
                // SAFETY: loading an FMU binary runs its initialisers; that is what
                // importing an FMU means, and the FMU is trusted to that extent.
                let lib = unsafe { Library::new(path) }.map_err(|e| e.to_string())?;
                $(
                    // SAFETY: the symbol has the signature of the FMI 3.0 headers.
                    let $r: $rt = unsafe {
                        *lib.get::<$rt>(concat!(stringify!($r), "\0").as_bytes())
                            .map_err(|_| format!("the binary does not export {}", stringify!($r)))?
                    };
                )*
                $(
                    // SAFETY: as above; optional functions may be absent.
                    let $o: Option<$ot> = unsafe {
                        lib.get::<$ot>(concat!(stringify!($o), "\0").as_bytes()).ok().map(|s| *s)
                    };
                )*
                Ok(Api { _lib: lib, path: path.to_owned(), $($r,)* $($o,)* })
            }

            /// `fmi3GetVersion()` as text (empty if it returned NULL).
            pub fn version(&self) -> String {
                // SAFETY: fmi3GetVersion takes no arguments and returns a static string.
                unsafe {
                    let p = (self.fmi3GetVersion)();
                    if p.is_null() {
                        String::new()
                    } else {
                        CStr::from_ptr(p).to_string_lossy().into_owned()
                    }
                }
            }
        }
    };
}

function_table! {
    required {
        fmi3GetVersion: unsafe extern "C" fn() -> *const c_char,
        fmi3SetDebugLogging: unsafe extern "C" fn(Instance, Boolean, usize, *const Str) -> Status,
        fmi3InstantiateCoSimulation: unsafe extern "C" fn(
            Str,                        // instanceName
            Str,                        // instantiationToken
            Str,                        // resourcePath
            Boolean,                    // visible
            Boolean,                    // loggingOn
            Boolean,                    // eventModeUsed
            Boolean,                    // earlyReturnAllowed
            *const Vr,                  // requiredIntermediateVariables
            usize,                      // nRequiredIntermediateVariables
            InstanceEnvironment,        // instanceEnvironment
            Option<LogMessage>,         // logMessage
            Option<IntermediateUpdate>, // intermediateUpdate
        ) -> Instance,
        fmi3FreeInstance: unsafe extern "C" fn(Instance),
        fmi3EnterInitializationMode: unsafe extern "C" fn(Instance, Boolean, f64, f64, Boolean, f64) -> Status,
        fmi3ExitInitializationMode: Unary,
        fmi3Terminate: Unary,
        fmi3Reset: Unary,
        fmi3GetFloat64: Get<f64>,
        fmi3SetFloat64: Set<f64>,
        fmi3GetInt32: Get<i32>,
        fmi3SetInt32: Set<i32>,
        fmi3GetInt64: Get<i64>,
        fmi3SetInt64: Set<i64>,
        fmi3GetBoolean: Get<Boolean>,
        fmi3SetBoolean: Set<Boolean>,
        fmi3GetString: Get<Str>,
        fmi3SetString: Set<Str>,
        fmi3DoStep: unsafe extern "C" fn(
            Instance,
            f64,          // currentCommunicationPoint
            f64,          // communicationStepSize
            Boolean,      // noSetFMUStatePriorToCurrentPoint
            *mut Boolean, // eventHandlingNeeded
            *mut Boolean, // terminateSimulation
            *mut Boolean, // earlyReturn
            *mut f64,     // lastSuccessfulTime
        ) -> Status,
    }
    optional {
        fmi3GetFMUState: unsafe extern "C" fn(Instance, *mut FmuState) -> Status,
        fmi3SetFMUState: unsafe extern "C" fn(Instance, FmuState) -> Status,
        fmi3FreeFMUState: unsafe extern "C" fn(Instance, *mut FmuState) -> Status,
        fmi3SerializedFMUStateSize: unsafe extern "C" fn(Instance, FmuState, *mut usize) -> Status,
        fmi3SerializeFMUState: unsafe extern "C" fn(Instance, FmuState, *mut u8, usize) -> Status,
        fmi3DeserializeFMUState: unsafe extern "C" fn(Instance, *const u8, usize, *mut FmuState) -> Status,
        fmi3GetOutputDerivatives: unsafe extern "C" fn(Instance, *const Vr, usize, *const i32, *mut f64, usize) -> Status,
    }
}
