//! The recording's high-rate streams in column blocks (issue 20): every device state, assistance
//! command and haptic tick, and the arm's joints, gathered over a chunk (a second) and written as
//! one `rehab.ColumnBlock` message (protobuf, its FileDescriptorSet as the schema) on
//! `/blocks/<the stream's topic>`, with the stream's column names in the channel's `columns`
//! metadata. Columns compress far better than rows: a sample's readings on the protocol's grids
//! take a few bytes where a row-wise CDR message costs ~40 after zstd (BENCHMARKS.md). The block
//! holds each row's log time as its first column; the rows come back exactly as they were
//! recorded (`--verify` re-encodes them to the same CDR bytes).
//!
//! The per-message CDR channels of those streams stay, for plotting, at a preview rate
//! ([`preview_period_ns`]); readers of this project take the blocks when a file has them.

mod codec;
mod streams;

pub use codec::{Column, ColumnBlock, ColumnError};

use super::HapticTickMsg;
use prost::Message;
use rehab_device::protocol::{ArmJointsMsg, AssistanceMsg, DeviceStateMsg};

/// The streams recorded in blocks: (their per-message topic, their block topic, the column
/// names after `log_time`).
pub fn streams() -> [(&'static str, &'static str, Vec<String>); 5] {
    use super::topic as t;
    [
        (t::STATE, t::STATE_BLOCKS, DeviceStateMsg::column_names()),
        (
            t::ASSISTANCE,
            t::ASSISTANCE_BLOCKS,
            AssistanceMsg::column_names(),
        ),
        (t::TICK, t::TICK_BLOCKS, HapticTickMsg::column_names()),
        (
            t::ARM_JOINTS,
            t::ARM_JOINTS_BLOCKS,
            ArmJointsMsg::column_names(),
        ),
        (
            t::ARM_TRUTH,
            t::ARM_TRUTH_BLOCKS,
            ArmJointsMsg::column_names(),
        ),
    ]
}

/// The schema's name.
pub const SCHEMA_NAME: &str = "rehab.ColumnBlock";

/// The `rehab.ColumnBlock` schema as MCAP's protobuf channels carry it: a FileDescriptorSet.
pub fn schema_descriptor() -> Vec<u8> {
    use prost_types::field_descriptor_proto::{Label, Type};
    use prost_types::{
        DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
    };
    let field = |name: &str, number: i32, ty: Type, label: Label| FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(ty as i32),
        type_name: (ty == Type::Message).then(|| ".rehab.Column".into()),
        ..FieldDescriptorProto::default()
    };
    let message = |name: &str, field: Vec<FieldDescriptorProto>| DescriptorProto {
        name: Some(name.into()),
        field,
        ..DescriptorProto::default()
    };
    let column = message(
        "Column",
        vec![
            field("order", 1, Type::Uint32, Label::Optional),
            field("places", 2, Type::Sint32, Label::Optional),
            field("numbers", 3, Type::Sint64, Label::Repeated),
            field("bits", 4, Type::Fixed64, Label::Repeated),
        ],
    );
    let block = message(
        "ColumnBlock",
        vec![
            field("count", 1, Type::Uint32, Label::Optional),
            field("columns", 2, Type::Message, Label::Repeated),
        ],
    );
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some("rehab/column_block.proto".into()),
            package: Some("rehab".into()),
            message_type: vec![column, block],
            syntax: Some("proto3".into()),
            ..FileDescriptorProto::default()
        }],
    }
    .encode_to_vec()
}

/// How often a stream recorded in blocks is also written one message at a time (its per-message
/// CDR channel, for plotting in Foxglove), ns of log time: the 1 kHz streams at 100 Hz (the device
/// states the hand's poses are drawn from), the arm's joints (recorded at 100 Hz) at 10 Hz.
pub fn preview_period_ns(topic: &str) -> u64 {
    match topic {
        super::topic::ARM_JOINTS | super::topic::ARM_TRUTH => 100_000_000,
        _ => rehab_device::foxglove_live::messages::POSE_PERIOD_NS,
    }
}

/// One row's values, pushed in its stream's column order.
#[derive(Debug)]
pub struct RowSink<'a> {
    columns: &'a mut Vec<Values>,
    index: usize,
}

/// A column's values, as they are gathered and as a block gives them back.
#[derive(Debug, Clone)]
enum Values {
    Integers(Vec<i64>),
    Floats(Vec<f64>),
}

impl RowSink<'_> {
    fn column(&mut self, make: impl FnOnce() -> Values) -> Option<&mut Values> {
        if self.columns.len() == self.index {
            self.columns.push(make());
        }
        let c = self.columns.get_mut(self.index);
        self.index += 1;
        c
    }

    /// An integer field (u64 fields go as their two's-complement i64).
    pub fn int(&mut self, x: i64) {
        if let Some(Values::Integers(v)) = self.column(|| Values::Integers(Vec::new())) {
            v.push(x);
        }
    }

    /// A float field.
    pub fn float(&mut self, x: f64) {
        if let Some(Values::Floats(v)) = self.column(|| Values::Floats(Vec::new())) {
            v.push(x);
        }
    }

    /// An array of float fields, a column each.
    pub fn floats(&mut self, xs: &[f64]) {
        for &x in xs {
            self.float(x);
        }
    }
}

