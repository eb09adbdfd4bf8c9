//! The plots of a history, renderer-neutral: which history columns each plot draws
//! ([`PLOT_KINDS`]: sin φ, ε_v, coordination, anisotropies, broken bonds, kinetic energy,
//! contacts, wall stresses), against what ([`Abscissa`]), and the bands of the biaxial test's
//! stages along that axis. One definition for the viewer's plot panel (`app::plots`, egui) and
//! the plots its Export menu writes (`export::svg::history_plots`).
//!
//! A plot is offered only when the history has at least one of its columns, and a missing
//! column is left out.

use super::Rgba;
use crate::analysis::History;
use crate::analysis::biaxial::{
    A, A_N, A_T, AXIAL_STRAIN, COORDINATION, COORDINATION_NONRATTLER, SIN_PHI, SIN_PHI_SFF,
    VOLUMETRIC_STRAIN, WALL_SIN_PHI,
};
use crate::analysis::record::{
    CONTACTS, KINETIC_ENERGY, TIME, WALL_CONTACTS, WALL_STRESS, broken_name,
};
use crate::protocol::Stage;
use crate::sim::BreakMode;

/// Which history columns a plot draws.
#[derive(Clone, Copy, Debug)]
pub enum Columns {
    /// These columns, each with its legend label.
    Named(&'static [(&'static str, &'static str)]),
    /// Every column named `wall_<name>_<suffix>`, labelled with the wall's name.
    OfEachWall(&'static str),
    /// The broken-bond column of each failure mode, labelled with the mode's name.
    OfEachMode,
}

/// A plot of the history.
#[derive(Clone, Copy, Debug)]
pub struct PlotKind {
    /// A name for files (`plot-<id>-<step>.svg`).
    pub id: &'static str,
    /// Title, with the unit of the values shown.
    pub title: &'static str,
    /// What it draws.
    pub columns: Columns,
    /// Factor from the history's values to the values shown (e.g. 100 for %).
    pub scale: f64,
    /// Shown in a new plot panel.
    pub shown_by_default: bool,
}

/// The plots, in order.
pub const PLOT_KINDS: [PlotKind; 8] = [
    PlotKind {
        id: "sin-phi",
        title: "sin φ",
        columns: Columns::Named(&[
            (SIN_PHI, "contacts"),
            (WALL_SIN_PHI, "walls"),
            (SIN_PHI_SFF, "stress–force–fabric"),
        ]),
        scale: 1.0,
        shown_by_default: true,
    },
    PlotKind {
        id: "volumetric-strain",
        title: "ε_v (%)",
        columns: Columns::Named(&[(VOLUMETRIC_STRAIN, "ε_v")]),
        scale: 100.0,
        shown_by_default: true,
    },
    PlotKind {
        id: "coordination",
        title: "coordination",
        columns: Columns::Named(&[
            (COORDINATION, "Z"),
            (COORDINATION_NONRATTLER, "Z without rattlers"),
        ]),
        scale: 1.0,
        shown_by_default: false,
    },
    PlotKind {
        id: "anisotropy",
        title: "anisotropy",
        columns: Columns::Named(&[(A, "a"), (A_N, "a_n"), (A_T, "a_t")]),
        scale: 1.0,
        shown_by_default: false,
    },
    PlotKind {
        id: "broken-bonds",
        title: "broken bonds",
        columns: Columns::OfEachMode,
        scale: 1.0,
        shown_by_default: false,
    },
    PlotKind {
        id: "kinetic-energy",
        title: "kinetic energy (J)",
        columns: Columns::Named(&[(KINETIC_ENERGY, "E_k")]),
        scale: 1.0,
        shown_by_default: true,
    },
    PlotKind {
        id: "contacts",
        title: "contacts",
        columns: Columns::Named(&[(CONTACTS, "between bodies"), (WALL_CONTACTS, "walls")]),
        scale: 1.0,
        shown_by_default: false,
    },
    PlotKind {
        id: "wall-stress",
        title: "wall stress (MPa)",
        columns: Columns::OfEachWall(WALL_STRESS),
        scale: 1e-6,
        shown_by_default: false,
    },
];

/// The quantity along the horizontal axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Abscissa {
    /// Axial strain ε_a, % (0 before shear), when the history has it: a new plot panel's.
    #[default]
    AxialStrain,
    /// Time, s.
    Time,
}

impl Abscissa {
    /// The axis label.
    pub fn label(self) -> &'static str {
        match self {
            Self::AxialStrain => "ε_a (%)",
            Self::Time => "t (s)",
        }
    }

