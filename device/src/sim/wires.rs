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

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Solves `m x = b` by Cramer's rule (`None` when singular).
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let d = det3(m);
    if !d.is_finite() || d.abs() < 1e-12 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = b[r];
        }
        *xk = det3(mk) / d;
    }
    Some(x)
}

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
    fn directions(&self, p: [f64; 3]) -> [[f64; 3]; MAX_WIRES] {
        let mut u = [[0.0; 3]; MAX_WIRES];
        for (ui, a) in u.iter_mut().zip(&self.anchors[..self.count]) {
            let d = sub(*a, p);
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
            *ui = [d[0] / n, d[1] / n, d[2] / n];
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
        // Residual the changes from pre-tension must produce.
        let mut r = force;
        for ui in &u[..n] {
            for k in 0..3 {
                r[k] -= t0 * ui[k];
            }
        }
        // U Uᵀ (3 × 3).
        let mut g = [[0.0; 3]; 3];
        for ui in &u[..n] {
            for a in 0..3 {
                for b in 0..3 {
                    g[a][b] += ui[a] * ui[b];
                }
            }
        }
        let y = solve3(g, r).unwrap_or([0.0; 3]);
        let mut out = [0.0; 3];
        for (i, ui) in u[..n].iter().enumerate() {
            let dt = ui[0] * y[0] + ui[1] * y[1] + ui[2] * y[2];
            let t = (t0 + dt).clamp(self.pretension, self.max_tension);
            tensions[i] = t;
            for k in 0..3 {
                out[k] += t * ui[k];
            }
        }
        for t in tensions[n..].iter_mut() {
            *t = 0.0;
        }
        out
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
