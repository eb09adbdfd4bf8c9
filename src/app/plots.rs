//! Live plots of the history (docs/ARCHITECTURE.md, "Measurements"): for a biaxial test sin φ (from the contacts, the
//! walls and the stress–force–fabric relation), ε_v, the coordination number, the
//! anisotropies and the broken bonds by mode against the axial strain ε_a, with the test's
//! stages shaded; for other scenes whatever the history holds (kinetic energy, contacts,
//! wall stresses, broken bonds) against time. For a scene with bonds, also the gradation
//! curves ([`super::gradation_plot`]).
//!
//! A plot is offered only when the history has at least one of its columns, and a missing
//! column is left out. Series are built only for the plots shown, and kept: a frame with no
//! new history rows copies nothing (the lines borrow the kept points), and new rows are
//! appended to them.

use egui_plot::{
    HLine, HoverPosition, Legend, Line, LineStyle, Plot, PlotPoint, PlotTransform, Span,
};

use super::canvas::colour32;
use super::command::Command;
use super::gradation_plot::{self, GradationPlot};
use super::panel::{Dock, Panel, View};
use crate::analysis::History;
use crate::draw::plot::{
    Abscissa, Axis, Corner, PLOT_KINDS, PlotKind, StageBand, ValueAxis, abscissa_of,
    extend_stage_bands, legend_corner, stage_colour,
};
use crate::protocol::Stage;

/// Space between a stage's label and its band's edges, points.
const STAGE_LABEL_PADDING: f32 = 4.0;

/// A plot narrower than this, points, writes its legend in the small text style: at four
/// plots across a 1280-point window a legend in the body style covered the plot's axis
/// labels.
const NARROW_PLOT_WIDTH: f32 = 320.0;

/// The points of one plot's lines, built from the first `rows` history rows.
#[derive(Clone, Debug, Default)]
struct PlotSeries {
    rows: usize,
    /// One line per column found: its label and points.
    lines: Vec<(String, Vec<PlotPoint>)>,
    /// Where the legend hides the least of the lines.
    legend: Corner,
}

/// Which history the kept series were built from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SeriesKey {
    /// The run ([`View::run`]).
    run: u64,
    abscissa: Abscissa,
}

/// The kept series of every plot (`None` until first shown) and the stage bands.
#[derive(Clone, Debug)]
struct SeriesCache {
    key: SeriesKey,
    /// History rows folded into `stages`.
    stage_rows: usize,
    stages: Vec<StageBand>,
    plots: [Option<PlotSeries>; PLOT_KINDS.len()],
}

impl SeriesCache {
    fn new(key: SeriesKey) -> Self {
        Self {
            key,
            stage_rows: 0,
            stages: Vec::new(),
            plots: Default::default(),
        }
    }
}

/// The plot panel: which plots are shown, the horizontal axis, and the series kept.
#[derive(Clone, Debug)]
pub struct PlotPanel {
    /// Whether each plot is shown.
    shown: [bool; PLOT_KINDS.len()],
    /// The preferred horizontal axis (time when the history has no axial strain).
    pub abscissa: Abscissa,
    cache: Option<SeriesCache>,
    /// Whether the gradation plot is shown (when offered), and the plot.
    gradation_shown: bool,
    gradation: GradationPlot,
}

impl Default for PlotPanel {
    /// sin φ, ε_v and the kinetic energy against ε_a; nothing built yet.
    fn default() -> Self {
        Self {
            shown: PLOT_KINDS.map(|kind| kind.shown_by_default),
            abscissa: Abscissa::default(),
            cache: None,
            gradation_shown: false,
            gradation: GradationPlot::default(),
        }
    }
}

/// Appends to `series` the points of the history rows it has not seen.
fn extend_series(series: &mut PlotSeries, kind: &PlotKind, history: &History, x: Axis) {
    let columns = kind.columns.find(history);
    if series.lines.len() != columns.len() {
        series.rows = 0;
        series.lines = columns
            .iter()
            .map(|(_, label)| (label.clone(), Vec::new()))
            .collect();
    }
    for ((column, _), (_, points)) in columns.iter().zip(&mut series.lines) {
        points.extend(
            kind.points(history, *column, x, series.rows)
                .map(PlotPoint::from),
        );
    }
    series.rows = history.rows().len();
    let points = series.lines.iter().flat_map(|(_, points)| points.iter());
    series.legend = legend_corner(points.map(|p| [p.x, p.y]));
}

