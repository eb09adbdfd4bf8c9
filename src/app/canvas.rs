//! The canvas: the world drawn to scale, with pan, zoom, fit and selection.
//! (Placeholder until the canvas lands: draws nothing but keeps the selection.)

use super::session::Session;

/// The canvas's view and selection.
#[derive(Clone, Debug, Default)]
pub struct CanvasView {
    /// The selected body, if any.
    pub selection: Option<usize>,
    fit_requested: bool,
}

impl CanvasView {
    /// Fit the world to the canvas on the next frame.
    pub fn request_fit(&mut self) {
        self.fit_requested = true;
    }

    /// A new scene is on screen: clear the selection and fit the view.
    pub fn scene_changed(&mut self) {
        self.selection = None;
        self.fit_requested = true;
    }

    /// Draws the world and handles pan, zoom and clicks.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.label(format!(
            "{} bodies",
            session.simulation.world.bodies().len()
        ));
    }
}
