//! Hardware in the loop across processes: the DAQ emulator (`rehab device emulate-daq`, a T7
//! wired to a simulated planar robot with the virtual patient), the device process driving it over
//! Modbus TCP on loopback (`rehab device --driver modbus-tcp://…`), and a headless clock session
//! through the app's haptic thread, recorded. The same session on the simulated device is the
//! reference: the HIL session must complete the same reaches, with a mean reach time within 25 %
//! and a mean farthest excursion of the outward reaches within 10 % of the simulated one, and
//! verify bit for bit. (Indicators that depend on the speed profile are not compared: the device
//! stamps samples with its tick count, and on a loaded machine its ticks and the emulator's plant
//! drift apart by milliseconds, which makes the HIL speed signal noisy; the geometry and the
//! timing of the reaches are what the hardware path must preserve.)

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_tests::process::{
    KillOnDrop, analyze_json, free_port, rehab_binary, serial, start_daq_emulator,
    start_device_on_daq,
};
use std::path::{Path, PathBuf};
use std::process::Command;

fn assets(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
        .display()
        .to_string()
}

/// `rehab device emulate-daq` (the planar_xy robot on the shipped T7 map, Modbus on a free
/// loopback port) with `extra` arguments; the process, killed when dropped, and its Modbus address.
fn emulator(extra: &[&str]) -> (KillOnDrop, String) {
    let map = PathBuf::from(assets("assets/io/t7_planar_xy.toml"));
    let (emulator, modbus, _) = start_daq_emulator("planar_xy", &map, extra);
    (emulator, modbus)
}

