//! Binary grids: a value rounded to a step of 2⁻ⁿ in its unit has few significant bits, so a
//! stream of them compresses to a few bytes a value where a float64's noisy low bits cost eight.
//! The device protocol's senders round what they write to such grids
//! (`rehab_device::protocol::grid`), and the games' scenes their lengths and positions.

/// Positions and lengths: 2⁻²⁰ m ≈ 0.95 µm (2⁻²⁰ rad ≈ 0.95 µrad on a rotary axis).
pub const POSITION_PLACES: i32 = 20;

/// `x` rounded to the nearest multiple of 2⁻`places` (ties away from zero); NaN and infinities as
/// they are, −0 as +0. Exact: scaling by a power of two is.
pub fn on_grid(x: f64, places: i32) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let scale = 2f64.powi(places);
    (x * scale).round() / scale + 0.0
}

/// Every value of `xs` on the grid of 2⁻`places` ([`on_grid`]).
pub fn all_on_grid(xs: &mut [f64], places: i32) {
    for x in xs {
        *x = on_grid(*x, places);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_lands_on_the_grid_and_keeps_what_it_cannot_round() {
        let x = on_grid(0.123_456_789, POSITION_PLACES);
        assert!((x - 0.123_456_789).abs() <= 0.5 / f64::from(1 << POSITION_PLACES));
        // On the grid: x × 2²⁰ is an integer, so the float has at most 20 bits after the point.
        assert_eq!((x * f64::from(1 << POSITION_PLACES)).fract(), 0.0);
        assert_eq!(on_grid(x, POSITION_PLACES), x, "a value on the grid stays");
        assert!(on_grid(f64::NAN, 10).is_nan());
        assert_eq!(on_grid(f64::INFINITY, 10), f64::INFINITY);
        assert!(on_grid(-1e-9, 10).is_sign_positive(), "−0 is written +0");
    }
}
