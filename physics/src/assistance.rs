//! Assist-as-needed: the dead-band law with ratchet of the bio-cooperative thesis (004 §3, the
//! `F_c,x`, `F_c,y`, `F_c,z` cases), per Cartesian axis.
//!
//! With `x_m,j` the minimum-jerk reference at step j, `x_f` the target and `x_prev` the position one
//! step earlier, for an axis moving in the positive direction (`x_f > x_i`):
//!
//! | situation | force |
//! |---|---|
//! | behind the reference, `x < x_m,j` | `−k(x − x_m,j) − d·ẋ` |
//! | in the band, moving forward, `x ≥ x_prev` | `0` |
//! | in the band, moving backward, `x < x_prev` (the ratchet) | `−k(x − x_prev) − d·ẋ` |
//! | past the target, `x > x_f` | `−k(x − x_f) − d·ẋ` |
//!
//! An axis moving in the negative direction is the mirror image. An axis whose start equals its
//! target is a side spring `−k_side(x − x_f) − d_side·ẋ` (the planar clock's stiff vertical axis,
//! 5000 N/m in 004). As published, the ratchet anchors to the previous sample, so its spring term is
//! `k·|ẋ|·T` and the damping dominates: it resists moving backward, it does not pull forward.

use crate::error::{ParameterError, non_negative};

/// Gains of one axis of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadBandParams {
    /// Assistance stiffness k, N/m, ≥ 0; adapted to the patient's global performance (004).
    /// Default 100 N/m (GAP: 004 gives three levels without their values; 0.1 N/m is "unassisted").
    pub stiffness: f64,
    /// Damping d, N·s/m, ≥ 0. Default 5 N·s/m (GAP in 004).
    pub damping: f64,
    /// Side-spring stiffness for an axis whose start equals its target, N/m. Default 5000 N/m (004:
    /// vertical stiffness of the planar clock game).
    pub side_stiffness: f64,
    /// Side-spring damping, N·s/m. Default 20 N·s/m (GAP).
    pub side_damping: f64,
    /// |x_f − x_i| at or below which an axis counts as "start equals target", m. Default 1e-6 m.
    pub same_point_tolerance: f64,
}

impl Default for DeadBandParams {
    fn default() -> Self {
        Self {
            stiffness: 100.0,
            damping: 5.0,
            side_stiffness: 5_000.0,
            side_damping: 20.0,
            same_point_tolerance: 1e-6,
        }
    }
}

/// Which row of the table applied; reported for logging and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeadBandCase {
    /// Behind the reference: pulled toward it.
    BehindReference,
    /// In the band, moving toward the target: no force.
    InBandForward,
    /// In the band, moving away from the target: the ratchet resists.
    InBandBackward,
    /// Beyond the target: pulled back to it.
    PastTarget,
    /// Start equals target: side spring.
    SideSpring,
}

/// Caller-owned state of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeadBandAxisState {
    /// Position one step earlier, x_prev, m. `None` before the first step (no ratchet yet).
    pub previous_position: Option<f64>,
}

/// The law, with validated gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadBandAssistance {
    params: DeadBandParams,
}

impl DeadBandAssistance {
    /// Validates the gains.
    pub fn new(params: DeadBandParams) -> Result<Self, ParameterError> {
        non_negative("stiffness", params.stiffness, "N/m")?;
        non_negative("damping", params.damping, "N·s/m")?;
        non_negative("side_stiffness", params.side_stiffness, "N/m")?;
        non_negative("side_damping", params.side_damping, "N·s/m")?;
        non_negative("same_point_tolerance", params.same_point_tolerance, "m")?;
        Ok(Self { params })
    }

    /// The gains.
    pub fn params(&self) -> &DeadBandParams {
        &self.params
    }

    /// Pure evaluation of the table: force (N) and the case, for position `x` (m), velocity `v`
    /// (m/s), previous position `x_prev`, reference `x_m`, start `x_i` and target `x_f`.
    pub fn evaluate(
        &self,
        x: f64,
        v: f64,
        x_prev: f64,
        x_m: f64,
        x_i: f64,
        x_f: f64,
    ) -> (f64, DeadBandCase) {
        let p = &self.params;
        if (x_f - x_i).abs() <= p.same_point_tolerance {
            return (
                -p.side_stiffness * (x - x_f) - p.side_damping * v,
                DeadBandCase::SideSpring,
            );
        }
        // Mirror a negative-direction axis into the positive one, then mirror the force back.
        let sign = if x_f > x_i { 1.0 } else { -1.0 };
        let (x, v, x_prev, x_m, x_f) = (sign * x, sign * v, sign * x_prev, sign * x_m, sign * x_f);
        let (force, case) = if x < x_m {
            (
                -p.stiffness * (x - x_m) - p.damping * v,
                DeadBandCase::BehindReference,
            )
        } else if x > x_f {
            (
                -p.stiffness * (x - x_f) - p.damping * v,
                DeadBandCase::PastTarget,
            )
        } else if x >= x_prev {
            (0.0, DeadBandCase::InBandForward)
        } else {
            (
                -p.stiffness * (x - x_prev) - p.damping * v,
                DeadBandCase::InBandBackward,
            )
        };
        (sign * force, case)
    }