/// A plot's legend in `corner`, in the small text style when the plot `ui` lays out is
/// narrower than [`NARROW_PLOT_WIDTH`].
pub(super) fn legend_in(ui: &egui::Ui, corner: Corner) -> Legend {
    let text = if ui.available_width() < NARROW_PLOT_WIDTH {
        egui::TextStyle::Small
    } else {
        egui::TextStyle::Body
    };
    Legend::default()
        .text_style(text)
        .position(egui_corner(corner))
}

/// egui_plot's name of `corner`.
fn egui_corner(corner: Corner) -> egui_plot::Corner {
    match corner {
        Corner::UpperRight => egui_plot::Corner::RightTop,
        Corner::UpperLeft => egui_plot::Corner::LeftTop,
        Corner::LowerRight => egui_plot::Corner::RightBottom,
        Corner::LowerLeft => egui_plot::Corner::LeftBottom,
    }
}

/// Folds the stages of the history rows from `cache.stage_rows` on into its bands.
fn extend_stages(cache: &mut SeriesCache, history: &History, x: Axis) {
    extend_stage_bands(&mut cache.stages, history, x, cache.stage_rows);
    cache.stage_rows = history.rows().len();
}

/// What the pointer over a plot on `axis` shows: the nearest line's name, and x and the
/// value y stands for (on a logarithmic axis, not its logarithm).
fn hover_label(axis: ValueAxis, position: &HoverPosition<'_>) -> String {
    let (name, point) = match position {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (*plot_name, position),
        HoverPosition::Elsewhere { position } => ("", position),
    };
    let coordinates = format!("x = {:.3}\ny = {:.3e}", point.x, axis.value(point.y));
    if name.is_empty() {
        coordinates
    } else {
        format!("{name}\n{coordinates}")
    }
}

/// The colour of a stage's band on screen.
fn band_colour(stage: Stage) -> egui::Color32 {
    colour32(stage_colour(stage))
}

/// Writes each stage's name at the top left of its band, where the band is wide enough on
/// screen. (Painted over the plot, so that the labels do not widen its bounds.)
fn label_stages(ui: &egui::Ui, transform: &PlotTransform, stages: &[StageBand]) {
    let frame = *transform.frame();
    let font = egui::TextStyle::Small.resolve(ui.style());
    let colour = ui.visuals().weak_text_color();
    for band in stages {
        let left = transform
            .position_from_point_x(band.start)
            .max(frame.left());
        let right = transform.position_from_point_x(band.end).min(frame.right());
        let galley =
            ui.painter()
                .layout_no_wrap(band.stage.name().to_owned(), font.clone(), colour);
        if right - left >= galley.size().x + 2.0 * STAGE_LABEL_PADDING {
            let corner = egui::pos2(left, frame.top()) + egui::Vec2::splat(STAGE_LABEL_PADDING);
            ui.painter().galley(corner, galley, colour);
        }
    }
}

