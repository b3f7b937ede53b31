//! Logging through the master's `fmi2CallbackLogger`, filtered by log categories.

use std::ffi::{c_char, CString};

use crate::types::{fmi2CallbackFunctions, Status};

/// The glue's own log categories (declared in `LogCategories` of every model description).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LogCategory {
    /// Informational messages: instantiation, mode changes, resets, state restores.
    Events,
    /// Messages with status `fmi2Warning`.
    StatusWarning,
    /// Messages with status `fmi2Discard`.
    StatusDiscard,
    /// Messages with status `fmi2Error`.
    StatusError,
    /// Messages with status `fmi2Fatal`.
    StatusFatal,
    /// A trace of every FMI call (verbose).
    Calls,
}

impl LogCategory {
    /// All built-in categories, in declaration order.
    pub const ALL: [LogCategory; 6] = [
        LogCategory::Events,
        LogCategory::StatusWarning,
        LogCategory::StatusDiscard,
        LogCategory::StatusError,
        LogCategory::StatusFatal,
        LogCategory::Calls,
    ];

    /// The name used in `LogCategories` and `fmi2SetDebugLogging`.
    pub fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusDiscard => "logStatusDiscard",
            LogCategory::StatusError => "logStatusError",
            LogCategory::StatusFatal => "logStatusFatal",
            LogCategory::Calls => "logCalls",
        }
    }

    /// The description used in `LogCategories`.
    pub fn description(self) -> &'static str {
        match self {
            LogCategory::Events => "Mode changes, resets and state restores",
            LogCategory::StatusWarning => "Messages with status fmi2Warning",
            LogCategory::StatusDiscard => "Messages with status fmi2Discard",
            LogCategory::StatusError => "Messages with status fmi2Error",
            LogCategory::StatusFatal => "Messages with status fmi2Fatal",
            LogCategory::Calls => "A trace of every FMI function call",
        }
    }

    /// The category for a message of the given status.
    pub fn for_status(status: Status) -> LogCategory {
        match status {
            Status::Warning => LogCategory::StatusWarning,
            Status::Discard => LogCategory::StatusDiscard,
            Status::Error => LogCategory::StatusError,
            Status::Fatal => LogCategory::StatusFatal,
            Status::Ok | Status::Pending => LogCategory::Events,
        }
    }
}

/// The catch-all category name accepted by `fmi2SetDebugLogging` (enables everything).
pub const LOG_ALL: &str = "logAll";

/// A message receiver other than the FMI 2.0 callback (used by other FMI versions' glue):
/// called with the status, the category name and the message of every message that passes
/// the filter.
pub type LogSink = Box<dyn Fn(Status, &str, &str)>;

/// Where messages go.
enum Backend {
    /// The master's FMI 2.0 callbacks.
    Fmi2(fmi2CallbackFunctions),
    /// Any other receiver.
    Sink(LogSink),
}

/// Logger of one instance: a copy of the master's callbacks, the instance name, and the set of
/// enabled categories.
///
/// Filtering rule: messages with status `fmi2Error` or `fmi2Fatal` are always passed to the
/// logger (a master must learn why a call failed); all other messages only when debug logging
/// is on and their category is enabled. `fmi2Instantiate(loggingOn=true)` and
/// `fmi2SetDebugLogging(true, 0, NULL)` enable all categories; `fmi2SetDebugLogging(true, n,
/// list)` enables exactly the listed ones (`logAll` stands for all); `loggingOn=false`
/// disables debug logging.
pub struct Logger {
    backend: Backend,
    instance_name: CString,
    logging_on: bool,
    /// Enabled names (built-in and model categories).
    enabled: Vec<String>,
    all_enabled: bool,
    known: Vec<String>,
}

impl Logger {
    pub(crate) fn new(
        callbacks: fmi2CallbackFunctions,
        instance_name: &str,
        logging_on: bool,
        model_categories: &[(String, String)],
    ) -> Self {
        Self::with_backend(
            Backend::Fmi2(callbacks),
            instance_name,
            logging_on,
            model_categories,
        )
    }

    /// A logger that hands every message passing the filter to `sink` (same filtering rules
    /// and category names as the FMI 2.0 logger).
    pub fn with_sink(
        sink: LogSink,
        instance_name: &str,
        logging_on: bool,
        model_categories: &[(String, String)],
    ) -> Self {
        Self::with_backend(
            Backend::Sink(sink),
            instance_name,
            logging_on,
            model_categories,
        )
    }

    fn with_backend(
        backend: Backend,
        instance_name: &str,
        logging_on: bool,
        model_categories: &[(String, String)],
    ) -> Self {
        let mut known: Vec<String> = LogCategory::ALL.iter().map(|c| c.name().into()).collect();
        known.extend(model_categories.iter().map(|(n, _)| n.clone()));
        known.push(LOG_ALL.into());
        Logger {
            backend,
            instance_name: to_cstring(instance_name),
            logging_on,
            enabled: Vec::new(),
            all_enabled: true,
            known,
        }
    }

    /// Applies `fmi2SetDebugLogging`. Returns the names that are not declared categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        self.logging_on = on;
        let unknown: Vec<String> = categories
            .iter()
            .filter(|c| !self.known.contains(c))
            .cloned()
            .collect();
        if on {
            if categories.is_empty() {
                self.all_enabled = true;
                self.enabled.clear();
            } else {
                self.all_enabled = categories.iter().any(|c| c == LOG_ALL);
                self.enabled = categories
                    .iter()
                    .filter(|c| self.known.contains(c))
                    .cloned()
                    .collect();
            }
        }
        unknown
    }

    /// Would a message of this status and category reach the master?
    pub fn is_enabled(&self, status: Status, category: &str) -> bool {
        if status >= Status::Error && status != Status::Pending {
            return true;
        }
        self.logging_on && (self.all_enabled || self.enabled.iter().any(|c| c == category))
    }

    /// Logs under a built-in category.
    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        self.log_named(status, category.name(), message);
    }

    /// Logs under any category name.
    pub fn log_named(&self, status: Status, category: &str, message: &str) {
        if !self.is_enabled(status, category) {
            return;
        }
        let callbacks = match &self.backend {
            Backend::Fmi2(c) => c,
            Backend::Sink(sink) => return sink(status, category, message),
        };
        let Some(logger) = callbacks.logger else {
            return;
        };
        let cat = to_cstring(category);
        let msg = to_cstring(message);
        let fmt: *const c_char = c"%s".as_ptr();
        // SAFETY: the master promised a valid printf-like logger in fmi2Instantiate; every
        // pointer passed is a valid NUL-terminated string that outlives the call, and the
        // format "%s" consumes exactly the one variadic `const char*` argument passed.
        unsafe {
            logger(
                callbacks.componentEnvironment,
                self.instance_name.as_ptr(),
                status.raw(),
                cat.as_ptr(),
                fmt,
                msg.as_ptr(),
            );
        }
    }
}

/// A C string from arbitrary text (interior NULs replaced by U+FFFD).
pub(crate) fn to_cstring(s: &str) -> CString {
    match CString::new(s) {
        Ok(c) => c,
        Err(_) => CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default(),
    }
}
