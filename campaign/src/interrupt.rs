//! Ctrl-C as a request to stop: SIGINT raises a flag the engine looks at between
//! runs (and every thousand steps within one), so the runs that finished are kept
//! and the outputs written; a second SIGINT ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_signal: libc::c_int) {
    // Only an atomic store and, the second time, _exit: both async-signal-safe.
    if STOP.swap(true, Ordering::SeqCst) {
        unsafe { libc::_exit(130) };
    }
}

/// Installs the SIGINT handler (once) and returns the flag it raises.
pub fn stop_on_sigint() -> &'static AtomicBool {
    // SAFETY: the handler does only what a signal handler may.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigint as *const () as libc::sighandler_t;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGINT, &action, std::ptr::null_mut());
    }
    &STOP
}
