//! The frame-time baseline of `scripts/bench-frames`: an eframe window on wgpu at the app's
//! size (1280×720) drawing one line of text and repainting at 30 Hz, nothing else — the floor
//! that the platform (the adapter, its presentation to the window system) sets under the app's
//! own frames. Prints the frame interval's p50 and p99 after SECONDS (default 15).
//!
//! `cargo run --release -p rehab-app --example bare_window -- [SECONDS] [WIDTHxHEIGHT] [clear]`
//! (`clear`: no central panel fill, the window's clear colour only).

// A frame-time benchmark measures wall-clock time.
#![allow(clippy::disallowed_methods)]

use std::time::{Duration, Instant};

struct Bare {
    started: Instant,
    seconds: f64,
    last: Option<Instant>,
    intervals: Vec<f64>,
    transparent: bool,
}

impl eframe::App for Bare {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        if let Some(last) = self.last {
            self.intervals.push((now - last).as_secs_f64());
        }
        self.last = Some(now);
        let panel = if self.transparent {
            egui::CentralPanel::default().frame(egui::Frame::default().inner_margin(8.0))
        } else {
            egui::CentralPanel::default()
        };
        panel.show(ui, |ui| {
            ui.heading("baseline: one line of text");
        });
        if self.started.elapsed().as_secs_f64() > self.seconds {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ui.ctx()
            .request_repaint_after(Duration::from_secs_f64(1.0 / 30.0));
    }
}

impl Drop for Bare {
    fn drop(&mut self) {
        let mut t = std::mem::take(&mut self.intervals);
        if t.is_empty() {
            return;
        }
        t.sort_by(f64::total_cmp);
        let pick = |q: f64| t[((t.len() - 1) as f64 * q) as usize] * 1e3;
        println!(
            "bare window: frames={} frame_p50_ms={:.1} frame_p99_ms={:.1}",
            t.len(),
            pick(0.5),
            pick(0.99)
        );
    }
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(15.0), |s| s.parse())?;
    let (w, h) = match args.next() {
        Some(s) => {
            let (w, h) = s
                .split_once('x')
                .ok_or_else(|| anyhow::anyhow!("size {s}: expected WIDTHxHEIGHT"))?;
            (w.parse::<f32>()?, h.parse::<f32>()?)
        }
        None => (1280.0, 720.0),
    };
    let transparent = args.next().as_deref() == Some("clear");
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([w, h]),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "bare window",
        native,
        Box::new(move |_cc| {
            Ok(Box::new(Bare {
                started: Instant::now(),
                seconds,
                last: None,
                intervals: Vec::new(),
                transparent,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}
