//! A stiff virtual wall sampled at 1 kHz on a low-damping device (Colgate & Brown; Hannaford & Ryu
//! 2002): active without the passivity controller, passive with it, and Colgate's condition
//! b > K·T/2 + B predicts which walls are passive without it.
//!
//! Set-up: a 1 kg device with physical damping b, pressed into a wall at x = 0 by a constant
//! 5 N push (a patient leaning on it), arriving at 0.05 m/s. The wall force `−K·x − B·v` (inside)
//! is computed from the samples and held for 1 ms. The energy measure is the continuous system's
//! `H = ½·m·v² + ½·K·max(x, 0)² − F_push·x` relative to its equilibrium: with a passive wall it can
//! only decrease; an active wall makes it grow.

// Test and benchmark harness code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::sim::{LinearAxisParams, LinearAxisPlant, LinearAxisState};
use rehab_physics::{
    PassivityController, PassivityParams, PassivityState, colgate_wall_is_passive,
};

const DT: f64 = 0.001;
const MASS: f64 = 1.0;
const PUSH: f64 = 5.0;

struct Run {
    /// (H − H_eq) at the start, J.
    initial: f64,
    /// Largest (H − H_eq) over the run, J.
    peak: f64,
    /// (H − H_eq) averaged over the last second, J.
    final_mean: f64,
    /// Smallest value of the passivity observer's energy, J.
    observer_min: f64,
}

fn simulate(
    device_damping: f64,
    wall_stiffness: f64,
    wall_damping: f64,
    with_pc: bool,
    seconds: f64,
) -> Run {
    let plant = LinearAxisPlant::new(
        LinearAxisParams {
            mass: MASS,
            viscous_friction: device_damping,
            coulomb_friction: 0.0,
            max_force: 1e6,
            substeps: 50,
            ..LinearAxisParams::default()
        },
        DT,
    )
    .unwrap();
    let pc = PassivityController::new(PassivityParams {
        dt: DT,
        ..PassivityParams::default()
    })
    .unwrap();
    let mut pc_state = PassivityState::default();
    let mut observer_min = 0.0_f64;
    let mut state = LinearAxisState {
        position: -0.001,
        velocity: 0.05,
    };
    let energy = |s: &LinearAxisState| {
        let pen = s.position.max(0.0);
        0.5 * MASS * s.velocity * s.velocity + 0.5 * wall_stiffness * pen * pen - PUSH * s.position
    };
    let equilibrium = {
        let pen = PUSH / wall_stiffness;
        0.5 * wall_stiffness * pen * pen - PUSH * pen
    };
    let initial = energy(&state) - equilibrium;
    let mut previous_position = state.position;
    let (mut peak, mut tail_sum, mut tail_n) = (initial, 0.0, 0);
    let ticks = (seconds / DT) as usize;
    for tick in 0..ticks {
        // The controller sees only samples: position now, backward-difference velocity.
        let x = state.position;
        let v = (x - previous_position) / DT;
        previous_position = x;
        let desired = if x > 0.0 {
            -wall_stiffness * x - wall_damping * v
        } else {
            0.0
        };
        let force = if with_pc {
            pc.step(&mut pc_state, v, desired)
        } else {
            desired
        };
        if with_pc {
            observer_min = observer_min.min(pc_state.energy);
        }
        plant.step(&mut state, force, PUSH);
        let h = energy(&state) - equilibrium;
        peak = peak.max(h);
        if tick >= ticks - 1000 {
            tail_sum += h;
            tail_n += 1;
        }
    }
    Run {
        initial,
        peak,
        final_mean: tail_sum / f64::from(tail_n),
        observer_min,
    }
}

#[test]
fn stiff_wall_on_low_damping_device_is_active_without_pc_and_passive_with_it() {
    // b = 0.5 N·s/m < K·T/2 = 2.5 N·s/m.
    assert!(!colgate_wall_is_passive(0.5, 5000.0, 0.0, DT));
    let without = simulate(0.5, 5000.0, 0.0, false, 10.0);
    assert!(
        without.final_mean > 10.0 * without.initial,
        "without PC the energy should grow: {} → {} J",
        without.initial,
        without.final_mean
    );
    let with = simulate(0.5, 5000.0, 0.0, true, 10.0);
    assert!(
        with.observer_min >= -1e-12,
        "observer went negative: {} J",
        with.observer_min
    );
    assert!(
        with.peak < 2.0 * with.initial && with.final_mean < with.initial,
        "with PC the energy must stay bounded and decay: initial {}, peak {}, final {} J",
        with.initial,
        with.peak,
        with.final_mean
    );
}

/// Colgate's condition predicts the outcome without the controller. Cases lie clearly on either
/// side; walls with `K·T/2 < b < K·T/2 + B` (where the condition is only sufficient) are left out.
#[test]
fn colgate_condition_predicts_which_walls_are_passive() {
    let cases = [
        // (b, K, B)
        (0.5, 2000.0, 0.0),
        (0.5, 5000.0, 0.0),
        (0.5, 20000.0, 0.0),
        (5.0, 2000.0, 0.0),
        (5.0, 5000.0, 0.0),
        (5.0, 5000.0, 1.0),
        (5.0, 20000.0, 0.0),
        (20.0, 20000.0, 5.0),
        (2.0, 20000.0, 1.0),
    ];
    for (b, k, wall_b) in cases {
        let predicted = colgate_wall_is_passive(b, k, wall_b, DT);
        let run = simulate(b, k, wall_b, false, 5.0);
        eprintln!(
            "b={b} K={k} B={wall_b}: initial {:.5} peak {:.5} final {:.5}",
            run.initial, run.peak, run.final_mean
        );
        if predicted {
            assert!(
                run.peak <= run.initial * (1.0 + 1e-6),
                "b={b}, K={k}, B={wall_b}: predicted passive but energy rose {} → {} J",
                run.initial,
                run.peak
            );
        } else {
            // A passive system cannot end up with more energy than it started with; an active wall
            // pumps it up (to a limit cycle once contact turns intermittent).
            assert!(
                run.peak > 1.1 * run.initial,
                "b={b}, K={k}, B={wall_b}: predicted active but energy {} → peak {} J",
                run.initial,
                run.peak
            );
        }
    }
}
