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

/// Sets this thread's timer slack (Linux), so a sleep wakes within `nanoseconds` of its time
/// instead of the default 50 µs. Returns false where unsupported.
pub fn set_timer_slack(nanoseconds: u64) -> bool {
    nix::sys::prctl::set_timerslack(nanoseconds).is_ok()
}
