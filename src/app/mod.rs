//! The viewer (feature `gui`): an eframe app that steps a [`Simulation`] in process within a
//! frame budget and shows it — canvas, status bar, roses, plots, inspector and scene panel.
//!
//! [`CrumbleApp::logic`](eframe::App::logic) reads the keyboard and advances the simulation;
//! [`CrumbleApp::ui`](eframe::App::ui) only draws what the session holds. Panels read the
//! session and hand back commands; what a hidden panel would show is not computed.
//!
//! [`Simulation`]: crate::simulation::Simulation

pub mod canvas;
pub mod inspector;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
pub mod plots;
pub mod roses;
pub mod run_control;
pub mod scene_panel;
pub mod session;
mod status;
#[cfg(target_arch = "wasm32")]
pub mod web;

use run_control::RunControl;
use session::{Banner, Session};
use web_time::Instant;

/// Which side panels are open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Panels {
    /// The live rose diagrams.
    pub roses: bool,
    /// The live plots against axial strain.
    pub plots: bool,
    /// The inspector of the selected body.
    pub inspector: bool,
    /// The scene chooser and parameter editor.
    pub scene: bool,
}

impl Default for Panels {
    /// Roses and inspector open; plots and the scene panel closed.
    fn default() -> Self {
        Self {
            roses: true,
            plots: false,
            inspector: true,
            scene: false,
        }
    }
}

/// How fast the viewer runs, measured over windows of about half a second of wall-clock time.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameStats {
    /// Frames per second.
    pub fps: f64,
    /// Simulation steps per second of wall-clock time.
    pub steps_per_second: f64,
    /// CPU time of the last frame (simulation, UI and tessellation), ms, when eframe reports it.
    pub cpu_ms: Option<f64>,
    window_start: Option<Instant>,
    window_frames: u32,
    window_steps: u64,
}

impl FrameStats {
    /// The length of a measuring window, s.
    const WINDOW_S: f64 = 0.5;

    /// Counts one frame that took `steps` simulation steps.
    fn frame(&mut self, steps: u64, cpu_s: Option<f32>) {
        self.cpu_ms = cpu_s.map(|s| f64::from(s) * 1e3);
        let now = Instant::now();
        let start = *self.window_start.get_or_insert(now);
        self.window_frames += 1;
        self.window_steps += steps;
        let elapsed = now.duration_since(start).as_secs_f64();
        if elapsed >= Self::WINDOW_S {
            self.fps = f64::from(self.window_frames) / elapsed;
            self.steps_per_second = self.window_steps as f64 / elapsed;
            self.window_start = Some(now);
            self.window_frames = 0;
            self.window_steps = 0;
        }
    }
}

/// The viewer.
pub struct CrumbleApp {
    /// The scene on screen and its simulation.
    pub session: Session,
    /// Paused, running or stepping.
    pub control: RunControl,
    /// Which panels are open.
    pub panels: Panels,
    /// The canvas: view, layers and the selected body.
    pub canvas: canvas::CanvasView,
    /// The rose panel's settings.
    pub roses: roses::RosePanel,
    /// The plot panel's settings.
    pub plots: plots::PlotPanel,
    /// The scene panel: preset choice and parameter edits.
    pub scene_panel: scene_panel::ScenePanel,
    /// Frame rate, simulation speed and frame time.
    pub stats: FrameStats,
}

impl CrumbleApp {
    /// The viewer on `session`, paused at its current step.
    pub fn new(session: Session) -> Self {
        let scene_panel = scene_panel::ScenePanel::new(&session);
        Self {
            session,
            control: RunControl::default(),
            panels: Panels::default(),
            canvas: canvas::CanvasView::default(),
            roses: roses::RosePanel::default(),
            plots: plots::PlotPanel::default(),
            scene_panel,
            stats: FrameStats::default(),
        }
    }

    /// The viewer on the default scene ([`session::DEFAULT_PRESET`]), paused at step 0.
    pub fn with_default_scene() -> Self {
        Self::new(Session::default_scene())
    }

    /// Replaces the scene (a preset, a file, or edits applied): paused, nothing selected.
    pub fn replace_session(&mut self, session: Session) {
        self.session = session;
        self.control.pause();
        self.canvas.scene_changed();
        self.scene_panel = scene_panel::ScenePanel::new(&self.session);
    }

