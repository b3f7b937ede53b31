//! Importing FMI 2.0 binaries, shared by the co-simulation master and the test kit.
//!
//! - [`types`]: the C types of `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` an importer
//!   passes (component, state, value reference, status, callback functions).
//! - [`functions`]: the function table, resolved from a shared library with `libloading`:
//!   [`Api`] (what a master needs, optional functions may be absent) and [`Complete`] (every
//!   Common + Co-Simulation function, for checking an exported ABI).
//! - [`logger`]: a real variadic `fmi2CallbackLogger`, compiled from C by the build script,
//!   that formats with `vsnprintf` and forwards the text to a Rust sink; and `calloc`/`free`
//!   memory callbacks.
//!
//! The declarations are written from the standard headers, independently of the
//! `fmi2-slave` export crate, so that loading a binary through them checks its ABI rather
//! than assumes it. An importer of another FMI version is a sibling crate with its own
//! table; nothing here is specific to one master.
#![allow(non_snake_case)]

pub mod functions;
pub mod logger;
pub mod types;

pub use functions::{Api, Complete, COMPLETE_FUNCTION_NAMES};
pub use logger::{alloc_memory, fmi2_import_logger, free_memory, LogSink, LoggerEnv};
pub use types::*;
