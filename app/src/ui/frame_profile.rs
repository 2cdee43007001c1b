//! `rehab --frame-profile`: where the window thread's time goes, frame by frame. A tracing layer
//! that times the spans entered on the window's thread — the app's own phases (`frame.*` spans:
//! the console, the plots, the patient view, the scene's preparation) and, in a build with the
//! `frame-profile` feature, eframe's, egui's, egui-wgpu's and wgpu's own profiling scopes (the
//! `profiling` crate's tracing back end: tessellation, paint, `get_current_texture`, submit,
//! present) — and writes a tree of mean milliseconds per frame when the window closes.
//!
//! Off unless asked: without the flag no layer is installed and the `frame.*` spans, at TRACE,
//! are disabled by the log filter (a level check each).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::ThreadId;
use std::time::{Duration, Instant};
use tracing::span;
use tracing_subscriber::layer::Context;
use tracing_subscriber::registry::LookupSpan;

/// Deepest level of the tree kept (a deeper span is not timed: its time is in its ancestors').
const MAX_DEPTH: usize = 10;

/// The target of the app's own frame phases.
pub const FRAME_TARGET: &str = "rehab_app::frame";

/// Whether the profile times a callsite: spans only (no events: the layer must not enable
/// zenoh's TRACE logs in the haptic thread), of the app's frame phases and of the window's
/// libraries.
pub fn is_timed(metadata: &tracing::Metadata<'_>) -> bool {
    const LIBRARIES: [&str; 5] = ["eframe", "egui", "epaint", "wgpu", "naga"];
    metadata.is_span()
        && (metadata.target().starts_with(FRAME_TARGET)
            || LIBRARIES.iter().any(|l| metadata.target().starts_with(l)))
}

/// Time spent in one path of spans, summed over the run.
#[derive(Debug, Default, Clone, Copy)]
struct PathTime {
    calls: u64,
    busy: Duration,
}

#[derive(Debug, Default)]
struct Totals {
    by_path: BTreeMap<String, PathTime>,
}

/// The profile's shared end: the window reads the totals when it closes.
#[derive(Debug, Clone, Default)]
pub struct FrameProfile {
    totals: Arc<Mutex<Totals>>,
}

/// A span being timed: its path from the outermost span, and its time inside so far.
struct Timing {
    path: String,
    entered: Option<Instant>,
    busy: Duration,
    on_ui_thread: bool,
}

/// The layer (installed by `rehab --frame-profile`).
pub struct FrameProfileLayer {
    profile: FrameProfile,
    ui_thread: ThreadId,
}

impl FrameProfileLayer {
    /// A layer timing the spans of the calling thread (the window's: eframe runs on main).
    pub fn new(profile: FrameProfile) -> Self {
        Self {
            profile,
            ui_thread: std::thread::current().id(),
        }
    }
}

/// The `profiling` crate names a function's scope by a message field.
struct MessageName(Option<String>);

impl tracing::field::Visit for MessageName {
    fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            self.0 = Some(format!("{value:?}"));
        }
    }
}

/// The short name of a span: the last two segments of a function's path (`Painter::paint`), or
/// the span's own name.
fn span_name(attrs: &span::Attributes<'_>) -> String {
    let name = attrs.metadata().name();
    if name != "function_scope" {
        return name.to_owned();
    }
    let mut message = MessageName(None);
    attrs.record(&mut message);
    let full = message.0.unwrap_or_else(|| name.to_owned());
    let parts: Vec<&str> = full.rsplit("::").take(2).collect();
    parts.into_iter().rev().collect::<Vec<_>>().join("::")
}

