//! Frames per second of the viewer against those of an empty eframe window, on this display,
//! measured in one run so that the ratio means something on a noisy machine.
//!
//! ```sh
//! xvfb-run -s "-screen 0 1280x800x24" cargo run --release --example viewer_fps -- --report docs/viewer-fps.md
//! ```
//!
//! Each window (1280 × 800) runs for `--seconds` (default 10) in its own process (winit allows
//! one event loop per process) and repaints continuously; the viewer runs its default scene at
//! "max speed" (12 ms of simulation a frame). The empty window is the ceiling any egui app
//! reaches here: on a machine without a GPU it is set by the software rasteriser.

use std::process;
use std::time::Instant;

use crumble::app::CrumbleApp;
use crumble::app::command::Command;

/// Counts frames after a warm-up and quits after the measuring time, printing `fps <value>`.
struct FrameCounter {
    start: Option<Instant>,
    frames: u32,
    seconds: f64,
}

impl FrameCounter {
    /// Counts one frame; true when the time is up (the count is printed).
    fn frame(&mut self) -> bool {
        let start = *self.start.get_or_insert_with(Instant::now);
        self.frames += 1;
        let elapsed = start.elapsed().as_secs_f64();
        if elapsed >= self.seconds {
            println!("fps {:.2}", f64::from(self.frames) / elapsed);
            return true;
        }
        false
    }
}

/// An empty window, or the viewer, under a frame counter.
struct Measured {
    counter: FrameCounter,
    viewer: Option<CrumbleApp>,
}

impl eframe::App for Measured {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        if let Some(viewer) = &mut self.viewer {
            viewer.logic(ctx, frame);
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        match &mut self.viewer {
            Some(viewer) => viewer.ui(ui, frame),
            None => {
                egui::CentralPanel::default().show(ui, |ui| ui.label("empty window"));
            }
        }
        if self.counter.frame() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ui.ctx().request_repaint();
    }
}

/// Runs one window (`empty`, `paused`: the viewer drawing without stepping, or `viewer`) and
/// prints its frame rate.
fn measure(which: &str, seconds: f64) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let counter = FrameCounter {
        start: None,
        frames: 0,
        seconds,
    };
    eframe::run_native(
        "viewer-fps",
        options,
        Box::new(move |creation| {
            let viewer = (which != "empty").then(|| {
                let mut app = CrumbleApp::with_default_scene(&creation.egui_ctx);
                if which == "viewer" {
                    app.run_command(Command::TogglePlay);
                }
                app
            });
            Ok(Box::new(Measured { counter, viewer }))
        }),
    )
}

/// Runs this program with `--measure WHICH` and reads the frame rate it prints.
fn fps_of(which: &str, seconds: f64) -> Result<f64, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let output = process::Command::new(exe)
        .args(["--measure", which, "--seconds", &seconds.to_string()])
        .output()
        .map_err(|e| e.to_string())?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    stdout
        .lines()
        .find_map(|l| l.strip_prefix("fps ").and_then(|v| v.parse().ok()))
        .ok_or_else(|| {
            format!(
                "the {which} window did not report a frame rate (a display is needed):\n{}",
                String::from_utf8_lossy(&output.stderr)
            )
        })
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|k| args.get(k + 1))
    };
    let seconds: f64 = value("--seconds")
        .map_or(Ok(10.0), |s| s.parse())
        .map_err(|e| format!("--seconds: {e}"))?;
    if let Some(which) = value("--measure") {
        return measure(which, seconds).map_err(|e| e.to_string());
    }
    let empty = fps_of("empty", seconds)?;
    let paused = fps_of("paused", seconds)?;
    let viewer = fps_of("viewer", seconds)?;
    let report = format!(
        "# Viewer frame rate\n\n\
         Written by `xvfb-run -s \"-screen 0 1280x800x24\" cargo run --release --example viewer_fps -- --report …`: \
         each window 1280 × 800, repainting continuously for {seconds} s.\n\n\
         | window | frames per second |\n| --- | ---: |\n\
         | empty eframe window (the ceiling on this display) | {empty:.1} |\n\
         | the viewer, default scene paused at step 0 (drawing only), roses and inspector open | {paused:.1} |\n\
         | the viewer, default scene running at max speed (12 ms of simulation a frame), roses and inspector open | {viewer:.1} |\n\n\
         Ratio viewer / empty: {:.2}.\n",
        viewer / empty
    );
    print!("{report}");
    if let Some(path) = value("--report") {
        std::fs::write(path, &report).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}
