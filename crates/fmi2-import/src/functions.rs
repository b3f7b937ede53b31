//! The FMI 2.0 Common + Co-Simulation function table, declared once from
//! `fmi2FunctionTypes.h` and resolved from a shared library.

use std::ffi::{c_char, c_int, CStr};
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::types::{CallbackFunctions, Component, FmuState, Status, Str, Vr};

fn open(path: &Path) -> Result<Library, libloading::Error> {
    // SAFETY: loading an FMU binary runs its initialisers; that is what importing an FMU
    // means, and the FMU is trusted to that extent.
    unsafe { Library::new(path) }
}

fn helper_string(lib: &Library, name: &str) -> Option<String> {
    let sym = format!("{name}\0");
    // SAFETY: the helper takes no arguments and returns a NUL-terminated string owned by
    // the library (or NULL).
    unsafe {
        let f = lib
            .get::<unsafe extern "C" fn() -> *const c_char>(sym.as_bytes())
            .ok()?;
        let p = f();
        if p.is_null() {
            return None;
        }
        Some(CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

macro_rules! function_table {
    (required { $($r:ident : $rt:ty),* $(,)? } optional { $($o:ident : $ot:ty),* $(,)? }) => {
        /// The functions a co-simulation master resolves: those it cannot run without are
        /// plain fields, the rest (state, derivatives, status queries, ...) are `Option`s,
        /// `None` when the binary does not export them. The library stays loaded as long
        /// as this value lives.
        pub struct Api {
            lib: Library,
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
                let lib = open(path).map_err(|e| e.to_string())?;
                $(
                    // SAFETY: the symbol has the signature of the FMI 2.0 headers.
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
                Ok(Api { lib, path: path.to_owned(), $($r,)* $($o,)* })
            }

            /// `fmi2GetVersion()` as text (empty if it returned NULL).
            pub fn version(&self) -> String {
                // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
                unsafe {
                    let p = (self.fmi2GetVersion)();
                    if p.is_null() {
                        String::new()
                    } else {
                        CStr::from_ptr(p).to_string_lossy().into_owned()
                    }
                }
            }

            /// Calls a non-FMI helper `const char* name(void)` exported by the binary, if
            /// present.
            pub fn helper_string(&self, name: &str) -> Option<String> {
                helper_string(&self.lib, name)
            }
        }

        /// Every FMI 2.0 Common + Co-Simulation function, all required: what a test of an
        /// exported ABI loads. The library stays loaded as long as this value lives.
        pub struct Complete {
            lib: Library,
            /// Path of the loaded library.
            pub path: PathBuf,
            $(
                #[doc = concat!("`", stringify!($r), "`")]
                pub $r: $rt,
            )*
            $(
                #[doc = concat!("`", stringify!($o), "`")]
                pub $o: $ot,
            )*
        }

        impl Complete {
            /// Loads the library and resolves all 34 functions (fails naming the first one
            /// missing).
            pub fn load(path: &Path) -> Result<Complete, String> {
                let lib = open(path).map_err(|e| format!("{}: {e}", path.display()))?;
                $(
                    // SAFETY: the symbol has the signature of the FMI 2.0 headers.
                    let $r: $rt = unsafe {
                        *lib.get::<$rt>(concat!(stringify!($r), "\0").as_bytes())
                            .map_err(|e| format!("missing symbol {}: {e}", stringify!($r)))?
                    };
                )*
                $(
                    // SAFETY: as above.
                    let $o: $ot = unsafe {
                        *lib.get::<$ot>(concat!(stringify!($o), "\0").as_bytes())
                            .map_err(|e| format!("missing symbol {}: {e}", stringify!($o)))?
                    };
                )*
                Ok(Complete { lib, path: path.to_owned(), $($r,)* $($o,)* })
            }

            /// Calls a non-FMI helper `const char* name(void)` exported by the binary (e.g.
            /// `fmi2slave_model_description`), if present.
            pub fn helper_string(&self, name: &str) -> Option<String> {
                helper_string(&self.lib, name)
            }
        }

        /// Names of the functions [`Complete::load`] resolves.
        pub const COMPLETE_FUNCTION_NAMES: &[&str] = &[$(stringify!($r),)* $(stringify!($o)),*];
    };
}

function_table! {
    required {
        fmi2GetVersion: unsafe extern "C" fn() -> Str,
        fmi2Instantiate: unsafe extern "C" fn(Str, c_int, Str, Str, *const CallbackFunctions, c_int, c_int) -> Component,
        fmi2FreeInstance: unsafe extern "C" fn(Component),
        fmi2SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
        fmi2EnterInitializationMode: unsafe extern "C" fn(Component) -> Status,
        fmi2ExitInitializationMode: unsafe extern "C" fn(Component) -> Status,
        fmi2Terminate: unsafe extern "C" fn(Component) -> Status,
        fmi2GetReal: unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> Status,
        fmi2GetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
        fmi2GetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
        fmi2GetString: unsafe extern "C" fn(Component, *const Vr, usize, *mut Str) -> Status,
        fmi2SetReal: unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> Status,
        fmi2SetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
        fmi2SetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
        fmi2SetString: unsafe extern "C" fn(Component, *const Vr, usize, *const Str) -> Status,
        fmi2DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
    }
    optional {
        fmi2GetTypesPlatform: unsafe extern "C" fn() -> Str,
        fmi2SetDebugLogging: unsafe extern "C" fn(Component, c_int, usize, *const Str) -> Status,
        fmi2Reset: unsafe extern "C" fn(Component) -> Status,
        fmi2GetFMUstate: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
        fmi2SetFMUstate: unsafe extern "C" fn(Component, FmuState) -> Status,
        fmi2FreeFMUstate: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
        fmi2SerializedFMUstateSize: unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status,
        fmi2SerializeFMUstate: unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> Status,
        fmi2DeSerializeFMUstate: unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> Status,
        fmi2GetDirectionalDerivative: unsafe extern "C" fn(Component, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> Status,
        fmi2SetRealInputDerivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *const f64) -> Status,
        fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *mut f64) -> Status,
        fmi2CancelStep: unsafe extern "C" fn(Component) -> Status,
        fmi2GetStatus: unsafe extern "C" fn(Component, c_int, *mut Status) -> Status,
        fmi2GetRealStatus: unsafe extern "C" fn(Component, c_int, *mut f64) -> Status,
        fmi2GetIntegerStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
        fmi2GetBooleanStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
        fmi2GetStringStatus: unsafe extern "C" fn(Component, c_int, *mut Str) -> Status,
    }
}
