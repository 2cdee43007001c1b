//! The window's frame pacing. egui's `request_repaint_after` counts from when it is called, and
//! eframe starts the next frame that long after this one's UI pass, so a delay of one period
//! after the pass gave frames a period plus the pass, tessellation and event loop apart: at 30 Hz
//! they came every 33.9 ms where a frame had time to spare, 29.5 a second (BENCHMARKS.md, issue
//! 22). [`FramePacer`] asks for the
//! period less the time the frame has already taken, less what the last frames ran over.

use rehab_device::timekeeping::MonotonicClock;

/// The gain of the pacer's correction per frame: the lag settles within ~10 frames and one
/// frame's jitter moves it by a fifth.
const LAG_GAIN: f64 = 0.2;

/// Keeps the frames `period` apart from start to start, where the frames take less than that.
#[derive(Debug)]
pub(super) struct FramePacer {
    clock: MonotonicClock,
    /// This frame's start, s of the pacer's clock.
    started: Option<f64>,
    /// How far the frames have started after the delay asked for (the time after the UI pass:
    /// tessellation, the paint, the event loop), s; between 0 and one period.
    lag: f64,
}

impl Default for FramePacer {
    fn default() -> Self {
        Self {
            clock: MonotonicClock::new(),
            started: None,
            lag: 0.0,
        }
    }
}

impl FramePacer {
    /// A frame starts: learns from the interval since the previous start how far the frames ran
    /// over `period`, and returns that interval, s (none for the first frame).
    pub(super) fn frame_starts(&mut self, period: f64) -> Option<f64> {
        let now = self.clock.now();
        let interval = self.started.map(|previous| now - previous);
        if let Some(i) = interval {
            self.learn(i, period);
        }
        self.started = Some(now);
        interval
    }

    /// The delay to ask for at the end of this frame's UI pass so that the next one starts
    /// `period` after this one did.
    pub(super) fn delay(&self, period: f64) -> std::time::Duration {
        let elapsed = self.started.map_or(0.0, |s| self.clock.now() - s);
        std::time::Duration::from_secs_f64(next_delay(period, elapsed, self.lag))
    }

    fn learn(&mut self, interval: f64, period: f64) {
        // An input's immediate repaint (a short interval) pulls the lag down, never below 0;
        // frames slower than the period (a CPU rasteriser's) push it to one period: no delay.
        self.lag = (self.lag + LAG_GAIN * (interval - period)).clamp(0.0, period);
    }
}

/// The delay, s: the period less the frame's `elapsed` time and the `lag`, never negative.
fn next_delay(period: f64, elapsed: f64, lag: f64) -> f64 {
    (period - elapsed - lag).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame loop like eframe's: the next frame starts `delay` after the UI pass (which took
    /// `pass`) plus `after` (tessellation, paint, the event loop), or when the paint ends if
    /// that is later (`work`: the whole frame's cost).
    fn intervals(pass: f64, after: f64, work: f64, frames: usize) -> Vec<f64> {
        let period = 1.0 / 30.0;
        let mut pacer = FramePacer::default();
        let mut out = Vec::new();
        for _ in 0..frames {
            let delay = next_delay(period, pass, pacer.lag);
            let interval = (pass + delay + after).max(work);
            pacer.learn(interval, period);
            out.push(interval);
        }
        out
    }

    #[test]
    fn frames_settle_at_the_period_where_they_take_less() {
        let period = 1.0 / 30.0;
        // Without pacing: period + pass + after, ~34.9 ms here.
        let paced = intervals(0.001, 0.0006, 0.010, 60);
        let last = paced.last().copied().unwrap_or_default();
        assert!((last - period).abs() < 1e-4, "{last}");
        assert!(paced.iter().all(|&i| i <= period + 0.0017), "{paced:?}");
    }

    #[test]
    fn frames_slower_than_the_period_ask_for_no_delay() {
        let slow = intervals(0.002, 0.0, 0.050, 40);
        let mut pacer = FramePacer::default();
        for &i in &slow {
            pacer.learn(i, 1.0 / 30.0);
        }
        assert_eq!(next_delay(1.0 / 30.0, 0.002, pacer.lag), 0.0);
        assert!(slow.iter().all(|&i| (i - 0.050).abs() < 1e-12));
    }

    #[test]
    fn a_short_interval_of_an_input_repaint_never_makes_the_lag_negative() {
        let mut pacer = FramePacer::default();
        pacer.learn(0.001, 1.0 / 30.0);
        assert_eq!(pacer.lag, 0.0);
        assert!((next_delay(1.0 / 30.0, 0.001, pacer.lag) - (1.0 / 30.0 - 0.001)).abs() < 1e-12);
    }
}
