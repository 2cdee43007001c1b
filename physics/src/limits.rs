//! Force, velocity and workspace limits: pure functions that the device's control loop and the
//! haptic world both apply, so a limit means the same everywhere.

use crate::error::{ParameterError, non_negative};

/// The result of limiting a vector: the limited value and whether the limit acted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limited<const N: usize> {
    /// The limited vector.
    pub value: [f64; N],
    /// True when the input was above the limit (or not finite) and was changed.
    pub limited: bool,
}

/// Scales `vector` down to Euclidean norm `max_norm`, keeping its direction. A vector with a NaN or
/// infinite component becomes zero (and counts as limited): a non-finite force is never rendered.
#[inline]
pub fn limit_norm<const N: usize>(vector: [f64; N], max_norm: f64) -> Limited<N> {
    if vector.iter().any(|x| !x.is_finite()) {
        return Limited {
            value: [0.0; N],
            limited: true,
        };
    }
    let norm = vector.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm <= max_norm {
        return Limited {
            value: vector,
            limited: false,
        };
    }
    let scale = if norm > 0.0 {
        max_norm.max(0.0) / norm
    } else {
        0.0
    };
    Limited {
        value: vector.map(|x| x * scale),
        limited: true,
    }
}

/// Clamps each component to `[−max[i], max[i]]` (per-axis actuator limits). Non-finite components
/// become zero.
#[inline]
pub fn limit_per_axis<const N: usize>(vector: [f64; N], max: &[f64; N]) -> Limited<N> {
    let mut limited = false;
    let mut value = vector;
    for (x, m) in value.iter_mut().zip(max.iter()) {
        if !x.is_finite() {
            *x = 0.0;
            limited = true;
        } else if x.abs() > *m {
            *x = x.signum() * m.max(0.0);
            limited = true;
        }
    }
    Limited { value, limited }
}

/// Force limit: the device's largest force norm, N.
#[inline]
pub fn limit_force<const N: usize>(force: [f64; N], max_force: f64) -> Limited<N> {
    limit_norm(force, max_force)
}

/// Velocity limit: the largest speed, m/s.
#[inline]
pub fn limit_velocity<const N: usize>(velocity: [f64; N], max_speed: f64) -> Limited<N> {
    limit_norm(velocity, max_speed)
}

/// An axis-aligned workspace box, m (or rad per axis for joint spaces).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace<const N: usize> {
    /// Lower corner.
    pub min: [f64; N],
    /// Upper corner.
    pub max: [f64; N],
}

/// How far a point is outside a [`Workspace`], on its worst axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkspaceViolation {
    /// Axis index.
    pub axis: usize,
    /// Distance outside the box along that axis, m (> 0).
    pub distance: f64,
}

impl<const N: usize> Workspace<N> {
    /// Validates that every `min[i] < max[i]` and all are finite.
    pub fn new(min: [f64; N], max: [f64; N]) -> Result<Self, ParameterError> {
        for i in 0..N {
            if !(min[i].is_finite() && max[i].is_finite()) || min[i] >= max[i] {
                return Err(ParameterError::Inconsistent(format!(
                    "workspace axis {i}: need finite min < max, got [{}, {}] m",
                    min[i], max[i]
                )));
            }
        }
        Ok(Self { min, max })
    }

    /// Whether `p` is inside (boundary included).
    pub fn contains(&self, p: &[f64; N]) -> bool {
        self.violation(p).is_none()
    }

    /// The worst axis outside the box, if any. A non-finite coordinate is an infinite violation.
    pub fn violation(&self, p: &[f64; N]) -> Option<WorkspaceViolation> {
        let mut worst: Option<WorkspaceViolation> = None;
        for (i, ((x, lo), hi)) in p.iter().zip(&self.min).zip(&self.max).enumerate() {
            let d = if !x.is_finite() {
                f64::INFINITY
            } else {
                (lo - x).max(x - hi)
            };
            if d > 0.0 && worst.is_none_or(|w| d > w.distance) {
                worst = Some(WorkspaceViolation {
                    axis: i,
                    distance: d,
                });
            }
        }
        worst
    }

    /// Closest point inside the box.
    pub fn clamp(&self, p: &[f64; N]) -> [f64; N] {
        let mut out = *p;
        for i in 0..N {
            out[i] = if p[i].is_finite() {
                p[i].clamp(self.min[i], self.max[i])
            } else {
                0.5 * (self.min[i] + self.max[i])
            };
        }
        out
    }

    /// A soft boundary: a spring-damper (`stiffness` N/m, `damping` N·s/m) that pushes back inside
    /// on each axis beyond the box; zero inside. Damping acts only on outward motion, so it never
    /// pulls the point out.
    pub fn boundary_force(
        &self,
        p: &[f64; N],
        v: &[f64; N],
        stiffness: f64,
        damping: f64,
    ) -> Result<[f64; N], ParameterError> {
        non_negative("stiffness", stiffness, "N/m")?;
        non_negative("damping", damping, "N·s/m")?;
        let mut f = [0.0; N];
        for i in 0..N {
            if p[i] < self.min[i] {
                f[i] = stiffness * (self.min[i] - p[i]) - damping * v[i].min(0.0);
            } else if p[i] > self.max[i] {
                f[i] = -stiffness * (p[i] - self.max[i]) - damping * v[i].max(0.0);
            }
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_limit_keeps_direction() {
        let l = limit_force([30.0, 40.0], 10.0);
        assert!(l.limited);
        assert!((l.value[0] - 6.0).abs() < 1e-12 && (l.value[1] - 8.0).abs() < 1e-12);
        let l = limit_velocity([0.1, 0.0, 0.0], 2.0);
        assert!(!l.limited);
        let l = limit_force([f64::NAN, 1.0], 10.0);
        assert!(l.limited && l.value == [0.0, 0.0]);
    }

    #[test]
    fn per_axis_limit() {
        let l = limit_per_axis([5.0, -5.0, 1.0], &[2.0, 3.0, 4.0]);
        assert_eq!(l.value, [2.0, -3.0, 1.0]);
        assert!(l.limited);
    }

    #[test]
    fn workspace_violation_clamp_and_boundary_force() {
        let w = Workspace::new([-0.2, -0.1], [0.2, 0.1]).unwrap();
        assert!(w.contains(&[0.0, 0.1]));
        let v = w.violation(&[0.25, -0.3]).unwrap();
        assert_eq!(v.axis, 1);
        assert!((v.distance - 0.2).abs() < 1e-12);
        assert_eq!(w.clamp(&[0.25, -0.3]), [0.2, -0.1]);
        let f = w
            .boundary_force(&[0.25, 0.0], &[0.1, 0.0], 1000.0, 10.0)
            .unwrap();
        assert!((f[0] - (-50.0 - 1.0)).abs() < 1e-9 && f[1] == 0.0);
        // Moving back inside: no damping pull.
        let f = w
            .boundary_force(&[0.25, 0.0], &[-0.1, 0.0], 1000.0, 10.0)
            .unwrap();
        assert!((f[0] + 50.0).abs() < 1e-9);
        assert!(Workspace::new([0.0], [0.0]).is_err());
        assert_eq!(
            w.violation(&[f64::NAN, 0.0]).unwrap().distance,
            f64::INFINITY
        );
    }
}
