//! References for passive exercises: a cubic spline through taught via points (NeReBot, 001) and
//! a circle with a logistic velocity profile (ELISE, 000 eq 10–11).

use crate::error::{ParameterError, in_range, positive};

/// Speed and acceleration limits of a spline path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplineLimits {
    /// Operator-set speed, m/s (or rad/s for joint-space points): the path's peak speed, unless the
    /// acceleration limit makes it slower. Must lie in `speed_range`. Default 0.03 m/s.
    pub max_speed: f64,
    /// Largest acceleration magnitude, m/s², > 0. Default 0.1 m/s² (GAP: 001 names the limit, not its value).
    pub max_acceleration: f64,
    /// Accepted `max_speed` range, (min, max). Default NeReBot's 5–60 mm/s (001).
    pub speed_range: (f64, f64),
}

impl Default for SplineLimits {
    fn default() -> Self {
        Self {
            max_speed: 0.03,
            max_acceleration: 0.1,
            speed_range: (0.005, 0.060),
        }
    }
}

/// A clamped cubic spline through via points in `D` dimensions, at rest at both ends, time-scaled
/// so that its peak speed equals `max_speed` or its peak acceleration equals `max_acceleration`,
/// whichever binds first. Knot times follow the chord lengths between via points.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSplinePath<const D: usize> {
    points: Vec<[f64; D]>,
    /// Knot times, s, starting at 0.
    times: Vec<f64>,
    /// Second derivatives at the knots (the spline's moments).
    moments: Vec<[f64; D]>,
    peak_speed: f64,
    peak_acceleration: f64,
}

/// Samples per segment when searching for the peak speed (then refined by golden section).
const SPEED_SAMPLES_PER_SEGMENT: u32 = 64;

