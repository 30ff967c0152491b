//! The clock deadlines are written on: `CLOCK_MONOTONIC`, which every process of one
//! host reads alike (a client sets a request's deadline on it, the server compares),
//! and which a suspended process or a changed wall clock does not disturb.

use std::time::Duration;

/// `struct timespec` of 64-bit Linux.
#[repr(C)]
struct Timespec {
    tv_sec: core::ffi::c_long,
    tv_nsec: core::ffi::c_long,
}

unsafe extern "C" {
    fn clock_gettime(clock: core::ffi::c_int, now: *mut Timespec) -> core::ffi::c_int;
}

/// `CLOCK_MONOTONIC` of Linux.
const CLOCK_MONOTONIC: core::ffi::c_int = 1;

/// `CLOCK_MONOTONIC` now \[ns\].
pub fn monotonic_ns() -> u64 {
    let mut now = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `now` is a valid timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { clock_gettime(CLOCK_MONOTONIC, &mut now) };
    (now.tv_sec as u64).saturating_mul(1_000_000_000) + now.tv_nsec as u64
}

/// The deadline `after` from now on `CLOCK_MONOTONIC` \[ns\] (never 0, which means none).
pub fn deadline_after(after: Duration) -> u64 {
    monotonic_ns()
        .saturating_add(u64::try_from(after.as_nanos()).unwrap_or(u64::MAX))
        .max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_monotonic_clock_moves_with_the_process_clock() {
        let (a, start) = (monotonic_ns(), std::time::Instant::now());
        std::thread::sleep(Duration::from_millis(20));
        let (b, waited) = (monotonic_ns(), start.elapsed());
        let moved = Duration::from_nanos(b - a);
        assert!(moved >= Duration::from_millis(20) && moved <= waited + Duration::from_millis(5));
    }
}
