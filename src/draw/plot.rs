//! The plots of a history, renderer-neutral: which history columns each plot draws
//! ([`PLOT_KINDS`]: sin φ, ε_v, coordination, anisotropies, broken bonds, kinetic energy,
//! unbalanced-force ratio, contacts, wall stresses), against what ([`Abscissa`]), on what
//! vertical axis ([`ValueAxis`]), what limit of the protocol it draws across it ([`Guide`]),
//! and the bands of the biaxial test's stages along that axis, and the corner its legend
//! hides least of ([`legend_corner`]). One
//! definition for the viewer's plot panel (`app::plots`, egui) and the plots its Export menu
//! and `run --plots` write (`export::svg::history_plots`).
//!
//! A plot is offered only when the history has at least one of its columns, and a missing
//! column is left out.

use super::Rgba;
use crate::analysis::History;
use crate::analysis::biaxial::{
    A, A_N, A_T, AXIAL_STRAIN, COORDINATION, COORDINATION_NONRATTLER, SIN_PHI, SIN_PHI_SFF,
    UNBALANCED_FORCE, VOLUMETRIC_STRAIN, WALL_SIN_PHI,
};
use crate::analysis::record::{
    CONTACTS, KINETIC_ENERGY, TIME, WALL_CONTACTS, WALL_STRESS, broken_name,
};
use crate::protocol::{Protocol, Stage};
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

/// How a plot's values are laid along its vertical axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueAxis {
    /// As they are.
    Linear,
    /// On a logarithmic axis: the value's log₁₀ is what is drawn, and a value of 0 or less,
    /// which has none, is left out. For a quantity that falls by decades, such as the kinetic
    /// energy from a drop or a compaction to a quasi-static shear, which a linear axis shows
    /// as a spike and a flat line.
    Logarithmic,
}

impl ValueAxis {
    /// The coordinate a value is drawn at (`None`: it cannot be drawn on this axis).
    pub fn coordinate(self, value: f64) -> Option<f64> {
        match self {
            Self::Linear => Some(value),
            Self::Logarithmic => (value > 0.0).then(|| value.log10()),
        }
    }

    /// The value drawn at `coordinate`: the inverse of [`ValueAxis::coordinate`].
    pub fn value(self, coordinate: f64) -> f64 {
        match self {
            Self::Linear => coordinate,
            Self::Logarithmic => 10f64.powf(coordinate),
        }
    }

    /// The label of a mark at `coordinate` on this axis: the value it stands for, for a
    /// logarithmic axis written as a power of ten where it is one ("1e3", "1e-2") and with
    /// two significant digits elsewhere ("3.2e2").
    pub fn label(self, coordinate: f64) -> String {
        match self {
            Self::Linear => format!("{coordinate}"),
            Self::Logarithmic => {
                let decade = coordinate.round();
                if (coordinate - decade).abs() < 1e-6 {
                    format!("1e{decade}")
                } else {
                    format!("{:.1e}", self.value(coordinate))
                }
            }
        }
    }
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
    /// How the values shown are laid along the vertical axis.
    pub axis: ValueAxis,
    /// Shown in a new plot panel.
    pub shown_by_default: bool,
    /// A limit of the protocol drawn across the plot, if any.
    pub guide: Option<Guide>,
}

/// A limit of the protocol that a plot draws as a horizontal line across it, so that the
/// reader sees how far the values are from what the protocol waits for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guide {
    /// The unbalanced-force ratio that compaction and confinement must get below to end
    /// (`biaxial.unbalanced_force_limit`).
    UnbalancedForceLimit,
}

/// A guide as drawn: its legend label and its height, a coordinate on the plot's axis.
#[derive(Clone, Debug, PartialEq)]
pub struct GuideLine {
    /// Legend label, with the limit's value.
    pub label: String,
    /// Where it is drawn on the plot's vertical axis.
    pub coordinate: f64,
}

