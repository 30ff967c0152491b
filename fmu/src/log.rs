//! Logging through the importer's callback: errors always, debug messages only when
//! `loggingOn`. The logger may be NULL; then nothing is logged.

use std::ffi::{CStr, CString};

use crate::fmi2::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// Category of calls rejected with fmi2Error (always logged).
pub const LOG_STATUS_ERROR: &CStr = c"logStatusError";
/// Category of panics turned into fmi2Fatal (always logged).
pub const LOG_STATUS_FATAL: &CStr = c"logStatusFatal";
/// Category of lifecycle and step messages (logged when `loggingOn`).
pub const LOG_DEBUG: &CStr = c"logDebug";

/// The `<LogCategories>` of the model description, as (name, description).
pub const CATEGORIES: [(&CStr, &str); 3] = [
    (LOG_STATUS_ERROR, "Calls rejected with fmi2Error, one sentence each; always logged"),
    (LOG_STATUS_FATAL, "Panics turned into fmi2Fatal; always logged"),
    (LOG_DEBUG, "Lifecycle calls and communication steps; logged when loggingOn is true"),
];

/// The importer's logger, its environment and the instance name it is called with.
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    /// `loggingOn` of fmi2Instantiate or fmi2SetDebugLogging.
    logging_on: bool,
    /// Whether `logDebug` is among the enabled categories.
    debug_category: bool,
}

impl Logger {
    /// A logger calling `callback` (which may be None) with `environment` passed back unchanged.
    pub fn new(callback: fmi2CallbackLogger, environment: fmi2ComponentEnvironment, instance_name: &str, logging_on: bool) -> Self {
        Logger { callback, environment, instance_name: to_c_string(instance_name), logging_on, debug_category: true }
    }

    /// Applies fmi2SetDebugLogging: `categories` None means all categories.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: Option<&[&str]>) {
        self.logging_on = logging_on;
        self.debug_category = categories.is_none_or(|c| c.iter().any(|n| n.as_bytes() == LOG_DEBUG.to_bytes()));
    }

    /// Whether debug messages are emitted (so callers can skip formatting them).
    pub fn debug_enabled(&self) -> bool {
        self.logging_on && self.debug_category && self.callback.is_some()
    }

    /// Logs the one sentence of a rejected call.
    pub fn error(&self, message: &str) {
        self.emit(fmi2Status::fmi2Error, LOG_STATUS_ERROR, message);
    }

    /// Logs the one sentence of a panic.
    pub fn fatal(&self, message: &str) {
        self.emit(fmi2Status::fmi2Fatal, LOG_STATUS_FATAL, message);
    }

    /// Logs a debug message built only if debug logging is on.
    pub fn debug(&self, message: impl FnOnce() -> String) {
        if self.debug_enabled() {
            self.emit(fmi2Status::fmi2OK, LOG_DEBUG, &message());
        }
    }

    fn emit(&self, status: fmi2Status, category: &CStr, message: &str) {
        let Some(callback) = self.callback else { return };
        let message = to_c_string(message);
        // SAFETY: the importer promised a printf-like logger; "%s" with one string
        // argument is the one format we ever pass, so the message is never parsed.
        unsafe { callback(self.environment, self.instance_name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), message.as_ptr()) }
    }
}

/// A C string of `s`, with any interior NUL replaced so nothing is cut off silently.
fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}
