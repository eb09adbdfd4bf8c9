//! The desktop entry point.

use super::CrumbleApp;
use super::session::Session;
use crate::simulation::Simulation;

/// Opens the viewer window on `session`'s scene, paused: at step 0, or at the state of
/// `simulation` (a run of that scene resumed from a checkpoint).
pub fn run(session: Session, simulation: Option<Simulation>) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Crumble")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    eframe::run_native(
        "crumble",
        options,
        Box::new(|creation| {
            Ok(Box::new(match simulation {
                Some(simulation) => CrumbleApp::resumed(creation, session, simulation),
                None => CrumbleApp::new(creation, session),
            }))
        }),
    )
}

/// What to tell the user when the window cannot be opened (no display, no graphics).
pub fn window_error(error: &eframe::Error) -> String {
    format!(
        "cannot open the viewer window: {error}\n(the headless commands need no window: see \
         `crumble --help`)"
    )
}