fn session(zenoh: &[String], device: &str, out: &Path) -> String {
    let exercise =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../app/tests/data/clock_planar_short.toml");
    let o = Command::new(rehab_binary())
        .args(zenoh)
        .args([
            "session",
            "--headless",
            "--device",
            device,
            "--patient",
            "healthy",
        ])
        .arg("--exercise")
        .arg(&exercise)
        .arg("--until-done")
        .arg("--out")
        .arg(out)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{device}: {stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

/// Mean farthest distance from the start (the origin) over the outward reaches, m.
fn mean_excursion(file: &Path) -> f64 {
    use rehab_games::event::EventKind;
    let r = rehab_app::recording::reader::Recording::read(file).unwrap();
    let mut shown = None;
    let mut excursions = Vec::new();
    for (t, e) in &r.events {
        match &e.kind {
            EventKind::TargetShown { direction, .. } if direction != "centre" => shown = Some(*t),
            EventKind::TargetReached { .. } | EventKind::ReachTimedOut { .. } => {
                if let Some(from) = shown.take() {
                    let far = r
                        .states
                        .iter()
                        .filter(|(st, _)| *st >= from && *st <= *t)
                        .map(|(_, s)| s.position[0].hypot(s.position[1]))
                        .fold(0.0, f64::max);
                    excursions.push(far);
                }
            }
            _ => {}
        }
    }
    assert!(!excursions.is_empty());
    excursions.iter().sum::<f64>() / excursions.len() as f64
}

/// (mean reach time of the outward reaches, s; reaches reached)
fn reach_means(file: &Path) -> (f64, usize) {
    let v = analyze_json(file);
    let reaches = v["reaches"].as_array().unwrap();
    let outward: Vec<&serde_json::Value> = reaches
        .iter()
        .filter(|r| r["direction"] != "centre")
        .collect();
    let n = outward.len() as f64;
    let time = outward
        .iter()
        .map(|r| r["duration_s"].as_f64().unwrap())
        .sum::<f64>()
        / n;
    let reached = reaches.iter().filter(|r| r["reached"] == true).count();
    (time, reached)
}

#[test]
fn a_clock_session_through_the_emulated_daq_behaves_like_the_simulated_device() {
    let _turn = serial();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("daq_session");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The shipped map, with a request timeout for a loaded 2-core CI machine running four
    // processes (the shipped 5 ms is for a T7 on its own Ethernet link).
    let map_text = std::fs::read_to_string(assets("assets/io/t7_planar_xy.toml")).unwrap();
    let map = dir.join("t7_planar_xy_ci.toml");
    std::fs::write(
        &map,
        map_text.replace("request_timeout = 0.005", "request_timeout = 0.1"),
    )
    .unwrap();
    let (device_port, emulator_port) = (free_port(), free_port());
    let id = format!("hil-{device_port}");

    let (_emulator, modbus) = emulator(&[
        "--patient",
        "healthy",
        "--device-id",
        &id,
        "--listen",
        &format!("tcp/127.0.0.1:{emulator_port}"),
    ]);

    let _device = start_device_on_daq(&modbus, "planar_xy", &map, &id, device_port);

    let hil = dir.join("hil.mcap");
    let zenoh = vec![
        "--connect".to_owned(),
        format!("tcp/127.0.0.1:{device_port}"),
        "--connect".to_owned(),
        format!("tcp/127.0.0.1:{emulator_port}"),
    ];
    let stdout = session(&zenoh, &format!("id:{id}"), &hil);
    assert!(
        stdout.contains("movements completed: 16 of 16"),
        "HIL: {stdout}"
    );

    let sim = dir.join("sim.mcap");
    let stdout = session(&[], "sim:planar_xy", &sim);
    assert!(
        stdout.contains("movements completed: 16 of 16"),
        "sim: {stdout}"
    );

    let (hil_time, hil_reached) = reach_means(&hil);
    let (sim_time, sim_reached) = reach_means(&sim);
    assert_eq!(hil_reached, sim_reached);
    assert!(
        (hil_time - sim_time).abs() <= 0.25 * sim_time,
        "mean reach time: HIL {hil_time:.3} s, simulated {sim_time:.3} s"
    );
    let (hil_far, sim_far) = (mean_excursion(&hil), mean_excursion(&sim));
    assert!(
        (hil_far - sim_far).abs() <= 0.1 * sim_far,
        "mean farthest excursion: HIL {hil_far:.4} m, simulated {sim_far:.4} m"
    );
    let recording = rehab_app::recording::reader::Recording::read(&hil).unwrap();
    let v = rehab_app::replay::verify(&recording).unwrap();
    assert_eq!(v.divergence, None);
    // The map's upper-arm accelerometer on AIN4 reaches the state message through the DAQ
    // (volts on the emulated T7's input, m/s² in the driver), and the app reconstructs the arm
    // from it: every sample's swivel measured, the elbow's motion in rehab analyze.
    let (_, last) = recording.states.last().unwrap();
    let radial = last
        .upper_arm_acceleration()
        .expect("the accelerometer through the DAQ");
    assert!(
        (3.0..11.0).contains(&radial),
        "radial acceleration {radial} m/s²"
    );
    // Recorded at every tenth device tick (`recording::ARM_JOINTS_EVERY`).
    assert!(
        recording.arm_joints.len() > 100,
        "{}",
        recording.arm_joints.len()
    );
    assert!(
        recording
            .arm_joints
            .iter()
            .all(|(_, j)| j.measured_swivel == 1)
    );
    let joints = analyze_json(&hil)["joints"].clone();
    assert_eq!(joints["measured_swivel"], true, "{joints}");
}

/// The emulated T7 answering each request after 1 ms (a T7 over Ethernet, LabJack's datasheet
/// appendix A-1): the device process measures the round trip at start, says it cannot run the
/// profile's 1 kHz and at what rate it runs instead — or, where the round trip is slower than the
/// profile's gains allow (two requests a tick on a loaded 2-core VM: ~130–200 Hz), refuses to run
/// and says why; one request a tick (pipelined) sustains more than two (reads, then the write):
/// about twice on an idle machine, 1.2–1.6× measured on CI's VMs.
#[test]
fn a_t7_answering_in_a_millisecond_cannot_run_1khz_and_the_device_says_at_what_rate_it_runs() {
    let _turn = serial();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("daq_session_t7_latency");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rehab = rehab_binary();
    let (_emulator, modbus) = emulator(&["--t7-latency-ms", "1.0"]);
    let map_text = std::fs::read_to_string(assets("assets/io/t7_planar_xy.toml")).unwrap();
    let mut rates = Vec::new();
    for pipelined in [false, true] {
        let map = dir.join(format!("pipelined_{pipelined}.toml"));
        let text = map_text
            .replace("request_timeout = 0.005", "request_timeout = 0.1")
            .replace("pipelined = false", &format!("pipelined = {pipelined}"));
        std::fs::write(&map, text).unwrap();
        let out = Command::new(&rehab)
            .args(["device", "--driver"])
            .arg(format!("modbus-tcp://{modbus}"))
            .args(["--profile", "planar_xy", "--io"])
            .arg(&map)
            .args(["--listen"])
            .arg(format!("tcp/127.0.0.1:{}", free_port()))
            .args(["--duration", "1"])
            .env("RUST_LOG", "warn")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let sustains = stderr
            .split("round trip sustains ")
            .nth(1)
            .map(|rest| rest.trim_start_matches("only "))
            .and_then(|rest| rest.split(" Hz").next())
            .and_then(|n| n.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("pipelined {pipelined}: no rate said: {stderr}"));
        if out.status.success() {
            assert!(
                stderr.contains("not the configured 1000 Hz: running the control loop at"),
                "{stderr}"
            );
        } else {
            // Too slow for the profile's PD gains: refused at start, with the rate and the bound.
            assert!(
                stderr.contains("cannot run slower than it was set for")
                    && stderr.contains("this profile needs at least"),
                "pipelined {pipelined}: {stderr}"
            );
        }
        assert!(sustains < 1000.0, "pipelined {pipelined}: {sustains} Hz");
        rates.push(sustains);
    }
    assert!(
        rates[1] > 1.1 * rates[0],
        "one request a tick sustains {} Hz, two {} Hz",
        rates[1],
        rates[0]
    );
}