    /// Keyboard shortcuts, unless a text field has the keyboard: Space play/pause, → or S
    /// step once, N step N, R reset, F fit the view.
    fn handle_keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        use egui::Key;
        let pressed = |key| ctx.input(|i| i.key_pressed(key));
        if pressed(Key::Space) {
            self.control.toggle_play();
        }
        if pressed(Key::ArrowRight) || pressed(Key::S) {
            self.control.step_once();
        }
        if pressed(Key::N) {
            self.control.step_many();
        }
        if pressed(Key::R) {
            self.session.reset();
            self.control.pause();
        }
        if pressed(Key::F) {
            self.canvas.request_fit();
        }
    }

    /// The menu bar: run controls and panel toggles.
    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let label = if self.control.mode() == run_control::RunMode::Running {
                "Pause"
            } else {
                "Run"
            };
            if ui.button(label).on_hover_text("Space").clicked() {
                self.control.toggle_play();
            }
            if ui.button("Step").on_hover_text("→ or S").clicked() {
                self.control.step_once();
            }
            if ui.button("Step N").on_hover_text("N").clicked() {
                self.control.step_many();
            }
            ui.add(
                egui::DragValue::new(&mut self.control.step_n)
                    .range(1..=1_000_000)
                    .prefix("N = "),
            );
            if ui.button("Reset").on_hover_text("R: same seed").clicked() {
                self.session.reset();
                self.control.pause();
            }
            if ui.button("New seed").clicked() {
                let seed = self.session.scene.seed.wrapping_add(1);
                match self.session.reseeded(seed) {
                    Ok(session) => self.replace_session(session),
                    Err(error) => {
                        self.session.banner = Some(Banner::InvalidScene(error.to_string()))
                    }
                }
            }
            ui.separator();
            speed_control(ui, &mut self.control);
            ui.separator();
            ui.toggle_value(&mut self.panels.scene, "Scene");
            ui.toggle_value(&mut self.panels.roses, "Roses");
            ui.toggle_value(&mut self.panels.plots, "Plots");
            ui.toggle_value(&mut self.panels.inspector, "Inspector");
        });
    }

    /// The banner above the canvas, with a button to dismiss it.
    fn banner(&mut self, ui: &mut egui::Ui) {
        let Some(banner) = &self.session.banner else {
            return;
        };
        let (fill, text) = if banner.is_error() {
            (egui::Color32::from_rgb(120, 30, 30), "Error: ")
        } else {
            (egui::Color32::from_rgb(30, 80, 50), "")
        };
        let mut dismissed = false;
        egui::Frame::new()
            .fill(fill)
            .inner_margin(6.0)
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    ui.colored_label(egui::Color32::WHITE, format!("{text}{}", banner.message()));
                    dismissed = ui.small_button("Dismiss").clicked();
                });
            });
        if dismissed {
            self.session.banner = None;
        }
    }
}

/// Speed: a fixed number of steps per frame, or as many as a frame budget allows.
fn speed_control(ui: &mut egui::Ui, control: &mut RunControl) {
    use run_control::Speed;
    let mut budgeted = matches!(control.speed, Speed::FrameBudget(_));
    ui.checkbox(&mut budgeted, "max speed")
        .on_hover_text("as many steps as fit in the frame budget");
    control.speed = match (budgeted, control.speed) {
        (true, Speed::FrameBudget(b)) => Speed::FrameBudget(b),
        (true, Speed::StepsPerFrame(_)) => Speed::FrameBudget(control.frame_budget_s),
        (false, Speed::StepsPerFrame(n)) => Speed::StepsPerFrame(n),
        (false, Speed::FrameBudget(_)) => Speed::StepsPerFrame(10),
    };
    match &mut control.speed {
        Speed::FrameBudget(budget) => {
            let mut ms = *budget * 1e3;
            ui.add(
                egui::DragValue::new(&mut ms)
                    .range(1.0..=30.0)
                    .suffix(" ms/frame"),
            );
            *budget = ms * 1e-3;
            control.frame_budget_s = *budget;
        }
        Speed::StepsPerFrame(n) => {
            ui.add(
                egui::DragValue::new(n)
                    .range(1..=100_000)
                    .suffix(" steps/frame"),
            );
        }
    }
}

impl eframe::App for CrumbleApp {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        self.handle_keys(ctx);
        let steps = self.session.advance(&mut self.control);
        self.stats.frame(steps, frame.info().cpu_usage);
        if self.control.is_active() {
            ctx.request_repaint();
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::Panel::top("run").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            status::show(ui, &self.session, &self.control, &self.stats);
        });
        if self.panels.scene {
            egui::Panel::left("scene")
                .default_size(300.0)
                .show(ui, |ui| {
                    if let Some(result) = self.scene_panel.show(ui, &self.session) {
                        match result {
                            Ok(session) => self.replace_session(session),
                            Err(error) => {
                                self.session.banner = Some(Banner::InvalidScene(error.to_string()));
                            }
                        }
                    }
                });
        }
        if self.panels.roses || self.panels.inspector {
            egui::Panel::right("side")
                .default_size(320.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        if self.panels.roses {
                            self.roses.show(ui, &self.session);
                        }
                        if self.panels.inspector {
                            ui.separator();
                            inspector::show(ui, &self.session, self.canvas.selection);
                        }
                    });
                });
        }
        if self.panels.plots {
            egui::Panel::bottom("plots")
                .default_size(260.0)
                .resizable(true)
                .show(ui, |ui| self.plots.show(ui, &self.session));
        }
        egui::CentralPanel::default().show(ui, |ui| {
            self.banner(ui);
            self.canvas.show(ui, &self.session);
        });
    }
}
