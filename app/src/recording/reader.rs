//! Reading a recording back: every channel of a session's MCAP file in memory (a truncated file up
//! to its last complete chunk, with the cut reported; a corrupt chunk named and skipped).

use super::{SessionHeader, topic};
use rehab_device::emg::EmgMontage;
use rehab_device::protocol::{
    ArmJointsMsg, AssistanceMsg, DeviceStateMsg, EmgBlockMsg, decode_cdr, encode_cdr,
};
use rehab_games::event::GameEvent;
use rehab_games::exercise::Exercise;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Errors reading a recording.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not an MCAP file, or not one of ours.
    #[error("{path}: {message}")]
    Foreign {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// The largest uncompressed chunk a recording may hold, bytes: our recorder writes chunks of a
/// second (at most `recording::CHUNK_SIZE`, 4 MiB); a header claiming more than 64 MiB is corrupt.
const MAX_CHUNK_BYTES: u64 = 64 * 1024 * 1024;

/// A chunk decompressed into a buffer no larger than its header says (and at most
/// [`MAX_CHUNK_BYTES`]) and checked against its CRC-32, before any record in it is parsed: the
/// chunk as an uncompressed one, with its bytes. A corrupt chunk is an error here, never a garbage
/// record length further on.
fn checked_chunk(
    header: mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<(mcap::records::ChunkHeader, Vec<u8>), mcap::McapError> {
    if header.compressed_size != data.len() as u64 || header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(mcap::McapError::BadChunkLength {
            header: header.compressed_size,
            available: data.len() as u64,
        });
    }
    let size = header.uncompressed_size as usize;
    let plain = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size)
            .map_err(|e| mcap::McapError::DecompressionError(e.to_string()))?,
        other => return Err(mcap::McapError::UnsupportedCompression(other.to_owned())),
    };
    let calculated = crc32fast::hash(&plain);
    if plain.len() != size
        || (header.uncompressed_crc != 0 && calculated != header.uncompressed_crc)
    {
        return Err(mcap::McapError::BadChunkCrc {
            saved: header.uncompressed_crc,
            calculated,
        });
    }
    let header = mcap::records::ChunkHeader {
        compression: String::new(),
        compressed_size: plain.len() as u64,
        ..header
    };
    Ok((header, plain))
}

/// A haptic tick's number and the state sequence it used: CDR (`HapticTick`), or the JSON of
/// recordings written before it (`{"tick", "state_sequence"}`; CDR never starts with `{`).
fn haptic_tick(data: &[u8]) -> Option<(u64, u64)> {
    if data.first() == Some(&b'{') {
        let v = serde_json::from_slice::<serde_json::Value>(data).ok()?;
        let tick = v.get("tick").and_then(serde_json::Value::as_u64)?;
        let seq = v
            .get("state_sequence")
            .and_then(serde_json::Value::as_u64)?;
        return Some((tick, seq));
    }
    decode_cdr::<super::HapticTickMsg>(data, "haptic tick")
        .ok()
        .map(|m| (m.tick, m.state_sequence))
}

