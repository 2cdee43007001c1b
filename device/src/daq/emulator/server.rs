//! The emulator's Modbus TCP server: the T7's standard register functions and LabJack's Modbus
//! Feedback (function 76), answered from the registers the plant thread keeps, after the T7's
//! command-response time.

use super::*;
use crate::daq::modbus::feedback;

/// Delays up to this long (ns) are slept precisely (a T7's response time); longer ones (injected
/// faults) on the runtime's timer.
const PRECISE_DELAY_NS: u64 = 5_000_000;

#[derive(Clone)]
struct T7Service {
    shared: Arc<Shared>,
}

impl tokio_modbus::server::Service for T7Service {
    type Request = SlaveRequest<'static>;
    type Response = Response;
    type Exception = ExceptionCode;
    type Future = Pin<Box<dyn Future<Output = Result<Response, ExceptionCode>> + Send>>;

    fn call(&self, req: Self::Request) -> Self::Future {
        let shared = Arc::clone(&self.shared);
        Box::pin(async move {
            let delay = shared.delay_ns.load(Ordering::Relaxed);
            if delay > 0 && delay <= PRECISE_DELAY_NS {
                // A T7's command-response time (about a millisecond): the runtime's timer rounds
                // up to its millisecond tick, so the thread sleeps instead (one client at a time).
                #[allow(clippy::disallowed_methods)]
                std::thread::sleep(Duration::from_nanos(delay));
            } else if delay > 0 {
                tokio::time::sleep(Duration::from_nanos(delay)).await;
            }
            shared.requests.fetch_add(1, Ordering::Relaxed);
            shared
                .last_request_ns
                .store((shared.clock.now() * 1e9) as u64, Ordering::Release);
            let mut r = lock(&shared.registers);
            match req.request {
                Request::ReadHoldingRegisters(addr, n) | Request::ReadInputRegisters(addr, n) => {
                    if n == 0 || n > t7::MAX_READ_REGISTERS {
                        return Err(ExceptionCode::IllegalDataValue);
                    }
                    Ok(Response::ReadHoldingRegisters(
                        (0..n).map(|k| r.read(addr.wrapping_add(k))).collect(),
                    ))
                }
                Request::WriteMultipleRegisters(addr, words) => {
                    r.write(addr, &words);
                    Ok(Response::WriteMultipleRegisters(addr, words.len() as u16))
                }
                Request::WriteSingleRegister(addr, word) => {
                    r.write(addr, &[word]);
                    Ok(Response::WriteSingleRegister(addr, word))
                }
                // LabJack's Modbus Feedback: the frames in order, the read data answered in order.
                Request::Custom(feedback::FUNCTION, pdu) => {
                    if pdu.len() + 8 > feedback::MAX_PACKET_BYTES {
                        return Err(ExceptionCode::IllegalDataValue);
                    }
                    let frames =
                        feedback::parse_frames(&pdu).ok_or(ExceptionCode::IllegalDataValue)?;
                    let mut data = Vec::new();
                    for f in frames {
                        match f {
                            feedback::ParsedFrame::Read { addr, count } => {
                                for k in 0..u16::from(count) {
                                    data.extend_from_slice(
                                        &r.read(addr.wrapping_add(k)).to_be_bytes(),
                                    );
                                }
                            }
                            feedback::ParsedFrame::Write { addr, data: bytes } => {
                                let words: Vec<u16> = bytes
                                    .chunks_exact(2)
                                    .map(|b| u16::from_be_bytes([b[0], b[1]]))
                                    .collect();
                                r.write(addr, &words);
                            }
                        }
                    }
                    if data.len() + 8 > feedback::MAX_PACKET_BYTES {
                        return Err(ExceptionCode::IllegalDataValue);
                    }
                    shared.feedback_requests.fetch_add(1, Ordering::Relaxed);
                    Ok(Response::Custom(
                        feedback::FUNCTION,
                        tokio_modbus::bytes::Bytes::from(data),
                    ))
                }
                _ => Err(ExceptionCode::IllegalFunction),
            }
        })
    }
}

pub(super) fn serve(shared: &Arc<Shared>, addr: SocketAddr, first: std::net::TcpListener) {
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()
    else {
        tracing::error!("the emulator's runtime did not start");
        return;
    };
    runtime.block_on(async {
        let mut first = Some(first);
        while !shared.stop.load(Ordering::Acquire) {
            if shared.dropped.load(Ordering::Acquire) {
                first = None;
                tokio::time::sleep(Duration::from_millis(5)).await;
                continue;
            }
            let bound = match first.take() {
                Some(l) => tokio::net::TcpListener::from_std(l),
                None => tokio::net::TcpListener::bind(addr).await,
            };
            let listener = match bound {
                Ok(l) => l,
                Err(e) => {
                    tracing::warn!(%addr, error = %e, "the emulator cannot listen; retrying");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            };
            let server = tokio_modbus::server::tcp::Server::new(listener);
            let service = T7Service {
                shared: Arc::clone(shared),
            };
            let on_connected = move |stream: tokio::net::TcpStream, socket: SocketAddr| {
                let service = service.clone();
                let _ = stream.set_nodelay(true);
                async move {
                    tokio_modbus::server::tcp::accept_tcp_connection(stream, socket, |_| {
                        Ok(Some(service.clone()))
                    })
                }
            };
            let s = Arc::clone(shared);
            // Serve until dropped (every connection closes with the server) or stopped.
            let abort = async move {
                while !s.dropped.load(Ordering::Acquire) && !s.stop.load(Ordering::Acquire) {
                    tokio::time::sleep(Duration::from_millis(2)).await;
                }
            };
            let _ = server
                .serve_until(
                    &on_connected,
                    |e| tracing::debug!(error = %e, "modbus connection"),
                    abort,
                )
                .await;
        }
    });
}
