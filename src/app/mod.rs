//! The viewer (feature `gui`): an eframe app that shows a running [`Simulation`] — canvas,
//! status bar and the side panels ([`panel::all`]: scene, roses, plots, inspector).
//!
//! The simulation advances apart from the drawing, in a [`runner`]: on its own thread on the
//! desktop, within a frame budget on the web. Every action — a button, a key, a panel's
//! request — is a [`Command`] carried out by [`CrumbleApp::run_command`]. Each frame,
//! [`CrumbleApp::logic`](eframe::App::logic) reads the keyboard and takes the runner's latest
//! state; [`CrumbleApp::ui`](eframe::App::ui) only draws it. What a hidden panel would show
//! is not computed.
//!
//! [`Simulation`]: crate::simulation::Simulation

pub mod canvas;
pub mod canvas_raster;
pub mod command;
pub mod export;
pub mod fonts;
pub mod gradation_plot;
pub mod inspector;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
pub mod panel;
pub mod plots;
pub mod rate;
pub mod roses;
pub mod run_control;
pub mod runner;
pub mod scene_panel;
pub mod session;
mod status;
#[cfg(target_arch = "wasm32")]
pub mod web;

use command::Command;
use rate::RateMeter;
use run_control::{Request, RunMode, Speed};
use runner::{RunStatus, Runner};
use session::{Banner, Session};

use crate::simulation::Simulation;

/// How fast the viewer draws.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameStats {
    frames: RateMeter,
    /// CPU time of the last frame (UI and tessellation), ms, when eframe reports it.
    pub cpu_ms: Option<f64>,
}

impl FrameStats {
    /// Frames drawn per second, lately.
    pub fn fps(&self) -> f64 {
        self.frames.rate()
    }

    /// Counts one frame, whose CPU time eframe gives (if it does) in seconds.
    fn frame(&mut self, cpu_s: Option<f32>) {
        self.cpu_ms = cpu_s.map(|s| f64::from(s) * 1e3);
        self.frames.count(1);
    }
}

/// The viewer.
pub struct CrumbleApp {
    /// The scene on screen, and what the user must be told.
    pub session: Session,
    /// Who advances its simulation.
    runner: Box<dyn Runner>,
    /// How many steps "Step N" takes (≥ 1).
    pub step_n: u64,
    /// The panels beside the canvas, in the order of their toggle buttons.
    pub panels: Vec<panel::PanelSlot>,
    /// The canvas: view, layers and the selected body.
    pub canvas: canvas::CanvasView,
    /// Frame rate and frame time.
    pub stats: FrameStats,
    /// Where the Export menu and Record write, and how frames look.
    pub exports: export::ExportSettings,
    /// What the last export wrote (or why it could not).
    pub last_export: Option<String>,
}

/// The default of "Step N".
const DEFAULT_STEP_N: u64 = 100;

impl CrumbleApp {
    /// The viewer on `session`'s scene at step 0, paused, in the window `creation` describes
    /// (its egui context is asked to repaint when the simulation has news; on the desktop its
    /// graphics adapter chooses the canvas's renderer, `CanvasRenderer::for_adapter`, and in
    /// the browser the page's WebGL renderer does, `CanvasRenderer::for_renderer_name`).
    pub fn new(creation: &eframe::CreationContext<'_>, session: Session) -> Self {
        let simulation = Simulation::new(&session.scene);
        Self::resumed(creation, session, simulation)
    }

    /// [`Self::new`] on `simulation`, a run of `session`'s scene at any step (resumed from a
    /// checkpoint), paused. Reset goes back to the scene's step 0.
    pub fn resumed(
        creation: &eframe::CreationContext<'_>,
        session: Session,
        simulation: Simulation,
    ) -> Self {
        creation.egui_ctx.set_fonts(fonts::definitions());
        let runner = runner::start(simulation, &creation.egui_ctx);
        let panels = panel::all(&session);
        // In the browser, `web::start` sets the renderer once the page's WebGL is known.
        #[cfg_attr(target_arch = "wasm32", allow(unused_mut))]
        let mut canvas = canvas::CanvasView::default();
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(render) = &creation.wgpu_render_state {
            canvas.renderer = canvas::CanvasRenderer::for_adapter(&render.adapter.get_info());
        }
        Self {
            session,
            runner,
            step_n: DEFAULT_STEP_N,
            panels,
            canvas,
            stats: FrameStats::default(),
            exports: export::ExportSettings::default(),
            last_export: None,
        }
    }

