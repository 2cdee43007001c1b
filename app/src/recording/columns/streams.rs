//! Each recorded stream's message as a row of columns: its fields in their wire order, an array a
//! column per entry (`position[0]` … `position[5]`).

use super::{ColumnError, Columnar, RowSink, RowSource};
use crate::recording::HapticTickMsg;
use rehab_device::profile::MAX_DOF;
use rehab_device::protocol::{ArmJointsMsg, AssistanceMsg, DeviceStateMsg};

fn names(fields: &[(&str, usize)]) -> Vec<String> {
    fields
        .iter()
        .flat_map(|&(name, n)| {
            (0..n).map(move |i| match n {
                1 => name.to_owned(),
                _ => format!("{name}[{i}]"),
            })
        })
        .collect()
}

impl Columnar for DeviceStateMsg {
    fn column_names() -> Vec<String> {
        names(&[
            ("version", 1),
            ("dof", 1),
            ("sequence", 1),
            ("time", 1),
            ("position", MAX_DOF),
            ("velocity", MAX_DOF),
            ("measured_force", MAX_DOF),
            ("rendered_force", MAX_DOF),
            ("motor_force", MAX_DOF),
            ("coupling_gain", 1),
            ("proxy_age", 1),
            ("proxy_sequence", 1),
            ("safety_state", 1),
            ("safety_cause", 1),
            ("accelerometer", 1),
            ("upper_arm_acceleration", 1),
        ])
    }

    fn push(&self, row: &mut RowSink<'_>) {
        row.int(self.version.into());
        row.int(self.dof.into());
        row.int(self.sequence as i64);
        row.float(self.time);
        row.floats(&self.position);
        row.floats(&self.velocity);
        row.floats(&self.measured_force);
        row.floats(&self.rendered_force);
        row.floats(&self.motor_force);
        row.float(self.coupling_gain);
        row.float(self.proxy_age);
        row.int(self.proxy_sequence as i64);
        row.int(self.safety_state.into());
        row.int(self.safety_cause.into());
        row.int(self.accelerometer.into());
        row.float(self.upper_arm_acceleration);
    }

    fn read(row: &mut RowSource<'_>) -> Result<Self, ColumnError> {
        Ok(Self {
            version: row.uint()?,
            dof: row.uint()?,
            sequence: row.uint()?,
            time: row.float()?,
            position: row.floats()?,
            velocity: row.floats()?,
            measured_force: row.floats()?,
            rendered_force: row.floats()?,
            motor_force: row.floats()?,
            coupling_gain: row.float()?,
            proxy_age: row.float()?,
            proxy_sequence: row.uint()?,
            safety_state: row.uint()?,
            safety_cause: row.uint()?,
            accelerometer: row.uint()?,
            upper_arm_acceleration: row.float()?,
        })
    }
}

impl Columnar for AssistanceMsg {
    fn column_names() -> Vec<String> {
        names(&[
            ("version", 1),
            ("enabled", 1),
            ("sequence", 1),
            ("reference_position", MAX_DOF),
            ("reference_velocity", MAX_DOF),
            ("start", MAX_DOF),
            ("target", MAX_DOF),
            ("stiffness", 1),
            ("damping", 1),
            ("side_stiffness", MAX_DOF),
        ])
    }

    fn push(&self, row: &mut RowSink<'_>) {
        row.int(self.version.into());
        row.int(self.enabled.into());
        row.int(self.sequence as i64);
        row.floats(&self.reference_position);
        row.floats(&self.reference_velocity);
        row.floats(&self.start);
        row.floats(&self.target);
        row.float(self.stiffness);
        row.float(self.damping);
        row.floats(&self.side_stiffness);
    }

    fn read(row: &mut RowSource<'_>) -> Result<Self, ColumnError> {
        Ok(Self {
            version: row.uint()?,
            enabled: row.uint()?,
            sequence: row.uint()?,
            reference_position: row.floats()?,
            reference_velocity: row.floats()?,
            start: row.floats()?,
            target: row.floats()?,
            stiffness: row.float()?,
            damping: row.float()?,
            side_stiffness: row.floats()?,
        })
    }
}

impl Columnar for HapticTickMsg {
    fn column_names() -> Vec<String> {
        names(&[("tick", 1), ("state_sequence", 1)])
    }

    fn push(&self, row: &mut RowSink<'_>) {
        row.int(self.tick as i64);
        row.int(self.state_sequence as i64);
    }

    fn read(row: &mut RowSource<'_>) -> Result<Self, ColumnError> {
        Ok(Self {
            tick: row.uint()?,
            state_sequence: row.uint()?,
        })
    }
}

impl Columnar for ArmJointsMsg {
    fn column_names() -> Vec<String> {
        names(&[
            ("version", 1),
            ("measured_swivel", 1),
            ("sequence", 1),
            ("time", 1),
            ("joints", 7),
            ("swivel", 1),
        ])
    }

    fn push(&self, row: &mut RowSink<'_>) {
        row.int(self.version.into());
        row.int(self.measured_swivel.into());
        row.int(self.sequence as i64);
        row.float(self.time);
        row.floats(&self.joints);
        row.float(self.swivel);
    }

    fn read(row: &mut RowSource<'_>) -> Result<Self, ColumnError> {
        Ok(Self {
            version: row.uint()?,
            measured_swivel: row.uint()?,
            sequence: row.uint()?,
            time: row.float()?,
            joints: row.floats()?,
            swivel: row.float()?,
        })
    }
}
