//! What the link to the DAQ sustains: each tick's I/O timed before the loop starts.

use super::*;

/// Round-trip statistics of the tick's requests, s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RoundTrip {
    /// Ticks measured.
    pub ticks: usize,
    /// Mean time of one tick's I/O (all its requests), s.
    pub tick_mean: f64,
    /// 99th percentile of a tick's I/O, s.
    pub tick_p99: f64,
    /// Slowest tick's I/O, s.
    pub tick_max: f64,
    /// Requests per tick.
    pub requests_per_tick: usize,
}

impl RoundTrip {
    /// The fastest control rate this link sustains with 25 % headroom on the 99th percentile, Hz.
    pub fn sustainable_rate(&self) -> f64 {
        if self.tick_p99 > 0.0 {
            1.0 / (1.25 * self.tick_p99)
        } else {
            f64::INFINITY
        }
    }
}

/// Ticks of I/O run before the round trip is timed (not counted).
pub const ROUND_TRIP_WARM_UP: usize = 50;

impl ModbusDaq {
    /// Runs [`ROUND_TRIP_WARM_UP`] ticks of I/O (reads, and a zero-force write with the amplifier
    /// disabled), then `ticks` more, each timed: the duration of each tick's I/O, s.
    pub fn tick_io_times(&mut self, ticks: usize) -> Result<Vec<f64>, DriverError> {
        for _ in 0..ROUND_TRIP_WARM_UP {
            self.read()?;
            self.write(&ActuatorCommand::default())?;
        }
        let clock = crate::timekeeping::MonotonicClock::new();
        let mut times = Vec::with_capacity(ticks);
        for _ in 0..ticks {
            let t0 = clock.now();
            self.read()?;
            self.write(&ActuatorCommand::default())?;
            times.push(clock.now() - t0);
        }
        Ok(times)
    }
}

impl ModbusDaq {
    /// Runs `ticks` ticks of I/O (reads, and a zero-force write with the amplifier disabled) and
    /// times them: what the link sustains, measured before the loop starts. The first
    /// [`ROUND_TRIP_WARM_UP`] ticks (a fresh connection, cold caches) are run but not counted.
    pub fn measure_round_trip(&mut self, ticks: usize) -> Result<RoundTrip, DriverError> {
        let mut times = self.tick_io_times(ticks)?;
        times.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            times
                .get(((times.len().saturating_sub(1)) as f64 * q) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        Ok(RoundTrip {
            ticks,
            tick_mean: times.iter().sum::<f64>() / times.len().max(1) as f64,
            tick_p99: pick(0.99),
            tick_max: pick(1.0),
            requests_per_tick: self.requests_per_tick(),
        })
    }
}