    /// The viewer on the default scene ([`session::DEFAULT_PRESET`]), paused at step 0.
    pub fn with_default_scene(creation: &eframe::CreationContext<'_>) -> Self {
        Self::new(creation, Session::default_scene())
    }

    /// The simulation as it is on screen.
    pub fn simulation(&self) -> &Simulation {
        self.runner.simulation()
    }

    /// Where the simulation steps, in words.
    pub fn stepped_in(&self) -> &'static str {
        self.runner.place()
    }

    /// The run mode and the simulation's speed, as of the state on screen.
    pub fn status(&self) -> RunStatus {
        self.runner.status()
    }

    /// Runs `simulation` (of the scene on screen) from its current state, paused.
    pub fn run_simulation(&mut self, simulation: Simulation) {
        self.runner.restart(simulation);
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
            Command::TogglePlay => self.runner.request(Request::TogglePlay),
            Command::StepOnce => self.runner.request(Request::Step(1)),
            Command::StepMany => self.runner.request(Request::Step(self.step_n)),
            Command::Reset => {
                self.session.banner = None;
                self.run_simulation(Simulation::new(&self.session.scene));
            }
            Command::NewSeed => {
                let seed = self.session.scene.seed.wrapping_add(1);
                self.run_command(Command::Open(Box::new(self.session.reseeded(seed))));
            }
            Command::SetSpeed(speed) => self.runner.request(Request::SetSpeed(speed)),
            Command::Open(opened) => match *opened {
                Ok(session) => self.replace_session(session),
                Err(error) => self.session.banner = Some(Banner::InvalidScene(error.to_string())),
            },
            Command::FitView => self.canvas.follow(),
            Command::TogglePanel(title) => {
                for slot in &mut self.panels {
                    if slot.panel.title() == title {
                        slot.open = !slot.open;
                    }
                }
            }
            Command::DismissBanner => self.session.banner = None,
            Command::Export(export) => {
                let simulation = self.runner.simulation();
                let archive = export.archive_name(simulation.world.step_count());
                let delivered = export
                    .files(
                        &self.exports,
                        &self.session.origin,
                        simulation,
                        &self.canvas.layers,
                    )
                    .and_then(|files| export::deliver(&files, &self.exports, &archive));
                self.last_export = Some(match delivered {
                    Ok(done) => done,
                    Err(error) => {
                        self.session.banner = Some(Banner::ExportFailed(error.clone()));
                        error
                    }
                });
            }
            Command::SetRoseBins(bins) => self.exports.rose_bins = bins,
            Command::SetPlotAbscissa(abscissa) => self.exports.plot_abscissa = abscissa,
            Command::ToggleRecord => {
                if self.runner.status().recorded.is_some() {
                    self.runner.record(None);
                    return;
                }
                let started = export::Recording::start(
                    &self.exports,
                    &self.session.origin,
                    self.canvas.layers,
                );
                match started {
                    Ok(recording) => self.runner.record(Some(recording)),
                    Err(error) => self.session.banner = Some(Banner::ExportFailed(error)),
                }
            }
        }
    }

    /// Replaces the scene (a preset, a file, or edits applied): at step 0, paused, nothing
    /// selected.
    fn replace_session(&mut self, session: Session) {
        self.session = session;
        self.run_simulation(Simulation::new(&self.session.scene));
        self.canvas.scene_changed();
        for slot in &mut self.panels {
            slot.panel.scene_changed(&self.session);
        }
    }

    /// The menu bar: run controls and panel toggles.
    fn top_bar(&mut self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        let status = self.runner.status();
        ui.horizontal_wrapped(|ui| {
            let running = status.mode == RunMode::Running;
            let play = if running { "Pause" } else { "Run" };
            button(ui, play, Command::TogglePlay, commands);
            button(ui, "Step", Command::StepOnce, commands);
            button(ui, "Step N", Command::StepMany, commands);
            ui.add(
                egui::DragValue::new(&mut self.step_n)
                    .range(1..=10_000_000)
                    .prefix("N = "),
            );
            button(ui, "Reset", Command::Reset, commands);
            button(ui, "New seed", Command::NewSeed, commands);
            ui.separator();
            // The browser has no folder to record into: no Record there.
            let recording = (!cfg!(target_arch = "wasm32")).then_some(status.recorded.is_some());
            export::menu(
                ui,
                &mut self.exports,
                recording,
                self.last_export.as_deref(),
                commands,
            );
            ui.separator();
            if let Some(speed) = speed_control(ui, status.speed) {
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

/// The pace a new "steps/s" field starts at.
const DEFAULT_PACE: u32 = 1_000;

/// Speed: as fast as possible, or a chosen number of steps per second. Returns the speed the
/// user chose, if it changed.
fn speed_control(ui: &mut egui::Ui, speed: Speed) -> Option<Speed> {
    let mut max = speed == Speed::Max;
    ui.checkbox(&mut max, "max speed")
        .on_hover_text("as many steps per second as the machine can take");
    let chosen = match (max, speed) {
        (true, _) => Speed::Max,
        (false, Speed::Max) => Speed::StepsPerSecond(DEFAULT_PACE),
        (false, Speed::StepsPerSecond(mut rate)) => {
            ui.add(
                egui::DragValue::new(&mut rate)
                    .range(1..=1_000_000)
                    .suffix(" steps/s"),
            );
            Speed::StepsPerSecond(rate)
        }
    };
    (chosen != speed).then_some(chosen)
}

/// A panel's frame without its fill. The window's background is the clear colour
/// ([`CrumbleApp`]'s `clear_color`, the panels' own colour), which a renderer clears for
/// nothing, while a filled panel costs a software rasteriser one shaded pixel for each pixel it
/// covers: with Mesa on a machine without a GPU, a full-window fill halves the frame rate
/// (`docs/viewer-fps.md`).
pub(crate) fn unfilled(frame: egui::Frame) -> egui::Frame {
    frame.fill(egui::Color32::TRANSPARENT)
}

impl eframe::App for CrumbleApp {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        if !ctx.egui_wants_keyboard_input() {
            for command in ctx.input(command::pressed) {
                self.run_command(command);
            }
        }
        if let Some(news) = self.runner.update() {
            self.session.banner = Some(news);
        }
        self.stats.frame(frame.info().cpu_usage);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let mut commands = Vec::new();
        let bar = unfilled(egui::Frame::side_top_panel(ui.style()));
        egui::Panel::top("run")
            .frame(bar)
            .show(ui, |ui| self.top_bar(ui, &mut commands));
        egui::Panel::bottom("status").frame(bar).show(ui, |ui| {
            status::show(
                ui,
                self.runner.simulation(),
                &self.runner.status(),
                &self.stats,
            );
        });
        let view = panel::View {
            session: &self.session,
            simulation: self.runner.simulation(),
            run: self.runner.run_id(),
            selection: self.canvas.selection,
            renderer: self.canvas.renderer,
        };
        panel::show_docked(ui, &mut self.panels, &view, &mut commands);
        let centre = unfilled(egui::Frame::central_panel(ui.style()));
        egui::CentralPanel::default().frame(centre).show(ui, |ui| {
            banner(ui, self.session.banner.as_ref(), &mut commands);
            self.canvas.show(
                ui,
                &self.runner.simulation().world,
                self.runner.run_id(),
                &mut commands,
            );
        });
        for command in commands {
            self.run_command(command);
        }
    }
}