/// The plots, in order.
pub const PLOT_KINDS: [PlotKind; 9] = [
    PlotKind {
        id: "sin-phi",
        title: "sin φ",
        columns: Columns::Named(&[
            (SIN_PHI, "contacts"),
            (WALL_SIN_PHI, "walls"),
            (SIN_PHI_SFF, "stress–force–fabric"),
        ]),
        scale: 1.0,
        axis: ValueAxis::Linear,
        shown_by_default: true,
        guide: None,
    },
    PlotKind {
        id: "volumetric-strain",
        title: "ε_v (%)",
        columns: Columns::Named(&[(VOLUMETRIC_STRAIN, "ε_v")]),
        scale: 100.0,
        axis: ValueAxis::Linear,
        shown_by_default: true,
        guide: None,
    },
    PlotKind {
        id: "coordination",
        title: "coordination",
        columns: Columns::Named(&[
            (COORDINATION, "Z"),
            (COORDINATION_NONRATTLER, "Z without rattlers"),
        ]),
        scale: 1.0,
        axis: ValueAxis::Linear,
        shown_by_default: false,
        guide: None,
    },
    PlotKind {
        id: "anisotropy",
        title: "anisotropy",
        columns: Columns::Named(&[(A, "a"), (A_N, "a_n"), (A_T, "a_t")]),
        scale: 1.0,
        axis: ValueAxis::Linear,
        shown_by_default: false,
        guide: None,
    },
    PlotKind {
        id: "broken-bonds",
        title: "broken bonds",
        columns: Columns::OfEachMode,
        scale: 1.0,
        axis: ValueAxis::Linear,
        shown_by_default: false,
        guide: None,
    },
    PlotKind {
        id: "kinetic-energy",
        title: "kinetic energy (J, log scale)",
        columns: Columns::Named(&[(KINETIC_ENERGY, "E_k")]),
        scale: 1.0,
        axis: ValueAxis::Logarithmic,
        shown_by_default: true,
        guide: None,
    },
    PlotKind {
        id: "unbalanced-force",
        title: "unbalanced-force ratio (log scale)",
        columns: Columns::Named(&[(UNBALANCED_FORCE, "mean net / mean contact force")]),
        scale: 1.0,
        axis: ValueAxis::Logarithmic,
        shown_by_default: false,
        guide: Some(Guide::UnbalancedForceLimit),
    },
    PlotKind {
        id: "contacts",
        title: "contacts",
        columns: Columns::Named(&[(CONTACTS, "between bodies"), (WALL_CONTACTS, "walls")]),
        scale: 1.0,
        axis: ValueAxis::Linear,
        shown_by_default: false,
        guide: None,
    },
    PlotKind {
        id: "wall-stress",
        title: "wall stress (MPa)",
        columns: Columns::OfEachWall(WALL_STRESS),
        scale: 1e-6,
        axis: ValueAxis::Linear,
        shown_by_default: false,
        guide: None,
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
    /// Its guide line under `protocol` (`None`: the plot has no guide, or the protocol sets
    /// no such limit, or the limit cannot be drawn on the plot's axis).
    pub fn guide_line(&self, protocol: &Protocol) -> Option<GuideLine> {
        let limit = match self.guide? {
            Guide::UnbalancedForceLimit => protocol.biaxial()?.spec().unbalanced_force_limit,
        };
        Some(GuideLine {
            label: format!("limit {limit} to end a stage"),
            coordinate: self.axis.coordinate(limit * self.scale)?,
        })
    }

    /// The points (x, y) of its line of history column `column` over the rows from `first`
    /// on, as drawn (y on its [`ValueAxis`]): rows where either value is missing or not
    /// finite, or cannot be drawn on the axis, are left out.
    pub fn points(
        &self,
        history: &History,
        column: usize,
        (x, x_scale): Axis,
        first: usize,
    ) -> impl Iterator<Item = [f64; 2]> {
        let rows = &history.rows()[first.min(history.rows().len())..];
        rows.iter().filter_map(move |row| {
            let y = self.axis.coordinate(row.get(column)? * self.scale)?;
            let point = [row.get(x)? * x_scale, y];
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

/// A corner of a plot's frame, where its legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Corner {
    /// Top right: where a legend usually is.
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

/// The share of a plot's width and of its height a legend of a few lines covers in its
/// corner (about what it does in the panel and in an exported plot).
const LEGEND_EXTENT: [f64; 2] = [0.5, 0.35];

/// The corner of the plot of `points` (every line's) where the fewest of them fall within
/// [`LEGEND_EXTENT`] of the bounds of all of them, so that its legend hides the least of the
/// lines: sin φ rises from 0 to its peak and stays there, and a legend at the top right
/// would sit on it. On a tie, the first of [`Corner::UpperRight`], `LowerRight`, `UpperLeft`
/// (where the stages' names are), `LowerLeft`.
pub fn legend_corner(points: impl Iterator<Item = [f64; 2]> + Clone) -> Corner {
    let (low, high) = points.clone().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(low, high), p| {
            (
                [low[0].min(p[0]), low[1].min(p[1])],
                [high[0].max(p[0]), high[1].max(p[1])],
            )
        },
    );
    // Whether `p` is within reach of the high (or low) end of the bounds along `axis`.
    let near = |p: &[f64; 2], axis: usize, high_end: bool| {
        let reach = LEGEND_EXTENT[axis] * (high[axis] - low[axis]);
        if high_end {
            p[axis] >= high[axis] - reach
        } else {
            p[axis] <= low[axis] + reach
        }
    };
    // Each corner, in the order ties are settled, as (right, top).
    [
        (Corner::UpperRight, [true, true]),
        (Corner::LowerRight, [true, false]),
        (Corner::UpperLeft, [false, true]),
        (Corner::LowerLeft, [false, false]),
    ]
    .into_iter()
    .min_by_key(|&(_, [right, top])| {
        points
            .clone()
            .filter(|p| near(p, 0, right) && near(p, 1, top))
            .count()
    })
    .map_or(Corner::UpperRight, |(corner, _)| corner)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `f` at 101 points from x = 0 to 10.
    fn line(f: impl Fn(f64) -> f64) -> Vec<[f64; 2]> {
        (0..=100)
            .map(|k| {
                let x = 0.1 * f64::from(k);
                [x, f(x)]
            })
            .collect()
    }

    #[test]
    fn the_legend_goes_where_the_lines_are_not() {
        // sin φ in shear: a steep rise, then a plateau at the top.
        let rising = line(|x| 1.0 - (-x).exp());
        assert_eq!(legend_corner(rising.into_iter()), Corner::LowerRight);
        // A decay to 0 from the top left, as kinetic energy after a drop.
        let decaying = line(|x| (-x).exp());
        assert_eq!(legend_corner(decaying.into_iter()), Corner::UpperRight);
        // A line along the top and one along the bottom right leave the bottom left.
        let top = line(|_| 1.0);
        let bottom_right: Vec<[f64; 2]> =
            line(|_| 0.0).into_iter().filter(|p| p[0] > 5.0).collect();
        let both = top.into_iter().chain(bottom_right);
        assert_eq!(legend_corner(both), Corner::LowerLeft);
    }

    /// The kinetic energy is drawn at log₁₀ of its values, zero left out, and its axis's
    /// marks name the values they stand for; the other plots but the unbalanced-force ratio
    /// (which also falls by decades as a sample settles) draw their values as they are.
    #[test]
    fn the_kinetic_energy_is_plotted_on_a_logarithmic_axis() {
        let column = |name: &'static str| crate::analysis::column::ColumnInfo {
            name: name.into(),
            unit: "",
            doc: "".into(),
        };
        let mut history = History::new(vec![column(TIME), column(KINETIC_ENERGY)]);
        for (t, energy) in [(0.0, 0.0), (1.0, 2.5e4), (2.0, 1e-3), (3.0, -1.0)] {
            history.push(vec![t, energy], None);
        }
        let kind = PLOT_KINDS
            .iter()
            .find(|kind| kind.id == "kinetic-energy")
            .expect("a kinetic energy plot");
        let [(_, points)] = &kind.lines(&history, (0, 1.0))[..] else {
            panic!("one line");
        };
        assert_eq!(
            points.len(),
            2,
            "0 J and a negative value have no logarithm"
        );
        assert!((points[0][1] - 2.5e4_f64.log10()).abs() < 1e-12);
        assert_eq!(points[1], [2.0, -3.0]);
        let axis = ValueAxis::Logarithmic;
        assert_eq!(axis.label(3.0), "1e3");
        assert_eq!(axis.label(-2.0), "1e-2");
        assert_eq!(axis.label(2.5), "3.2e2");
        let logarithmic: Vec<&str> = PLOT_KINDS
            .iter()
            .filter(|k| k.axis == ValueAxis::Logarithmic)
            .map(|k| k.id)
            .collect();
        assert_eq!(logarithmic, ["kinetic-energy", "unbalanced-force"]);
    }

    #[test]
    fn a_plot_with_no_or_even_points_has_its_legend_at_the_top_right() {
        assert_eq!(legend_corner([].into_iter()), Corner::UpperRight);
        let flat = line(|_| 2.0);
        assert_eq!(legend_corner(flat.into_iter()), Corner::UpperRight, "a tie");
    }
}