impl Panel for PlotPanel {
    fn title(&self) -> &'static str {
        "Plots"
    }

    fn dock(&self) -> Dock {
        Dock::Bottom
    }

    /// Draws the plot choice and the plots shown, side by side with their x axes linked.
    fn progress(&self) -> Option<u64> {
        self.cache.as_ref().map(|cache| cache.stage_rows as u64)
    }

    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, commands: &mut Vec<Command>) {
        let history = &view.simulation.history;
        let offered: Vec<bool> = PLOT_KINDS
            .iter()
            .map(|kind| !kind.columns.find(history).is_empty())
            .collect();
        let used = abscissa_of(history, self.abscissa);
        let gradation_offered = GradationPlot::offered(view.simulation);
        ui.horizontal_wrapped(|ui| {
            ui.strong("Plots");
            for ((kind, shown), &offered) in PLOT_KINDS.iter().zip(&mut self.shown).zip(&offered) {
                if offered {
                    ui.checkbox(shown, kind.title);
                }
            }
            if gradation_offered {
                ui.checkbox(&mut self.gradation_shown, gradation_plot::TITLE);
            }
            ui.separator();
            if history.position(Abscissa::AxialStrain.column().0).is_some() {
                ui.label("x:");
                for abscissa in [Abscissa::AxialStrain, Abscissa::Time] {
                    let chosen = ui
                        .selectable_value(&mut self.abscissa, abscissa, abscissa.label())
                        .on_hover_text(
                            "ε_a is 0 until shear starts: until then the plots are against \
                             time",
                        );
                    if chosen.changed() {
                        commands.push(Command::SetPlotAbscissa(self.abscissa));
                    }
                }
            }
            if history.stage(0).is_some() {
                ui.separator();
                for stage in [Stage::Compaction, Stage::Confinement, Stage::Shear] {
                    ui.colored_label(band_colour(stage), stage.name());
                }
            }
        });
        let Some((abscissa, x)) = used else {
            ui.label("this history has no time column to plot against");
            return;
        };
        let visible: Vec<usize> = (0..PLOT_KINDS.len())
            .filter(|&k| self.shown[k] && offered[k])
            .collect();
        let gradation_visible = gradation_offered && self.gradation_shown;
        if visible.is_empty() && !gradation_visible {
            ui.label("choose a plot above");
            return;
        }
        let link = ui.make_persistent_id("plots x");
        let gradation = &mut self.gradation;
        let cache = Self::series(&mut self.cache, view, abscissa, x, &visible);
        let state = (view.run, view.simulation.world.step_count());
        ui.columns(visible.len() + usize::from(gradation_visible), |columns| {
            if gradation_visible {
                let last = columns.last_mut().expect("a column for the gradation");
                gradation.show(last, view.simulation, state);
            }
            for (ui, &k) in columns.iter_mut().zip(&visible) {
                let kind = &PLOT_KINDS[k];
                ui.label(kind.title);
                let series = cache.plots[k].as_ref();
                let guide = kind.guide_line(&view.simulation.protocol);
                let mut plot = Plot::new(("plot", k))
                    .link_axis(link, [true, false])
                    .link_cursor(link, [true, false])
                    .x_axis_label(abscissa.label());
                // A single line needs no legend: the plot's title names it.
                let named = series.map_or(0, |s| s.lines.len()) + usize::from(guide.is_some());
                if named > 1 {
                    plot = plot.legend(legend_in(
                        ui,
                        series.map_or(Corner::default(), |s| s.legend),
                    ));
                }
                if kind.axis == ValueAxis::Logarithmic {
                    plot = plot
                        .y_axis_formatter(|mark, _| kind.axis.label(mark.value))
                        .label_formatter(|position| Some(hover_label(kind.axis, position)));
                }
                let guide_colour = ui.visuals().text_color().gamma_multiply(0.7);
                let response = plot.show(ui, |plot| {
                    for band in &cache.stages {
                        // Unnamed, so that the legend lists only the lines; labelled
                        // below.
                        plot.span(
                            Span::new("", band.start..=band.end)
                                .fill(band_colour(band.stage).gamma_multiply(0.12))
                                .border(egui::Stroke::new(1.0, band_colour(band.stage))),
                        );
                    }
                    if let Some(guide) = guide {
                        plot.hline(
                            HLine::new(guide.label, guide.coordinate)
                                .color(guide_colour)
                                .style(LineStyle::dashed_dense()),
                        );
                    }
                    for (label, points) in series.map_or(&[][..], |s| &s.lines) {
                        plot.line(Line::new(label.as_str(), points.as_slice()));
                    }
                });
                label_stages(ui, &response.transform, &cache.stages);
            }
        });
    }
}

