//! LabJack's Modbus Feedback (MBFB, function code 76) over a plain TCP socket: one request carries
//! a list of frames, each a read or a write of consecutive registers, and the response carries the
//! read data in order (spec `interfaces.md`, LabJack T-series datasheet, "Modbus Feedback").
//!
//! A frame is a type byte (0 read, 1 write), the starting register (u16, big-endian) and the
//! number of registers (u8), followed for a write by its data (big-endian words). The request is a
//! Modbus TCP frame (MBAP header: transaction id, protocol 0, length, unit id) whose PDU is the
//! function code and the frames; an error answers with the function code + 0x80 and an exception
//! code.
//!
//! The packet size: [`MAX_PACKET_BYTES`] = 64 bytes for a request and for a response, whole
//! Modbus TCP frame included. It is LJM's default `MaxBytesPerMBFB` (64, the T7's USB packet),
//! which every T7 link accepts; Ethernet takes more, but the datasheet's figure was not at hand,
//! so the driver keeps to the number that is known to work. A tick whose frames need more is
//! split into the fewest requests that fit ([`FeedbackLink::transact`]).
//!
//! Nothing here allocates after [`FeedbackLink::connect`]: the request and the response are built
//! and read in fixed buffers, over a `std::net::TcpStream` with `TCP_NODELAY` and a read timeout
//! (no async runtime in the control loop).

use std::io::{Read as _, Write as _};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// Modbus Feedback's function code.
pub const FUNCTION: u8 = 76;
/// Largest request or response, whole Modbus TCP frame, bytes (see the module documentation).
pub const MAX_PACKET_BYTES: usize = 64;
/// MBAP header (7 bytes) and the function code.
const HEADER_BYTES: usize = 8;
/// A frame's type, address and count.
const FRAME_HEADER_BYTES: usize = 4;

/// One frame of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame<'a> {
    /// Read `count` registers from `addr`.
    Read {
        /// First register.
        addr: u16,
        /// Registers (1–255).
        count: u8,
    },
    /// Write `words` to the registers from `addr`.
    Write {
        /// First register.
        addr: u16,
        /// The data (1–255 words).
        words: &'a [u16],
    },
}

impl Frame<'_> {
    /// Bytes the frame takes in the request.
    fn request_bytes(&self) -> usize {
        match self {
            Self::Read { .. } => FRAME_HEADER_BYTES,
            Self::Write { words, .. } => FRAME_HEADER_BYTES + 2 * words.len(),
        }
    }

    /// Bytes its data takes in the response.
    fn response_bytes(&self) -> usize {
        match self {
            Self::Read { count, .. } => 2 * usize::from(*count),
            Self::Write { .. } => 0,
        }
    }

    /// Words it reads.
    fn read_words(&self) -> usize {
        self.response_bytes() / 2
    }
}