impl<const D: usize> CubicSplinePath<D> {
    /// Builds the path. Needs at least two points; consecutive points must differ; every coordinate
    /// finite. Allocates (once, here); sampling does not.
    pub fn new(points: Vec<[f64; D]>, limits: SplineLimits) -> Result<Self, ParameterError> {
        let (lo, hi) = limits.speed_range;
        positive("speed_range.min", lo, f64::INFINITY, "m/s")?;
        in_range("max_speed", limits.max_speed, lo, hi, "m/s")?;
        positive(
            "max_acceleration",
            limits.max_acceleration,
            f64::INFINITY,
            "m/s²",
        )?;
        if points.len() < 2 {
            return Err(ParameterError::Inconsistent(format!(
                "a spline path needs at least 2 via points, got {}",
                points.len()
            )));
        }
        if let Some((i, _)) = points
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|x| !x.is_finite()))
        {
            return Err(ParameterError::Inconsistent(format!(
                "via point {i} has a coordinate that is not finite"
            )));
        }
        let mut durations = Vec::with_capacity(points.len() - 1);
        for (i, pair) in points.windows(2).enumerate() {
            let chord = distance(&pair[0], &pair[1]);
            if chord <= 1e-9 {
                return Err(ParameterError::Inconsistent(format!(
                    "via points {i} and {} coincide (distance {chord} m); remove one",
                    i + 1
                )));
            }
            durations.push(chord / limits.max_speed);
        }
        let mut path = Self::solve(points, &durations);
        // Uniform time scaling by λ divides speeds by λ and accelerations by λ²; pick λ so that the
        // binding limit is met with equality.
        let lambda = (path.peak_speed / limits.max_speed)
            .max((path.peak_acceleration / limits.max_acceleration).sqrt())
            // The peak-speed search is accurate to ~1e-12; keep the limit a limit.
            * (1.0 + 1e-10);
        for h in &mut durations {
            *h *= lambda;
        }
        path = Self::solve(path.points, &durations);
        Ok(path)
    }

    fn solve(points: Vec<[f64; D]>, durations: &[f64]) -> Self {
        let n = points.len();
        let mut times = Vec::with_capacity(n);
        let mut t = 0.0;
        times.push(0.0);
        for h in durations {
            t += h;
            times.push(t);
        }
        // Clamped spline (zero end slopes): tridiagonal system in the moments, per dimension.
        let mut moments = vec![[0.0; D]; n];
        let mut sub = vec![0.0; n];
        let mut diag = vec![0.0; n];
        let mut sup = vec![0.0; n];
        for i in 0..n {
            let h_prev = if i > 0 { durations[i - 1] } else { 0.0 };
            let h_next = if i + 1 < n { durations[i] } else { 0.0 };
            sub[i] = h_prev;
            diag[i] = 2.0 * (h_prev + h_next);
            sup[i] = h_next;
        }
        for dim in 0..D {
            let mut rhs = vec![0.0; n];
            for (i, r) in rhs.iter_mut().enumerate() {
                let slope_next = if i + 1 < n {
                    (points[i + 1][dim] - points[i][dim]) / durations[i]
                } else {
                    0.0
                };
                let slope_prev = if i > 0 {
                    (points[i][dim] - points[i - 1][dim]) / durations[i - 1]
                } else {
                    0.0
                };
                *r = 6.0 * (slope_next - slope_prev);
            }
            // Thomas algorithm (the matrix is strictly diagonally dominant).
            let mut c = vec![0.0; n];
            let mut d = vec![0.0; n];
            for i in 0..n {
                let denom = diag[i] - if i > 0 { sub[i] * c[i - 1] } else { 0.0 };
                c[i] = sup[i] / denom;
                d[i] = (rhs[i] - if i > 0 { sub[i] * d[i - 1] } else { 0.0 }) / denom;
            }
            for i in (0..n).rev() {
                let next = if i + 1 < n { moments[i + 1][dim] } else { 0.0 };
                moments[i][dim] = d[i] - c[i] * next;
            }
        }
        let mut path = Self {
            points,
            times,
            moments,
            peak_speed: 0.0,
            peak_acceleration: 0.0,
        };
        path.peak_acceleration = path.moments.iter().map(norm).fold(0.0, f64::max);
        path.peak_speed = path.find_peak_speed();
        path
    }

    fn find_peak_speed(&self) -> f64 {
        let mut best = 0.0_f64;
        for w in self.times.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            let h = (t1 - t0) / f64::from(SPEED_SAMPLES_PER_SEGMENT);
            let mut best_t = t0;
            let mut best_here = 0.0;
            for k in 0..=SPEED_SAMPLES_PER_SEGMENT {
                let t = t0 + f64::from(k) * h;
                let s = norm(&self.sample(t).1);
                if s > best_here {
                    best_here = s;
                    best_t = t;
                }
            }
            // Golden-section refinement around the best sample.
            let (mut a, mut b) = ((best_t - h).max(t0), (best_t + h).min(t1));
            let g = 0.5 * (5.0_f64.sqrt() - 1.0);
            for _ in 0..60 {
                let c = b - g * (b - a);
                let d = a + g * (b - a);
                if norm(&self.sample(c).1) > norm(&self.sample(d).1) {
                    b = d;
                } else {
                    a = c;
                }
            }
            best = best.max(best_here).max(norm(&self.sample(0.5 * (a + b)).1));
        }
        best
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Times at which the path passes each via point, s.
    pub fn knot_times(&self) -> &[f64] {
        &self.times
    }

    /// Peak speed along the path (m/s).
    pub fn peak_speed(&self) -> f64 {
        self.peak_speed
    }

    /// Peak acceleration magnitude (m/s²), reached at a via point.
    pub fn peak_acceleration(&self) -> f64 {
        self.peak_acceleration
    }

    /// Position, velocity and acceleration at time `t` (s); at rest at the end points outside
    /// `[0, duration]` (at the end times themselves the acceleration is the spline's one-sided value).
    pub fn sample(&self, t: f64) -> ([f64; D], [f64; D], [f64; D]) {
        let zero = [0.0; D];
        let last = self.points.len() - 1;
        if t < 0.0 {
            return (self.points[0], zero, zero);
        }
        if t > self.duration() {
            return (self.points[last], zero, zero);
        }
        // Segment i with times[i] ≤ t < times[i+1].
        let i = self
            .times
            .partition_point(|&ti| ti <= t)
            .saturating_sub(1)
            .min(last - 1);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let h = t1 - t0;
        let (a, b) = (t1 - t, t - t0);
        let (m0, m1) = (&self.moments[i], &self.moments[i + 1]);
        let (y0, y1) = (&self.points[i], &self.points[i + 1]);
        let mut p = zero;
        let mut v = zero;
        let mut acc = zero;
        for d in 0..D {
            p[d] = m0[d] * a * a * a / (6.0 * h)
                + m1[d] * b * b * b / (6.0 * h)
                + (y0[d] / h - m0[d] * h / 6.0) * a
                + (y1[d] / h - m1[d] * h / 6.0) * b;
            v[d] = -m0[d] * a * a / (2.0 * h) + m1[d] * b * b / (2.0 * h) + (y1[d] - y0[d]) / h
                - (m1[d] - m0[d]) * h / 6.0;
            acc[d] = (m0[d] * a + m1[d] * b) / h;
        }
        (p, v, acc)
    }
}

fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (y - x) * (y - x))
        .sum::<f64>()
        .sqrt()
}

fn norm<const D: usize>(a: &[f64; D]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Parameters of the ELISE circle exercise (000 Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogisticCircleParams {
    /// Circle centre (d, e), m. Default (0.3, 0).
    pub centre: [f64; 2],
    /// Radius r, m, > 0. Default 0.1 m.
    pub radius: f64,
    /// Start angle about the centre, rad. Default π/2 (the table's start point (0.3, 0.1)).
    pub start_angle: f64,
    /// Maximum speed V_C, m/s, > 0. Default 0.4 m/s.
    pub max_speed: f64,
    /// Rate of change f, 1/s, > 0. Default 10 1/s.
    pub rate: f64,
    /// Acceleration time t1, s. Default 3 s.
    pub acceleration_time: f64,
    /// Deceleration time t2, s, > t1. Default 97 s.
    pub deceleration_time: f64,
    /// +1 counter-clockwise, −1 clockwise. Default +1.
    pub direction: f64,
}

impl Default for LogisticCircleParams {
    fn default() -> Self {
        Self {
            centre: [0.3, 0.0],
            radius: 0.1,
            start_angle: std::f64::consts::FRAC_PI_2,
            max_speed: 0.4,
            rate: 10.0,
            acceleration_time: 3.0,
            deceleration_time: 97.0,
            direction: 1.0,
        }
    }
}

/// A circle traversed with the speed `V*(t) = V_C·[σ(f(t − t1)) − σ(f(t − t2))]`.
///
/// 000 eq 11 prints a `+` between the two logistic terms, which would accelerate to `2·V_C`
/// instead of stopping; the minus sign makes `t2` the deceleration time, as the text defines it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogisticCircle {
    params: LogisticCircleParams,
    /// s(0) offset so that the path starts at the start angle.
    s0: f64,
}

fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// ln(1 + eˣ) without overflow.
fn softplus(x: f64) -> f64 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

impl LogisticCircle {
    /// Validates the parameters.
    pub fn new(params: LogisticCircleParams) -> Result<Self, ParameterError> {
        positive("radius", params.radius, f64::INFINITY, "m")?;
        positive("max_speed", params.max_speed, f64::INFINITY, "m/s")?;
        positive("rate", params.rate, f64::INFINITY, "1/s")?;
        in_range(
            "acceleration_time",
            params.acceleration_time,
            0.0,
            f64::MAX,
            "s",
        )?;
        in_range(
            "deceleration_time",
            params.deceleration_time,
            params.acceleration_time,
            f64::MAX,
            "s",
        )?;
        in_range("start_angle", params.start_angle, -1e3, 1e3, "rad")?;
        if params.direction != 1.0 && params.direction != -1.0 {
            return Err(ParameterError::Inconsistent(format!(
                "direction must be +1 or −1, got {}",
                params.direction
            )));
        }
        for c in params.centre {
            in_range("centre", c, -1e3, 1e3, "m")?;
        }
        let mut circle = Self { params, s0: 0.0 };
        circle.s0 = circle.raw_distance(0.0);
        Ok(circle)
    }

    fn raw_distance(&self, t: f64) -> f64 {
        let p = &self.params;
        p.max_speed / p.rate
            * (softplus(p.rate * (t - p.acceleration_time))
                - softplus(p.rate * (t - p.deceleration_time)))
    }

    /// Speed V*(t), m/s.
    pub fn speed(&self, t: f64) -> f64 {
        let p = &self.params;
        p.max_speed
            * (sigmoid(p.rate * (t - p.acceleration_time))
                - sigmoid(p.rate * (t - p.deceleration_time)))
    }

    /// Arc length travelled since t = 0, m: ∫₀ᵗ V*.
    pub fn distance(&self, t: f64) -> f64 {
        self.raw_distance(t) - self.s0
    }

    /// Time after which the speed is below 1e-6·V_C, s.
    pub fn end_time(&self) -> f64 {
        self.params.deceleration_time + 14.0 / self.params.rate
    }

    /// Position, velocity and acceleration at time `t` (s), m, m/s, m/s².
    pub fn sample(&self, t: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let p = &self.params;
        let phi = p.start_angle + p.direction * self.distance(t) / p.radius;
        let (sin, cos) = phi.sin_cos();
        let speed = self.speed(t);
        let s1 = sigmoid(p.rate * (t - p.acceleration_time));
        let s2 = sigmoid(p.rate * (t - p.deceleration_time));
        let tangential = p.max_speed * p.rate * (s1 * (1.0 - s1) - s2 * (1.0 - s2));
        let tangent = [-sin * p.direction, cos * p.direction];
        let inward = [-cos, -sin];
        let normal = speed * speed / p.radius;
        (
            [p.centre[0] + p.radius * cos, p.centre[1] + p.radius * sin],
            [speed * tangent[0], speed * tangent[1]],
            [
                tangential * tangent[0] + normal * inward[0],
                tangential * tangent[1] + normal * inward[1],
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn taught_points() -> Vec<[f64; 3]> {
        // An arm-elevation path taught at five via points (m).
        vec![
            [0.0, 0.0, 0.0],
            [0.05, 0.02, 0.03],
            [0.10, 0.05, 0.08],
            [0.12, 0.10, 0.12],
            [0.08, 0.15, 0.15],
        ]
    }

    #[test]
    fn spline_passes_via_points_at_rest_at_ends() {
        let path = CubicSplinePath::new(taught_points(), SplineLimits::default()).unwrap();
        for (p, &t) in taught_points().iter().zip(path.knot_times()) {
            let (q, _, _) = path.sample(t);
            for d in 0..3 {
                assert!((q[d] - p[d]).abs() < 1e-12, "{q:?} vs {p:?}");
            }
        }
        let (_, v0, _) = path.sample(1e-9);
        let (_, v1, _) = path.sample(path.duration() - 1e-9);
        assert!(norm(&v0) < 1e-9 && norm(&v1) < 1e-9);
    }

    /// 001: operator speed 5–60 mm/s; speed and acceleration limits hold on a dense grid.
    #[test]
    fn spline_respects_speed_and_acceleration_limits() {
        for (speed, acc) in [(0.005, 0.1), (0.03, 0.1), (0.06, 0.1), (0.06, 0.01)] {
            let limits = SplineLimits {
                max_speed: speed,
                max_acceleration: acc,
                ..SplineLimits::default()
            };
            let path = CubicSplinePath::new(taught_points(), limits).unwrap();
            let n = 200_000;
            let (mut vmax, mut amax) = (0.0_f64, 0.0_f64);
            for i in 0..=n {
                let t = path.duration() * f64::from(i) / f64::from(n);
                let (_, v, a) = path.sample(t);
                vmax = vmax.max(norm(&v));
                amax = amax.max(norm(&a));
            }
            // Acceleration is linear per segment: its peak is at a via point.
            for &t in path.knot_times() {
                amax = amax.max(norm(&path.sample(t).2));
            }
            assert!(vmax <= speed * (1.0 + 1e-9), "{speed}: {vmax}");
            assert!(amax <= acc * (1.0 + 1e-9), "{acc}: {amax}");
            // One limit binds: the operator's speed is reached unless acceleration is limiting.
            assert!(
                (vmax - speed).abs() < 1e-6 * speed || (amax - acc).abs() < 1e-6 * acc,
                "neither limit reached: {vmax} {amax}"
            );
        }
    }

    #[test]
    fn spline_rejects_bad_input_with_the_reason() {
        let l = SplineLimits::default();
        let e = CubicSplinePath::new(vec![[0.0; 2]], l).unwrap_err();
        assert!(e.to_string().contains("at least 2 via points"));
        let e = CubicSplinePath::new(vec![[0.0; 2], [0.0; 2]], l).unwrap_err();
        assert!(e.to_string().contains("via points 0 and 1 coincide"));
        let fast = SplineLimits {
            max_speed: 0.1,
            ..l
        };
        let e = CubicSplinePath::new(vec![[0.0; 2], [1.0; 2]], fast).unwrap_err();
        assert!(
            e.to_string()
                .contains("max_speed = 0.1 m/s is out of range"),
            "{e}"
        );
        let e = CubicSplinePath::new(vec![[0.0; 2], [f64::NAN, 0.0]], l).unwrap_err();
        assert!(e.to_string().contains("via point 1"));
    }

    /// 000 Table 2 circle (d = 0.3, e = 0, r = 0.1, V_C = 0.4, f = 10, t1 = 3, t2 = 97), with the sign
    /// of eq 11 corrected: it starts and ends at rest and cruises at V_C.
    #[test]
    fn logistic_circle_accelerates_cruises_and_decelerates() {
        let c = LogisticCircle::new(LogisticCircleParams::default()).unwrap();
        assert!(c.speed(0.0) < 1e-12);
        assert!((c.speed(50.0) - 0.4).abs() < 1e-12);
        assert!(c.speed(c.end_time()) < 1e-6 * 0.4);
        assert!((c.speed(3.0) - 0.2).abs() < 1e-9, "half speed at t1");
        let (p0, _, _) = c.sample(0.0);
        assert!((p0[0] - 0.3).abs() < 1e-12 && (p0[1] - 0.1).abs() < 1e-12);
        // Every sample lies on the circle.
        for i in 0..1000 {
            let (p, v, a) = c.sample(f64::from(i) * 0.1);
            let r = ((p[0] - 0.3).powi(2) + p[1].powi(2)).sqrt();
            assert!((r - 0.1).abs() < 1e-12);
            // Velocity tangent to the circle.
            assert!((v[0] * (p[0] - 0.3) + v[1] * p[1]).abs() < 1e-12);
            assert!(a.iter().all(|x| x.is_finite()));
        }
        // Distance = ∫ speed: 0.4·(97 − 3) m to within the logistic tails.
        let total = c.distance(c.end_time() + 10.0);
        assert!((total - 0.4 * 94.0).abs() < 1e-6, "{total}");
        // Numerical integral of the speed agrees with the closed form.
        let dt = 1e-3;
        let integral: f64 = (0..20_000)
            .map(|i| c.speed((f64::from(i) + 0.5) * dt) * dt)
            .sum();
        assert!((integral - c.distance(20.0)).abs() < 1e-6);
    }

    #[test]
    fn logistic_circle_rejects_swapped_times() {
        let p = LogisticCircleParams {
            acceleration_time: 10.0,
            deceleration_time: 5.0,
            ..Default::default()
        };
        let e = LogisticCircle::new(p).unwrap_err();
        assert!(
            e.to_string()
                .contains("deceleration_time = 5 s is out of range")
        );
    }
}
