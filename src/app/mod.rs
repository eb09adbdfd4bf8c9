//! The viewer (feature `gui`): an eframe app that steps a [`Simulation`] in process within a
//! frame budget and shows it — canvas, status bar, roses, plots, inspector and scene panel.
//!
//! [`CrumbleApp::logic`](eframe::App::logic) reads the keyboard and advances the simulation;
//! [`CrumbleApp::ui`](eframe::App::ui) only draws what the session holds. Panels read the
//! session and hand back commands; what a hidden panel would show is not computed.
//!
//! [`Simulation`]: crate::simulation::Simulation

pub mod canvas;
pub mod command;
pub mod inspector;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
pub mod panel;
pub mod plots;
pub mod roses;
pub mod run_control;
pub mod scene_panel;
pub mod session;
mod status;
#[cfg(target_arch = "wasm32")]
pub mod web;

use command::Command;
use run_control::{RunControl, Speed};
use session::{Banner, Session};
use web_time::Instant;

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
    /// The panels beside the canvas, in the order of their toggle buttons.
    pub panels: Vec<panel::PanelSlot>,
    /// The canvas: view, layers and the selected body.
    pub canvas: canvas::CanvasView,
    /// Frame rate, simulation speed and frame time.
    pub stats: FrameStats,
}

impl CrumbleApp {
    /// The viewer on `session`, paused at its current step.
    pub fn new(session: Session) -> Self {
        let panels = panel::all(&session);
        Self {
            session,
            control: RunControl::default(),
            panels,
            canvas: canvas::CanvasView::default(),
            stats: FrameStats::default(),
        }
    }

    /// The viewer on the default scene ([`session::DEFAULT_PRESET`]), paused at step 0.
    pub fn with_default_scene() -> Self {
        Self::new(Session::default_scene())
    }

    /// Whether the panel titled `title` is open.
    pub fn panel_open(&self, title: &str) -> bool {
        self.panels
            .iter()
            .any(|slot| slot.open && slot.panel.title() == title)
    }

    /// Carries out `command`: the one place where the viewer's actions happen.
    pub fn run_command(&mut self, command: Command) {
        match command {
            Command::TogglePlay => self.control.toggle_play(),
            Command::StepOnce => self.control.step_once(),
            Command::StepMany => self.control.step_many(),
            Command::Reset => {
                self.session.reset();
                self.control.pause();
            }
            Command::NewSeed => {
                let seed = self.session.scene.seed.wrapping_add(1);
                self.run_command(Command::Open(Box::new(self.session.reseeded(seed))));
            }
            Command::SetSpeed(speed) => self.control.set_speed(speed),
            Command::Open(opened) => match *opened {
                Ok(session) => self.replace_session(session),
                Err(error) => self.session.banner = Some(Banner::InvalidScene(error.to_string())),
            },
            Command::FitView => self.canvas.request_fit(),
            Command::TogglePanel(title) => {
                for slot in &mut self.panels {
                    if slot.panel.title() == title {
                        slot.open = !slot.open;
                    }
                }
            }
            Command::DismissBanner => self.session.banner = None,
        }
    }

    /// Replaces the scene (a preset, a file, or edits applied): paused, nothing selected.
    fn replace_session(&mut self, session: Session) {
        self.session = session;
        self.control.pause();
        self.canvas.scene_changed();
        for slot in &mut self.panels {
            slot.panel.scene_changed(&self.session);
        }
    }

    /// The menu bar: run controls and panel toggles.
    fn top_bar(&mut self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        ui.horizontal_wrapped(|ui| {
            let running = self.control.mode() == run_control::RunMode::Running;
            let play = if running { "Pause" } else { "Run" };
            button(ui, play, Command::TogglePlay, commands);
            button(ui, "Step", Command::StepOnce, commands);
            button(ui, "Step N", Command::StepMany, commands);
            ui.add(
                egui::DragValue::new(&mut self.control.step_n)
                    .range(1..=1_000_000)
                    .prefix("N = "),
            );
            button(ui, "Reset", Command::Reset, commands);
            button(ui, "New seed", Command::NewSeed, commands);
            ui.separator();
            if let Some(speed) = speed_control(ui, &self.control) {
                commands.push(Command::SetSpeed(speed));
            }
            ui.separator();
            for slot in &self.panels {
                let title = slot.panel.title();
                if ui.selectable_label(slot.open, title).clicked() {
                    commands.push(Command::TogglePanel(title));
                }
            }
        });
    }
}