/// One row's values, read back in its stream's column order.
#[derive(Debug)]
pub struct RowSource<'a> {
    columns: &'a [Values],
    row: usize,
    index: usize,
}

impl RowSource<'_> {
    fn next(&mut self) -> Result<&Values, ColumnError> {
        let c = self
            .columns
            .get(self.index)
            .ok_or(ColumnError::MissingColumns {
                got: self.columns.len(),
                needed: self.index + 1,
            })?;
        self.index += 1;
        Ok(c)
    }

    /// An integer field.
    pub fn int(&mut self) -> Result<i64, ColumnError> {
        let (index, row) = (self.index, self.row);
        match self.next()? {
            Values::Integers(v) => v.get(row).copied().ok_or(ColumnError::MissingColumns {
                got: index,
                needed: index + 1,
            }),
            Values::Floats(_) => Err(ColumnError::Malformed {
                column: index,
                what: "a float column where an integer one belongs".into(),
            }),
        }
    }

    /// An unsigned integer field of type `T`.
    pub fn uint<T: TryFrom<u64>>(&mut self) -> Result<T, ColumnError> {
        let column = self.index;
        let x = self.int()?;
        T::try_from(x as u64).map_err(|_| ColumnError::OutOfRange { column, value: x })
    }

    /// A float field.
    pub fn float(&mut self) -> Result<f64, ColumnError> {
        let (index, row) = (self.index, self.row);
        match self.next()? {
            Values::Floats(v) => v.get(row).copied().ok_or(ColumnError::MissingColumns {
                got: index,
                needed: index + 1,
            }),
            // A float column whose values are all integers has a step of 1 (see `read_block`).
            Values::Integers(v) => {
                v.get(row)
                    .map(|&k| k as f64)
                    .ok_or(ColumnError::MissingColumns {
                        got: index,
                        needed: index + 1,
                    })
            }
        }
    }

    /// An array of float fields.
    pub fn floats<const N: usize>(&mut self) -> Result<[f64; N], ColumnError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = self.float()?;
        }
        Ok(out)
    }
}

