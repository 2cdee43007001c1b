//! The router's log of refused accesses: zenoh's access control writes its decisions at TRACE
//! only, by zenoh id; this layer picks out what a participant sent and was refused, names the
//! participant by its certificate, and writes one WARN line per distinct refusal every
//! [`REPEAT_AFTER_S`] (at most [`LINES_PER_SECOND`] a second, the rest counted).

use std::collections::HashMap;
use std::sync::Mutex;

/// zenoh's access-control decisions, as a `tracing` target prefix.
const ACL_TARGET: &str = "zenoh::net::routing::interceptor::access_control";
/// The same refusal is written again after this long, s (the repeats meanwhile are counted).
const REPEAT_AFTER_S: f64 = 10.0;
/// Lines written per second at most (a flood of distinct refusals).
const LINES_PER_SECOND: u32 = 50;
/// Lines zenoh writes while it caches a key expression's permissions (one per kind of message).
const CACHING_LINES: u8 = 9;

thread_local! {
    /// Lines left of a caching burst on this thread.
    static CACHING_LINES_LEFT: std::cell::Cell<u8> = const { std::cell::Cell::new(0) };
}

/// Whether an event's target is zenoh's access control.
pub fn is_access_control(target: &str) -> bool {
    target.starts_with(ACL_TARGET)
}

/// One decision of zenoh's, parsed from its line: `[Using cached result: ]ZID [on SUBJECT ]is
/// (un)authorized to WHAT`.
#[derive(Debug, PartialEq)]
struct Decision<'a> {
    zid: &'a str,
    subject: Option<&'a str>,
    refused: bool,
    what: &'a str,
}

fn parse(line: &str) -> Option<Decision<'_>> {
    let line = line.strip_prefix("Using cached result: ").unwrap_or(line);
    let (head, refused, what) = if let Some((h, w)) = line.split_once(" is unauthorized to ") {
        (h, true, w)
    } else {
        let (h, w) = line.split_once(" is authorized to ")?;
        (h, false, w)
    };
    let (zid, subject) = match head.split_once(" on ") {
        Some((z, s)) => (z, Some(s)),
        None => (head, None),
    };
    Some(Decision {
        zid,
        subject,
        refused,
        what,
    })
}

/// The certificate's common name in zenoh's subject, `…+CertCommonName(display:tablet)+…`.
fn common_name(subject: &str) -> Option<&str> {
    let rest = subject.split_once("CertCommonName(")?.1;
    rest.split_once(')').map(|(cn, _)| cn)
}

#[derive(Default)]
struct Seen {
    /// zenoh id → the certificate's common name, learnt from zenoh's longer lines.
    names: HashMap<String, String>,
    /// Each refusal written, and when.
    written: HashMap<String, f64>,
    repeats: u64,
    second: u64,
    lines_this_second: u32,
}

/// The log layer (installed by `rehab router`).
#[derive(Default)]
pub struct AccessDenials {
    clock: rehab_device::timekeeping::MonotonicClock,
    seen: Mutex<Seen>,
}

struct MessageField(String);

impl tracing::field::Visit for MessageField {
    fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            self.0 = format!("{value:?}");
        }
    }
}

impl AccessDenials {
    /// The line to write for zenoh's `message`, if any.
    fn line_for(&self, message: &str) -> Option<String> {
        let mut seen = self.seen.lock().ok()?;
        let decision = parse(message);
        if let Some(d) = &decision
            && let Some(cn) = d.subject.and_then(common_name)
        {
            seen.names.insert(d.zid.to_owned(), cn.to_owned());
        }
        // zenoh works out every permission of a key expression at once when it first meets it
        // (a "caching permissions" line, then one line per kind of message): those are not
        // attempts. What a participant really sent and was refused comes after, one line each.
        if message.contains("caching permissions") {
            CACHING_LINES_LEFT.set(CACHING_LINES);
            return None;
        }
        if CACHING_LINES_LEFT.get() > 0 && !message.starts_with("Using cached result") {
            CACHING_LINES_LEFT.set(CACHING_LINES_LEFT.get() - 1);
            return None;
        }
        let line = match decision {
            // Only what came in: what the router withholds going out (a station's declarations
            // kept from another station) is the rules working, not an attempt.
            Some(d) if d.refused && d.what.contains("(ingress)") => {
                let who = seen.names.get(d.zid).map_or(d.zid, String::as_str);
                format!("{who} may not {}", d.what)
            }
            None if message.contains("did not match any configured ACL subject") => {
                message.to_owned()
            }
            _ => return None,
        };
        let now = self.clock.now();
        if seen
            .written
            .get(&line)
            .is_some_and(|at| now - at < REPEAT_AFTER_S)
        {
            seen.repeats += 1;
            return None;
        }
        let second = now as u64;
        if seen.second != second {
            (seen.second, seen.lines_this_second) = (second, 0);
        }
        if seen.lines_this_second >= LINES_PER_SECOND {
            seen.repeats += 1;
            return None;
        }
        seen.lines_this_second += 1;
        if seen.written.len() > 4096 {
            seen.written.clear();
        }
        seen.written.insert(line.clone(), now);
        let repeats = std::mem::take(&mut seen.repeats);
        Some(if repeats > 0 {
            format!("{line} ({repeats} refusals not repeated since the last line)")
        } else {
            line
        })
    }
}

impl<S: tracing::Subscriber> tracing_subscriber::Layer<S> for AccessDenials {
    fn on_event(
        &self,
        event: &tracing::Event<'_>,
        _ctx: tracing_subscriber::layer::Context<'_, S>,
    ) {
        let mut message = MessageField(String::new());
        event.record(&mut message);
        if let Some(line) = self.line_for(&message.0) {
            eprintln!("WARN rehab::ward: access denied: {line}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIRST: &str = "a5fc on Interface(lo)+CertCommonName(display:tablet)+Transport(Tls)+a5fc \
                         is unauthorized to Put (ingress) on rehab/device/bed1/cmd/control";
    const CACHED: &str = "Using cached result: a5fc is unauthorized to Put (ingress) on rehab/device/bed1/cmd/control";

    #[test]
    fn refusals_are_named_by_certificate_written_once_and_counted() {
        let log = AccessDenials::default();
        let first = log.line_for(FIRST).unwrap();
        assert_eq!(
            first,
            "display:tablet may not Put (ingress) on rehab/device/bed1/cmd/control"
        );
        // The cached decision names only the zenoh id: the name learnt above is used; a repeat
        // within the window is counted, not written.
        assert_eq!(log.line_for(CACHED), None);
        let other = CACHED.replace("bed1", "bed2");
        let line = log.line_for(&other).unwrap();
        assert!(line.starts_with("display:tablet may not Put (ingress) on rehab/device/bed2/"));
        assert!(line.contains("1 refusals not repeated"), "{line}");
        // What is allowed, or withheld going out, is not an attempt.
        assert_eq!(
            log.line_for(&CACHED.replace("unauthorized", "authorized")),
            None
        );
        assert_eq!(log.line_for(&other.replace("ingress", "egress")), None);
    }

    #[test]
    fn zenohs_caching_burst_is_not_taken_for_attempts() {
        let log = AccessDenials::default();
        assert_eq!(
            log.line_for("ACL (ingress): caching permissions for `k` ..."),
            None
        );
        for _ in 0..CACHING_LINES {
            assert_eq!(log.line_for(FIRST), None);
        }
        assert!(log.line_for(FIRST).is_some());
    }
}
