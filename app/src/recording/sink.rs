//! The MCAP side of the recorder's writer thread: the channels with their schemas (ROS 2 message
//! definitions for the CDR channels, JSON schemas for the rest), one message per record, chunks
//! pushed to the disk once a second.

use super::foxglove::{FoxgloveView, channels as foxglove_channels};
use super::live::LiveChannels;
use super::*;

/// The ROS 2 message definition of `rehab_msgs/msg/{name}` (from `docs/msg/`).
fn ros2_schema(name: &str) -> String {
    rehab_device::protocol::ros2_message_definition(name).unwrap_or_default()
}

/// A message waiting for its chunk: channel, sequence, log time, and where its bytes are in the
/// pending buffer.
#[derive(Debug, Clone, Copy)]
struct Pending {
    channel: u16,
    sequence: u32,
    log_time: u64,
    bytes: (usize, usize),
}

/// A high-rate stream's block being gathered, and when it is next written on its own.
#[derive(Debug)]
struct Stream {
    block: columns::BlockBuilder,
    /// The block's topic.
    topic: &'static str,
    /// The next preview's log time, ns.
    next_preview: u64,
}

pub(super) struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    /// The streams recorded in blocks, by their per-message topic.
    streams: BTreeMap<&'static str, Stream>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    messages: u64,
    path: PathBuf,
    /// The messages of the chunk being gathered (about a second), written grouped by channel when
    /// it closes: zstd compresses a run of one channel's messages far better than the channels
    /// interleaved (BENCHMARKS.md). Each message keeps its sequence, so the order they were
    /// recorded in is there for anyone who wants it.
    pending: Vec<Pending>,
    pending_bytes: Vec<u8>,
    /// The session in Foxglove's schemas (built from the records as they are written).
    foxglove: Option<FoxgloveView>,
    /// Where the Foxglove messages also go live, if a live server runs.
    live: Option<LiveChannels>,
    /// The file, to push written chunks to the disk once a second and at the end.
    pub(super) sync: Option<disk_sync::DiskSync>,
}

