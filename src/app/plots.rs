//! Live plots against axial strain. (Placeholder until the plots land.)

use super::session::Session;

/// The plot panel's settings.
#[derive(Clone, Debug, Default)]
pub struct PlotPanel {}

impl PlotPanel {
    /// Draws the history's plots.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.label(format!("{} rows", session.simulation.history.rows().len()));
    }
}
