//! A sampled hand trajectory: time, position in 3D (2D movements have z = 0), and optionally the
//! interaction force.

use super::MetricError;

/// A validated trajectory: at least two samples, time strictly increasing, all values finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    time: Vec<f64>,
    position: Vec<[f64; 3]>,
    force: Option<Vec<[f64; 3]>>,
}

impl Trajectory {
    /// Validates and builds. `force`, when given, has one entry per sample.
    pub fn new(
        time: Vec<f64>,
        position: Vec<[f64; 3]>,
        force: Option<Vec<[f64; 3]>>,
    ) -> Result<Self, MetricError> {
        if time.len() != position.len() || force.as_ref().is_some_and(|f| f.len() != time.len()) {
            return Err(MetricError::Parameter(format!(
                "time ({}), position ({}) and force ({}) must have one entry per sample",
                time.len(),
                position.len(),
                force.as_ref().map_or(0, Vec::len)
            )));
        }
        if time.len() < 2 {
            return Err(MetricError::TooFewSamples {
                metric: "a trajectory",
                needed: 2,
                got: time.len(),
            });
        }
        for (i, t) in time.iter().enumerate() {
            if !t.is_finite() {
                return Err(MetricError::NotFinite {
                    index: i,
                    field: "t",
                    value: *t,
                });
            }
            if i > 0 && *t <= time[i - 1] {
                return Err(MetricError::TimeNotIncreasing {
                    index: i,
                    time: *t,
                    previous: time[i - 1],
                });
            }
        }
        let names = ["x", "y", "z"];
        for (i, p) in position.iter().enumerate() {
            if let Some(axis) = p.iter().position(|v| !v.is_finite()) {
                return Err(MetricError::NotFinite {
                    index: i,
                    field: names[axis],
                    value: p[axis],
                });
            }
        }
        if let Some(f) = &force {
            let names = ["fx", "fy", "fz"];
            for (i, p) in f.iter().enumerate() {
                if let Some(axis) = p.iter().position(|v| !v.is_finite()) {
                    return Err(MetricError::NotFinite {
                        index: i,
                        field: names[axis],
                        value: p[axis],
                    });
                }
            }
        }
        Ok(Self {
            time,
            position,
            force,
        })
    }

    /// Sample times, s.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Positions, m.
    pub fn position(&self) -> &[[f64; 3]] {
        &self.position
    }

    /// Forces, N, if recorded.
    pub fn force(&self) -> Option<&[[f64; 3]]> {
        self.force.as_deref()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Always false: a trajectory has at least two samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Velocity by central differences (one-sided at the ends), m/s.
    pub fn velocity(&self) -> Vec<[f64; 3]> {
        let n = self.len();
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let dt = self.time[b] - self.time[a];
                let mut v = [0.0; 3];
                for k in 0..3 {
                    v[k] = (self.position[b][k] - self.position[a][k]) / dt;
                }
                v
            })
            .collect()
    }

    /// Speed |v|, m/s.
    pub fn speed(&self) -> Vec<f64> {
        self.velocity().iter().map(norm).collect()
    }

    /// Mean sample rate, Hz.
    pub fn sample_rate(&self) -> f64 {
        (self.len() - 1) as f64 / (self.time[self.len() - 1] - self.time[0])
    }

    /// The samples `range` as a new trajectory (at least two samples).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Result<Self, MetricError> {
        let r = range.start.min(self.len())..range.end.min(self.len());
        Self::new(
            self.time[r.clone()].to_vec(),
            self.position[r.clone()].to_vec(),
            self.force.as_ref().map(|f| f[r].to_vec()),
        )
    }
}

/// Euclidean norm.
pub fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `a − b`.
pub fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Dot product.
pub fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
