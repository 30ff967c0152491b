//! Logging through the importer's callback, by category.
//!
//! The categories are declared in `<LogCategories>` of both standards' XML. Status
//! messages (a refused call, a discarded step, a panic) go to the status categories;
//! successful calls log only to the debug categories, and those are switched on by
//! `SetDebugLogging` alone: an importer that instantiates with `loggingOn` (libcosim
//! does) gets no line per step. Which categories start enabled, and how
//! `SetDebugLogging` changes them, differs between the standards and is decided in
//! `fmi2/` and `fmi3/` through [`Logger::set_enabled`]. The importer's environment
//! pointer is passed back unchanged; a NULL logger means nothing is logged.
//!
//! Every message in this crate, like every error of the model core, is a lowercase
//! phrase without a final full stop; [`sentence`], here at the edge, makes it the one
//! sentence the importer reads.

use std::ffi::{CStr, CString};

use crate::fmi2::shell::Fmi2;
use crate::fmi2::types::{fmi2CallbackLogger, fmi2CallbackLoggerFn, fmi2ComponentEnvironment};
use crate::fmi3::shell::Fmi3;
use crate::fmi3::types::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3LogMessageCallbackFn};
use crate::standard::shell::c_status;
use crate::status::Status;

/// One log category (a bit in a [`Categories`] mask).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Category {
    /// Lifecycle calls and mode changes (debug).
    Events = 1 << 0,
    /// Every communication step and every completed integrator step (debug).
    Steps = 1 << 1,
    /// Calls that returned Warning.
    StatusWarning = 1 << 2,
    /// Calls that returned Discard.
    StatusDiscard = 1 << 3,
    /// Calls that returned Error.
    StatusError = 1 << 4,
    /// Panics turned into Fatal.
    StatusFatal = 1 << 5,
}

/// A set of categories.
pub type Categories = u32;

/// Every category, in `<LogCategories>` order, with its name and description.
pub const CATEGORIES: [(Category, &CStr, &str); 6] = [
    (
        Category::Events,
        c"logEvents",
        "Lifecycle calls and mode changes; only when switched on by SetDebugLogging",
    ),
    (
        Category::Steps,
        c"logSteps",
        "Each communication step and completed integrator step; only when switched on by SetDebugLogging",
    ),
    (
        Category::StatusWarning,
        c"logStatusWarning",
        "Calls that returned Warning, one sentence each",
    ),
    (
        Category::StatusDiscard,
        c"logStatusDiscard",
        "Calls that returned Discard (a step that could not be taken), one sentence each",
    ),
    (
        Category::StatusError,
        c"logStatusError",
        "Calls that returned Error, one sentence each",
    ),
    (Category::StatusFatal, c"logStatusFatal", "Panics turned into Fatal"),
];

/// Every category.
pub const ALL: Categories = (1 << CATEGORIES.len()) - 1;
/// The status categories (Warning, Discard, Error, Fatal).
pub const STATUS: Categories = Category::StatusWarning as u32
    | Category::StatusDiscard as u32
    | Category::StatusError as u32
    | Category::StatusFatal as u32;

/// The category of a declared name, if it is one.
pub fn category_named(name: &[u8]) -> Option<Category> {
    CATEGORIES
        .iter()
        .find(|(_, n, _)| n.to_bytes() == name)
        .map(|(c, _, _)| *c)
}

