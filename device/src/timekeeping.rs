//! The only place the device reads the wall clock: a monotonic clock for the control loop's
//! deadlines, and the sleep-then-spin wait that meets them.

#![allow(clippy::disallowed_methods)] // This module is the clock.

use std::time::{Duration, Instant};

/// A monotonic clock started at construction.
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    start: Instant,
}

impl Default for MonotonicClock {
    fn default() -> Self {
        Self::new()
    }
}

impl MonotonicClock {
    /// Starts the clock now.
    pub fn new() -> Self {
        Self {
            start: Instant::now(),
        }
    }

    /// Seconds since start.
    #[inline]
    pub fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Waits until `deadline` (s since start): sleeps until `spin` seconds before it, then spins.
    /// Returns the time it woke, s.
    #[inline]
    pub fn wait_until(&self, deadline: f64, spin: f64) -> f64 {
        let now = self.now();
        let sleep = deadline - spin - now;
        if sleep > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(sleep));
        }
        loop {
            let now = self.now();
            if now >= deadline {
                return now;
            }
            std::hint::spin_loop();
        }
    }
}

/// The spin before a deadline that a periodic thread uses by default, s: 200 µs where the machine
/// has a core to spare for it (4 or more), none on a smaller one, where a spinning thread takes
/// the time the other real-time thread and the window need and is then late itself (issue 22:
/// on 2 cores the app's haptic thread waited 1.2 s of every 5 s on the run queue while spinning).
pub fn default_spin() -> f64 {
    spin_for_cores(std::thread::available_parallelism().map_or(1, usize::from))
}

/// [`default_spin`] for a machine with `cores` cores, s.
pub fn spin_for_cores(cores: usize) -> f64 {
    if cores >= 4 { 200e-6 } else { 0.0 }
}

/// Sets this thread's timer slack (Linux), so a sleep wakes within `nanoseconds` of its time
/// instead of the default 50 µs. Returns false where unsupported.
pub fn set_timer_slack(nanoseconds: u64) -> bool {
    nix::sys::prctl::set_timerslack(nanoseconds).is_ok()
}

/// Now as RFC 3339 UTC (seconds), from the system clock.
pub fn rfc3339_now() -> String {
    #[allow(clippy::disallowed_methods)] // The session header's wall-clock start time.
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339(secs)
}

/// Seconds since 1970 as RFC 3339 UTC.
pub fn rfc3339(secs: u64) -> String {
    let days = secs / 86_400;
    let rem = secs % 86_400;
    let (h, m, s) = (rem / 3600, rem % 3600 / 60, rem % 60);
    // Civil date from days since 1970 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let mo = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if mo <= 2 { y + 1 } else { y };
    format!("{y:04}-{mo:02}-{d:02}T{h:02}:{m:02}:{s:02}Z")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spin_is_spent_only_where_a_core_is_spare() {
        assert_eq!(spin_for_cores(1), 0.0);
        assert_eq!(spin_for_cores(2), 0.0);
        assert_eq!(spin_for_cores(3), 0.0);
        assert_eq!(spin_for_cores(4), 200e-6);
        assert_eq!(spin_for_cores(16), 200e-6);
    }

    #[test]
    fn a_wait_without_spin_still_ends_at_or_after_its_deadline() {
        let clock = MonotonicClock::new();
        let deadline = clock.now() + 2e-3;
        assert!(clock.wait_until(deadline, 0.0) >= deadline);
    }
}
