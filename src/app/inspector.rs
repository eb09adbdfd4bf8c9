//! The inspector: the selected body, its base particle, cluster (fragment), bonds (intact, or
//! broken and how) and contacts, as grids of name–value labels.

use super::command::Command;
use super::panel::{Dock, Panel, View};
use crate::sim::{Contact, World};

/// The inspector panel (it keeps no state: it shows the selection of the canvas).
#[derive(Clone, Copy, Debug, Default)]
pub struct Inspector;

impl Panel for Inspector {
    fn title(&self) -> &'static str {
        "Inspector"
    }

    fn dock(&self) -> Dock {
        Dock::Right
    }

    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, _commands: &mut Vec<Command>) {
        show(ui, &view.simulation.world, view.selection);
    }
}

/// Shows what is known about body `selection`.
fn show(ui: &mut egui::Ui, world: &World, selection: Option<usize>) {
    ui.heading("Inspector");
    let Some(k) = selection.filter(|&k| k < world.bodies().len()) else {
        ui.label("click a body to inspect it");
        return;
    };
    body_grid(ui, world, k);
    ui.add_space(6.0);
    bond_grid(ui, world, k);
    ui.add_space(6.0);
    contact_grid(ui, world, k);
}

/// A name–value row of a two-column grid.
fn row(ui: &mut egui::Ui, name: &str, value: String) {
    ui.label(name);
    ui.label(value);
    ui.end_row();
}

/// The body itself: index, base particle, cluster and its size, area, mass and motion.
fn body_grid(ui: &mut egui::Ui, world: &World, k: usize) {
    let body = &world.bodies()[k];
    let clusters = world.clusters();
    let cluster = clusters.label(k);
    let members = clusters.labels().iter().filter(|&&l| l == cluster).count();
    let cluster_area = clusters.areas(world.bodies())[cluster as usize];
    ui.strong(format!("Body {k}"));
    egui::Grid::new("inspector body")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            row(ui, "body", k.to_string());
            row(ui, "base particle", body.base.to_string());
            row(
                ui,
                "cluster",
                format!(
                    "{cluster}: {}, {cluster_area:.4e} m²",
                    crate::shown::count(members, "sub-particle")
                ),
            );
            row(ui, "area", format!("{:.4e} m²", body.area));
            row(ui, "mass", format!("{:.4e} kg", body.mass));
            row(
                ui,
                "position",
                format!("({:.5}, {:.5}) m", body.position.x, body.position.y),
            );
            row(
                ui,
                "velocity",
                format!("({:.3e}, {:.3e}) m/s", body.velocity.x, body.velocity.y),
            );
            row(ui, "ω", format!("{:.3e} rad/s", body.angular_velocity));
            row(ui, "angle", format!("{:.2}°", body.angle.to_degrees()));
        });
}

/// The body's bonds: partner, state, and the utilisation of each criterion (now, or at failure
/// for a broken bond).
fn bond_grid(ui: &mut egui::Ui, world: &World, k: usize) {
    let bonds: Vec<usize> = (0..world.bonds().len())
        .filter(|&b| {
            let bond = &world.bonds()[b];
            bond.i as usize == k || bond.j as usize == k
        })
        .collect();
    ui.strong(format!("Bonds: {}", bonds.len()));
    if bonds.is_empty() {
        return;
    }
    egui::Grid::new("inspector bonds")
        .num_columns(5)
        .striped(true)
        .show(ui, |ui| {
            for header in ["partner", "state", "tension", "compression", "shear"] {
                ui.label(header);
            }
            ui.end_row();
            for b in bonds {
                let bond = &world.bonds()[b];
                let partner = if bond.i as usize == k { bond.j } else { bond.i };
                let (state, stresses) = match bond.broken {
                    None => ("intact".to_owned(), world.bond_stresses(b)),
                    Some(mode) => {
                        let event = world.breaks().iter().find(|e| e.bond == b);
                        (
                            match event {
                                Some(e) => format!("broke in {} at step {}", mode.name(), e.step),
                                None => format!("broke in {}", mode.name()),
                            },
                            event.map(|e| e.stresses).unwrap_or_default(),
                        )
                    }
                };
                let u = bond.utilisation(&stresses);
                ui.label(format!("body {partner}"));
                ui.label(state);
                for ratio in [u.tension, u.compression, u.shear] {
                    ui.label(format!("{ratio:.3}"));
                }
                ui.end_row();
            }
        });
}

/// The body's contacts with other bodies and walls: forces and depth.
fn contact_grid(ui: &mut egui::Ui, world: &World, k: usize) {
    let k32 = k as u32;
    let with_bodies = world
        .contacts()
        .iter()
        .filter(|c| c.i == k32 || c.j == k32)
        .map(|c| {
            let partner = if c.i == k32 { c.j } else { c.i };
            (format!("body {partner}"), c)
        });
    let with_walls = world
        .wall_contacts()
        .iter()
        .filter(|c| c.i == k32)
        .map(|c| {
            let name = world
                .walls()
                .get(c.j as usize)
                .map_or_else(|| c.j.to_string(), |w| w.name.clone());
            (format!("wall {name}"), c)
        });
    let contacts: Vec<(String, &Contact)> = with_bodies.chain(with_walls).collect();
    ui.strong(format!("Contacts: {}", contacts.len()));
    if contacts.is_empty() {
        return;
    }
    egui::Grid::new("inspector contacts")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            for header in ["partner", "F_n", "F_t", "depth"] {
                ui.label(header);
            }
            ui.end_row();
            for (partner, c) in contacts {
                ui.label(partner);
                ui.label(format!("{:.3e} N", c.normal_force));
                ui.label(format!("{:.3e} N", c.tangential_force));
                ui.label(format!("{:.3e} m", c.depth));
                ui.end_row();
            }
        });
}
