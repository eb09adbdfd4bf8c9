//! Live rose diagrams of contact normals and mean forces. (Placeholder until the roses land.)

use super::session::Session;

/// The rose panel's settings.
#[derive(Clone, Debug, Default)]
pub struct RosePanel {}

impl RosePanel {
    /// Draws the roses of the current contacts.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.label(format!(
            "{} contacts",
            session.simulation.world.contacts().len()
        ));
    }
}
