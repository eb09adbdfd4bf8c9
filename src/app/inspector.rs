//! The inspector: the selected body, its base particle, cluster, bonds and contacts.
//! (Placeholder until the inspector lands.)

use super::session::Session;

/// Shows what is known about body `selection`.
pub fn show(ui: &mut egui::Ui, session: &Session, selection: Option<usize>) {
    match selection {
        Some(k) => ui.label(format!(
            "body {k} of {}",
            session.simulation.world.bodies().len()
        )),
        None => ui.label("click a body to inspect it"),
    };
}
