//! The control core does not allocate per tick: one 3-axis tick of every law the device loop runs
//! (admittance + PD, virtual coupling, hybrid impedance, dead-band assistance, minimum-jerk and
//! spline references, passivity controller, limits) is counted by a global allocator after warm-up;
//! so are the device loop, the DAQ driver and a reach's SPARC (scored on the haptic thread).

// A counting global allocator needs `unsafe impl GlobalAlloc`; it only forwards to `System`.
#![allow(unsafe_code)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::control_loop::{ControlLoop, LoopCommand, ProxyCommand};
use rehab_device::driver::Device;
use rehab_device::patient::{PatientPreset, VirtualPatient};
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::sim::{AdmittanceRig, LinearAxisParams, SimulatedRobot};
use rehab_physics::limits::{limit_force, limit_velocity};
use rehab_physics::{
    AdmittanceParams, AxisMode, AxisReference, CubicSplinePath, DeadBandAssistance,
    DeadBandAxisState, DeadBandParams, HybridImpedanceController, HybridImpedanceParams,
    HybridImpedanceState, MinimumJerk, PassivityController, PassivityParams, PassivityState,
    PositionPd, SplineLimits, VirtualCoupling,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct CountingAllocator;

// Per thread: tests run in parallel, each counts only its own allocations.
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting has no effect on
// the memory handed out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn count_allocations(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn control_tick_allocates_nothing_after_warm_up() {
    let dt = 0.001;
    let mut rig = AdmittanceRig::new(
        AdmittanceParams::default(),
        PositionPd::default(),
        LinearAxisParams::default(),
        dt,
    )
    .unwrap();
    let coupling = VirtualCoupling::default();
    let hic = HybridImpedanceController::new([HybridImpedanceParams::default(); 3], dt).unwrap();
    let mut hic_state = [HybridImpedanceState::at_rest(0.0); 3];
    let assistance = DeadBandAssistance::new(DeadBandParams::default()).unwrap();
    let mut assist_state = [DeadBandAxisState::default(); 3];
    let reference = MinimumJerk::new([0.0; 3], [0.14, 0.0, 0.0], 5.0).unwrap();
    let spline = CubicSplinePath::new(
        vec![[0.0; 3], [0.05, 0.02, 0.0], [0.1, 0.0, 0.03]],
        SplineLimits::default(),
    )
    .unwrap();
    let pc = PassivityController::new(PassivityParams::default()).unwrap();
    let mut pc_state = PassivityState::default();

    let mut tick = |n: u32| {
        let t = f64::from(n) * dt;
        let s = rig.tick(1.0, 0.1);
        let x = [s.device_position, 0.0, 0.0];
        let v = [s.device_velocity, 0.0, 0.0];
        let (x_m, _, _) = reference.sample(t);
        let (x_s, v_s, a_s) = spline.sample(t);
        let fc = coupling.force_on_device(&x, &v, &x_s, &v_s);
        let refs = [0, 1, 2].map(|i| AxisReference {
            position: x_s[i],
            velocity: v_s[i],
            acceleration: a_s[i],
        });
        let sp = hic.step(
            &mut hic_state,
            &[AxisMode::Position, AxisMode::Force, AxisMode::Position],
            &refs,
            &fc,
            &[0.5; 3],
        );
        let fa = assistance.step(
            &mut assist_state,
            &x,
            &v,
            &x_m,
            &[0.0; 3],
            &[0.14, 0.0, 0.0],
        );
        let wall = pc.step(&mut pc_state, v[0], -fa[0] - sp[0].position);
        let f = limit_force([wall, fc[1], fc[2]], 50.0);
        std::hint::black_box((f, limit_velocity(v, 2.0)));
    };
    for n in 0..100 {
        tick(n);
    }
    let allocations = count_allocations(|| {
        for n in 100..5100 {
            tick(n);
        }
    });
    assert_eq!(allocations, 0, "allocations in 5000 control ticks");
    // The counter works: a Vec allocates.
    assert!(count_allocations(|| drop(std::hint::black_box(vec![1_u8; 16]))) > 0);
}