/// A recording in memory.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// The header.
    pub header: Option<SessionHeader>,
    /// The exercise.
    pub exercise: Option<Exercise>,
    /// The arm the session reconstructed (`/session/arm`; older recordings: none, their
    /// exercise's or the default arm was used).
    pub arm: Option<rehab_games::body::ArmGeometry>,
    /// The device's profile (kinematics, limits) as the session used it.
    pub profile: Option<rehab_device::profile::DeviceProfile>,
    /// State samples in order, with their log time (ns).
    pub states: Vec<(u64, DeviceStateMsg)>,
    /// Haptic ticks: (log time, tick, state sequence used).
    pub ticks: Vec<(u64, u64, u64)>,
    /// Proxy commands: (log time, CDR bytes).
    pub proxies: Vec<(u64, Vec<u8>)>,
    /// Assistance commands: (log time, CDR bytes).
    pub assistances: Vec<(u64, Vec<u8>)>,
    /// Commands the haptic thread applied: (log time, command, value).
    pub controls: Vec<(u64, String, bool)>,
    /// Scenes: (log time, JSON bytes).
    pub scenes: Vec<(u64, Vec<u8>)>,
    /// Game events.
    pub events: Vec<(u64, GameEvent)>,
    /// Surface EMG blocks in order, with their log time (ns).
    pub emg: Vec<(u64, EmgBlockMsg)>,
    /// The EMG montage (a device with EMG).
    pub emg_montage: Option<EmgMontage>,
    /// The arm's reconstructed joints, with their log time (ns).
    pub arm_joints: Vec<(u64, ArmJointsMsg)>,
    /// A simulated patient's true arm joints, with their log time (ns).
    pub arm_truth: Vec<(u64, ArmJointsMsg)>,
    /// Sound cues played, with their log time (ns).
    pub cues: Vec<(u64, super::RecordedCue)>,
    /// Messages read.
    pub messages: u64,
    /// Records the recorder reported lost.
    pub lost: u64,
    /// Where the file was cut, if it was: (messages read before, why).
    pub truncated: Option<String>,
    /// The chunks whose CRC does not match their contents (or a record that cannot be parsed in
    /// a finished file): which, and why. A corrupt chunk's messages are skipped and reading goes
    /// on; replay and analysis warn, verification fails.
    pub corrupt: Option<String>,
}

/// The rows of a file's column blocks ([`super::columns`]) as they are read: used instead of
/// their streams' per-message previews once the file is read.
#[derive(Debug, Clone, Default)]
struct BlockRows {
    states: Vec<(u64, DeviceStateMsg)>,
    assistances: Vec<(u64, Vec<u8>)>,
    ticks: Vec<(u64, u64, u64)>,
    arm_joints: Vec<(u64, ArmJointsMsg)>,
    arm_truth: Vec<(u64, ArmJointsMsg)>,
    /// Blocks that could not be read: which, and why.
    bad: Vec<String>,
}

impl BlockRows {
    /// Takes a block message; false for another channel's.
    fn take(&mut self, channel: &str, t: u64, data: &[u8]) -> bool {
        use super::columns::read_block;
        let result = match channel {
            topic::STATE_BLOCKS => read_block(data).map(|rows| self.states.extend(rows)),
            topic::ASSISTANCE_BLOCKS => read_block::<AssistanceMsg>(data).map(|rows| {
                let cdr = rows.into_iter().map(|(t, a)| (t, encode_cdr(&a)));
                self.assistances.extend(cdr);
            }),
            topic::TICK_BLOCKS => read_block::<super::HapticTickMsg>(data).map(|rows| {
                let ticks = rows.into_iter().map(|(t, k)| (t, k.tick, k.state_sequence));
                self.ticks.extend(ticks);
            }),
            topic::ARM_JOINTS_BLOCKS => read_block(data).map(|rows| self.arm_joints.extend(rows)),
            topic::ARM_TRUTH_BLOCKS => read_block(data).map(|rows| self.arm_truth.extend(rows)),
            _ => return false,
        };
        if let Err(e) = result {
            let at = t as f64 * 1e-9;
            self.bad
                .push(format!("the block on {channel} at {at:.3} s ({e})"));
        }
        true
    }

    /// Puts each stream the blocks hold in place of its previews.
    fn replace(self, r: &mut Recording) -> Vec<String> {
        fn over<T>(blocks: Vec<T>, messages: &mut Vec<T>) {
            if !blocks.is_empty() {
                *messages = blocks;
            }
        }
        over(self.states, &mut r.states);
        over(self.assistances, &mut r.assistances);
        over(self.ticks, &mut r.ticks);
        over(self.arm_joints, &mut r.arm_joints);
        over(self.arm_truth, &mut r.arm_truth);
        self.bad
    }
}