/// A button labelled `label` that gives `command` (its keys on hover).
fn button(ui: &mut egui::Ui, label: &str, command: Command, commands: &mut Vec<Command>) {
    let keys = command.keys();
    let mut response = ui.button(label);
    if !keys.is_empty() {
        response = response.on_hover_text(keys);
    }
    if response.clicked() {
        commands.push(command);
    }
}

/// The banner above the canvas, with a button to dismiss it.
fn banner(ui: &mut egui::Ui, banner: Option<&Banner>, commands: &mut Vec<Command>) {
    let Some(banner) = banner else {
        return;
    };
    let (fill, text) = if banner.is_error() {
        (egui::Color32::from_rgb(120, 30, 30), "Error: ")
    } else {
        (egui::Color32::from_rgb(30, 80, 50), "")
    };
    egui::Frame::new()
        .fill(fill)
        .inner_margin(6.0)
        .show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(egui::Color32::WHITE, format!("{text}{}", banner.message()));
                if ui.small_button("Dismiss").clicked() {
                    commands.push(Command::DismissBanner);
                }
            });
        });
}

/// Speed: a fixed number of steps per frame, or as many as a frame budget allows. Returns the
/// speed the user chose, if it changed.
fn speed_control(ui: &mut egui::Ui, control: &RunControl) -> Option<Speed> {
    let mut budgeted = matches!(control.speed, Speed::FrameBudget(_));
    ui.checkbox(&mut budgeted, "max speed")
        .on_hover_text("as many steps as fit in the frame budget");
    let mut speed = match (budgeted, control.speed) {
        (true, Speed::FrameBudget(b)) => Speed::FrameBudget(b),
        (true, Speed::StepsPerFrame(_)) => Speed::FrameBudget(control.frame_budget_s),
        (false, Speed::StepsPerFrame(n)) => Speed::StepsPerFrame(n),
        (false, Speed::FrameBudget(_)) => Speed::StepsPerFrame(10),
    };
    match &mut speed {
        Speed::FrameBudget(budget) => {
            let mut ms = *budget * 1e3;
            ui.add(
                egui::DragValue::new(&mut ms)
                    .range(1.0..=30.0)
                    .suffix(" ms/frame"),
            );
            *budget = ms * 1e-3;
        }
        Speed::StepsPerFrame(n) => {
            ui.add(
                egui::DragValue::new(n)
                    .range(1..=100_000)
                    .suffix(" steps/frame"),
            );
        }
    }
    (speed != control.speed).then_some(speed)
}

impl eframe::App for CrumbleApp {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        if !ctx.egui_wants_keyboard_input() {
            for command in ctx.input(command::pressed) {
                self.run_command(command);
            }
        }
        let steps = self.session.advance(&mut self.control);
        self.stats.frame(steps, frame.info().cpu_usage);
        if self.control.is_active() {
            ctx.request_repaint();
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let mut commands = Vec::new();
        egui::Panel::top("run").show(ui, |ui| self.top_bar(ui, &mut commands));
        egui::Panel::bottom("status").show(ui, |ui| {
            status::show(ui, &self.session, &self.control, &self.stats);
        });
        let view = panel::View {
            session: &self.session,
            simulation: &self.session.simulation,
            selection: self.canvas.selection,
        };
        panel::show_docked(ui, &mut self.panels, &view, &mut commands);
        egui::CentralPanel::default().show(ui, |ui| {
            banner(ui, self.session.banner.as_ref(), &mut commands);
            self.canvas.show(ui, &self.session, &mut commands);
        });
        for command in commands {
            self.run_command(command);
        }
    }
}