    /// One control step of `N` axes: evaluates the table with the stored `x_prev` and stores `x`.
    /// `reference` is the minimum-jerk point x_m,j of this step.
    #[inline]
    pub fn step<const N: usize>(
        &self,
        state: &mut [DeadBandAxisState; N],
        position: &[f64; N],
        velocity: &[f64; N],
        reference: &[f64; N],
        start: &[f64; N],
        target: &[f64; N],
    ) -> [f64; N] {
        let mut force = [0.0; N];
        for i in 0..N {
            let x_prev = state[i].previous_position.unwrap_or(position[i]);
            force[i] = self
                .evaluate(
                    position[i],
                    velocity[i],
                    x_prev,
                    reference[i],
                    start[i],
                    target[i],
                )
                .0;
            state[i].previous_position = Some(position[i]);
        }
        force
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 100.0;
    const D: f64 = 5.0;

    fn law() -> DeadBandAssistance {
        DeadBandAssistance::new(DeadBandParams::default()).unwrap()
    }

    /// Every row of the table (spec §4, 004 F_c,x), forward axis x_i = 0 → x_f = 0.14 m.
    #[test]
    fn every_row_forward() {
        let l = law();
        let (x_i, x_f, x_m) = (0.0, 0.14, 0.05);
        // Behind the reference.
        let (f, c) = l.evaluate(0.03, 0.1, 0.029, x_m, x_i, x_f);
        assert_eq!(c, DeadBandCase::BehindReference);
        assert!((f - (-K * (0.03 - x_m) - D * 0.1)).abs() < 1e-12);
        // In the band, moving forward: zero.
        let (f, c) = l.evaluate(0.08, 0.1, 0.079, x_m, x_i, x_f);
        assert_eq!((f, c), (0.0, DeadBandCase::InBandForward));
        // In the band, moving backward: ratchet to x_prev.
        let (f, c) = l.evaluate(0.08, -0.1, 0.0801, x_m, x_i, x_f);
        assert_eq!(c, DeadBandCase::InBandBackward);
        assert!((f - (-K * (0.08 - 0.0801) - D * -0.1)).abs() < 1e-12);
        assert!(f > 0.0, "resists moving backward");
        // Past the target.
        let (f, c) = l.evaluate(0.15, 0.05, 0.149, x_m, x_i, x_f);
        assert_eq!(c, DeadBandCase::PastTarget);
        assert!((f - (-K * (0.15 - x_f) - D * 0.05)).abs() < 1e-12);
        assert!(f < 0.0);
        // Band edges belong to the band (x_m ≤ x ≤ x_f).
        assert_eq!(
            l.evaluate(x_m, 0.0, x_m, x_m, x_i, x_f).1,
            DeadBandCase::InBandForward
        );
        assert_eq!(
            l.evaluate(x_f, 0.0, x_f, x_m, x_i, x_f).1,
            DeadBandCase::InBandForward
        );
    }

    /// The same rows mirrored: x_i = 0 → x_f = −0.14 m; every force is the negation.
    #[test]
    fn every_row_mirrored() {
        let l = law();
        let (x_i, x_f, x_m) = (0.0, -0.14, -0.05);
        let cases = [
            (-0.03, -0.1, -0.029, DeadBandCase::BehindReference),
            (-0.08, -0.1, -0.079, DeadBandCase::InBandForward),
            (-0.08, 0.1, -0.0801, DeadBandCase::InBandBackward),
            (-0.15, -0.05, -0.149, DeadBandCase::PastTarget),
        ];
        for (x, v, xp, expect) in cases {
            let (f, c) = l.evaluate(x, v, xp, x_m, x_i, x_f);
            let (f_fwd, c_fwd) = l.evaluate(-x, -v, -xp, -x_m, -x_i, -x_f);
            assert_eq!(c, expect);
            assert_eq!(c, c_fwd);
            assert!((f + f_fwd).abs() < 1e-12, "{expect:?}: {f} vs {f_fwd}");
        }
        // Direction checks in absolute terms.
        assert!(
            l.evaluate(-0.03, 0.0, -0.03, x_m, x_i, x_f).0 < 0.0,
            "pulled toward −x"
        );
        assert!(
            l.evaluate(-0.15, 0.0, -0.15, x_m, x_i, x_f).0 > 0.0,
            "pulled back from past target"
        );
        assert!(
            l.evaluate(-0.08, 0.1, -0.0801, x_m, x_i, x_f).0 < 0.0,
            "ratchet resists +x"
        );
    }

    /// An axis with start = target is a side spring of 5000 N/m (004's planar clock vertical axis).
    #[test]
    fn side_spring_when_start_equals_target() {
        let l = law();
        let (f, c) = l.evaluate(0.012, 0.0, 0.011, 0.01, 0.01, 0.01);
        assert_eq!(c, DeadBandCase::SideSpring);
        assert!((f + 5000.0 * 0.002).abs() < 1e-9);
        let (f, _) = l.evaluate(0.008, -0.1, 0.009, 0.01, 0.01, 0.01);
        assert!((f - (5000.0 * 0.002 + 20.0 * 0.1)).abs() < 1e-9);
    }

    #[test]
    fn step_keeps_previous_position_per_axis() {
        let l = law();
        let mut s = [DeadBandAxisState::default(); 2];
        let f0 = l.step(
            &mut s,
            &[0.08, 0.0],
            &[0.0, 0.0],
            &[0.05, 0.0],
            &[0.0, 0.0],
            &[0.14, 0.0],
        );
        assert_eq!(f0[0], 0.0);
        assert_eq!(s[0].previous_position, Some(0.08));
        let f1 = l.step(
            &mut s,
            &[0.079, 0.0],
            &[-0.1, 0.0],
            &[0.05, 0.0],
            &[0.0, 0.0],
            &[0.14, 0.0],
        );
        assert!(f1[0] > 0.0, "ratchet after moving back");
        assert!(
            DeadBandAssistance::new(DeadBandParams {
                stiffness: -1.0,
                ..Default::default()
            })
            .is_err()
        );
    }
}
