//! The IO map's wiring of what is on the patient rather than the robot: the calibration record's
//! companion here is the upper-arm accelerometer (004 §4.3.2) on one of the T7's analog inputs,
//! which the app's arm reconstruction reads through the state message.

use super::io_map::{IoMapError, invalid};
use serde::{Deserialize, Serialize};

/// What calibration found and when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRecord {
    /// When, RFC 3339 UTC.
    pub date: String,
    /// The known force used to scale the load cells, N.
    pub known_force: f64,
    /// Travel between the limit switches per axis, m or rad.
    pub travel: Vec<f64>,
    /// Notes (the amplifier's sign check, …).
    #[serde(default)]
    pub notes: Vec<String>,
}

/// An analog accelerometer strapped to the upper arm, its axis along the arm towards the
/// shoulder, on one of the T7's inputs (`[accelerometer]` in the map). An ADXL335 at 3.3 V, for
/// instance: 1.65 V at 0 g, 0.3 V/g (32.7 m/s² per V).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmAccelerometer {
    /// The analog input, `AIN#` (0–13).
    pub ain: u16,
    /// Its output at 0 m/s², V.
    pub zero_volts: f64,
    /// Its sensitivity, m/s² per V (non-zero; negative when the axis is mounted reversed).
    pub per_volt: f64,
    /// Outside these the sensor is unplugged or saturated: the tick has no reading (the arm's
    /// reconstruction then estimates the swivel angle), never a safety fault — it is not a safety
    /// sensor. V.
    pub min_volts: f64,
    /// See `min_volts`.
    pub max_volts: f64,
}

impl ArmAccelerometer {
    /// Checks the fields; `taken` are the inputs the load cells and the EMG already use.
    pub fn validate(&self, taken: &[u16]) -> Result<(), IoMapError> {
        if self.ain > 13 {
            return Err(invalid(
                "accelerometer.ain",
                format!("AIN{}: the T7 has AIN0–AIN13", self.ain),
            ));
        }
        if taken.contains(&self.ain) {
            return Err(invalid(
                "accelerometer.ain",
                format!(
                    "AIN{} is already wired to a load cell or an EMG channel",
                    self.ain
                ),
            ));
        }
        let finite = [
            self.zero_volts,
            self.per_volt,
            self.min_volts,
            self.max_volts,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite || self.per_volt == 0.0 {
            return Err(invalid(
                "accelerometer.per_volt",
                format!(
                    "{} m/s² per V: expected a finite, non-zero sensitivity",
                    self.per_volt
                ),
            ));
        }
        if !(-10.0..=10.0).contains(&self.min_volts)
            || !(-10.0..=10.0).contains(&self.max_volts)
            || self.min_volts >= self.max_volts
        {
            return Err(invalid(
                "accelerometer.min_volts",
                format!(
                    "{}–{} V: expected min < max within the T7's ±10 V",
                    self.min_volts, self.max_volts
                ),
            ));
        }
        Ok(())
    }

    /// The acceleration a voltage means, m/s²; `None` outside the plausible volts.
    pub fn acceleration(&self, volts: f64) -> Option<f64> {
        (volts >= self.min_volts && volts <= self.max_volts)
            .then_some((volts - self.zero_volts) * self.per_volt)
    }

    /// The voltage of an acceleration, V (the DAQ emulator's side), on the T7's ±10 V.
    pub fn volts(&self, acceleration: f64) -> f64 {
        (self.zero_volts + acceleration / self.per_volt).clamp(-10.0, 10.0)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn adxl335() -> ArmAccelerometer {
        ArmAccelerometer {
            ain: 4,
            zero_volts: 1.65,
            per_volt: 32.69,
            min_volts: 0.1,
            max_volts: 3.2,
        }
    }

    #[test]
    fn volts_and_accelerations_round_trip_and_a_loose_wire_reads_nothing() {
        let a = adxl335();
        assert!(a.validate(&[0, 1]).is_ok());
        let v = a.volts(9.81);
        assert!((a.acceleration(v).unwrap() - 9.81).abs() < 1e-9);
        assert_eq!(a.acceleration(0.0), None, "0 V: unplugged");
        let e = a.validate(&[4]).unwrap_err().to_string();
        assert!(
            e.contains("accelerometer.ain") && e.contains("already wired"),
            "{e}"
        );
        let e = ArmAccelerometer { per_volt: 0.0, ..a }
            .validate(&[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("per_volt"), "{e}");
    }
}