#[test]
fn device_control_loop_allocates_nothing_after_warm_up() {
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    let dt = 0.001;
    let mut patient = VirtualPatient::new(PatientPreset::Severe.params(), &profile, 3);
    patient.set_target(0.0, &[0.0; MAX_DOF], &[0.1, 0.05, 0.0, 0.0, 0.0, 0.0], None);
    // With the patient's muscles making EMG inside the loop's reads (the blocks drained as the
    // EMG publisher drains them).
    let montage = rehab_device::emg::EmgMontage::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/emg/planar_arm.toml"),
    )
    .unwrap();
    let mut robot = SimulatedRobot::new(profile.clone(), dt, 3)
        .unwrap()
        .with_patient(patient)
        .with_emg(montage, 3)
        .unwrap();
    let emg = robot.start_emg().unwrap().unwrap();
    let mut control = ControlLoop::new(profile, dt).unwrap();
    let mut proxy = ProxyCommand {
        coupling_stiffness: 500.0,
        coupling_damping: 5.0,
        plane_count: 1,
        ..Default::default()
    };
    proxy.planes[0].normal[0] = -1.0;
    proxy.planes[0].offset = -0.08;
    proxy.planes[0].stiffness = 2000.0;
    let mut tick = |n: u64| {
        proxy.sequence = n;
        proxy.position[0] = robot.state().position[0];
        control.apply(&LoopCommand::Proxy(proxy));
        if n == 1 {
            control.apply(&LoopCommand::Arm);
        }
        let reading = robot.read();
        let (command, sample) = control.tick(reading);
        robot.write(&command).unwrap();
        std::hint::black_box(sample);
        while let Some(b) = emg.blocks.pop() {
            std::hint::black_box(b);
        }
    };
    for n in 0..100 {
        tick(n);
    }
    let allocations = count_allocations(|| {
        for n in 100..5100 {
            tick(n);
        }
    });
    assert_eq!(
        allocations, 0,
        "allocations in 5000 device control-loop ticks"
    );
}

#[test]
fn the_modbus_feedback_driver_allocates_nothing_per_tick() {
    use rehab_device::daq::emulator::{DaqEmulator, EmulatorConfig};
    use rehab_device::daq::io_map::{DaqRequests, IoMap};
    use rehab_device::daq::modbus::ModbusDaq;
    use rehab_device::driver::ActuatorCommand;
    let profile = DeviceProfile::find("planar_xy", &default_profile_dir()).unwrap();
    let map = IoMap::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/io/t7_planar_xy.toml"),
    )
    .unwrap();
    let emulator = DaqEmulator::start(EmulatorConfig {
        profile: profile.clone(),
        map: map.clone(),
        patient: None,
        seed: 3,
        listen: "127.0.0.1:0".parse().unwrap(),
    })
    .unwrap();
    for pipelined in [false, true] {
        let mut map = map.clone();
        map.daq.requests = DaqRequests::Feedback;
        map.daq.pipelined = pipelined;
        map.daq.request_timeout = 0.5;
        let mut daq = ModbusDaq::connect(emulator.addr(), profile.clone(), map, 1e-3).unwrap();
        let mut force = [0.0; MAX_DOF];
        let mut tick = |n: usize| {
            // The enable line changes now and then, so its write is in the counted ticks too.
            force[0] = if n % 200 < 100 { 1.0 } else { -1.0 };
            daq.read().unwrap();
            daq.write(&ActuatorCommand {
                force,
                enabled: n % 400 < 300,
            })
            .unwrap();
        };
        for n in 0..100 {
            tick(n);
        }
        let allocations = count_allocations(|| {
            for n in 100..1100 {
                tick(n);
            }
        });
        assert_eq!(
            allocations, 0,
            "allocations in 1000 ticks of the feedback driver (pipelined: {pipelined})"
        );
    }
}

#[test]
fn a_reachs_sparc_allocates_nothing_once_prepared_or_scored_once() {
    use rehab_games::metrics::smoothness::{SparcParams, prepare_sparc, sparc};
    // A 2 s reach at 1 kHz (a 32 768-point transform), scored on the haptic thread at its end.
    let reach = |samples: u32| -> Vec<f64> {
        (0..samples)
            .map(|i| {
                let t = f64::from(i) / f64::from(samples);
                30.0 * t * t * (1.0 - t) * (1.0 - t)
            })
            .collect()
    };
    // 1 500 samples: the same transform's length as 2 000; 700: half of it.
    let (long, shorter, short) = (reach(2000), reach(1500), reach(700));
    let p = SparcParams::default();
    // Scored once, the same reach again and a shorter one of the same transform's length fit
    // what the first left.
    let first = sparc(&long, 1000.0, p).unwrap();
    let mut again = 0.0;
    let allocations = count_allocations(|| {
        again = sparc(&long, 1000.0, p).unwrap();
        std::hint::black_box(sparc(&shorter, 1000.0, p).unwrap());
    });
    assert_eq!(
        allocations, 0,
        "allocations in a reach's SPARC after warm-up"
    );
    assert_eq!(again.to_bits(), first.to_bits());
    // Prepared (the haptic thread, before its loop), a thread scores its first reaches of any
    // length up to the prepared one without allocating.
    let prepared = std::thread::Builder::new()
        .spawn(move || {
            prepare_sparc(2000, p);
            count_allocations(|| {
                std::hint::black_box(sparc(&short, 1000.0, p).unwrap());
                std::hint::black_box(sparc(&long, 1000.0, p).unwrap());
            })
        })
        .unwrap()
        .join()
        .unwrap();
    assert_eq!(
        prepared, 0,
        "allocations in the first reaches after prepare_sparc"
    );
}
