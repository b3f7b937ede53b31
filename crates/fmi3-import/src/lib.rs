//! Importing FMI 3.0 Co-Simulation binaries, beside `fmi2-import`.
//!
//! - [`types`]: the C types of `fmi3PlatformTypes.h` / `fmi3FunctionTypes.h` an importer
//!   passes (instance, state, value reference, status, the log-message callback).
//! - [`functions`]: the function table a Co-Simulation master calls, resolved from a shared
//!   library with `libloading` ([`Api`]).
//!
//! FMI 3.0 needs no C shim: its log-message callback takes a formatted string, not a
//! `printf` format and variadic arguments, so it is a plain `extern "C"` Rust function.
//! The declarations are written from the standard headers, independently of the
//! `fmi3-slave` export crate, so that loading a binary through them checks its ABI rather
//! than assumes it.
#![allow(non_snake_case)]

pub mod functions;
pub mod types;

pub use functions::Api;
pub use types::*;
