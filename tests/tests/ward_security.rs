//! The ward closed, through the real processes (issue 18): certificates made by `rehab pki`,
//! configurations by `rehab ward config`, the router `rehab router` with TLS and access control,
//! a station `rehab-device --ward`; then clients holding each kind of certificate (or none) try
//! what their role may and may not do.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
#![allow(clippy::disallowed_methods)] // Wall-clock timeouts of a test harness.

use rehab_app::ward::{Attention, WardBoard, WardWatch};
use rehab_device::client::{DeviceClient, DeviceStreams};
use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::{ControlAction, SessionSummaryMsg};
use rehab_device::ward::configs::read_config;
use rehab_device::zenoh_config::ZenohArgs;
use rehab_tests::process::{
    ASSETS, KillGroupOnDrop, KillOnDrop, arm_with_heartbeats, device_binary, free_port, heartbeats,
    rehab_binary, serial, wait_for, wait_until,
};
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use zenoh::Wait as _;

struct Ward {
    dir: PathBuf,
    router_port: u16,
}

impl Ward {
    /// A ward file with two stations, a console and a display, its PKI and its configurations,
    /// all made by the `rehab` command line.
    fn new(name: &str) -> Self {
        Self::with_router_options(name, "")
    }

    /// The same ward with `extra` lines in the ward file's `[router]` table.
    fn with_router_options(name: &str, extra: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("rehab-ward-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let router_port = free_port();
        std::fs::write(
            dir.join("ward.toml"),
            format!(
                "name = \"unit3\"\n[router]\nlisten = \"tls/127.0.0.1:{router_port}\"\n\
                 connect = \"tls/127.0.0.1:{router_port}\"\nhosts = [\"127.0.0.1\"]\n{extra}\n\
                 [[station]]\nid = \"bed1\"\n[[station]]\nid = \"bed2\"\n\
                 [[console]]\nname = \"therapist\"\n[[display]]\nname = \"tablet\"\n"
            ),
        )
        .unwrap();
        let ward = Self { dir, router_port };
        ward.rehab_ok(&["pki", "init", "--dir", "pki", "--ward", "unit3"]);
        ward.rehab_ok(&["pki", "issue", "--dir", "pki", "--ward", "ward.toml"]);
        ward.rehab_ok(&["ward", "config", "--ward", "ward.toml", "--out", "zenoh"]);
        ward
    }

    fn rehab(&self, args: &[&str]) -> Output {
        Command::new(rehab_binary())
            .current_dir(&self.dir)
            .args(args)
            .output()
            .unwrap()
    }

    fn rehab_ok(&self, args: &[&str]) {
        let out = self.rehab(args);
        assert!(
            out.status.success(),
            "rehab {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    /// The router, its log in `router.log`.
    fn router(&self, config: &str) -> KillOnDrop {
        let log = std::fs::File::create(self.path("router.log")).unwrap();
        KillOnDrop(
            Command::new(rehab_binary())
                .current_dir(&self.dir)
                .args(["router", "--config", config, "--duration", "120"])
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .unwrap(),
        )
    }

    /// zenoh's own router, `zenohd`, on the same configuration (the test of a clinic that runs
    /// one): `$REHAB_ZENOHD` (which `scripts/test` builds) or `zenohd` on the PATH.
    fn zenohd(&self, config: &str) -> KillOnDrop {
        let zenohd = std::env::var_os("REHAB_ZENOHD").unwrap_or_else(|| "zenohd".into());
        let log = std::fs::File::create(self.path("zenohd.log")).unwrap();
        KillOnDrop(
            Command::new(&zenohd)
                .current_dir(&self.dir)
                .args(["-c", config])
                .env("RUST_LOG", "info")
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .unwrap_or_else(|e| {
                    panic!(
                        "{}: {e}: zenohd 1.10 is needed (scripts/test builds it: cargo install \
                         zenohd --version =1.10.2)",
                        zenohd.to_string_lossy()
                    )
                }),
        )
    }

    fn router_log(&self) -> String {
        std::fs::read_to_string(self.path("router.log")).unwrap_or_default()
    }

    /// Station `id`'s device, on its own loopback endpoint, joined to the ward.
    fn station(&self, id: &str, local: &str) -> KillOnDrop {
        KillOnDrop(
            Command::new(device_binary())
                .current_dir(&self.dir)
                .args(["--sim", "bedside", "--id", id, "--listen", local])
                .args(["--duration", "120", "--spin-us", "0"])
                .args(["--ward", &format!("zenoh/station-{id}.json5")])
                .env("REHAB_ASSETS", ASSETS)
                .stdout(Stdio::null())
                .stderr(Stdio::inherit())
                .spawn()
                .unwrap(),
        )
    }

    /// The bedside window (`rehab ARGS`) under Xvfb, run in the ward's folder, its data there, no
    /// assistant; the whole process group ends with the test.
    fn window(&self, args: &[&str]) -> KillGroupOnDrop {
        KillGroupOnDrop(
            Command::new("xvfb-run")
                .process_group(0)
                .current_dir(&self.dir)
                .args(["-a", "-s", "-screen 0 1280x720x24"])
                .arg(rehab_binary())
                .args(args)
                .args(["--no-assistant", "--data-dir"])
                .arg(self.path("data"))
                .env("REHAB_ASSETS", ASSETS)
                .env("RUST_LOG", "warn")
                .stdout(Stdio::null())
                .stderr(Stdio::inherit())
                .spawn()
                .expect("xvfb-run is needed (Debian package xvfb; scripts/test installs it)"),
        )
    }

    /// The therapist's console on the ward: a `WardWatch` holding its certificate.
    fn console_watch(&self) -> WardWatch {
        let config = absolute_config(&self.dir, "zenoh/console-therapist.json5");
        WardWatch::start(config, "console:therapist").unwrap()
    }

    /// A client of device `id` through the router, holding participant `member`'s certificate.
    /// The paths in the generated configuration are relative to the ward's directory.
    fn member(&self, member: &str, id: &str) -> (DeviceClient, DeviceStreams) {
        let config = absolute_config(&self.dir, &format!("zenoh/{member}.json5"));
        // A client's session needs the router up: the router process may still be starting.
        let end = Instant::now() + Duration::from_secs(20);
        loop {
            match DeviceClient::connect(config.clone(), id) {
                Ok(client) => return client,
                Err(e) if Instant::now() > end => panic!("{member} could not join: {e}"),
                Err(_) => std::thread::sleep(Duration::from_millis(200)),
            }
        }
    }
}

impl Drop for Ward {
    fn drop(&mut self) {
        if std::env::var_os("KEEP_WARD").is_none() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// A generated configuration with its certificate paths made absolute under `dir`.
fn absolute_config(dir: &Path, rel: &str) -> zenoh::Config {
    let text = std::fs::read_to_string(dir.join(rel)).unwrap();
    let pki = format!("\"{}/pki/", dir.display());
    let text = text.replace("\"pki/", &pki);
    zenoh::Config::from_json5(&text).unwrap()
}

/// Whether the device is armed in any state sample within `seconds`, keeping the local app's
/// heartbeats going.
fn armed_within(streams: &DeviceStreams, seconds: f64, keep_alive: &mut impl FnMut()) -> bool {
    wait_for(streams, seconds, keep_alive, |s| {
        s.safety_state == SafetyState::Armed as u8
    })
    .is_some()
}

#[test]
fn only_a_console_commands_a_device_and_anyone_authenticated_stops_it() {
    let _turn = serial();
    let ward = Ward::new("roles");
    let _router = ward.router("zenoh/router.json5");
    let local = format!("tcp/127.0.0.1:{}", free_port());
    let _bed1 = ward.station("bed1", &local);

    // The station's own app, on its loopback: heartbeats make the device armable, and it sees
    // the state stream (which never crosses the router).
    let (app, app_streams) =
        DeviceClient::connect(ZenohArgs::client_of(&local).config().unwrap(), "bed1").unwrap();
    app.wait_alive(Duration::from_secs(20)).unwrap();
    let mut beat = heartbeats(&app);

    // Every member sees the station through the router (its liveliness token crosses it).
    let (console, console_streams) = ward.member("console-therapist", "bed1");
    console.wait_alive(Duration::from_secs(20)).unwrap();
    let (display, display_streams) = ward.member("display-tablet", "bed1");
    display.wait_alive(Duration::from_secs(20)).unwrap();
    let (intruder, _intruder_streams) = ward.member("station-bed2", "bed1");

    // A display cannot arm the device: the router drops it and logs the attempt.
    display.control(ControlAction::Arm).unwrap();
    assert!(
        !armed_within(&app_streams, 1.5, &mut beat),
        "a display armed the device"
    );
    assert!(
        wait_until(5.0, || {
            ward.router_log().contains(
                "access denied: display:tablet may not Put (ingress) on \
                 rehab/device/bed1/cmd/control",
            )
        }),
        "the router did not log the display's attempt:\n{}",
        ward.router_log()
    );
    // Another station cannot command this station's device.
    intruder.control(ControlAction::Arm).unwrap();
    assert!(
        !armed_within(&app_streams, 1.5, &mut beat),
        "station bed2 armed bed1's device"
    );
    assert!(
        wait_until(5.0, || ward.router_log().contains(
            "access denied: station:bed2 may not Put (ingress) on rehab/device/bed1/cmd/control"
        )),
        "the router did not log the other station's attempt"
    );

    // A console can, through the router; and its status reaches the console and the display.
    console.control(ControlAction::Arm).unwrap();
    assert!(
        armed_within(&app_streams, 5.0, &mut beat),
        "the console could not arm the device"
    );
    for (who, streams) in [("console", &console_streams), ("display", &display_streams)] {
        let seen = wait_until(5.0, || {
            streams
                .status
                .try_iter()
                .any(|s| s.state == SafetyState::Armed)
        });
        assert!(
            seen,
            "the {who} never saw the armed status through the router"
        );
    }
    // No state stream on the ward: the 1 kHz loop stays on the station.
    assert!(console_streams.state.try_recv().is_err());

    // Anyone authenticated may stop it: the display's e-stop does.
    display.emergency_stop("tablet", "test").unwrap();
    let stopped = wait_for(&app_streams, 5.0, &mut beat, |s| {
        s.safety_state != SafetyState::Armed as u8
    });
    assert!(
        stopped.is_some(),
        "the display's e-stop did not stop the device"
    );
    // And the device, re-armed by its own app, is stopped by a console's ward-wide e-stop.
    app.control(ControlAction::Reset).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert!(arm_with_heartbeats(&app, &app_streams, &mut beat, 5.0));
    console.emergency_stop("therapist", "ward stop").unwrap();
    let stopped = wait_for(&app_streams, 5.0, &mut beat, |s| {
        s.safety_state != SafetyState::Armed as u8
    });
    assert!(
        stopped.is_some(),
        "the console's e-stop did not stop the device"
    );
}

/// A clinic that runs zenoh's own router gives it the same `router.json5`: the roles hold there
/// too (TLS with mutual authentication, the generated access rules); only our start-up checks and
/// the denial log are `rehab router`'s own.
#[test]
fn zenohd_on_the_same_configuration_keeps_the_ward_closed() {
    let _turn = serial();
    let ward = Ward::new("zenohd");
    let _router = ward.zenohd("zenoh/router.json5");
    let local = format!("tcp/127.0.0.1:{}", free_port());
    let _bed1 = ward.station("bed1", &local);
    let (app, app_streams) =
        DeviceClient::connect(ZenohArgs::client_of(&local).config().unwrap(), "bed1").unwrap();
    app.wait_alive(Duration::from_secs(20)).unwrap();
    let mut beat = heartbeats(&app);
    let (console, console_streams) = ward.member("console-therapist", "bed1");
    console.wait_alive(Duration::from_secs(20)).unwrap();
    let (display, _display_streams) = ward.member("display-tablet", "bed1");
    display.wait_alive(Duration::from_secs(20)).unwrap();
    let (intruder, _intruder_streams) = ward.member("station-bed2", "bed1");

    display.control(ControlAction::Arm).unwrap();
    intruder.control(ControlAction::Arm).unwrap();
    assert!(
        !armed_within(&app_streams, 1.5, &mut beat),
        "a display or another station armed the device through zenohd:\n{}",
        std::fs::read_to_string(ward.path("zenohd.log")).unwrap_or_default()
    );
    console.control(ControlAction::Arm).unwrap();
    assert!(
        armed_within(&app_streams, 5.0, &mut beat),
        "the console could not arm the device through zenohd"
    );
    assert!(
        console_streams.state.try_recv().is_err(),
        "the state stream crossed the router"
    );
    display.emergency_stop("tablet", "test").unwrap();
    let stopped = wait_for(&app_streams, 5.0, &mut beat, |s| {
        s.safety_state != SafetyState::Armed as u8
    });
    assert!(
        stopped.is_some(),
        "the display's e-stop did not stop the device"
    );

    // No client certificate: refused.
    let ca = ward.path("pki/ca.pem").display().to_string();
    let anonymous = format!(
        "{{ mode: 'client', connect: {{ endpoints: ['tls/127.0.0.1:{}'] }}, \
         scouting: {{ multicast: {{ enabled: false }} }}, \
         transport: {{ link: {{ tls: {{ root_ca_certificate: '{ca}' }} }} }} }}",
        ward.router_port
    );
    assert!(
        zenoh::open(zenoh::Config::from_json5(&anonymous).unwrap())
            .wait()
            .is_err(),
        "a client without a certificate joined the ward through zenohd"
    );
}

#[test]
fn a_client_without_the_wards_certificate_cannot_join() {
    let _turn = serial();
    let ward = Ward::new("outsiders");
    let _router = ward.router("zenoh/router.json5");
    let endpoint = format!("tls/127.0.0.1:{}", ward.router_port);
    // The router is up: a member with its certificate joins.
    let member = absolute_config(&ward.dir, "zenoh/console-therapist.json5");
    let mut opened = false;
    for _ in 0..40 {
        if let Ok(s) = zenoh::open(member.clone()).wait() {
            let _ = s.close().wait();
            opened = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    assert!(opened, "the console could not join its own ward");

    // No client certificate at all: the router refuses the handshake.
    let ca = ward.path("pki/ca.pem").display().to_string();
    let anonymous = format!(
        "{{ mode: 'client', connect: {{ endpoints: ['{endpoint}'] }}, \
         scouting: {{ multicast: {{ enabled: false }} }}, \
         transport: {{ link: {{ tls: {{ root_ca_certificate: '{ca}' }} }} }} }}"
    );
    let anonymous = zenoh::Config::from_json5(&anonymous).unwrap();
    assert!(
        zenoh::open(anonymous).wait().is_err(),
        "a client without a certificate joined the ward"
    );

    // A certificate from another CA: refused by the router, and by our own start-up check.
    let other = ward.path("other");
    ward.rehab_ok(&["pki", "init", "--dir", "other", "--ward", "elsewhere"]);
    ward.rehab_ok(&[
        "pki",
        "issue",
        "--dir",
        "other",
        "--role",
        "console",
        "therapist",
    ]);
    let foreign = format!(
        "{{ mode: 'client', connect: {{ endpoints: ['{endpoint}'] }}, \
         scouting: {{ multicast: {{ enabled: false }} }}, \
         transport: {{ link: {{ tls: {{ root_ca_certificate: '{ca}', enable_mtls: true, \
         connect_certificate: '{0}/console-therapist.pem', \
         connect_private_key: '{0}/console-therapist.key' }} }} }} }}",
        other.display()
    );
    assert!(
        zenoh::open(zenoh::Config::from_json5(&foreign).unwrap())
            .wait()
            .is_err(),
        "a client with a foreign CA's certificate joined the ward"
    );
    std::fs::write(ward.path("foreign.json5"), &foreign).unwrap();
    let config = read_config(&ward.path("foreign.json5")).unwrap();
    let e = rehab_device::ward::configs::check_member(
        &config,
        "foreign",
        (rehab_device::ward::Role::Console, None),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("not signed by the ward's CA"), "{e}");
}

/// Whether a client with this configuration joins the ward within `seconds` (the router may
/// still be starting).
fn joins(config: &zenoh::Config, seconds: f64) -> bool {
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    loop {
        if let Ok(s) = zenoh::open(config.clone()).wait() {
            let _ = s.close().wait();
            return true;
        }
        if Instant::now() > end {
            return false;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

#[test]
fn with_passwords_on_top_of_tls_a_certificate_alone_or_a_wrong_password_cannot_join() {
    let _turn = serial();
    let ward = Ward::with_router_options("passwords", "user_password = true");
    let dictionary = std::fs::read_to_string(ward.path("zenoh/router-users.txt")).unwrap();
    assert!(dictionary.contains("station-bed1:"), "{dictionary}");
    let _router = ward.router("zenoh/router.json5");
    let member = absolute_config(&ward.dir, "zenoh/console-therapist.json5");
    assert!(
        joins(&member, 20.0),
        "the console with its password could not join"
    );

    let text = std::fs::read_to_string(ward.path("zenoh/console-therapist.json5")).unwrap();
    let password = dictionary
        .lines()
        .find_map(|l| l.strip_prefix("console-therapist:"))
        .unwrap();
    assert!(text.contains(password));
    // The right certificate with a wrong password, or with none: refused.
    let wrong = text.replace(password, "0123456789abcdef0123456789abcdef");
    std::fs::write(ward.path("zenoh/wrong.json5"), wrong).unwrap();
    let wrong = absolute_config(&ward.dir, "zenoh/wrong.json5");
    assert!(!joins(&wrong, 2.0), "a wrong password joined the ward");
    let mut none: serde_json::Value =
        serde_json::from_str(&text).expect("the generated configuration is JSON");
    none["transport"]
        .as_object_mut()
        .unwrap()
        .remove("auth")
        .unwrap();
    std::fs::write(ward.path("zenoh/none.json5"), none.to_string()).unwrap();
    let none = absolute_config(&ward.dir, "zenoh/none.json5");
    assert!(
        !joins(&none, 2.0),
        "a certificate without its password joined"
    );
    // A station's own device joins with its password and shows on the console's board.
    let _bed1 = ward.station("bed1", &format!("tcp/127.0.0.1:{}", free_port()));
    let watch = ward.console_watch();
    let (mut board, clock) = (WardBoard::default(), Instant::now());
    assert!(
        board_until(
            &watch,
            &mut board,
            &clock,
            20.0,
            || {},
            |b, now| b.cards(now).iter().any(|c| c.id == "bed1" && c.alive)
        )
        .is_some(),
        "the station did not come up on the console's board"
    );
    // A user list the router cannot use is refused at its start with the reason.
    std::fs::write(ward.path("zenoh/router-users.txt"), "station-bed1:short\n").unwrap();
    let o = ward.rehab(&[
        "router",
        "--config",
        "zenoh/router.json5",
        "--duration",
        "1",
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("usrpwd") && e.contains("16 characters"), "{e}");
}

#[test]
fn bad_set_ups_are_refused_at_start_with_the_reason() {
    let _turn = serial();
    let ward = Ward::new("refusals");

    // A station id used twice.
    let text = std::fs::read_to_string(ward.path("ward.toml")).unwrap();
    std::fs::write(
        ward.path("twice.toml"),
        text.replace("\"bed2\"", "\"bed1\""),
    )
    .unwrap();
    let out = ward.rehab(&["ward", "config", "--ward", "twice.toml", "--out", "z2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("used twice"), "{err}");

    // Access rules that would let a display command a device: the router will not start.
    let router = std::fs::read_to_string(ward.path("zenoh/router.json5")).unwrap();
    let mut config: serde_json::Value = serde_json::from_str(&router).unwrap();
    for rule in config["access_control"]["rules"].as_array_mut().unwrap() {
        if rule["id"] == "display-tablet-says-in" {
            rule["key_exprs"] = serde_json::json!(["rehab/**"]);
        }
    }
    std::fs::write(ward.path("open.json5"), config.to_string()).unwrap();
    let out = ward.rehab(&["router", "--config", "open.json5", "--duration", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("a display may only watch"),
        "{err}"
    );

    // A station holding another station's configuration, an expired certificate, a key that
    // is not the certificate's: the device will not start.
    let device = |id: &str, config: &str| {
        Command::new(device_binary())
            .current_dir(&ward.dir)
            .args(["--sim", "bedside", "--id", id, "--duration", "1"])
            .args(["--listen", &format!("tcp/127.0.0.1:{}", free_port())])
            .args(["--ward", config])
            .env("REHAB_ASSETS", ASSETS)
            .output()
            .unwrap()
    };
    let out = device("bed1", "zenoh/station-bed2.json5");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("station:bed2, expected station:bed1"),
        "{err}"
    );
    std::fs::copy(ward.path("pki/station-bed1.key"), ward.path("pki/bed1.key")).unwrap();
    ward.rehab_ok(&[
        "pki", "issue", "--dir", "pki", "--role", "station", "bed2", "--days", "0",
    ]);
    std::thread::sleep(Duration::from_millis(1100));
    let out = device("bed2", "zenoh/station-bed2.json5");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("expired"), "{err}");
    ward.rehab_ok(&["pki", "issue", "--dir", "pki", "--role", "station", "bed1"]);
    std::fs::copy(ward.path("pki/bed1.key"), ward.path("pki/station-bed1.key")).unwrap();
    let out = device("bed1", "zenoh/station-bed1.json5");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("does not belong to the certificate"),
        "{err}"
    );
}

/// The console's board, fed by a real `WardWatch` through the router, polled until `f` holds.
fn board_until(
    watch: &WardWatch,
    board: &mut WardBoard,
    clock: &Instant,
    seconds: f64,
    mut keep_alive: impl FnMut(),
    f: impl Fn(&WardBoard, f64) -> bool,
) -> Option<f64> {
    let start = clock.elapsed().as_secs_f64();
    while clock.elapsed().as_secs_f64() - start < seconds {
        keep_alive();
        let now = clock.elapsed().as_secs_f64();
        for e in watch.events() {
            if std::env::var_os("WARD_DEBUG").is_some() {
                eprintln!("{now:.2} {e:?}");
            }
            board.apply(e, now);
        }
        if f(board, now) {
            return Some(now - start);
        }
        // Often enough for a keep-alive of heartbeats (the device's watchdog is 20 ms).
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

#[test]
fn the_ward_view_sees_a_lost_router_or_station_within_two_seconds_and_the_station_plays_on() {
    use rehab_device::protocol::PROTOCOL_VERSION;
    let _turn = serial();
    let ward = Ward::new("faults");
    let router = ward.router("zenoh/router.json5");
    let local = format!("tcp/127.0.0.1:{}", free_port());
    let mut bed1 = ward.station("bed1", &local);
    let (app, app_streams) =
        DeviceClient::connect(ZenohArgs::client_of(&local).config().unwrap(), "bed1").unwrap();
    app.wait_alive(Duration::from_secs(20)).unwrap();
    let summary = SessionSummaryMsg {
        version: PROTOCOL_VERSION,
        patient: "p-17".into(),
        exercise: "clock_planar".into(),
        activity: "playing".into(),
        done: 2,
        total: 8,
        elapsed: 30.0,
        idle_alert: false,
    };
    // The station's app: heartbeats from a thread of their own every 2 ms, as the window's haptic
    // thread sends its commands (the device's watchdog is 20 ms: a test loop that also polls the
    // ward's events missed it on a loaded 2-core machine), and its session summary.
    let beating = AtomicBool::new(true);
    std::thread::scope(|threads| {
        // Stops the heartbeats however the test's body ends (a failed assertion included), so the
        // scope can join the thread.
        let _stop = StopOnDrop(&beating);
        threads.spawn(|| {
            let mut sequence = 0;
            while beating.load(Ordering::Relaxed) {
                sequence += 1;
                let _ = app.heartbeat(sequence);
                std::thread::sleep(Duration::from_millis(2));
            }
        });
        router_and_station_faults(&ward, router, &mut bed1, &app, &app_streams, &summary);
    });
}

/// Sets the flag to false when dropped.
struct StopOnDrop<'a>(&'a AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Relaxed);
    }
}

/// The body of the test above, with the station's heartbeats going on a thread of their own.
fn router_and_station_faults(
    ward: &Ward,
    mut router: KillOnDrop,
    bed1: &mut KillOnDrop,
    app: &DeviceClient,
    app_streams: &DeviceStreams,
    summary: &SessionSummaryMsg,
) {
    let mut sent = 0;
    let mut station_app = || {
        sent += 1;
        if sent % 5 == 0 {
            app.send_session_summary(summary).unwrap();
        }
    };
    let watch = ward.console_watch();
    let mut board = WardBoard::default();
    let clock = Instant::now();
    let playing = |b: &WardBoard, now: f64| {
        b.cards(now)
            .first()
            .is_some_and(|c| c.id == "bed1" && c.attention(now) == Attention::Playing)
    };
    let unreachable = |b: &WardBoard, now: f64| {
        b.cards(now)
            .first()
            .is_some_and(|c| c.attention(now) == Attention::Unreachable)
    };
    assert!(
        board_until(&watch, &mut board, &clock, 20.0, &mut station_app, playing).is_some(),
        "the card never showed bed1 playing"
    );
    let card = board.cards(clock.elapsed().as_secs_f64())[0].clone();
    let session = card.summary.unwrap().session.unwrap();
    assert_eq!((session.patient.as_str(), session.done), ("p-17", 2));
    // The station armed by its own app (the loop is local).
    app.control(ControlAction::Arm).unwrap();
    assert!(armed_within(app_streams, 5.0, &mut station_app));

    // The router dies: the card says so within 2 s; the station's loop goes on, still armed.
    rehab_tests::process::kill_and_reap(&mut router.0);
    let seen = board_until(
        &watch,
        &mut board,
        &clock,
        2.0,
        &mut station_app,
        unreachable,
    );
    assert!(seen.is_some(), "the lost router was not shown within 2 s");
    let mut states = Vec::new();
    let end = Instant::now() + Duration::from_secs(1);
    while Instant::now() < end {
        station_app();
        states.extend(app_streams.state.try_iter());
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        states.len() > 500,
        "the station's loop stalled: {} samples",
        states.len()
    );
    let not_armed = states
        .iter()
        .find(|s| s.safety_state != SafetyState::Armed as u8);
    assert!(
        not_armed.is_none(),
        "the station's session did not go on without the router: state {:?} cause {:?} at {:?}",
        not_armed.map(|s| s.safety_state),
        not_armed.map(|s| s.safety_cause),
        not_armed.map(|s| s.time)
    );
    // The router comes back: so does the card.
    let _router = ward.router("zenoh/router.json5");
    assert!(
        board_until(&watch, &mut board, &clock, 20.0, &mut station_app, playing).is_some(),
        "the card did not come back with the router"
    );
    // The station is killed: within 2 s.
    rehab_tests::process::kill_and_reap(&mut bed1.0);
    let seen = board_until(&watch, &mut board, &clock, 2.0, || {}, unreachable);
    assert!(
        seen.is_some(),
        "the killed station was not shown within 2 s"
    );
    eprintln!(
        "killed station shown after {:.2} s",
        seen.unwrap_or_default()
    );
}

#[test]
fn a_console_starts_pauses_and_ends_a_stations_session_and_the_stations_stop_wins() {
    use rehab_device::protocol::SessionAction;
    let _turn = serial();
    let ward = Ward::new("sessions");
    let _router = ward.router("zenoh/router.json5");
    let port = free_port();
    let local = format!("tcp/127.0.0.1:{port}");
    let _bed1 = ward.station("bed1", &local);
    // The station's app: the real window, under Xvfb, on the station's loopback.
    let _window = ward.window(&[
        "--device-id",
        "bed1",
        "--connect",
        &local,
        "--exercise",
        "block_push",
        "--quit-after",
        "90",
        "--patient-id",
        "p-017",
    ]);
    let watch = ward.console_watch();
    let mut board = WardBoard::default();
    let clock = Instant::now();
    let activity_is = |wanted: &'static [&'static str]| {
        move |b: &WardBoard, now: f64| {
            b.cards(now).iter().any(|c| {
                c.id == "bed1"
                    && c.reachable(now)
                    && c.summary
                        .as_ref()
                        .and_then(|s| s.session.as_ref())
                        .is_some_and(|p| wanted.contains(&p.activity.as_str()))
            })
        }
    };
    assert!(
        board_until(
            &watch,
            &mut board,
            &clock,
            60.0,
            || {},
            activity_is(&["idle"])
        )
        .is_some(),
        "the station's window never said it is ready"
    );
    let ask = |action| {
        // The router may still be sending the first summaries: retry until linked.
        assert!(wait_until(10.0, || watch
            .session("bed1", action, "console:therapist")
            .is_ok()));
    };
    ask(SessionAction::Start);
    assert!(
        board_until(
            &watch,
            &mut board,
            &clock,
            15.0,
            || {},
            activity_is(&["playing"])
        )
        .is_some(),
        "the ward's start did not start the station's session"
    );
    let card = board.cards(clock.elapsed().as_secs_f64())[0].clone();
    let session = card.summary.unwrap().session.unwrap();
    assert_eq!(
        (session.patient.as_str(), session.exercise.as_str()),
        ("p-017", "block_push")
    );
    let steps: [(SessionAction, &'static [&'static str]); 3] = [
        (SessionAction::Pause, &["paused"]),
        (SessionAction::Resume, &["playing"]),
        (SessionAction::Stop, &["idle", "done"]),
    ];
    for (action, wanted) in steps {
        ask(action);
        let done = board_until(&watch, &mut board, &clock, 10.0, || {}, activity_is(wanted));
        assert!(
            done.is_some(),
            "the ward's {action:?} did not make it {wanted:?}"
        );
    }
    // The station's own STOP (its app's e-stop on its loopback) wins over the ward's start.
    let (station_app, _streams) =
        DeviceClient::connect(ZenohArgs::client_of(&local).config().unwrap(), "bed1").unwrap();
    station_app.wait_alive(Duration::from_secs(10)).unwrap();
    station_app
        .emergency_stop("bedside", "patient asked")
        .unwrap();
    let stopped = |b: &WardBoard, now: f64| {
        b.cards(now).iter().any(|c| {
            c.summary
                .as_ref()
                .is_some_and(|s| s.state == SafetyState::Stopped)
        })
    };
    assert!(board_until(&watch, &mut board, &clock, 10.0, || {}, stopped).is_some());
    ask(SessionAction::Start);
    assert!(
        board_until(
            &watch,
            &mut board,
            &clock,
            3.0,
            || {},
            activity_is(&["playing"])
        )
        .is_none(),
        "the ward started a session on a robot stopped at the station"
    );
}

#[test]
fn the_bedside_app_joins_its_embedded_device_to_the_ward() {
    let _turn = serial();
    let ward = Ward::new("embedded");
    let _router = ward.router("zenoh/router.json5");
    // `rehab --ward`: the window's own simulated device joins the ward as station bed2.
    let _window = ward.window(&[
        "--ward",
        "zenoh/station-bed2.json5",
        "--profile",
        "planar",
        "--quit-after",
        "60",
        "--patient-id",
        "p-042",
    ]);
    let watch = ward.console_watch();
    let mut board = WardBoard::default();
    let clock = Instant::now();
    let ready = |b: &WardBoard, now: f64| {
        b.cards(now).iter().any(|c| {
            c.id == "bed2"
                && c.attention(now) == Attention::Quiet
                && c.summary
                    .as_ref()
                    .and_then(|s| s.session.as_ref())
                    .is_some_and(|p| p.patient == "p-042")
        })
    };
    assert!(
        board_until(&watch, &mut board, &clock, 60.0, || {}, ready).is_some(),
        "the bedside app's embedded device never showed on the ward as bed2"
    );
}

/// A card's live view: following a station brings its state through the router downsampled at
/// the station (50 Hz, never the 1 kHz stream) and its events (a change of safety state); letting
/// it go stops them. A display may not follow (its certificate's rules withhold the state).
#[test]
fn a_followed_station_sends_its_state_downsampled_and_its_events_and_a_display_gets_neither() {
    let _turn = serial();
    let ward = Ward::new("follow");
    let _router = ward.router("zenoh/router.json5");
    let local = format!("tcp/127.0.0.1:{}", free_port());
    let _bed1 = ward.station("bed1", &local);
    let watch = ward.console_watch();
    let mut board = WardBoard::default();
    let clock = Instant::now();
    let seen = |b: &WardBoard, now: f64| b.card("bed1").is_some_and(|c| c.reachable(now));
    assert!(
        board_until(&watch, &mut board, &clock, 20.0, || {}, seen).is_some(),
        "bed1 never came up"
    );
    assert!(
        board.card("bed1").unwrap().trace.is_empty(),
        "not followed: no state"
    );
    watch.follow("bed1", true);
    let traced = |b: &WardBoard, _: f64| {
        b.card("bed1")
            .is_some_and(|c| c.trace.len() >= 150 && !c.axes.is_empty())
    };
    assert!(
        board_until(&watch, &mut board, &clock, 15.0, || {}, traced).is_some(),
        "the followed station's state did not come"
    );
    // Its axes by name, from its profile through the router (the bedside robot's knee).
    assert_eq!(
        board.card("bed1").unwrap().axes,
        vec![("knee".to_owned(), false)]
    );
    let trace = &board.card("bed1").unwrap().trace;
    let (first, last) = (trace.front().unwrap().time, trace.back().unwrap().time);
    let rate = (trace.len() - 1) as f64 / (last - first);
    assert!(
        (35.0..=55.0).contains(&rate),
        "{rate:.1} Hz, not the 50 Hz the station sends"
    );
    // Its events: an e-stop from the console shows in the log as the change it made.
    watch.estop("bed1", "console:therapist", "test").unwrap();
    let logged = |b: &WardBoard, _: f64| {
        b.card("bed1")
            .is_some_and(|c| c.log.iter().any(|l| l.contains("stopped")))
    };
    assert!(
        board_until(&watch, &mut board, &clock, 5.0, || {}, logged).is_some(),
        "no event in the log: {:?}",
        board.card("bed1").map(|c| c.log.clone())
    );
    // Let go: nothing more comes.
    watch.follow("bed1", false);
    let _ = board_until(&watch, &mut board, &clock, 1.0, || {}, |_, _| false);
    let before = board.card("bed1").unwrap().trace.back().map(|p| p.time);
    let _ = board_until(&watch, &mut board, &clock, 1.5, || {}, |_, _| false);
    assert_eq!(
        board.card("bed1").unwrap().trace.back().map(|p| p.time),
        before
    );
    // A display's certificate: no state, however it asks.
    let display = WardWatch::start(
        absolute_config(&ward.dir, "zenoh/display-tablet.json5"),
        "display:tablet",
    )
    .unwrap();
    let mut shown = WardBoard::default();
    assert!(
        board_until(&display, &mut shown, &clock, 20.0, || {}, seen).is_some(),
        "the display never saw bed1"
    );
    display.follow("bed1", true);
    let _ = board_until(&display, &mut shown, &clock, 3.0, || {}, |_, _| false);
    assert!(
        shown.card("bed1").unwrap().trace.is_empty(),
        "a display received the station's movements"
    );
}
