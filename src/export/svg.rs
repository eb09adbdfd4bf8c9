//! SVG line plots (with plotters; features `cli` and `gui`): the plots of `crumble
//! compare-paper`, `run --plots` and the sweeps, and the history plots of the viewer's Export
//! menu ([`history_plots`], the plot panel's plots of [`crate::draw::plot`]).

use std::path::Path;

use plotters::prelude::*;

use crate::analysis::History;
use crate::draw::plot::{
    Abscissa, Corner, GuideLine, PLOT_KINDS, StageBand, ValueAxis, abscissa_of, extend_stage_bands,
    legend_corner, stage_colour,
};
use crate::protocol::Protocol;

/// The width of a character of a stage's name, pixels (at most, for the 12-pixel font).
const STAGE_LABEL_CHAR_PX: i32 = 7;

/// One line of a plot: its legend label and its points (x, y).
pub type Series = (String, Vec<(f64, f64)>);

/// Writes an SVG line plot of `series` to `path` ([`line_plot_svg`] on a linear axis, with no
/// stages and the legend at the middle of the right side).
pub fn line_plot(path: &Path, title: &str, x_label: &str, series: &[Series]) -> Result<(), String> {
    let svg = line_plot_svg(
        (title, x_label),
        series,
        (ValueAxis::Linear, None),
        &[],
        SeriesLabelPosition::MiddleRight,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    super::write_file(path, svg)
}

/// An SVG line plot of `series`, 720 × 440 pixels: x from 0 to the largest x, y over the
/// values' range and the guide's with 5 % padding (the series' y are coordinates on `y_axis`,
/// its marks labelled by the values they stand for), one colour a line, the `guide` dashed
/// across the plot, a legend at `legend`, and each band of `stages` shaded in its stage's
/// colour and named at its top left where it is wide enough.
pub fn line_plot_svg(
    (title, x_label): (&str, &str),
    series: &[Series],
    (y_axis, guide): (ValueAxis, Option<&GuideLine>),
    stages: &[StageBand],
    legend: SeriesLabelPosition,
) -> Result<String, String> {
    let error = |e: &dyn std::fmt::Display| format!("{title}: {e}");
    let points = series.iter().flat_map(|(_, s)| s.iter());
    let (x_max, mut y_min, mut y_max) = points.fold(
        (0.0_f64, f64::INFINITY, f64::NEG_INFINITY),
        |(x, lo, hi), p| (x.max(p.0), lo.min(p.1), hi.max(p.1)),
    );
    if let Some(guide) = guide {
        (y_min, y_max) = (y_min.min(guide.coordinate), y_max.max(guide.coordinate));
    }
    if !y_min.is_finite() {
        (y_min, y_max) = (0.0, 1.0);
    }
    let pad = 0.05 * (y_max - y_min).max(1e-9);
    let (y_low, y_high) = (y_min - pad, y_max + pad);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| error(&e))?;
        let mut chart = framed(&root, title)
            .build_cartesian_2d(0.0..x_max.max(1e-6), y_low..y_high)
            .map_err(|e| error(&e))?;
        let y_label = |coordinate: &f64| y_axis.label(*coordinate);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(x_label);
        // A linear axis keeps plotters' own labels.
        if y_axis == ValueAxis::Logarithmic {
            mesh.y_label_formatter(&y_label);
        }
        mesh.draw().map_err(|e| error(&e))?;
        for band in stages {
            let colour = stage_colour(band.stage);
            let colour = RGBColor(colour.r, colour.g, colour.b);
            let corners = [(band.start, y_low), (band.end, y_high)];
            chart
                .draw_series([Rectangle::new(corners, colour.mix(0.15).filled())])
                .map_err(|e| error(&e))?;
            // Named where the band is wide enough for its name, as in the viewer.
            let name = band.stage.name();
            let width = chart.backend_coord(&corners[1]).0 - chart.backend_coord(&corners[0]).0;
            if width >= STAGE_LABEL_CHAR_PX * name.chars().count() as i32 + 8 {
                let font = ("sans-serif", 12).into_font().color(&colour);
                chart
                    .draw_series([
                        EmptyElement::at((band.start, y_high)) + Text::new(name, (4, 4), font)
                    ])
                    .map_err(|e| error(&e))?;
            }
        }
        if let Some(guide) = guide {
            let ends = [(0.0, guide.coordinate), (x_max.max(1e-6), guide.coordinate)];
            let style = BLACK.mix(0.7).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(ends, 6, 4, style))
                .map_err(|e| error(&e))?
                .label(guide.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        let colours = [RED, BLUE, MAGENTA, CYAN];
        for (k, (label, data)) in series.iter().enumerate() {
            let colour = colours[k % colours.len()];
            chart
                .draw_series(LineSeries::new(
                    data.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| error(&e))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(legend)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| error(&e))?;
        root.present().map_err(|e| error(&e))?;
    }
    Ok(svg)
}

/// The plot panel's plots of `history` that it has columns for, against `preferred` (time
/// when the history has no such column), with the biaxial test's stages shaded, the guides
/// that `protocol` sets drawn across them, and the legend in the corner it hides least of
/// (as in the panel): each plot's id ([`crate::draw::plot::PlotKind::id`]) and SVG. None
/// when the history has no time column.
pub fn history_plots(
    history: &History,
    protocol: &Protocol,
    preferred: Abscissa,
) -> Result<Vec<(&'static str, String)>, String> {
    let Some((abscissa, axis)) = abscissa_of(history, preferred) else {
        return Ok(Vec::new());
    };
    let mut stages = Vec::new();
    extend_stage_bands(&mut stages, history, axis, 0);
    PLOT_KINDS
        .iter()
        .filter_map(|kind| {
            let lines = kind.lines(history, axis);
            if lines.is_empty() {
                return None;
            }
            let series: Vec<Series> = lines
                .into_iter()
                .map(|(label, points)| (label, points.into_iter().map(|[x, y]| (x, y)).collect()))
                .collect();
            let points = series.iter().flat_map(|(_, line)| line.iter());
            let legend = match legend_corner(points.map(|&(x, y)| [x, y])) {
                Corner::UpperRight => SeriesLabelPosition::UpperRight,
                Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
                Corner::LowerRight => SeriesLabelPosition::LowerRight,
                Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            };
            let guide = kind.guide_line(protocol);
            Some(
                line_plot_svg(
                    (kind.title, abscissa.label()),
                    &series,
                    (kind.axis, guide.as_ref()),
                    &stages,
                    legend,
                )
                .map(|svg| (kind.id, svg)),
            )
        })
        .collect()
}

/// One labelled point of a scatter plot: (label, x, y).
pub type Point = (String, f64, f64);

/// Writes an SVG scatter plot of `points` to `path`, 720 × 440 pixels, x on a log axis (it
/// must be positive), each point marked and labelled: a Pareto plot of error against cost.
pub fn scatter_plot(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    points: &[Point],
) -> Result<(), String> {
    let error = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let (x_min, x_max, y_max) = points
        .iter()
        .fold((f64::INFINITY, 0.0_f64, 0.0_f64), |(lo, hi, top), p| {
            (lo.min(p.1), hi.max(p.1), top.max(p.2))
        });
    let (x_min, x_max) = if x_min.is_finite() && x_min > 0.0 {
        (0.8 * x_min, 1.25 * x_max)
    } else {
        (0.1, 10.0)
    };
    let root = SVGBackend::new(path, (720, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| error(&e))?;
    let mut chart = framed(&root, title)
        .build_cartesian_2d((x_min..x_max).log_scale(), 0.0..(1.1 * y_max).max(1e-6))
        .map_err(|e| error(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| error(&e))?;
    chart
        .draw_series(points.iter().map(|(label, x, y)| {
            EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 4, BLUE.filled())
                + Text::new(label.clone(), (6, -12), ("sans-serif", 11))
        }))
        .map_err(|e| error(&e))?;
    root.present().map_err(|e| error(&e))
}

/// The chart frame of every plot here: the title above, margins and room for the axis labels.
fn framed<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56);
    builder
}