impl<W: Write + Seek> McapSink<W> {
    pub(super) fn new(w: W, path: &Path) -> Result<Self, RecordingError> {
        let mcap_err = |e: mcap::McapError| RecordingError::Mcap {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("rehab ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            // No message index records: 16 bytes per message, uncompressed, after every chunk,
            // as much as the compressed messages themselves. The chunk indexes stay (the MCAP
            // spec's "no message indexing available": readers read a chunk whole).
            .emit_message_indexes(false)
            .compression_level(ZSTD_LEVEL)
            .create(w)
            .map_err(mcap_err)?;
        let mut channels = BTreeMap::new();
        let empty = BTreeMap::new();
        for (topic, name) in [
            (topic::STATE, "DeviceState"),
            (topic::PROXY, "ProxyCommand"),
            (topic::ASSISTANCE, "Assistance"),
            (topic::EMG, "EmgBlock"),
            (topic::ARM_JOINTS, "ArmJoints"),
            (topic::ARM_TRUTH, "ArmJoints"),
            (topic::TICK, "HapticTick"),
        ] {
            let schema = writer
                .add_schema(
                    &format!("rehab_msgs/msg/{name}"),
                    "ros2msg",
                    ros2_schema(name).as_bytes(),
                )
                .map_err(mcap_err)?;
            let id = writer
                .add_channel(schema, topic, "cdr", &empty)
                .map_err(mcap_err)?;
            channels.insert(topic, id);
        }
        for t in [
            topic::CONTROL,
            topic::EVENTS,
            topic::SCENE,
            topic::STATUS,
            topic::STATS,
            topic::EXERCISE,
            topic::PROFILE,
            topic::PATIENT,
            topic::HEADER,
            topic::RECORDER,
            topic::EMG_MONTAGE,
            topic::CUES,
            topic::ARM,
        ] {
            // A permissive JSON schema: tools decode the JSON as is; the Rust types are the
            // definition (docs/recording.md lists their fields).
            let schema = writer
                .add_schema(
                    &format!("rehab{}", t.replace('/', ".")),
                    "jsonschema",
                    br#"{"type":"object"}"#,
                )
                .map_err(mcap_err)?;
            let id = writer
                .add_channel(schema, t, "json", &empty)
                .map_err(mcap_err)?;
            channels.insert(t, id);
        }
        let mut streams = BTreeMap::new();
        let block_schema = writer
            .add_schema(
                columns::SCHEMA_NAME,
                "protobuf",
                &columns::schema_descriptor(),
            )
            .map_err(mcap_err)?;
        for (of, topic, names) in columns::streams() {
            let metadata = BTreeMap::from([
                (
                    "columns".to_owned(),
                    format!("log_time,{}", names.join(",")),
                ),
                ("rows_of".to_owned(), of.to_owned()),
            ]);
            let id = writer
                .add_channel(block_schema, topic, "protobuf", &metadata)
                .map_err(mcap_err)?;
            channels.insert(topic, id);
            let stream = Stream {
                block: columns::BlockBuilder::default(),
                topic,
                next_preview: 0,
            };
            streams.insert(of, stream);
        }
        for c in foxglove_channels() {
            let schema = writer
                .add_schema(&c.schema.name, &c.schema.encoding, &c.schema.data)
                .map_err(mcap_err)?;
            let id = writer
                .add_channel(schema, c.topic, "protobuf", &empty)
                .map_err(mcap_err)?;
            channels.insert(c.topic, id);
        }
        Ok(Self {
            writer,
            streams,
            channels,
            sequence: 0,
            messages: 0,
            path: path.to_owned(),
            pending: Vec::with_capacity(8192),
            pending_bytes: Vec::with_capacity(1 << 20),
            foxglove: None,
            live: None,
            sync: None,
        })
    }

    /// Also serves the Foxglove messages on `live`'s channels.
    pub(super) fn set_live(&mut self, live: Option<LiveChannels>) {
        self.live = live;
    }

    /// Writes the gathered messages, grouped by channel (each channel's in the order recorded),
    /// and closes the chunk.
    pub(super) fn close_chunk(&mut self) -> Result<(), RecordingError> {
        let mcap_err = |e: mcap::McapError, path: &Path| RecordingError::Mcap {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let blocks: Vec<(&'static str, u64, Vec<u8>)> = self
            .streams
            .values_mut()
            .filter_map(|s| s.block.take().map(|(t, bytes)| (s.topic, t, bytes)))
            .collect();
        for (topic, t, bytes) in blocks {
            self.write(topic, t, &bytes)?;
        }
        // A stable sort: within a channel the recorded order stays.
        self.pending.sort_by_key(|p| p.channel);
        for p in &self.pending {
            let data = self
                .pending_bytes
                .get(p.bytes.0..p.bytes.1)
                .unwrap_or_default();
            self.writer
                .write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: p.channel,
                        sequence: p.sequence,
                        log_time: p.log_time,
                        publish_time: p.log_time,
                    },
                    data,
                )
                .map_err(|e| mcap_err(e, &self.path))?;
        }
        self.pending.clear();
        self.pending_bytes.clear();
        self.writer.flush().map_err(|e| mcap_err(e, &self.path))
    }

    pub(super) fn write(
        &mut self,
        topic: &str,
        log_time: u64,
        data: &[u8],
    ) -> Result<(), RecordingError> {
        let Some(&channel) = self.channels.get(topic) else {
            return Ok(());
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        let start = self.pending_bytes.len();
        self.pending_bytes.extend_from_slice(data);
        self.pending.push(Pending {
            channel,
            sequence: self.sequence,
            log_time,
            bytes: (start, self.pending_bytes.len()),
        });
        Ok(())
    }

    /// Adds `message` to its stream's block, and writes it on its own channel too when a preview
    /// is due ([`columns::preview_period_ns`]) — or always, for a message that is not `timed`
    /// (an "assistance off"). The previews follow the Foxglove poses' rule, so a hand pose (or a
    /// reference) has its device state (or its assistance command) at its time on both channels.
    fn write_stream<T: columns::Columnar + Serialize>(
        &mut self,
        topic: &'static str,
        t: u64,
        message: &T,
        timed: bool,
    ) -> Result<(), RecordingError> {
        let Some(stream) = self.streams.get_mut(topic) else {
            return Ok(());
        };
        stream.block.push(t, message);
        if timed {
            if t < stream.next_preview {
                return Ok(());
            }
            stream.next_preview = t + columns::preview_period_ns(topic);
        }
        self.write(topic, t, &encode_cdr(message))
    }

    pub(super) fn write_json<T: Serialize>(
        &mut self,
        topic: &str,
        log_time: u64,
        value: &T,
    ) -> Result<(), RecordingError> {
        let bytes = serde_json::to_vec(value).map_err(|e| RecordingError::Mcap {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        self.write(topic, log_time, &bytes)
    }

    pub(super) fn write_session(&mut self, info: &SessionInfo) -> Result<(), RecordingError> {
        let header = SessionHeader {
            format_version: FORMAT_VERSION,
            ..info.header.clone()
        };
        self.write_json(topic::HEADER, 0, &header)?;
        self.write_json(topic::EXERCISE, 0, &info.exercise)?;
        self.write_json(topic::PROFILE, 0, &info.profile)?;
        self.write_json(topic::PATIENT, 0, &info.patient)?;
        if let Some(m) = &info.emg_montage {
            self.write_json(topic::EMG_MONTAGE, 0, m)?;
        }
        if let Some(arm) = &info.arm {
            self.write_json(topic::ARM, 0, arm)?;
        }
        let profile = serde_json::from_value(info.profile.clone()).ok();
        self.foxglove = Some(FoxgloveView::new(profile.as_ref(), info.arm.as_ref()));
        Ok(())
    }

    /// Writes `record` on its channel and what it makes in Foxglove's schemas (also served live).
    pub(super) fn write_record(&mut self, t: u64, record: &Record) -> Result<(), RecordingError> {
        self.write_own(t, record)?;
        let Some(mut view) = self.foxglove.take() else {
            return Ok(());
        };
        let mut live = self.live.take();
        let result = view.on_record(t, record, &mut |topic, t, data| {
            if let Some(live) = &mut live {
                live.log(topic, t, data);
            }
            self.write(topic, t, data)
        });
        self.foxglove = Some(view);
        self.live = live;
        result
    }

    fn write_own(&mut self, t: u64, record: &Record) -> Result<(), RecordingError> {
        match record {
            Record::State(m) => self.write_stream(topic::STATE, t, m, true),
            Record::Proxy(m) => self.write(topic::PROXY, t, &encode_cdr(m)),
            Record::Assistance(m) => self.write_stream(topic::ASSISTANCE, t, m, m.enabled != 0),
            Record::Tick {
                tick,
                state_sequence,
            } => self.write_stream(
                topic::TICK,
                t,
                &HapticTickMsg {
                    tick: *tick,
                    state_sequence: *state_sequence,
                },
                true,
            ),
            Record::Control { command, value } => self.write_json(
                topic::CONTROL,
                t,
                &serde_json::json!({"command": command, "value": value}),
            ),
            Record::Event(e) => self.write_json(topic::EVENTS, t, e),
            Record::Scene(s) => self.write_json(topic::SCENE, t, s.as_ref()),
            Record::Status(s) => self.write_json(topic::STATUS, t, s),
            Record::Stats(s) => self.write_json(topic::STATS, t, s),
            Record::Emg(b) => self.write(topic::EMG, t, &encode_cdr(b)),
            Record::ArmJoints(j) if j.sequence % ARM_JOINTS_EVERY == 0 => {
                self.write_stream(topic::ARM_JOINTS, t, j, true)
            }
            Record::ArmTruth(j) if j.sequence % ARM_JOINTS_EVERY == 0 => {
                self.write_stream(topic::ARM_TRUTH, t, j, true)
            }
            Record::ArmJoints(_) | Record::ArmTruth(_) => Ok(()),
            Record::Cue(c) => self.write_json(topic::CUES, t, c),
        }
    }

    /// Writes until stopped; the first error is published at once ([`Recorder::failure`]) and
    /// logged, then returned.
    pub(super) fn run(
        self,
        shared: &RecorderShared,
        stop: &AtomicBool,
        path: &Path,
    ) -> Result<RecordingSummary, RecordingError> {
        let result = self.write_until_stopped(shared, stop, path);
        if let Err(e) = &result {
            let _ = shared.failure.set(e.to_string());
            tracing::error!(error = %e, "the recording failed: the session goes on unrecorded");
        }
        result
    }

    pub(super) fn write_until_stopped(
        mut self,
        shared: &RecorderShared,
        stop: &AtomicBool,
        path: &Path,
    ) -> Result<RecordingSummary, RecordingError> {
        let mut last_time = 0;
        let mut last_report = 0;
        let clock = rehab_device::timekeeping::MonotonicClock::new();
        let mut stop_seen: Option<f64> = None;
        loop {
            let stopping = stop.load(Ordering::Acquire);
            if stopping && stop_seen.is_none() {
                stop_seen = Some(clock.now());
            }
            let mut wrote = false;
            while let Some((t, r)) = shared.queue.pop() {
                self.write_record(t, &r)?;
                last_time = last_time.max(t);
                wrote = true;
            }
            if last_time >= last_report + 1_000_000_000 {
                last_report = last_time;
                self.write_json(
                    topic::RECORDER,
                    last_time,
                    &serde_json::json!({"lost": shared.lost.load(Ordering::Relaxed), "messages": self.messages}),
                )?;
                // Once a second: the chunk out and onto the disk, so a crash or a power cut
                // loses at most the last second.
                self.close_chunk()?;
                if let Some(sync) = &mut self.sync {
                    sync.request().map_err(|source| RecordingError::Io {
                        path: path.to_owned(),
                        source,
                    })?;
                }
            }
            let handles_gone = shared.live.load(Ordering::Acquire) == 0
                || stop_seen.is_some_and(|t0| clock.now() - t0 > HANDLE_GRACE);
            if stopping && handles_gone && shared.queue.is_empty() {
                shared.closed.store(true, Ordering::Release);
                // Anything pushed between the last pop and `closed` is still written.
                while let Some((t, r)) = shared.queue.pop() {
                    self.write_record(t, &r)?;
                    last_time = last_time.max(t);
                }
                break;
            }
            if !wrote {
                #[allow(clippy::disallowed_methods)] // The writer idles between bursts.
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
        let lost_total = shared.lost.load(Ordering::Relaxed);
        self.write_json(
            topic::RECORDER,
            last_time,
            &serde_json::json!({"lost": lost_total, "messages": self.messages, "final": true}),
        )?;
        self.close_chunk()?;
        self.writer.finish().map_err(|e| RecordingError::Mcap {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        let messages = self.messages;
        let sync = self.sync.take();
        // Dropping the writer flushes the file's buffer before its size is read.
        drop(self);
        if let Some(sync) = sync {
            sync.finish().map_err(|source| RecordingError::Io {
                path: path.to_owned(),
                source,
            })?;
        }
        let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        let cpu_seconds = nix::time::clock_gettime(nix::time::ClockId::CLOCK_THREAD_CPUTIME_ID)
            .map_or(0.0, |t| t.tv_sec() as f64 + t.tv_nsec() as f64 * 1e-9);
        Ok(RecordingSummary {
            messages,
            lost: lost_total,
            bytes,
            cpu_seconds,
        })
    }
}
