//! The scene panel: choose a preset, open a file, edit the main parameters.
//! (Placeholder until the scene panel lands.)

use super::session::Session;
use crate::scene::SceneError;

/// The scene panel's state.
#[derive(Clone, Debug, Default)]
pub struct ScenePanel {}

impl ScenePanel {
    /// The panel for `session`'s scene.
    pub fn new(_session: &Session) -> Self {
        Self {}
    }

    /// Draws the panel; returns a new session when the user applies a choice or an edit
    /// (or the error that prevented it).
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
    ) -> Option<Result<Session, SceneError>> {
        ui.label(&session.origin);
        None
    }
}