    /// The history column and the factor to the values shown.
    pub fn column(self) -> (&'static str, f64) {
        match self {
            Self::AxialStrain => (AXIAL_STRAIN, 100.0),
            Self::Time => (TIME, 1.0),
        }
    }
}

/// The horizontal axis of a plot: the history column's index and the factor to the values
/// shown.
pub type Axis = (usize, f64);

/// The horizontal axis used for `history` when `preferred` is chosen: the preferred one if
/// the history has its column and that column has moved (ε_a stays 0 until shear starts,
/// and a plot against one value is a vertical line), else time; `None` when the history has
/// no time column either.
pub fn abscissa_of(history: &History, preferred: Abscissa) -> Option<(Abscissa, Axis)> {
    let axis = |abscissa: Abscissa| {
        let (name, scale) = abscissa.column();
        history
            .position(name)
            .map(|column| (abscissa, (column, scale)))
    };
    axis(preferred)
        .filter(|&(abscissa, (column, _))| abscissa == Abscissa::Time || has_moved(history, column))
        .or_else(|| axis(Abscissa::Time))
}

/// Whether column `column` of `history` holds more than one value.
fn has_moved(history: &History, column: usize) -> bool {
    let mut values = history.rows().iter().map(|row| row[column]);
    values
        .next()
        .is_some_and(|first| values.any(|value| value != first))
}

impl Columns {
    /// The history columns this draws that exist: index and legend label.
    pub fn find(self, history: &History) -> Vec<(usize, String)> {
        match self {
            Self::Named(columns) => columns
                .iter()
                .filter_map(|&(name, label)| Some((history.position(name)?, label.to_owned())))
                .collect(),
            Self::OfEachWall(suffix) => history
                .columns()
                .iter()
                .enumerate()
                .filter_map(|(index, column)| {
                    let wall = column.name.strip_prefix("wall_")?.strip_suffix(suffix)?;
                    Some((index, wall.strip_suffix('_')?.to_owned()))
                })
                .collect(),
            Self::OfEachMode => BreakMode::ALL
                .iter()
                .filter_map(|&mode| {
                    Some((
                        history.position(&broken_name(mode))?,
                        mode.name().to_owned(),
                    ))
                })
                .collect(),
        }
    }
}

impl PlotKind {
    /// The points (x, y) of its line of history column `column` over the rows from `first`
    /// on, as shown: rows where either value is missing or not finite are left out.
    pub fn points(
        &self,
        history: &History,
        column: usize,
        (x, x_scale): Axis,
        first: usize,
    ) -> impl Iterator<Item = [f64; 2]> {
        let rows = &history.rows()[first.min(history.rows().len())..];
        rows.iter().filter_map(move |row| {
            let point = [row.get(x)? * x_scale, row.get(column)? * self.scale];
            point.iter().all(|v| v.is_finite()).then_some(point)
        })
    }

    /// Its lines of the whole `history` against `axis`: each found column's label and points.
    pub fn lines(&self, history: &History, axis: Axis) -> Vec<(String, Vec<[f64; 2]>)> {
        self.columns
            .find(history)
            .into_iter()
            .map(|(column, label)| (label, self.points(history, column, axis, 0).collect()))
            .collect()
    }
}

/// The range of one stage of a biaxial test along the horizontal axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageBand {
    /// The stage.
    pub stage: Stage,
    /// Where its first row is.
    pub start: f64,
    /// Where its last row is.
    pub end: f64,
}

/// Folds the stages of `history`'s rows from `first` on into `bands` along `axis` (a row of
/// the last band's stage extends it).
pub fn extend_stage_bands(
    bands: &mut Vec<StageBand>,
    history: &History,
    (x, x_scale): Axis,
    first: usize,
) {
    for (index, row) in history.rows().iter().enumerate().skip(first) {
        let (Some(stage), Some(&value)) = (history.stage(index), row.get(x)) else {
            continue;
        };
        let value = value * x_scale;
        match bands.last_mut() {
            Some(band) if band.stage == stage => band.end = value,
            _ => bands.push(StageBand {
                stage,
                start: value,
                end: value,
            }),
        }
    }
}

/// The colour of a stage's band.
pub fn stage_colour(stage: Stage) -> Rgba {
    match stage {
        Stage::Compaction => Rgba::rgb(110, 110, 200),
        Stage::Confinement => Rgba::rgb(110, 200, 110),
        Stage::Shear => Rgba::rgb(200, 150, 80),
        Stage::Done => Rgba::rgb(150, 150, 150),
    }
}
