//! The tick over Modbus Feedback: the reads and the write as feedback requests, their answers
//! decoded, and how many requests a tick takes.

use super::dac_span;
use super::*;

impl ModbusDaq {
    /// One tick's feedback frames carried out; the words read are in `self.rx`.
    pub(super) fn feedback_exchange(&mut self, frames: &[Frame<'_>]) -> Result<(), DriverError> {
        let Some(link) = self.feedback.as_mut() else {
            return Err(DriverError::ConnectionLost(
                self.down.clone().unwrap_or_else(|| "not connected".into()),
            ));
        };
        match link.transact(frames, &mut self.rx) {
            Ok(_) => Ok(()),
            Err(FeedbackError::Exception { code }) => Err(DriverError::Hardware(format!(
                "a feedback request at {}: Modbus exception {code}",
                self.addr
            ))),
            Err(e) => {
                self.ctx = None;
                self.feedback = None;
                self.pending = None;
                let message = format!("a feedback request at {}: {e}", self.addr);
                self.down = Some(message.clone());
                Err(if e.timed_out() {
                    DriverError::Timeout(message)
                } else {
                    DriverError::ConnectionLost(message)
                })
            }
        }
    }

    /// The readings in `self.rx` after an exchange whose only reads were [`read_frames`].
    pub(super) fn decode_feedback(&self) -> Result<RawReading, DriverError> {
        let (ain_n, ef_n) = (usize::from(self.ain_block.1), usize::from(self.ef_block.1));
        let words = self.rx.get(..ain_n + ef_n + 2).ok_or_else(|| {
            DriverError::Hardware("a feedback answer shorter than its reads".into())
        })?;
        let (ain, rest) = words.split_at(ain_n);
        let (ef, dio) = rest.split_at(ef_n);
        let dio_state = match dio {
            [h, l] => t7::words_u32(*h, *l),
            _ => return Err(DriverError::Hardware("DIO_STATE missing".into())),
        };
        self.decode_raw(ain, ef, dio_state)
    }

    /// Requests a tick takes in this map's mode.
    pub fn requests_per_tick(&self) -> usize {
        let reads = read_frames(self.ain_block, self.ef_block);
        match (self.map.daq.requests, self.map.daq.pipelined) {
            (DaqRequests::Registers, _) => 4,
            (DaqRequests::Feedback, false) => FeedbackLink::requests_for(&reads).unwrap_or(1) + 1,
            (DaqRequests::Feedback, true) => {
                let (words, used) = self.dac_words(&ActuatorCommand::default());
                let mut frames: Vec<Frame<'_>> = dac_span(&words, used)
                    .map(|(addr, words)| Frame::Write { addr, words })
                    .into_iter()
                    .collect();
                frames.extend_from_slice(&reads);
                FeedbackLink::requests_for(&frames).unwrap_or(1)
            }
        }
    }
}

impl ModbusDaq {
    /// The tick's write as one feedback request: the DACs, `DIO_STATE` when the enable output
    /// changes, and (pipelined) the next tick's reads.
    pub(super) fn write_feedback(
        &mut self,
        command: &ActuatorCommand,
        outputs: u32,
    ) -> Result<(), DriverError> {
        let (dac, used) = self.dac_words(command);
        let dio = t7::u32_words(outputs);
        let filler = Frame::Read { addr: 0, count: 1 };
        let mut frames = [filler; 6];
        let mut n = 0;
        let mut push = |f| {
            if let Some(slot) = frames.get_mut(n) {
                *slot = f;
                n += 1;
            }
        };
        if let Some((addr, words)) = dac_span(&dac, used) {
            push(Frame::Write { addr, words });
        }
        if self.outputs != Some(outputs) {
            push(Frame::Write {
                addr: t7::DIO_STATE,
                words: &dio,
            });
        }
        let pipelined = self.map.daq.pipelined;
        if pipelined {
            for f in read_frames(self.ain_block, self.ef_block) {
                push(f);
            }
        }
        let frames = frames.get(..n).unwrap_or_default();
        if frames.is_empty() {
            return Ok(());
        }
        self.feedback_exchange(frames)?;
        self.outputs = Some(outputs);
        if pipelined {
            self.pending = Some(self.decode_feedback()?);
        }
        Ok(())
    }
}

/// The tick's reads as feedback frames: the `AIN#` block, the encoders' block, `DIO_STATE`.
pub(super) fn read_frames(ain: (u16, u16), ef: (u16, u16)) -> [Frame<'static>; 3] {
    let count = |n: u16| u8::try_from(n).unwrap_or(u8::MAX);
    [
        Frame::Read {
            addr: ain.0,
            count: count(ain.1),
        },
        Frame::Read {
            addr: ef.0,
            count: count(ef.1),
        },
        Frame::Read {
            addr: t7::DIO_STATE,
            count: 2,
        },
    ]
}
