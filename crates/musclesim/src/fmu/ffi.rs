//! The C API of FMI 2.0 (`fmi2FunctionTypes.h`), resolved from a binary with `libloading`.
#![allow(non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::Path;

use libloading::Library;

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Vr = c_uint;
pub type RawStatus = c_int;
pub type S = *const c_char;

/// `fmi2CallbackLogger`.
pub type Logger = unsafe extern "C" fn(*mut c_void, S, c_int, S, S, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

unsafe extern "C" {
    /// The variadic logger compiled from `logger.c`.
    pub fn musclesim_fmi2_logger(
        env: *mut c_void,
        instance: S,
        status: c_int,
        category: S,
        format: S,
        ...
    );
}

/// `calloc`-backed memory callbacks (FMI 2.0 requires them to be non-NULL).
pub unsafe extern "C" fn alloc_memory(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain libc calloc.
    unsafe { libc_calloc(n, size) }
}
/// Counterpart of [`alloc_memory`].
pub unsafe extern "C" fn free_memory(p: *mut c_void) {
    // SAFETY: p came from calloc or is NULL.
    unsafe { libc_free(p) }
}
unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

macro_rules! api {
    (required { $($r:ident : $rt:ty),* $(,)? } optional { $($o:ident : $ot:ty),* $(,)? }) => {
        /// Resolved FMI functions. The library stays loaded as long as this value lives.
        pub struct Api {
            _lib: Library,
            $(pub $r: $rt,)*
            $(pub $o: Option<$ot>,)*
        }
        impl Api {
            pub fn load(path: &Path) -> Result<Api, String> {
                // SAFETY: loading an FMU binary runs its initialisers; that is what
                // importing an FMU means, and the FMU is trusted to that extent.
                let lib = unsafe { Library::new(path) }.map_err(|e| e.to_string())?;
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
                Ok(Api { _lib: lib, $($r,)* $($o,)* })
            }
        }
    };
}

api! {
    required {
        fmi2GetVersion: unsafe extern "C" fn() -> S,
        fmi2Instantiate: unsafe extern "C" fn(S, c_int, S, S, *const CallbackFunctions, c_int, c_int) -> Component,
        fmi2FreeInstance: unsafe extern "C" fn(Component),
        fmi2SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> RawStatus,
        fmi2EnterInitializationMode: unsafe extern "C" fn(Component) -> RawStatus,
        fmi2ExitInitializationMode: unsafe extern "C" fn(Component) -> RawStatus,
        fmi2Terminate: unsafe extern "C" fn(Component) -> RawStatus,
        fmi2GetReal: unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> RawStatus,
        fmi2GetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> RawStatus,
        fmi2GetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> RawStatus,
        fmi2GetString: unsafe extern "C" fn(Component, *const Vr, usize, *mut S) -> RawStatus,
        fmi2SetReal: unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> RawStatus,
        fmi2SetInteger: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> RawStatus,
        fmi2SetBoolean: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> RawStatus,
        fmi2SetString: unsafe extern "C" fn(Component, *const Vr, usize, *const S) -> RawStatus,
        fmi2DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> RawStatus,
    }
    optional {
        fmi2GetFMUstate: unsafe extern "C" fn(Component, *mut FmuState) -> RawStatus,
        fmi2SetFMUstate: unsafe extern "C" fn(Component, FmuState) -> RawStatus,
        fmi2FreeFMUstate: unsafe extern "C" fn(Component, *mut FmuState) -> RawStatus,
        fmi2SetRealInputDerivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *const f64) -> RawStatus,
        fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *mut f64) -> RawStatus,
        fmi2GetBooleanStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> RawStatus,
    }
}
