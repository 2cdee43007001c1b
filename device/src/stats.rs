//! Loop-period statistics that never allocate: a fixed-bucket histogram of lateness (how late each
//! tick started after its deadline) in microseconds, with overruns and the maximum.

/// Number of 1 µs buckets; later ticks land in the overflow bucket (and still count in `max`).
pub const BUCKETS: usize = 5000;

/// Lateness histogram of a fixed-rate loop.
#[derive(Debug, Clone)]
pub struct LoopStatistics {
    buckets: Box<[u64; BUCKETS]>,
    overflow: u64,
    /// Ticks measured.
    pub ticks: u64,
    /// Ticks that started a whole period or more late (a missed deadline).
    pub overruns: u64,
    /// Largest lateness, s.
    pub max_lateness: f64,
    /// Largest time spent inside one tick's work, s.
    pub max_work: f64,
    sum_work: f64,
}

/// A summary, for publishing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopSummary {
    /// Ticks measured.
    pub ticks: u64,
    /// Missed deadlines.
    pub overruns: u64,
    /// Lateness percentiles and maximum, s.
    pub p50: f64,
    /// 99th percentile, s.
    pub p99: f64,
    /// 99.9th percentile, s.
    pub p999: f64,
    /// Maximum, s.
    pub max: f64,
    /// Mean work per tick, s.
    pub mean_work: f64,
    /// Largest work per tick, s.
    pub max_work: f64,
}

impl Default for LoopStatistics {
    fn default() -> Self {
        Self {
            buckets: Box::new([0; BUCKETS]),
            overflow: 0,
            ticks: 0,
            overruns: 0,
            max_lateness: 0.0,
            max_work: 0.0,
            sum_work: 0.0,
        }
    }
}

impl LoopStatistics {
    /// Records one tick: `lateness` (s) after the deadline, `work` (s) spent, `period` (s).
    #[inline]
    pub fn record(&mut self, lateness: f64, work: f64, period: f64) {
        let lateness = lateness.max(0.0);
        self.ticks += 1;
        if lateness >= period {
            self.overruns += 1;
        }
        self.max_lateness = self.max_lateness.max(lateness);
        self.max_work = self.max_work.max(work);
        self.sum_work += work;
        let us = (lateness * 1e6) as usize;
        match self.buckets.get_mut(us) {
            Some(b) => *b += 1,
            None => self.overflow += 1,
        }
    }

    /// The lateness at quantile `q` (0–1), s, to 1 µs.
    pub fn quantile(&self, q: f64) -> f64 {
        if self.ticks == 0 {
            return 0.0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.ticks as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (us, count) in self.buckets.iter().enumerate() {
            seen += count;
            if seen >= rank {
                return us as f64 * 1e-6;
            }
        }
        self.max_lateness
    }

    /// Percentiles and totals.
    pub fn summary(&self) -> LoopSummary {
        LoopSummary {
            ticks: self.ticks,
            overruns: self.overruns,
            p50: self.quantile(0.5),
            p99: self.quantile(0.99),
            p999: self.quantile(0.999),
            max: self.max_lateness,
            mean_work: if self.ticks > 0 {
                self.sum_work / self.ticks as f64
            } else {
                0.0
            },
            max_work: self.max_work,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_distribution() {
        let mut s = LoopStatistics::default();
        for i in 0..1000 {
            s.record(f64::from(i) * 1e-6, 1e-6, 1e-3);
        }
        s.record(2e-3, 1e-6, 1e-3);
        let sum = s.summary();
        assert_eq!(sum.ticks, 1001);
        assert_eq!(sum.overruns, 1);
        assert!((sum.p50 - 500e-6).abs() < 1.5e-6, "{}", sum.p50);
        assert!((sum.p99 - 990e-6).abs() < 1.5e-6, "{}", sum.p99);
        assert_eq!(sum.max, 2e-3);
    }
}