impl Recording {
    /// Reads a recording; a truncated file yields everything before the cut.
    pub fn read(path: &Path) -> Result<Self, ReadError> {
        let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses bytes (`path` names them in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, ReadError> {
        let foreign = |message: String| ReadError::Foreign {
            path: path.to_owned(),
            message,
        };
        if bytes.len() < 8 || &bytes[..8] != b"\x89MCAP0\r\n" {
            return Err(foreign(
                "not an MCAP file (no MCAP magic at the start)".into(),
            ));
        }
        let complete = bytes.len() >= 16 && bytes.ends_with(b"\x89MCAP0\r\n");
        let mut r = Recording::default();
        r.read_records(bytes, complete)
            .map_err(|e| foreign(format!("unreadable MCAP: {e}")))?;
        if r.header.is_none() {
            return Err(foreign(
                "not a rehab session recording (no /session/header channel)".into(),
            ));
        }
        Ok(r)
    }

    /// Reads every record of an MCAP file in order. Each chunk is decompressed and its CRC checked
    /// on its own: a corrupt chunk is named and its messages skipped, and reading goes on with the
    /// next one. A record that cannot be parsed ends the reading: in a finished file (`complete`:
    /// it ends with the MCAP magic) that is corruption, otherwise the cut of a crash.
    fn read_records(&mut self, bytes: &[u8], complete: bool) -> Result<(), mcap::McapError> {
        use mcap::records::Record;
        let reader = mcap::read::LinearReader::new_with_options(
            bytes,
            mcap::read::Options::IgnoreEndMagic.into(),
        )?;
        let mut topics: HashMap<u16, String> = HashMap::new();
        let mut blocks = BlockRows::default();
        let (mut chunks, mut corrupt) = (0_usize, Vec::new());
        // The summary's own count of chunks and messages (a finished file has one).
        let mut statistics: Option<(u32, u64)> = None;
        for record in reader {
            match record {
                Ok(Record::Statistics(s)) => statistics = Some((s.chunk_count, s.message_count)),
                Ok(Record::Channel(c)) => {
                    topics.insert(c.id, c.topic);
                }
                Ok(Record::Message { header, data }) => {
                    if let Some(topic) = topics.get(&header.channel_id) {
                        self.take(&mut blocks, topic, header.log_time, &data);
                    }
                }
                Ok(Record::Chunk { header, data }) => {
                    chunks += 1;
                    // Checked whole (CRC first), then kept only if every record in it parses.
                    let mut channels = Vec::new();
                    let mut messages = Vec::new();
                    let checked = checked_chunk(header, &data).and_then(|(header, plain)| {
                        let inner = mcap::read::ChunkReader::new(header, &plain)?;
                        for rec in inner {
                            match rec? {
                                Record::Channel(c) => channels.push(c),
                                Record::Message { header, data } => {
                                    messages.push((header, data.into_owned()))
                                }
                                _ => {}
                            }
                        }
                        Ok(())
                    });
                    match checked {
                        Ok(()) => {
                            for c in channels {
                                topics.insert(c.id, c.topic);
                            }
                            for (h, data) in messages {
                                if let Some(topic) = topics.get(&h.channel_id).cloned() {
                                    self.take(&mut blocks, &topic, h.log_time, &data);
                                }
                            }
                        }
                        Err(e) => corrupt.push(format!("chunk {chunks} ({e})")),
                    }
                }
                Ok(_) => {}
                Err(e) if complete => {
                    corrupt.push(format!(
                        "the record after chunk {chunks} ({e}); nothing after it is used"
                    ));
                    break;
                }
                Err(e) => {
                    self.truncated = Some(format!(
                        "the file ends early (cut after {} messages): {e}",
                        self.messages
                    ));
                    break;
                }
            }
        }
        corrupt.extend(blocks.replace(self));
        // A file cut between two records (a crash right after a chunk was written) reads to its
        // end without an error: without the end magic it is cut all the same.
        if !complete && self.truncated.is_none() {
            self.truncated = Some(format!(
                "the file ends early (cut after {} messages, between two records: no summary)",
                self.messages
            ));
        }
        // A record changed into another kind (a chunk's opcode flipped: the reader would skip
        // it without a word) shows as fewer chunks or messages than the summary counted.
        if let Some((chunk_count, message_count)) = statistics
            && (chunks != chunk_count as usize || self.messages != message_count)
            && corrupt.is_empty()
        {
            corrupt.push(format!(
                "the file's summary counts {chunk_count} chunks and {message_count} messages, \
                 {chunks} and {} were read",
                self.messages
            ));
        }
        if !corrupt.is_empty() {
            self.corrupt = Some(format!(
                "corrupt, skipped: {} (the other {} messages are used)",
                corrupt.join("; "),
                self.messages
            ));
        }
        Ok(())
    }

    /// One message on `channel` (its topic) at log time `t`, ns.
    fn take(&mut self, blocks: &mut BlockRows, channel: &str, t: u64, data: &[u8]) {
        self.messages += 1;
        if blocks.take(channel, t, data) {
            return;
        }
        match channel {
            topic::STATE => {
                if let Ok(s) = DeviceStateMsg::decode_recorded(data) {
                    self.states.push((t, s));
                }
            }
            topic::PROXY => self.proxies.push((t, data.to_vec())),
            topic::ASSISTANCE => self.assistances.push((t, data.to_vec())),
            topic::CONTROL => {
                if let Ok(v) = serde_json::from_slice::<serde_json::Value>(data) {
                    let command = v.get("command").and_then(serde_json::Value::as_str);
                    let value = v.get("value").and_then(serde_json::Value::as_bool);
                    if let (Some(c), Some(v)) = (command, value) {
                        self.controls.push((t, c.to_owned(), v));
                    }
                }
            }
            topic::SCENE => self.scenes.push((t, data.to_vec())),
            topic::TICK => {
                if let Some((tick, seq)) = haptic_tick(data) {
                    self.ticks.push((t, tick, seq));
                }
            }
            topic::EVENTS => {
                if let Ok(e) = serde_json::from_slice(data) {
                    self.events.push((t, e));
                }
            }
            topic::EMG => {
                if let Ok(b) = decode_cdr::<EmgBlockMsg>(data, "EMG block") {
                    self.emg.push((t, b));
                }
            }
            topic::EMG_MONTAGE => self.emg_montage = serde_json::from_slice(data).ok(),
            topic::ARM_JOINTS => {
                if let Ok(j) = ArmJointsMsg::decode(data) {
                    self.arm_joints.push((t, j));
                }
            }
            topic::ARM_TRUTH => {
                if let Ok(j) = ArmJointsMsg::decode(data) {
                    self.arm_truth.push((t, j));
                }
            }
            topic::CUES => {
                if let Ok(c) = serde_json::from_slice(data) {
                    self.cues.push((t, c));
                }
            }
            topic::HEADER => self.header = serde_json::from_slice(data).ok(),
            topic::EXERCISE => self.exercise = serde_json::from_slice(data).ok(),
            topic::PROFILE => self.profile = serde_json::from_slice(data).ok(),
            topic::ARM => self.arm = serde_json::from_slice(data).ok(),
            topic::RECORDER => {
                if let Some(lost) = serde_json::from_slice::<serde_json::Value>(data)
                    .ok()
                    .and_then(|v| v.get("lost").and_then(serde_json::Value::as_u64))
                {
                    self.lost = lost;
                }
            }
            _ => {}
        }
    }

    /// Why the recording holds less than the session: its corrupt chunks (skipped), or the cut.
    /// Replay, analysis and reports use what precedes it and say so; only [`verify`] tells the two
    /// apart (a cut file verifies up to the cut, a corrupt one does not verify).
    pub fn incomplete(&self) -> Option<&str> {
        self.corrupt.as_deref().or(self.truncated.as_deref())
    }

    /// The arm the session reconstructed: its `/session/arm`, else (older recordings) its
    /// exercise's arm, else the default arm.
    pub fn arm_geometry(&self) -> rehab_games::body::ArmGeometry {
        self.arm
            .clone()
            .or_else(|| self.exercise.as_ref().and_then(Exercise::arm))
            .unwrap_or_default()
    }

    /// Duration covered by scenes, s: up to the last scene, bounded by the session's own span
    /// (the last haptic tick or device state, plus a second), so a scene stamped far in the future
    /// cannot make a replay render without end.
    pub fn duration(&self) -> f64 {
        let span = self
            .ticks
            .last()
            .map(|t| t.0)
            .into_iter()
            .chain(self.states.last().map(|s| s.0))
            .max()
            .map_or(0.0, |t| t as f64 * 1e-9 + 1.0);
        self.scenes
            .iter()
            .map(|s| s.0 as f64 * 1e-9)
            .filter(|&t| t <= span)
            .fold(0.0, f64::max)
    }
}
