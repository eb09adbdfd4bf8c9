//! Gathers a sweep's results: every run's `summary.json` into `sweep.csv` (one row a run, the
//! swept values first), plots of peak sin φ and of the share of broken bonds against each
//! numeric swept value (one line per scene and combination of the other values; a run
//! stopped early, whose figures are those of its stop, is in the table but not in the plots),
//! and a Markdown table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::plan::{Plan, PlannedRun};
use crate::export::summary::INTERRUPTED;
use crate::export::svg::{Series, line_plot};
use crate::export::{create_folder, write_file};

/// Reads one figure from a run's summary (`None` where it has none).
type ReadFigure = fn(&Value) -> Option<f64>;

/// The summary figures a sweep tabulates: column name and how to read it from a summary.
const FIGURES: [(&str, ReadFigure); 11] = [
    ("steps", |s| s["steps"].as_f64()),
    ("wall_clock_seconds", |s| s["wall_clock_seconds"].as_f64()),
    ("peak_sin_phi", |s| s["peak_sin_phi"].as_f64()),
    ("axial_strain_at_peak", |s| {
        s["axial_strain_at_peak"].as_f64()
    }),
    ("final_volumetric_strain", |s| {
        s["final"]["volumetric_strain"].as_f64()
    }),
    ("final_coordination", |s| {
        s["final"]["coordination"].as_f64()
    }),
    ("bonds", |s| s["bonds"].as_f64()),
    ("broken_share", |s| {
        let bonds = s["bonds"].as_f64()?;
        (bonds > 0.0).then(|| s["bonds_broken"].as_f64().unwrap_or(0.0) / bonds)
    }),
    ("broken_tension", |s| broken(s, "tension")),
    ("broken_shear", |s| broken(s, "shear")),
    ("broken_compression", |s| broken(s, "compression")),
];

/// The plotted figures: column and axis label.
const PLOTTED: [(&str, &str); 2] = [
    ("peak_sin_phi", "peak sin φ"),
    ("broken_share", "broken bonds / all bonds at the end"),
];

/// Bonds broken in `mode` over all stages, if the summary has the breaks by stage.
fn broken(summary: &Value, mode: &str) -> Option<f64> {
    let stages = summary["breaks"][mode].as_object()?;
    Some(stages.values().filter_map(Value::as_f64).sum())
}

/// One run's row: the run and its summary (if it has finished).
struct Row<'a> {
    run: &'a PlannedRun,
    summary: Option<Value>,
}

impl Row<'_> {
    fn figure(&self, name: &str) -> Option<f64> {
        let (_, read) = FIGURES.iter().find(|(n, _)| *n == name)?;
        self.summary.as_ref().and_then(read)
    }

    fn state_hash(&self) -> &str {
        self.summary
            .as_ref()
            .and_then(|s| s["state_hash"].as_str())
            .unwrap_or("")
    }

    /// Whether the run was stopped early (Ctrl-C, SIGTERM) and is still to be gone on with.
    fn interrupted(&self) -> bool {
        self.stopped() == INTERRUPTED
    }

    fn stopped(&self) -> &str {
        self.summary
            .as_ref()
            .and_then(|s| s["stopped"].as_str())
            .unwrap_or("not run")
    }
}

/// Writes `out/sweep.csv`, `out/plots/` and (with `report`, whose folder the caller has made:
/// [`crate::export::make_room_for`]) a Markdown report whose plots go into the folder of the
/// report's name.
pub fn collect(plan: &Plan, out: &Path, report: Option<&Path>) -> Result<(), String> {
    let rows: Vec<Row> = plan
        .runs
        .iter()
        .map(|run| Row {
            run,
            summary: super::summary_of(out, run),
        })
        .collect();
    let csv_path = out.join("sweep.csv");
    write_file(&csv_path, csv(plan, &rows))?;
    let collected = rows.iter().filter(|r| r.summary.is_some()).count();
    let interrupted = rows.iter().filter(|r| r.interrupted()).count();
    eprintln!(
        "collected {collected} of {} runs into {}{}",
        rows.len(),
        csv_path.display(),
        if interrupted == 0 {
            String::new()
        } else {
            format!(
                "; {interrupted} of them stopped early (\"{INTERRUPTED}\" in the stopped column, \
                 left out of the plots): run the sweep again, or submit its job array again, \
                 to finish them"
            )
        }
    );
    let plot_dir = report.map_or_else(|| out.join("plots"), |r| r.with_extension(""));
    let plots = plot(plan, &rows, &plot_dir)?;
    if let Some(path) = report {
        write_report(plan, &rows, path, &plots)?;
    }
    Ok(())
}

/// The CSV: scene, swept values, how the run stopped, then the figures (empty where missing).
fn csv(plan: &Plan, rows: &[Row]) -> String {
    let mut text = String::from("scene");
    for key in &plan.keys {
        let _ = write!(text, ",{key}");
    }
    text.push_str(",stopped,state_hash");
    for (name, _) in FIGURES {
        let _ = write!(text, ",{name}");
    }
    text.push('\n');
    for row in rows {
        text.push_str(&row.run.scene);
        for (_, value) in &row.run.swept {
            let _ = write!(text, ",{}", value.trim_matches('"'));
        }
        let _ = write!(text, ",{},{}", row.stopped(), row.state_hash());
        for (name, _) in FIGURES {
            let _ = write!(
                text,
                ",{}",
                row.figure(name).map_or(String::new(), |v| format!("{v}"))
            );
        }
        text.push('\n');
    }
    text
}