/// What went wrong in one exchange.
#[derive(Debug, thiserror::Error)]
pub enum FeedbackError {
    /// The socket failed or timed out.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The DAQ answered with a Modbus exception.
    #[error("Modbus exception {code} answering a feedback request")]
    Exception {
        /// The exception code.
        code: u8,
    },
    /// The answer does not match the request (another transaction, function or length).
    #[error("a feedback answer out of step: {0}")]
    OutOfStep(&'static str),
    /// A frame that can never fit one packet, or more read data than the caller's buffer holds.
    #[error("a feedback frame too large: {0}")]
    TooLarge(&'static str),
}

impl FeedbackError {
    /// Whether the socket timed out.
    pub fn timed_out(&self) -> bool {
        matches!(self, Self::Io(e) if matches!(e.kind(), std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock))
    }
}

/// A Modbus TCP connection that speaks Modbus Feedback.
#[derive(Debug)]
pub struct FeedbackLink {
    stream: TcpStream,
    unit: u8,
    transaction: u16,
    request: [u8; MAX_PACKET_BYTES],
    response: [u8; MAX_PACKET_BYTES],
    requests: u64,
}

impl FeedbackLink {
    /// Connects to `addr` (unit id `unit`); each exchange times out after `timeout`.
    pub fn connect(addr: SocketAddr, unit: u8, timeout: Duration) -> std::io::Result<Self> {
        let stream = TcpStream::connect_timeout(&addr, timeout)?;
        stream.set_nodelay(true)?;
        stream.set_read_timeout(Some(timeout))?;
        stream.set_write_timeout(Some(timeout))?;
        Ok(Self {
            stream,
            unit,
            transaction: 0,
            request: [0; MAX_PACKET_BYTES],
            response: [0; MAX_PACKET_BYTES],
            requests: 0,
        })
    }

    /// Sets the timeout of each exchange.
    pub fn set_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.stream.set_read_timeout(Some(timeout))?;
        self.stream.set_write_timeout(Some(timeout))
    }

    /// Requests sent so far.
    pub fn requests(&self) -> u64 {
        self.requests
    }

    /// How many requests `frames` take (the fewest that keep each within the packet size, in
    /// order), or an error for a frame that fits no packet.
    pub fn requests_for(frames: &[Frame<'_>]) -> Result<usize, FeedbackError> {
        let mut n = 0;
        let mut rest = frames;
        while !rest.is_empty() {
            let take = fitting(rest)?;
            rest = rest.get(take..).unwrap_or_default();
            n += 1;
        }
        Ok(n)
    }

    /// Carries out `frames` in order, in as few requests as fit; the words read are written to
    /// `out` in order. Returns how many words were read.
    pub fn transact(
        &mut self,
        frames: &[Frame<'_>],
        out: &mut [u16],
    ) -> Result<usize, FeedbackError> {
        let mut read = 0;
        let mut rest = frames;
        while !rest.is_empty() {
            let take = fitting(rest)?;
            let (now, later) = rest.split_at(take);
            let words = now.iter().map(Frame::read_words).sum::<usize>();
            let slot = out
                .get_mut(read..read + words)
                .ok_or(FeedbackError::TooLarge(
                    "more read data than the buffer holds",
                ))?;
            self.exchange(now, slot)?;
            read += words;
            rest = later;
        }
        Ok(read)
    }

    /// One request of `frames` (which fit one packet); the read data into `out`.
    fn exchange(&mut self, frames: &[Frame<'_>], out: &mut [u16]) -> Result<(), FeedbackError> {
        self.transaction = self.transaction.wrapping_add(1);
        let len = encode_request(&mut self.request, self.transaction, self.unit, frames)?;
        let request = self.request.get(..len).unwrap_or_default();
        self.stream.write_all(request)?;
        self.requests += 1;
        let expected = HEADER_BYTES + 2 * out.len();
        // The header first: an exception is shorter than the answer.
        let (head, _) = self
            .response
            .split_at_mut(HEADER_BYTES.min(MAX_PACKET_BYTES));
        self.stream.read_exact(head)?;
        let [t0, t1, _, _, l0, l1, _, function] = *head else {
            return Err(FeedbackError::OutOfStep("short header"));
        };
        if u16::from_be_bytes([t0, t1]) != self.transaction {
            return Err(FeedbackError::OutOfStep("another transaction id"));
        }
        let length = usize::from(u16::from_be_bytes([l0, l1]));
        if function == FUNCTION | 0x80 {
            let mut code = [0_u8; 1];
            self.stream.read_exact(&mut code)?;
            return Err(FeedbackError::Exception { code: code[0] });
        }
        if function != FUNCTION {
            return Err(FeedbackError::OutOfStep("another function code"));
        }
        // MBAP length counts the unit id and the PDU (function code + data).
        if length + 6 != expected || expected > MAX_PACKET_BYTES {
            return Err(FeedbackError::OutOfStep("another length"));
        }
        let data = self
            .response
            .get_mut(HEADER_BYTES..expected)
            .ok_or(FeedbackError::OutOfStep("another length"))?;
        self.stream.read_exact(data)?;
        for (w, b) in out.iter_mut().zip(data.chunks_exact(2)) {
            *w = u16::from_be_bytes([b[0], b[1]]);
        }
        Ok(())
    }
}

/// How many of `frames`, from the first, fit one request and its response.
fn fitting(frames: &[Frame<'_>]) -> Result<usize, FeedbackError> {
    let (mut request, mut response, mut n) = (HEADER_BYTES, HEADER_BYTES, 0);
    for f in frames {
        if request + f.request_bytes() > MAX_PACKET_BYTES
            || response + f.response_bytes() > MAX_PACKET_BYTES
        {
            break;
        }
        request += f.request_bytes();
        response += f.response_bytes();
        n += 1;
    }
    if n == 0 && !frames.is_empty() {
        return Err(FeedbackError::TooLarge(
            "a frame larger than a feedback packet",
        ));
    }
    Ok(n)
}

/// Writes the Modbus TCP frame of a feedback request into `buf`; returns its length.
pub fn encode_request(
    buf: &mut [u8; MAX_PACKET_BYTES],
    transaction: u16,
    unit: u8,
    frames: &[Frame<'_>],
) -> Result<usize, FeedbackError> {
    let mut at = HEADER_BYTES;
    for f in frames {
        let (kind, addr, count, words): (u8, u16, usize, &[u16]) = match *f {
            Frame::Read { addr, count } => (0, addr, usize::from(count), &[]),
            Frame::Write { addr, words } => (1, addr, words.len(), words),
        };
        let count = u8::try_from(count)
            .ok()
            .filter(|c| *c > 0)
            .ok_or(FeedbackError::TooLarge(
                "a frame of 0 or more than 255 registers",
            ))?;
        let end = at + f.request_bytes();
        let slot = buf.get_mut(at..end).ok_or(FeedbackError::TooLarge(
            "frames larger than a feedback packet",
        ))?;
        let [a0, a1] = addr.to_be_bytes();
        slot[..FRAME_HEADER_BYTES].copy_from_slice(&[kind, a0, a1, count]);
        for (b, w) in slot[FRAME_HEADER_BYTES..].chunks_exact_mut(2).zip(words) {
            b.copy_from_slice(&w.to_be_bytes());
        }
        at = end;
    }
    // MBAP: transaction, protocol 0, the length of what follows it (unit id + PDU), unit id.
    let [t0, t1] = transaction.to_be_bytes();
    let [l0, l1] = u16::try_from(at - 6).unwrap_or(0).to_be_bytes();
    buf[..HEADER_BYTES].copy_from_slice(&[t0, t1, 0, 0, l0, l1, unit, FUNCTION]);
    Ok(at)
}

/// A feedback request's frames as the DAQ sees them: the PDU after the function code. What the
/// emulator serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParsedFrame<'a> {
    /// Read `count` registers from `addr`.
    Read {
        /// First register.
        addr: u16,
        /// Registers.
        count: u8,
    },
    /// Write the big-endian words in `data` from `addr`.
    Write {
        /// First register.
        addr: u16,
        /// The data, two bytes a register.
        data: &'a [u8],
    },
}

/// Splits a feedback request's PDU data (after the function code) into its frames; `None` if it
/// is malformed (a short frame, an unknown type, a count of 0).
pub fn parse_frames(mut pdu: &[u8]) -> Option<Vec<ParsedFrame<'_>>> {
    let mut out = Vec::new();
    while !pdu.is_empty() {
        let [kind, a0, a1, count, ref rest @ ..] = *pdu else {
            return None;
        };
        if count == 0 {
            return None;
        }
        let addr = u16::from_be_bytes([a0, a1]);
        match kind {
            0 => {
                out.push(ParsedFrame::Read { addr, count });
                pdu = rest;
            }
            1 => {
                let n = 2 * usize::from(count);
                let data = rest.get(..n)?;
                out.push(ParsedFrame::Write { addr, data });
                pdu = rest.get(n..)?;
            }
            _ => return None,
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_encodes_as_labjacks_frames_and_parses_back() {
        let mut buf = [0; MAX_PACKET_BYTES];
        let frames = [
            Frame::Read { addr: 0, count: 4 },
            Frame::Write {
                addr: 1000,
                words: &[0x4020, 0x0000],
            },
        ];
        let len = encode_request(&mut buf, 7, 1, &frames).unwrap();
        assert_eq!(
            &buf[..len],
            &[
                0, 7, 0, 0, 0, 14, 1, 76, // MBAP + function
                0, 0, 0, 4, // read AIN0..AIN1
                1, 0x03, 0xe8, 2, 0x40, 0x20, 0, 0, // write DAC0 = 2.5 V
            ]
        );
        let parsed = parse_frames(&buf[8..len]).unwrap();
        assert_eq!(
            parsed,
            vec![
                ParsedFrame::Read { addr: 0, count: 4 },
                ParsedFrame::Write {
                    addr: 1000,
                    data: &[0x40, 0x20, 0, 0]
                }
            ]
        );
        assert!(parse_frames(&[0, 0, 0]).is_none(), "a short frame");
        assert!(parse_frames(&[2, 0, 0, 1]).is_none(), "an unknown type");
        assert!(
            parse_frames(&[1, 0, 0, 2, 0, 0]).is_none(),
            "short write data"
        );
    }

    #[test]
    fn frames_past_the_packet_size_split_into_the_fewest_requests() {
        let one = [Frame::Read { addr: 0, count: 20 }];
        assert_eq!(FeedbackLink::requests_for(&one).unwrap(), 1);
        // 8 + 2·20 + 2·20 response bytes > 64: two requests.
        let two = [
            Frame::Read { addr: 0, count: 20 },
            Frame::Read {
                addr: 100,
                count: 20,
            },
        ];
        assert_eq!(FeedbackLink::requests_for(&two).unwrap(), 2);
        let never = [Frame::Read { addr: 0, count: 40 }];
        assert!(FeedbackLink::requests_for(&never).is_err());
    }
}
