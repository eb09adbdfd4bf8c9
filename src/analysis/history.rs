//! [`History`]: a time series of named measurements, one row per output step.

use crate::sim::{BreakMode, World};

/// Breakage columns, present when the world has bonds.
const BREAKAGE_COLUMNS: [&str; 6] = [
    "bonds_total",
    "bonds_intact",
    "broken_tension",
    "broken_compression",
    "broken_shear",
    "particles",
];

/// Named columns and one row of values per output step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl History {
    /// An empty history with the columns [`sample`] writes for `world`.
    pub fn for_world(world: &World) -> Self {
        let mut columns: Vec<String> = [
            "step",
            "time",
            "kinetic_energy",
            "contacts",
            "wall_contacts",
            "dt",
        ]
        .iter()
        .map(|c| (*c).to_owned())
        .collect();
        for wall in world.walls() {
            for quantity in ["force_x", "force_y", "stress", "displacement"] {
                columns.push(format!("wall_{}_{quantity}", wall.name));
            }
        }
        if !world.bonds().is_empty() {
            columns.extend(BREAKAGE_COLUMNS.iter().map(|c| (*c).to_owned()));
        }
        Self {
            columns,
            rows: Vec::new(),
        }
    }

    /// The column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The rows, oldest first.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// The values of column `name`, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let index = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|row| row[index]).collect())
    }

    /// Appends a row measured on `world` now.
    pub fn record(&mut self, world: &World) {
        self.rows.push(sample(world));
    }
}

/// The measurements of [`History::for_world`]'s columns, in order.
pub fn sample(world: &World) -> Vec<f64> {
    let mut row = vec![
        world.step_count() as f64,
        world.time(),
        world.kinetic_energy(),
        world.contacts().len() as f64,
        world.wall_contacts().len() as f64,
        world.params().dt,
    ];
    for (index, wall) in world.walls().iter().enumerate() {
        row.extend([
            wall.force.x,
            wall.force.y,
            world.wall_stress(index),
            wall.displacement,
        ]);
    }
    let bonds = world.bonds();
    if !bonds.is_empty() {
        let broken =
            |mode: BreakMode| bonds.iter().filter(|b| b.broken == Some(mode)).count() as f64;
        row.extend([
            bonds.len() as f64,
            bonds.iter().filter(|b| b.is_intact()).count() as f64,
            broken(BreakMode::Tension),
            broken(BreakMode::Compression),
            broken(BreakMode::Shear),
            world.clusters().count() as f64,
        ]);
    }
    row
}