impl PlotPanel {
    /// The kept series brought up to date for the `visible` plots: rebuilt after a new
    /// scene or horizontal axis, extended by the new rows otherwise, untouched when there
    /// are none.
    fn series<'a>(
        kept: &'a mut Option<SeriesCache>,
        view: &View<'_>,
        abscissa: Abscissa,
        x: Axis,
        visible: &[usize],
    ) -> &'a SeriesCache {
        let history = &view.simulation.history;
        let key = SeriesKey {
            run: view.run,
            abscissa,
        };
        let rows = history.rows().len();
        // A new scene or axis, or a history that has shrunk (a reset): start again.
        if kept
            .as_ref()
            .is_none_or(|cache| cache.key != key || cache.stage_rows > rows)
        {
            *kept = Some(SeriesCache::new(key));
        }
        let cache = kept.as_mut().expect("the cache was set above");
        if cache.stage_rows != rows {
            extend_stages(cache, history, x);
        }
        for &k in visible {
            let series = cache.plots[k].get_or_insert_with(PlotSeries::default);
            if series.rows > rows {
                *series = PlotSeries::default();
            }
            if series.rows != rows {
                extend_series(series, &PLOT_KINDS[k], history, x);
            }
        }
        cache
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::biaxial::{self, AXIAL_STRAIN};
    use crate::analysis::column::{ColumnInfo, infos};
    use crate::analysis::record::{KINETIC_ENERGY, STEP, TIME};
    use crate::app::panel::testing;
    use crate::app::session::Session;
    use crate::simulation::Simulation;

    /// Draws the panel once on `simulation` (run 0 of the default scene), as a frame of the
    /// viewer would.
    fn draw(panel: &mut PlotPanel, simulation: &Simulation) {
        let session = Session::default_scene();
        testing::draw(panel, &testing::view(&session, simulation, 0));
    }

    /// A simulation of `preset` at step 0.
    fn simulation_of(preset: &str) -> Simulation {
        Simulation::new(&Session::from_preset(preset).unwrap().scene)
    }

    /// The kept points of plot `title`'s line `label`.
    fn points<'a>(panel: &'a PlotPanel, title: &str, label: &str) -> &'a [PlotPoint] {
        let k = PLOT_KINDS
            .iter()
            .position(|kind| kind.title == title)
            .unwrap();
        let series = panel.cache.as_ref().unwrap().plots[k].as_ref().unwrap();
        let (_, points) = series.lines.iter().find(|(l, _)| l == label).unwrap();
        points
    }

    /// An empty biaxial history: the columns of the biaxial table.
    fn empty_biaxial_history() -> History {
        History::new(infos(&biaxial::columns()))
    }

    /// A history with columns of these names (no units or meanings).
    fn history_of(names: &[&'static str]) -> History {
        History::new(
            names
                .iter()
                .map(|&name| ColumnInfo {
                    name: name.into(),
                    unit: "",
                    doc: "".into(),
                })
                .collect(),
        )
    }

    /// A biaxial history of `rows` rows where every value is `value` but the step, time and
    /// axial strain, which grow with the row.
    fn biaxial_history(rows: usize, value: f64) -> History {
        let mut history = empty_biaxial_history();
        for index in 0..rows {
            history.push(biaxial_row(&history, index, value), Some(Stage::Shear));
        }
        history
    }

    fn biaxial_row(history: &History, index: usize, value: f64) -> Vec<f64> {
        history
            .columns()
            .iter()
            .map(|column| match column.name.as_ref() {
                STEP | TIME => index as f64,
                AXIAL_STRAIN => 0.01 * index as f64,
                _ => value,
            })
            .collect()
    }

    #[test]
    fn plot_series_are_kept_while_no_rows_are_added() {
        let mut simulation = simulation_of("paper-b-small");
        simulation.history = biaxial_history(5, 0.25);
        let mut panel = PlotPanel::default();
        draw(&mut panel, &simulation);
        let first = points(&panel, "sin φ", "contacts").to_vec();
        assert_eq!(first.len(), 5);
        assert_eq!(first[4], PlotPoint::new(4.0, 0.25), "x is ε_a in %");

        // Other values, as many rows: the kept series are not rebuilt.
        simulation.history = biaxial_history(5, 0.5);
        draw(&mut panel, &simulation);
        assert_eq!(points(&panel, "sin φ", "contacts"), first.as_slice());

        // A new row is appended to them.
        let row = biaxial_row(&simulation.history, 5, 0.75);
        simulation.history.push(row, Some(Stage::Shear));
        draw(&mut panel, &simulation);
        let extended = points(&panel, "sin φ", "contacts");
        assert_eq!(&extended[..5], first.as_slice());
        assert_eq!(extended[5], PlotPoint::new(5.0, 0.75));

        // Another run (a reset, a new scene): rebuilt from its own history.
        simulation.history = biaxial_history(5, 0.5);
        let session = Session::default_scene();
        testing::draw(&mut panel, &testing::view(&session, &simulation, 1));
        let rebuilt = points(&panel, "sin φ", "contacts");
        assert_eq!(rebuilt.len(), 5);
        assert_eq!(rebuilt[4], PlotPoint::new(4.0, 0.5));
    }

    #[test]
    fn plots_against_a_strain_that_has_not_moved_are_against_time() {
        // ε_a stays 0 until shear starts: against it, every point would be at x = 0.
        let mut simulation = simulation_of("paper-b-small");
        simulation.history = biaxial_history(1, 0.25);
        let mut panel = PlotPanel::default();
        assert_eq!(panel.abscissa, Abscissa::AxialStrain);
        draw(&mut panel, &simulation);
        let used = |panel: &PlotPanel| panel.cache.as_ref().unwrap().key.abscissa;
        assert_eq!(used(&panel), Abscissa::Time);
        // Once ε_a has moved, the plots are against it.
        let row = biaxial_row(&simulation.history, 1, 0.5);
        simulation.history.push(row, Some(Stage::Shear));
        draw(&mut panel, &simulation);
        assert_eq!(used(&panel), Abscissa::AxialStrain);
    }

    #[test]
    fn plot_series_are_built_only_for_plots_shown() {
        let simulation = simulation_of("paper-b-small");
        let mut panel = PlotPanel::default();
        draw(&mut panel, &simulation);
        let cache = panel.cache.as_ref().unwrap();
        for (kind, series) in PLOT_KINDS.iter().zip(&cache.plots) {
            assert_eq!(series.is_some(), kind.shown_by_default, "{}", kind.title);
        }
    }

    #[test]
    fn plot_stages_are_bands_along_the_axis() {
        let mut simulation = simulation_of("paper-b-small");
        let mut history = empty_biaxial_history();
        for (index, stage) in [Stage::Compaction, Stage::Compaction, Stage::Confinement]
            .into_iter()
            .chain([Stage::Shear; 3])
            .enumerate()
        {
            let row = biaxial_row(&history, index, 0.0);
            history.push(row, Some(stage));
        }
        simulation.history = history;
        let mut panel = PlotPanel {
            abscissa: Abscissa::Time,
            ..PlotPanel::default()
        };
        draw(&mut panel, &simulation);
        let band = |stage, start, end| StageBand { stage, start, end };
        assert_eq!(
            panel.cache.as_ref().unwrap().stages,
            [
                band(Stage::Compaction, 0.0, 1.0),
                band(Stage::Confinement, 2.0, 2.0),
                band(Stage::Shear, 3.0, 5.0),
            ]
        );
    }

    #[test]
    fn plotting_a_history_without_biaxial_columns_plots_against_time() {
        let mut simulation = simulation_of("collision");
        for _ in 0..3 {
            simulation.record();
        }
        let mut panel = PlotPanel::default();
        draw(&mut panel, &simulation);
        let energy = points(&panel, "kinetic energy (J, log scale)", "E_k");
        assert_eq!(energy.len(), 4);
        let time = simulation.history.column(TIME).unwrap();
        assert_eq!(energy[3].x, time[3]);
        // Plots of missing columns are neither offered nor built.
        let cache = panel.cache.as_ref().unwrap();
        assert!(cache.plots[0].is_none(), "no sin φ without a biaxial test");
        assert!(cache.stages.is_empty());
    }

    #[test]
    fn plotting_odd_histories_does_not_panic() {
        let mut simulation = simulation_of("collision");
        let mut panel = PlotPanel {
            shown: [true; PLOT_KINDS.len()],
            ..PlotPanel::default()
        };
        for history in [
            History::default(),
            history_of(&[TIME]),
            history_of(&[KINETIC_ENERGY]),
            {
                let mut history = history_of(&[TIME, KINETIC_ENERGY]);
                history.push(vec![0.0, f64::NAN], None);
                history.push(vec![1.0, 2.0], Some(Stage::Done));
                history
            },
        ] {
            simulation.history = history;
            draw(&mut panel, &simulation);
        }
        assert_eq!(
            points(&panel, "kinetic energy (J, log scale)", "E_k").len(),
            1
        );
    }
}
