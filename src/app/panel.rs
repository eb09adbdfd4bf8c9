//! The side panels: the [`Panel`] each implements, where it docks, and [`all`], the list of
//! them. A new panel is one file implementing [`Panel`] and one entry in [`all`]; its toggle
//! button and its place beside the canvas follow.

use super::canvas::CanvasRenderer;
use super::command::Command;
use super::session::Session;
use crate::simulation::Simulation;

/// The edge of the window a panel sits at. Panels at the same edge share it, one below the
/// other in the order of [`all`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dock {
    /// Left of the canvas.
    Left,
    /// Right of the canvas.
    Right,
    /// Below the canvas, between the side panels.
    Bottom,
}

impl Dock {
    /// Every edge, in the order they are laid out (the sides first, so that they run the
    /// full height).
    pub const ALL: [Self; 3] = [Self::Left, Self::Right, Self::Bottom];

    /// The starting size of the edge's panel, points (width at the sides, height below).
    pub fn default_size(self) -> f32 {
        match self {
            Self::Left => 300.0,
            Self::Right => 320.0,
            Self::Bottom => 260.0,
        }
    }
}

/// What a panel may read: the scene, the simulation as it is on screen and the selection.
#[derive(Clone, Copy)]
pub struct View<'a> {
    /// The scene on screen.
    pub session: &'a Session,
    /// Its simulation, at the step on screen.
    pub simulation: &'a Simulation,
    /// Which run the simulation is (a new number after each reset or new scene): with the
    /// step count, it names the state on screen, so that what a panel computes from it can be
    /// kept until either changes.
    pub run: u64,
    /// The selected body, if any.
    pub selection: Option<usize>,
    /// How the canvas is drawn: a panel of many small shapes paints them on the CPU too
    /// where the canvas does ([`CanvasRenderer::Raster`]: the GL renderer is itself CPU code).
    pub renderer: CanvasRenderer,
}

/// A panel beside the canvas.
pub trait Panel {
    /// Its name, on its toggle button.
    fn title(&self) -> &'static str;

    /// Where it sits.
    fn dock(&self) -> Dock;

    /// Draws it; what the user asks for goes into `commands`.
    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, commands: &mut Vec<Command>);

    /// A new scene is on screen (a preset, a file, edits applied or a new seed).
    fn scene_changed(&mut self, _session: &Session) {}

    /// How far the content it computes and keeps has been brought (the step of its last
    /// rose, the history rows its plots hold), or `None` if it keeps none yet or computes
    /// nothing of its own. Only [`Panel::show`] computes, and a closed panel is not shown, so
    /// this does not move while the panel is closed.
    fn progress(&self) -> Option<u64> {
        None
    }
}

/// A panel and whether it is open.
pub struct PanelSlot {
    /// The panel.
    pub panel: Box<dyn Panel>,
    /// Whether it is shown.
    pub open: bool,
}

impl PanelSlot {
    fn new(panel: impl Panel + 'static, open: bool) -> Self {
        Self {
            panel: Box::new(panel),
            open,
        }
    }
}

/// Every panel the viewer offers, in the order of their toggle buttons, and whether each
/// starts open.
pub fn all(session: &Session) -> Vec<PanelSlot> {
    vec![
        PanelSlot::new(super::scene_panel::ScenePanel::new(session), false),
        PanelSlot::new(super::roses::RosePanel::default(), true),
        PanelSlot::new(super::plots::PlotPanel::default(), false),
        PanelSlot::new(super::inspector::Inspector, true),
    ]
}

/// Draws the open panels of each edge (those of one edge one below the other).
pub fn show_docked(
    ui: &mut egui::Ui,
    slots: &mut [PanelSlot],
    view: &View<'_>,
    commands: &mut Vec<Command>,
) {
    for dock in Dock::ALL {
        let mut open = slots
            .iter_mut()
            .filter(|slot| slot.open && slot.panel.dock() == dock)
            .peekable();
        if open.peek().is_none() {
            continue;
        }
        let panel = match dock {
            Dock::Left => egui::Panel::left("left panels"),
            Dock::Right => egui::Panel::right("right panels"),
            Dock::Bottom => egui::Panel::bottom("bottom panels").resizable(true),
        };
        let frame = super::unfilled(egui::Frame::side_top_panel(ui.style()));
        panel
            .frame(frame)
            .default_size(dock.default_size())
            .show(ui, |ui| {
                let show = |ui: &mut egui::Ui| {
                    for (index, slot) in open.enumerate() {
                        if index > 0 {
                            ui.separator();
                        }
                        slot.panel.show(ui, view, commands);
                    }
                };
                // Plots fill the height they are given; the side panels scroll.
                match dock {
                    Dock::Bottom => show(ui),
                    Dock::Left | Dock::Right => {
                        egui::ScrollArea::vertical().show(ui, show);
                    }
                }
            });
    }
}

/// Helpers for the panels' tests.
#[cfg(test)]
pub(super) mod testing {
    use super::*;

    /// The view of `simulation` of `session`'s scene as run number `run`, nothing selected.
    pub fn view<'a>(session: &'a Session, simulation: &'a Simulation, run: u64) -> View<'a> {
        View {
            session,
            simulation,
            run,
            selection: None,
            renderer: CanvasRenderer::Mesh,
        }
    }

    /// Draws `panel` once on `view` in a fresh egui context, as a frame of the viewer would;
    /// returns the commands it gave.
    pub fn draw(panel: &mut dyn Panel, view: &View<'_>) -> Vec<Command> {
        let ctx = egui::Context::default();
        let mut commands = Vec::new();
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            panel.show(ui, view, &mut commands);
        });
        // Nothing renders the font atlas here.
        output.textures_delta.clear();
        commands
    }
}