/// The declared category names, for messages.
pub fn category_names() -> String {
    CATEGORIES
        .iter()
        .map(|(_, n, _)| n.to_string_lossy())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The importer's callback, as each standard declares it.
#[derive(Debug, Clone, Copy)]
enum Callback {
    None,
    Fmi2 {
        logger: fmi2CallbackLoggerFn,
        environment: fmi2ComponentEnvironment,
    },
    Fmi3 {
        logger: fmi3LogMessageCallbackFn,
        environment: fmi3InstanceEnvironment,
    },
}

/// The importer's logger, its environment, the instance name and the enabled categories.
pub struct Logger {
    callback: Callback,
    instance_name: CString,
    enabled: Categories,
}

// SAFETY: the environment pointer is the importer's, only passed back to it; an
// instance is used by one thread at a time (FMI), and may move between threads.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for an FMI 2.0 instance.
    pub fn fmi2(
        logger: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        enabled: Categories,
    ) -> Self {
        let callback = match logger {
            Some(logger) => Callback::Fmi2 { logger, environment },
            None => Callback::None,
        };
        Logger {
            callback,
            instance_name: to_c_string(instance_name),
            enabled,
        }
    }

    /// A logger for an FMI 3.0 instance.
    pub fn fmi3(
        logger: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        instance_name: &str,
        enabled: Categories,
    ) -> Self {
        let callback = match logger {
            Some(logger) => Callback::Fmi3 { logger, environment },
            None => Callback::None,
        };
        Logger {
            callback,
            instance_name: to_c_string(instance_name),
            enabled,
        }
    }

    /// A logger that logs nothing.
    pub fn silent() -> Self {
        Logger {
            callback: Callback::None,
            instance_name: CString::default(),
            enabled: 0,
        }
    }

    /// The enabled categories.
    pub fn enabled(&self) -> Categories {
        self.enabled
    }

    /// Replaces the enabled categories (the standards' SetDebugLogging rules).
    pub fn set_enabled(&mut self, enabled: Categories) {
        self.enabled = enabled & ALL;
    }

    /// Whether messages of `category` reach the importer (so callers can skip formatting them).
    pub fn on(&self, category: Category) -> bool {
        self.enabled & category as u32 != 0 && !matches!(self.callback, Callback::None)
    }

    /// Logs the phrase of a call that returned `status` (not OK), in its status category.
    pub fn status(&self, status: Status, phrase: &str) {
        let category = match status {
            Status::Ok => return,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        };
        self.emit(status, category, phrase);
    }

    /// Logs a debug phrase, built only if its category is on.
    pub fn debug(&self, category: Category, message: impl FnOnce() -> String) {
        if self.on(category) {
            self.emit(Status::Ok, category, &message());
        }
    }

    fn emit(&self, status: Status, category: Category, phrase: &str) {
        if !self.on(category) {
            return;
        }
        let name = CATEGORIES
            .iter()
            .find(|(c, _, _)| *c == category)
            .map(|(_, n, _)| *n)
            .unwrap_or(c"logEvents");
        let message = to_c_string(&sentence(phrase));
        match self.callback {
            Callback::None => {}
            // SAFETY: the importer promised a printf-like logger; "%s" with one string
            // argument is the one format ever passed, so the message is never parsed.
            Callback::Fmi2 { logger, environment } => unsafe {
                logger(
                    environment,
                    self.instance_name.as_ptr(),
                    c_status::<Fmi2>(status),
                    name.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            },
            // SAFETY: the importer's callback, with its own environment pointer.
            Callback::Fmi3 { logger, environment } => unsafe {
                logger(environment, c_status::<Fmi3>(status), name.as_ptr(), message.as_ptr())
            },
        }
    }
}

/// A phrase as the sentence the importer reads: with its final full stop. The one
/// place where this crate's messages are punctuated.
pub fn sentence(phrase: &str) -> String {
    format!("{phrase}.")
}

/// A C string of `s`, with any interior NUL replaced so nothing is cut off silently.
fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_are_distinct_bits_with_declared_names() {
        let mut seen = 0;
        for (c, name, _) in CATEGORIES {
            assert_eq!(seen & c as u32, 0);
            seen |= c as u32;
            assert_eq!(category_named(name.to_bytes()), Some(c));
        }
        assert_eq!(seen, ALL);
        assert_eq!(category_named(b"logNonsense"), None);
    }

    #[test]
    fn a_null_callback_logs_nothing_whatever_is_enabled() {
        let mut log = Logger::fmi2(None, std::ptr::null_mut(), "x", ALL);
        assert!(!log.on(Category::StatusError));
        log.set_enabled(ALL);
        log.status(Status::Error, "nothing happens");
    }
}
