//! The desktop entry point.

use super::CrumbleApp;
use super::session::Session;

/// Opens the viewer window on `session`'s scene, paused.
pub fn run(session: Session) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Crumble")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    eframe::run_native(
        "crumble",
        options,
        Box::new(|creation| Ok(Box::new(CrumbleApp::new(creation, session)))),
    )
}

/// What to tell the user when the window cannot be opened (no display, no graphics).
pub fn window_error(error: &eframe::Error) -> String {
    format!(
        "cannot open the viewer window: {error}\n(the headless commands need no window: see \
         `crumble --help`)"
    )
}
