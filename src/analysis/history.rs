//! [`History`]: a time series of named measurements, one row per output step.

use crate::protocol::Stage;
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

/// Named columns and one row of values per output step. A history of a biaxial test also
/// knows the stage of each row (its `stage` column is written as the stage's name).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
    stages: Vec<Option<Stage>>,
}

impl History {
    /// An empty history with the given columns.
    pub fn with_columns(columns: &[&str]) -> Self {
        Self {
            columns: columns.iter().map(|c| (*c).to_owned()).collect(),
            ..Self::default()
        }
    }

    /// Appends a row (one value per column) and the stage it was measured in, if any.
    pub fn push(&mut self, row: Vec<f64>, stage: Option<Stage>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
        self.stages.push(stage);
    }

    /// The stage of row `index`, for a biaxial test.
    pub fn stage(&self, index: usize) -> Option<Stage> {
        self.stages.get(index).copied().flatten()
    }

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
            ..Self::default()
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

    /// Appends a row measured on `world` now (the columns of [`History::for_world`]).
    pub fn record(&mut self, world: &World) {
        self.push(sample(world), None);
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
