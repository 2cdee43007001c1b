//! One tick of the device's control loop (`ControlLoop::tick`: sensor checks, watchdog, coupling
//! with a contact plane through the passivity controller, force limit, boundary, safety checks,
//! admittance model, outer PD), closed with the simulated planar robot and a virtual patient,
//! against a baseline in the same run that steps only the simulated robot with the same command.
//! `cargo bench -p rehab-device --bench control_loop_tick`.

// Benchmark harness code: a failed unwrap is a failed benchmark.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use rehab_device::control_loop::{ControlLoop, LoopCommand, ProxyCommand};
use rehab_device::driver::{ActuatorCommand, Device};
use rehab_device::patient::{PatientPreset, VirtualPatient};
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::sim::SimulatedRobot;
use std::hint::black_box;

const DT: f64 = 0.001;

fn robot(profile: &DeviceProfile) -> SimulatedRobot {
    let mut patient = VirtualPatient::new(PatientPreset::Moderate.params(), profile, 3);
    patient.set_target(0.0, &[0.0; MAX_DOF], &[0.1, 0.05, 0.0, 0.0, 0.0, 0.0], None);
    SimulatedRobot::new(profile.clone(), DT, 3)
        .unwrap()
        .with_patient(patient)
}

fn proxy() -> ProxyCommand {
    let mut proxy = ProxyCommand {
        coupling_stiffness: 500.0,
        coupling_damping: 5.0,
        plane_count: 1,
        ..Default::default()
    };
    proxy.planes[0].normal[0] = -1.0;
    proxy.planes[0].offset = -0.08;
    proxy.planes[0].stiffness = 2000.0;
    proxy
}

fn bench(c: &mut Criterion) {
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();

    let mut sim = robot(&profile);
    let command = ActuatorCommand {
        force: [1.0, 0.5, 0.0, 0.0, 0.0, 0.0],
        enabled: true,
    };
    c.bench_function("baseline_simulated_robot_only", |b| {
        b.iter(|| {
            let reading = sim.read();
            black_box(&reading);
            sim.write(black_box(&command)).unwrap();
        });
    });

    let mut sim = robot(&profile);
    let mut control = ControlLoop::new(profile.clone(), DT).unwrap();
    let mut proxy = proxy();
    let mut n = 0_u64;
    control.apply(&LoopCommand::Proxy(proxy));
    control.apply(&LoopCommand::Arm);
    c.bench_function("control_loop_tick_planar_armed_with_robot", |b| {
        b.iter(|| {
            n += 1;
            proxy.sequence = n;
            proxy.position[0] = sim.state().position[0];
            control.apply(&LoopCommand::Proxy(proxy));
            let reading = sim.read();
            let (command, sample) = control.tick(reading);
            sim.write(&command).unwrap();
            black_box(sample);
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