/// A message type recorded in column blocks: its fields, a column each, in a fixed order.
pub trait Columnar: Sized {
    /// The columns' names, in order (the channel's `columns` metadata), after `log_time`.
    fn column_names() -> Vec<String>;
    /// Pushes this message's fields.
    fn push(&self, row: &mut RowSink<'_>);
    /// Reads a message's fields back.
    fn read(row: &mut RowSource<'_>) -> Result<Self, ColumnError>;
}

/// The rows of one stream gathered for its next block.
#[derive(Debug, Default)]
pub struct BlockBuilder {
    columns: Vec<Values>,
    rows: u32,
    first_log_time: u64,
}

impl BlockBuilder {
    /// Adds a row at log time `log_time` (ns).
    pub fn push<T: Columnar>(&mut self, log_time: u64, message: &T) {
        if self.rows == 0 {
            self.first_log_time = log_time;
        }
        let mut row = RowSink {
            columns: &mut self.columns,
            index: 0,
        };
        row.int(log_time as i64);
        message.push(&mut row);
        self.rows += 1;
    }

    /// The block of the rows gathered, with the first row's log time, and starts a new one; `None`
    /// when there are none.
    pub fn take(&mut self) -> Option<(u64, Vec<u8>)> {
        if self.rows == 0 {
            return None;
        }
        let columns = std::mem::take(&mut self.columns)
            .iter()
            .map(|c| match c {
                Values::Integers(v) => Column::of_integers(v),
                Values::Floats(v) => Column::of_floats(v),
            })
            .collect();
        let block = ColumnBlock {
            count: std::mem::take(&mut self.rows),
            columns,
        };
        Some((self.first_log_time, block.encode_to_vec()))
    }
}

/// A block that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlockError {
    /// Not a `rehab.ColumnBlock`.
    #[error("not a column block: {0}")]
    Decode(String),
    /// A column is malformed.
    #[error(transparent)]
    Column(#[from] ColumnError),
}

/// The most rows a block may claim (a second of a 64 kHz stream).
pub const MAX_BLOCK_ROWS: usize = 1 << 16;

/// The rows of a block, with their log times (ns). A block whose columns disagree with `T`'s is
/// refused whole.
pub fn read_block<T: Columnar>(bytes: &[u8]) -> Result<Vec<(u64, T)>, BlockError> {
    let block = ColumnBlock::decode(bytes).map_err(|e| BlockError::Decode(e.to_string()))?;
    let count = block.count as usize;
    // What a damaged count or extra columns can make this allocate is bounded: a block holds a
    // second of a stream (1000 rows at 1 kHz), and only `T`'s columns are read.
    if count > MAX_BLOCK_ROWS {
        return Err(BlockError::Decode(format!(
            "a block of {count} rows (at most {MAX_BLOCK_ROWS})"
        )));
    }
    let needed = T::column_names().len() + 1;
    let mut columns = Vec::with_capacity(needed);
    for (i, c) in block.columns.iter().take(needed).enumerate() {
        // A float column with a step of 1 reads the same as an integer one (k × 2⁰ = k), so a
        // column is read as floats only where it has another step or bits.
        columns.push(if c.places != 0 || !c.bits.is_empty() {
            Values::Floats(c.floats(count, i)?)
        } else {
            Values::Integers(c.integers(count, i)?)
        });
    }
    (0..count)
        .map(|row| {
            let mut src = RowSource {
                columns: &columns,
                row,
                index: 0,
            };
            let t = src.int()? as u64;
            Ok((t, T::read(&mut src)?))
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rehab_device::protocol::encode_cdr;

    fn states(n: u64) -> Vec<DeviceStateMsg> {
        (0..n)
            .map(|i| {
                let x = (i as f64 * 0.01).sin();
                let mut s = DeviceStateMsg {
                    version: 2,
                    dof: 2,
                    sequence: 1000 + i,
                    time: i as f64 * 1e-3,
                    proxy_age: 1e9,
                    safety_state: 1,
                    accelerometer: 1,
                    upper_arm_acceleration: 9.81 + 0.02 * x,
                    ..Default::default()
                };
                s.position[0] = 0.1 * x;
                s.velocity[1] = -0.3 * x;
                s.measured_force[0] = 2.0 * x + 1e-3 * ((i * 7919) % 13) as f64;
                s
            })
            .collect()
    }

    #[test]
    fn a_block_gives_back_every_row_bit_for_bit_on_the_grid_or_not() {
        for on_grid in [false, true] {
            let rows: Vec<DeviceStateMsg> = states(1000)
                .into_iter()
                .map(|s| if on_grid { s.on_grid() } else { s })
                .collect();
            let mut block = BlockBuilder::default();
            for (i, s) in rows.iter().enumerate() {
                block.push(5_000_000 + i as u64 * 1_000_000, s);
            }
            let (t0, bytes) = block.take().unwrap();
            assert_eq!(t0, 5_000_000);
            assert!(block.take().is_none(), "a block is taken once");
            let back = read_block::<DeviceStateMsg>(&bytes).unwrap();
            assert_eq!(back.len(), rows.len());
            for ((t, b), (i, s)) in back.iter().zip(rows.iter().enumerate()) {
                assert_eq!(*t, 5_000_000 + i as u64 * 1_000_000);
                assert_eq!(encode_cdr(b), encode_cdr(s), "row {i}");
            }
            if on_grid {
                // A thousand states with noise-free readings on the grids: a few bytes each.
                assert!(bytes.len() < 12_000, "{} bytes", bytes.len());
            }
        }
    }

    #[test]
    fn the_column_names_match_the_fields_pushed() {
        fn pushed<T: Columnar>(m: &T) -> usize {
            let mut columns = Vec::new();
            m.push(&mut RowSink {
                columns: &mut columns,
                index: 0,
            });
            columns.len()
        }
        assert_eq!(
            pushed(&DeviceStateMsg::default()),
            DeviceStateMsg::column_names().len()
        );
        let a = AssistanceMsg::from_command(None, 0);
        assert_eq!(pushed(&a), AssistanceMsg::column_names().len());
        let k = HapticTickMsg {
            tick: 1,
            state_sequence: 2,
        };
        assert_eq!(pushed(&k), HapticTickMsg::column_names().len());
        assert_eq!(
            pushed(&ArmJointsMsg::default()),
            ArmJointsMsg::column_names().len()
        );
        let names = DeviceStateMsg::column_names();
        assert_eq!(names[4], "position[0]");
        assert_eq!(
            names.last().map(String::as_str),
            Some("upper_arm_acceleration")
        );
    }

    #[test]
    fn a_malformed_block_is_refused_with_what_is_wrong() {
        let mut block = BlockBuilder::default();
        for s in states(10) {
            block.push(0, &s);
        }
        let (_, bytes) = block.take().unwrap();
        let cut = bytes.get(..bytes.len() / 2).unwrap();
        assert!(matches!(
            read_block::<DeviceStateMsg>(cut),
            Err(BlockError::Decode(_))
        ));
        // A block of another stream's columns (a tick's two) read as states.
        let mut ticks = BlockBuilder::default();
        ticks.push(
            0,
            &HapticTickMsg {
                tick: 1,
                state_sequence: 1,
            },
        );
        let (_, tick_bytes) = ticks.take().unwrap();
        let e = read_block::<DeviceStateMsg>(&tick_bytes).unwrap_err();
        assert!(e.to_string().contains("columns"), "{e}");
        // A count no column holds.
        let mut b = ColumnBlock::decode(bytes.as_slice()).unwrap();
        b.count = 5;
        let e = read_block::<DeviceStateMsg>(&b.encode_to_vec()).unwrap_err();
        assert!(e.to_string().contains("numbers in a block of 5"), "{e}");
    }
}