/// The swept keys whose every value is a number (the axes a plot can have).
fn numeric_axes(plan: &Plan, rows: &[Row]) -> Vec<usize> {
    (0..plan.keys.len())
        .filter(|&axis| {
            rows.iter()
                .all(|r| r.run.swept[axis].1.parse::<f64>().is_ok())
        })
        .collect()
}

/// `figure` against the value of swept key `axis`: one line per scene and combination of
/// the other swept values, sorted by x; runs without the figure, and runs stopped early, are
/// left out.
fn series_of(rows: &[Row], axis: usize, figure: &str) -> Vec<Series> {
    let mut series: Vec<Series> = Vec::new();
    for row in rows.iter().filter(|row| !row.interrupted()) {
        let Some(y) = row.figure(figure) else {
            continue;
        };
        let x: f64 = row.run.swept[axis].1.parse().unwrap_or(0.0);
        let others = row
            .run
            .swept
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != axis)
            .map(|(_, (k, v))| format!("{k}={v}"));
        let name = std::iter::once(row.run.scene.clone())
            .chain(others)
            .collect::<Vec<_>>()
            .join(", ");
        match series.iter_mut().find(|(n, _)| *n == name) {
            Some((_, points)) => points.push((x, y)),
            None => series.push((name, vec![(x, y)])),
        }
    }
    for (_, points) in &mut series {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    series
}

/// One plot per numeric swept key and plotted figure; returns the files written.
fn plot(plan: &Plan, rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for axis in numeric_axes(plan, rows) {
        let key = &plan.keys[axis];
        for (figure, label) in PLOTTED {
            let series = series_of(rows, axis, figure);
            if series.is_empty() {
                continue;
            }
            create_folder(dir)?;
            let path = dir.join(format!("{figure}-vs-{key}.svg"));
            line_plot(&path, &format!("{label} against {key}"), key, &series)?;
            files.push(path);
        }
    }
    Ok(files)
}

/// One sentence per line of each plot: how the figure goes as the swept value grows (rises,
/// falls or neither throughout), with its first and last values.
fn trends(plan: &Plan, rows: &[Row]) -> String {
    let mut text = String::new();
    for axis in numeric_axes(plan, rows) {
        for (figure, label) in PLOTTED {
            for (name, points) in series_of(rows, axis, figure) {
                let (Some(first), Some(last)) = (points.first(), points.last()) else {
                    continue;
                };
                if points.len() < 2 {
                    continue;
                }
                let steps: Vec<f64> = points.windows(2).map(|w| w[1].1 - w[0].1).collect();
                let way = if steps.iter().all(|&d| d < 0.0) {
                    "falls at every step"
                } else if steps.iter().all(|&d| d > 0.0) {
                    "rises at every step"
                } else {
                    "does not move one way throughout"
                };
                let _ = writeln!(
                    text,
                    "- {name}: {label} {way} as {} grows, from {:.3} at {} to {:.3} at {}.",
                    plan.keys[axis], first.1, first.0, last.1, last.0
                );
            }
        }
    }
    text
}

/// The Markdown report: how it was made, the table, the plots.
fn write_report(plan: &Plan, rows: &[Row], path: &Path, plots: &[PathBuf]) -> Result<(), String> {
    let command: Vec<String> = std::env::args().skip(1).collect();
    let mut text = String::from("# Sweep\n\n");
    if !plan.about.is_empty() {
        let _ = write!(text, "{}\n\n", plan.about.trim());
    }
    let _ = write!(
        text,
        "Planned and run by `crumble {}`, this report written by `crumble {}`. Each run is \
         `crumble run` of its scene with the overrides below, on one thread, {} at a time.\n\n",
        plan.command,
        command.join(" "),
        plan.jobs
    );
    let _ = write!(text, "| scene |");
    for key in &plan.keys {
        let _ = write!(text, " {key} |");
    }
    let _ = writeln!(
        text,
        " stopped | peak sin φ | ε_a at peak | ε_v at end | Z at end | broken / bonds (T / S / C) | wall time |"
    );
    let _ = writeln!(text, "|{}", "---|".repeat(plan.keys.len() + 8));
    let number =
        |v: Option<f64>, digits: usize| v.map_or("–".to_owned(), |v| format!("{v:.digits$}"));
    for row in rows {
        let _ = write!(text, "| {} |", row.run.scene);
        for (_, value) in &row.run.swept {
            let _ = write!(text, " {} |", value.trim_matches('"'));
        }
        let broken = match (row.figure("bonds"), row.figure("broken_share")) {
            (Some(bonds), Some(share)) if bonds > 0.0 => format!(
                "{:.1} % ({} / {} / {})",
                100.0 * share,
                number(row.figure("broken_tension"), 0),
                number(row.figure("broken_shear"), 0),
                number(row.figure("broken_compression"), 0)
            ),
            _ => "no bonds".to_owned(),
        };
        let _ = writeln!(
            text,
            " {} | {} | {} | {} | {} | {broken} | {} s |",
            row.stopped(),
            number(row.figure("peak_sin_phi"), 3),
            number(row.figure("axial_strain_at_peak"), 4),
            number(row.figure("final_volumetric_strain"), 4),
            number(row.figure("final_coordination"), 2),
            number(row.figure("wall_clock_seconds"), 1),
        );
    }
    let trends = trends(plan, rows);
    if !trends.is_empty() {
        let _ = write!(text, "\n{trends}");
    }
    text.push('\n');
    let base = path.parent().unwrap_or(Path::new(""));
    for plot in plots {
        let relative = plot.strip_prefix(base).unwrap_or(plot);
        let _ = write!(
            text,
            "\n![{}]({})\n",
            relative.display(),
            relative.display()
        );
    }
    write_file(path, text)
}
