//! The variadic logger callback (compiled from `logger.c`) and the memory callbacks.

use std::ffi::{c_char, c_int, c_void};

/// The Rust side of the logger: `(ctx, instance, status, category, format, message)`, where
/// `message` is the formatted text and the other strings are the FMU's raw arguments (any
/// may be NULL).
pub type LogSink =
    extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);

/// What `componentEnvironment` must point to when [`fmi2_import_logger`] is the logger
/// (layout shared with `logger.c`). An importer may embed it as the first field of a larger
/// `#[repr(C)]` structure.
#[repr(C)]
#[derive(Debug)]
pub struct LoggerEnv {
    /// Receives every message.
    pub sink: LogSink,
    /// Passed to `sink` as its first argument.
    pub ctx: *const c_void,
}

unsafe extern "C" {
    /// `fmi2CallbackLogger` compiled from `logger.c`: formats with `vsnprintf` (up to 16 KiB)
    /// and calls the [`LoggerEnv`] sink that `env` points to (nothing if `env` is NULL).
    pub fn fmi2_import_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// `calloc`-backed `allocateMemory` (FMI 2.0 requires it to be non-NULL).
///
/// # Safety
/// As `calloc`.
pub unsafe extern "C" fn alloc_memory(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain libc calloc.
    unsafe { libc_calloc(n, size) }
}

/// Counterpart of [`alloc_memory`].
///
/// # Safety
/// `p` must come from [`alloc_memory`] or be NULL.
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
