//! Key expressions of a device and the largest payload each command key accepts.

use crate::control_loop::MAX_PLANES;
use crate::profile::MAX_DOF;

/// Key expressions of one device, all under `rehab/device/<id>/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeviceKeys {
    /// The device id.
    pub id: String,
    /// `rehab/device/<id>/state`: [`DeviceStateMsg`] (CDR) every control tick.
    pub state: String,
    /// `rehab/device/<id>/status`: [`StatusMsg`] (JSON) when the safety state changes, and 1 Hz.
    pub status: String,
    /// `rehab/device/<id>/stats`: [`StatsMsg`] (JSON) once a second.
    pub stats: String,
    /// `rehab/device/<id>/cmd/proxy`: [`ProxyCommandMsg`] (CDR) from the controlling app.
    pub proxy: String,
    /// `rehab/device/<id>/cmd/heartbeat`: [`HeartbeatMsg`] (CDR) from the controlling app.
    pub heartbeat: String,
    /// `rehab/device/<id>/cmd/assistance`: [`AssistanceMsg`] (CDR) from the controlling app.
    pub assistance: String,
    /// `rehab/device/<id>/cmd/control`: [`ControlMsg`] (JSON): arm, disarm, reset, gains.
    pub control: String,
    /// `rehab/device/<id>/cmd/patient`: [`PatientTargetMsg`] (JSON), simulated devices only.
    pub patient: String,
    /// `rehab/device/<id>/cmd/ping`: [`HeartbeatMsg`] (CDR) echoed at once on `pong`.
    pub ping: String,
    /// `rehab/device/<id>/pong`: the echo of `ping`.
    pub pong: String,
    /// `rehab/device/<id>/rejected`: [`RejectedMsg`] (JSON) for every command refused.
    pub rejected: String,
    /// `rehab/device/<id>/estop`: emergency stop for this device (any payload stops it).
    pub estop: String,
    /// `rehab/device/<id>/profile`: queryable, replies the profile as JSON.
    pub profile: String,
    /// `rehab/device/<id>/alive`: liveliness token.
    pub alive: String,
    /// `input`: the device's own inputs for the operator (the therapist's button), on change.
    pub input: String,
    /// `rehab/device/<id>/cmd/summary`: [`SessionSummaryMsg`] (JSON) from the station's app.
    pub session_summary: String,
    /// `rehab/device/<id>/summary`: [`StationSummaryMsg`] (JSON) at 10 Hz, for the ward.
    pub summary: String,
    /// `rehab/device/<id>/cmd/session`: [`SessionRequestMsg`] (JSON) from a console.
    pub session_request: String,
    /// `rehab/device/<id>/session`: the accepted [`SessionRequestMsg`], for the station's app.
    pub session: String,
    /// `rehab/device/<id>/emg`: [`EmgBlockMsg`] (CDR), blocks of surface EMG (≈ 50 a second).
    pub emg: String,
    /// `rehab/device/<id>/emg/montage`: queryable, replies [`EmgMontageMsg`] (JSON).
    pub emg_montage: String,
    /// `rehab/device/<id>/ward/state`: [`DeviceStateMsg`] (CDR) at most 50 Hz, on the ward's
    /// session only, and only while a console follows the station (docs/ward.md).
    pub ward_state: String,
    /// `rehab/device/<id>/sim/arm_truth`: [`ArmJointsMsg`] (CDR) every tick, from a simulated
    /// device whose virtual patient has an arm: its true joint angles (a real device never
    /// publishes it).
    pub arm_truth: String,
}

/// `rehab/estop`: emergency stop for every device (any payload stops them).
pub const GLOBAL_ESTOP_KEY: &str = "rehab/estop";

impl DeviceKeys {
    /// The keys of device `id`. Ids are `[A-Za-z0-9_-]+`.
    pub fn new(id: &str) -> Result<Self, String> {
        if id.is_empty()
            || !id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!(
                "device id {id:?} must be non-empty letters, digits, '_' or '-'"
            ));
        }
        let k = |suffix: &str| format!("rehab/device/{id}/{suffix}");
        Ok(Self {
            id: id.to_owned(),
            state: k("state"),
            status: k("status"),
            stats: k("stats"),
            proxy: k("cmd/proxy"),
            heartbeat: k("cmd/heartbeat"),
            assistance: k("cmd/assistance"),
            control: k("cmd/control"),
            patient: k("cmd/patient"),
            ping: k("cmd/ping"),
            pong: k("pong"),
            rejected: k("rejected"),
            estop: k("estop"),
            profile: k("profile"),
            alive: k("alive"),
            input: k("input"),
            session_summary: k("cmd/summary"),
            summary: k("summary"),
            session_request: k("cmd/session"),
            session: k("session"),
            emg: k("emg"),
            emg_montage: k("emg/montage"),
            ward_state: k("ward/state"),
            arm_truth: k("sim/arm_truth"),
        })
    }
}

/// The device id in a key `rehab/device/<id>/…` (the inverse of [`DeviceKeys::new`]'s layout).
pub fn device_id_of(key: &str) -> Option<&str> {
    let rest = key.strip_prefix("rehab/device/")?;
    let id = rest.split('/').next()?;
    (!id.is_empty()).then_some(id)
}

/// Largest JSON command (`cmd/control`, `cmd/patient`, an e-stop's who-and-why), bytes.
pub const MAX_JSON_BYTES: usize = 1024;
/// Size of a CDR proxy command, bytes (header + fixed layout, docs/protocol.md).
pub const PROXY_BYTES: usize = 4 + 16 + 8 * (12 + 2 + MAX_PLANES * 8);
/// Size of a CDR assistance command, bytes.
pub const ASSISTANCE_BYTES: usize = 4 + 16 + 8 * (5 * MAX_DOF + 2);
/// Size of a CDR heartbeat or ping, bytes.
pub const HEARTBEAT_BYTES: usize = 4 + 24;

/// The largest payload a device accepts on one of its command keys, bytes: the exact size of the
/// fixed-layout CDR messages, [`MAX_JSON_BYTES`] for JSON ones.
pub fn max_payload(key: &str) -> usize {
    if key.ends_with("/cmd/proxy") {
        PROXY_BYTES
    } else if key.ends_with("/cmd/assistance") {
        ASSISTANCE_BYTES
    } else if key.ends_with("/cmd/heartbeat") || key.ends_with("/cmd/ping") {
        HEARTBEAT_BYTES
    } else {
        MAX_JSON_BYTES
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_ids_come_back_from_their_keys() {
        let keys = DeviceKeys::new("bed1").unwrap();
        for key in [&keys.alive, &keys.summary, &keys.session_request] {
            assert_eq!(device_id_of(key), Some("bed1"));
        }
        assert_eq!(device_id_of(GLOBAL_ESTOP_KEY), None);
        assert_eq!(device_id_of("other/device/bed1/alive"), None);
        assert_eq!(device_id_of("rehab/device//alive"), None);
    }
}
