//! Pull-only wires (NeReBot, 001; spec `devices-and-safety.md`): a cuff moved by wires from fixed
//! anchors. A force asked of the cuff is shared among the wires as tensions between a taut
//! pre-tension and the largest tension; what would need a wire to push is rendered only as far
//! as pulls can. The wires also carry the limb's weight (NeReBot supports the arm from above).
//!
//! Tension distribution: `t = t_min + Uᵀ(U Uᵀ)⁻¹(F − U t_min)` (the least change from the
//! pre-tensions that gives `F`; exact for three wires), then clamped to `[t_min, t_max]`; the
//! force rendered is `U t`. No allocation: at most [`MAX_WIRES`] wires.

/// The most wires a device may have.
pub const MAX_WIRES: usize = 8;

/// The wires of a wire-driven device.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireModel {
    anchors: [[f64; 3]; MAX_WIRES],
    count: usize,
    pretension: f64,
    max_tension: f64,
}

type V3 = nalgebra::Vector3<f64>;

/// Below this determinant the wires' directions are taken as degenerate (no change from the
/// pre-tension is solved for).
const SINGULAR: f64 = 1e-12;

impl WireModel {
    /// The wires from `anchors` (the first [`MAX_WIRES`]), tensions in `[pretension, max_tension]`.
    pub fn new(anchors: &[[f64; 3]], pretension: f64, max_tension: f64) -> Self {
        let mut a = [[0.0; 3]; MAX_WIRES];
        let count = anchors.len().min(MAX_WIRES);
        a[..count].copy_from_slice(&anchors[..count]);
        Self {
            anchors: a,
            count,
            pretension,
            max_tension,
        }
    }

    /// Number of wires.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Unit vectors from the cuff at `p` toward each anchor (the direction each wire pulls).
    fn directions(&self, p: [f64; 3]) -> [V3; MAX_WIRES] {
        let mut u = [V3::zeros(); MAX_WIRES];
        for (ui, a) in u.iter_mut().zip(&self.anchors[..self.count]) {
            let d = V3::from(*a) - V3::from(p);
            *ui = d / d.norm().max(1e-9);
        }
        u
    }

    /// Tensions (into `tensions`, N) for the force `force` (N) on the cuff at `position` (m);
    /// returns the force the wires produce.
    pub fn distribute(
        &self,
        position: [f64; 3],
        force: [f64; 3],
        tensions: &mut [f64; MAX_WIRES],
    ) -> [f64; 3] {
        let u = self.directions(position);
        let n = self.count;
        let t0 = self.pretension;
        // Residual the changes from pre-tension must produce, and U Uᵀ (3 × 3).
        let r = V3::from(force) - u[..n].iter().fold(V3::zeros(), |acc, ui| acc + ui * t0);
        let g = u[..n].iter().fold(nalgebra::Matrix3::zeros(), |acc, ui| {
            acc + ui * ui.transpose()
        });
        // The least-norm change of tensions: y = (U Uᵀ)⁻¹ r, Δt_i = u_i · y.
        let y = if g.determinant().abs() < SINGULAR {
            V3::zeros()
        } else {
            g.lu().solve(&r).unwrap_or_else(V3::zeros)
        };
        let mut out = V3::zeros();
        for (i, ui) in u[..n].iter().enumerate() {
            let t = (t0 + ui.dot(&y)).clamp(self.pretension, self.max_tension);
            tensions[i] = t;
            out += ui * t;
        }
        for t in tensions[n..].iter_mut() {
            *t = 0.0;
        }
        out.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nerebot() -> WireModel {
        WireModel::new(
            &[[0.6, 0.0, 0.8], [-0.3, 0.52, 0.8], [-0.3, -0.52, 0.8]],
            2.0,
            100.0,
        )
    }

    #[test]
    fn feasible_forces_are_rendered_exactly_and_tensions_stay_in_range() {
        let w = nerebot();
        let mut t = [0.0; MAX_WIRES];
        // Upward and sideways forces within the wires' cone.
        for f in [[0.0, 0.0, 20.0], [3.0, -2.0, 25.0], [0.0, 4.0, 15.0]] {
            let got = w.distribute([0.05, -0.02, 0.0], f, &mut t);
            for k in 0..3 {
                assert!((got[k] - f[k]).abs() < 1e-9, "{f:?} → {got:?}");
            }
            assert!(t[..3].iter().all(|&x| (2.0..=100.0).contains(&x)), "{t:?}");
        }
    }

    #[test]
    fn wires_only_pull_a_downward_push_is_not_rendered() {
        let w = nerebot();
        let mut t = [0.0; MAX_WIRES];
        let got = w.distribute([0.0; 3], [0.0, 0.0, -30.0], &mut t);
        // Every wire at its pre-tension: the least upward force they can give.
        assert!(t[..3].iter().all(|&x| x == 2.0), "{t:?}");
        assert!(got[2] > 0.0, "{got:?}");
        // And a pull beyond 3 × 100 N saturates.
        let got = w.distribute([0.0; 3], [0.0, 0.0, 1000.0], &mut t);
        assert!(t[..3].iter().all(|&x| x == 100.0) && got[2] < 300.0);
    }
}
