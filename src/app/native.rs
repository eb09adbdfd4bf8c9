//! The desktop entry point.

use super::CrumbleApp;

/// Opens the viewer window on the default scene, paused.
pub fn run() -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Crumble")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    eframe::run_native(
        "crumble",
        options,
        Box::new(|creation| Ok(Box::new(CrumbleApp::with_default_scene(creation)))),
    )
}
