//! One control tick on 3 axes: admittance model + outer PD + virtual coupling + hybrid impedance
//! control, as the device loop runs them. `cargo bench --workspace --bench control_tick`.

// Test and benchmark harness code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use rehab_physics::{
    AdmittanceModel, AdmittanceParams, AdmittanceState, AxisMode, AxisReference,
    HybridImpedanceController, HybridImpedanceParams, HybridImpedanceState, PositionPd,
    VirtualCoupling,
};
use std::hint::black_box;

struct Tick {
    admittance: AdmittanceModel,
    pd: PositionPd,
    coupling: VirtualCoupling,
    hic: HybridImpedanceController<3>,
    model: [AdmittanceState; 3],
    hic_state: [HybridImpedanceState; 3],
}

impl Tick {
    fn run(
        &mut self,
        position: &[f64; 3],
        velocity: &[f64; 3],
        force: &[f64; 3],
        proxy: &[f64; 3],
    ) -> [f64; 3] {
        let coupling = self
            .coupling
            .force_on_device(position, velocity, proxy, &[0.0; 3]);
        let mut command = [0.0; 3];
        for i in 0..3 {
            self.admittance
                .step(&mut self.model[i], force[i] + coupling[i], 0.0);
            command[i] = self.pd.force(&self.model[i], position[i], velocity[i]);
        }
        let refs = [AxisReference::default(); 3];
        let sp = self.hic.step(
            &mut self.hic_state,
            &[AxisMode::Position, AxisMode::Force, AxisMode::Position],
            &refs,
            force,
            &[1.0; 3],
        );
        for i in 0..3 {
            command[i] += sp[i].position;
        }
        command
    }
}

fn control_tick(c: &mut Criterion) {
    let dt = 0.001;
    let mut tick = Tick {
        admittance: AdmittanceModel::new(AdmittanceParams::default(), dt).unwrap(),
        pd: PositionPd::default(),
        coupling: VirtualCoupling::default(),
        hic: HybridImpedanceController::new([HybridImpedanceParams::default(); 3], dt).unwrap(),
        model: [AdmittanceState::default(); 3],
        hic_state: [HybridImpedanceState::at_rest(0.0); 3],
    };
    let mut n = 0_u32;
    c.bench_function("control_tick_3_axes", |b| {
        b.iter(|| {
            n = n.wrapping_add(1);
            let s = f64::from(n % 1000) * 1e-4;
            black_box(tick.run(
                black_box(&[s, -s, 0.5 * s]),
                black_box(&[0.01, 0.0, -0.01]),
                black_box(&[1.0, -2.0, 0.5]),
                black_box(&[0.01, 0.0, 0.0]),
            ))
        });
    });
}

/// Baseline in the same run: the same admittance work when the discretisation is recomputed every
/// tick (what a law that re-derives its coefficients from changing gains would pay).
fn rediscretise_each_tick(c: &mut Criterion) {
    let mut state = [AdmittanceState::default(); 3];
    c.bench_function("admittance_3_axes_rediscretised_each_tick", |b| {
        b.iter(|| {
            let model =
                AdmittanceModel::new(black_box(AdmittanceParams::default()), 0.001).unwrap();
            for s in &mut state {
                model.step(s, black_box(1.0), 0.0);
            }
            black_box(state)
        });
    });
}

criterion_group!(benches, control_tick, rediscretise_each_tick);
criterion_main!(benches);