impl<S> tracing_subscriber::Layer<S> for FrameProfileLayer
where
    S: tracing::Subscriber + for<'a> LookupSpan<'a>,
{
    fn on_new_span(&self, attrs: &span::Attributes<'_>, id: &span::Id, ctx: Context<'_, S>) {
        let Some(span) = ctx.span(id) else { return };
        let on_ui_thread = std::thread::current().id() == self.ui_thread;
        let parent = span
            .parent()
            .and_then(|p| p.extensions().get::<Timing>().map(|t| t.path.clone()));
        let path = match parent {
            Some(p) if p.matches('/').count() + 1 >= MAX_DEPTH => return,
            Some(p) => format!("{p}/{}", span_name(attrs)),
            None => span_name(attrs),
        };
        span.extensions_mut().insert(Timing {
            path,
            entered: None,
            busy: Duration::ZERO,
            on_ui_thread,
        });
    }

    // A profiler measures wall-clock time: the one place outside the clock modules that reads it.
    #[allow(clippy::disallowed_methods)]
    fn on_enter(&self, id: &span::Id, ctx: Context<'_, S>) {
        if let Some(span) = ctx.span(id)
            && let Some(t) = span.extensions_mut().get_mut::<Timing>()
        {
            t.entered = Some(Instant::now());
        }
    }

    fn on_exit(&self, id: &span::Id, ctx: Context<'_, S>) {
        if let Some(span) = ctx.span(id)
            && let Some(t) = span.extensions_mut().get_mut::<Timing>()
            && let Some(at) = t.entered.take()
        {
            t.busy += at.elapsed();
        }
    }

    fn on_close(&self, id: span::Id, ctx: Context<'_, S>) {
        let Some(span) = ctx.span(&id) else { return };
        let extensions = span.extensions();
        let Some(t) = extensions.get::<Timing>() else {
            return;
        };
        if !t.on_ui_thread {
            return;
        }
        let mut totals = self
            .profile
            .totals
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let entry = totals.by_path.entry(t.path.clone()).or_default();
        entry.calls += 1;
        entry.busy += t.busy;
    }
}

impl FrameProfile {
    /// The tree of mean time per frame over `frames` frames (paths under `min_ms` left out), and
    /// the share of the frame interval `interval_ms` that no span covers (waiting for the next
    /// frame's time, for input, or for the window system).
    pub fn report(&self, frames: usize, interval_ms: f64, min_ms: f64) -> String {
        let totals = self.totals.lock().unwrap_or_else(PoisonError::into_inner);
        let frames = frames.max(1) as f64;
        let mut out = format!(
            "frame profile: {frames} frames, mean interval {interval_ms:.1} ms; mean ms per \
             frame (calls per frame) on the window's thread\n"
        );
        let mut roots = 0.0;
        for (path, t) in &totals.by_path {
            let ms = t.busy.as_secs_f64() * 1e3 / frames;
            if !path.contains('/') {
                roots += ms;
            }
            if ms < min_ms {
                continue;
            }
            let depth = path.matches('/').count();
            let name = path.rsplit('/').next().unwrap_or(path);
            out.push_str(&format!(
                "{:indent$}{name}: {ms:.2} ({:.1})\n",
                "",
                t.calls as f64 / frames,
                indent = 2 * depth + 2
            ));
        }
        out.push_str(&format!(
            "  outside any span: {:.2}\n",
            (interval_ms - roots).max(0.0)
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracing_subscriber::layer::SubscriberExt as _;

    #[test]
    fn nested_spans_are_timed_by_path_on_the_calling_thread_only() {
        let profile = FrameProfile::default();
        let dispatch = tracing::Dispatch::new(
            tracing_subscriber::registry().with(FrameProfileLayer::new(profile.clone())),
        );
        tracing::dispatcher::with_default(&dispatch, || {
            for _ in 0..4 {
                let _frame = tracing::info_span!("frame").entered();
                let _inner = tracing::info_span!("paint").entered();
                std::thread::sleep(Duration::from_millis(2));
            }
            // Another thread's spans are not the window's.
            std::thread::scope(|s| {
                s.spawn(|| {
                    tracing::dispatcher::with_default(&dispatch, || {
                        let _other = tracing::info_span!("haptic").entered();
                    })
                });
            });
        });
        let report = profile.report(4, 10.0, 0.0);
        assert!(report.contains("frame: 2."), "{report}");
        assert!(report.contains("    paint: 2."), "{report}");
        assert!(report.contains("(1.0)"), "{report}");
        assert!(!report.contains("haptic"), "{report}");
        assert!(report.contains("outside any span: 7."), "{report}");
    }
}
