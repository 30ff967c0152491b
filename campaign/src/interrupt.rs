//! Ctrl-C, and the signals that batch schedulers, `timeout` and service managers
//! send (SIGTERM, SIGHUP), as a request to stop: the first raises a flag the engine
//! looks at between runs (and every thousand steps within one), so the runs that
//! finished are kept, the controller processes killed and the outputs written; a
//! second signal ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// The signals that ask a campaign to stop.
const STOP_SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

extern "C" fn on_stop_signal(signal: libc::c_int) {
    // Only an atomic store and, the second time, _exit: both async-signal-safe.
    if STOP.swap(true, Ordering::SeqCst) {
        unsafe { libc::_exit(128 + signal) };
    }
}

/// Installs the handler of SIGINT, SIGTERM and SIGHUP (once) and returns the flag it raises.
pub fn stop_on_signals() -> &'static AtomicBool {
    for signal in STOP_SIGNALS {
        // SAFETY: the handler does only what a signal handler may.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_stop_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
    &STOP
}
