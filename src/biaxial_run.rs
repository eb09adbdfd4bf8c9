//! `crumble run` on a biaxial scene: the protocol drives the walls, every output interval adds
//! a row of the biaxial measurements, and the run ends when the test is done.

use std::fs;
use std::path::Path;
use std::time::Instant;

use crumble::analysis::History;
use crumble::analysis::biaxial::{BIAXIAL_COLUMNS, measure};
use crumble::export::csv::{write_breaks, write_contacts, write_history};
use crumble::protocol::{Biaxial, Stage};
use crumble::scene::Scene;
use crumble::sim::BreakMode;

use crate::cli::{outcome, progress_bar, write_file, write_summary};

/// Runs the test to its end (or for `steps` steps) and writes `history.csv`, `summary.json`,
/// `breaks.csv` (with breakage) and, every `contacts_every` steps, a contacts dump.
pub fn run(
    scene: Scene,
    steps: Option<u64>,
    out: &Path,
    contacts_every: Option<u64>,
) -> Result<(), String> {
    let (spec, walls) = scene.biaxial.clone().ok_or("not a biaxial scene")?;
    let mut world = scene.world.clone();
    fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create the folder: {e}", out.display()))?;
    if contacts_every.is_some() {
        fs::create_dir_all(out.join("contacts")).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    let mut test = Biaxial::new(&mut world, spec, walls);
    let mut history = History::with_columns(&BIAXIAL_COLUMNS);
    let progress = progress_bar(steps.unwrap_or(0));
    let started = Instant::now();
    let mut failure = None;
    let mut record =
        |world: &crumble::sim::World, test: &Biaxial, dump: bool| -> Result<(), String> {
            let (row, records) = measure(world, test);
            history.push(row, Some(test.stage()));
            if dump {
                let path = out
                    .join("contacts")
                    .join(format!("contacts-{}.csv", world.step_count()));
                write_file(&path, |w| write_contacts(w, &records))?;
            }
            Ok(())
        };
    record(&world, &test, contacts_every.is_some())?;
    let limit = steps.unwrap_or(u64::MAX);
    for k in 0..limit {
        test.update(&mut world);
        if test.stage() == Stage::Done {
            record(&world, &test, contacts_every.is_some())?;
            break;
        }
        if let Err(error) = world.step() {
            failure = Some(error.to_string());
            break;
        }
        let step = world.step_count();
        let dump = contacts_every.is_some_and(|n| step.is_multiple_of(n));
        if step.is_multiple_of(scene.output_every) || dump || k + 1 == limit {
            record(&world, &test, dump)?;
        }
        if let Some(bar) = &progress
            && k % 256 == 0
        {
            bar.set_position(k);
            bar.set_message(test.stage().name());
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    write_file(&out.join("history.csv"), |w| write_history(w, &history))?;
    if !world.bonds().is_empty() {
        write_file(&out.join("breaks.csv"), |w| {
            write_breaks(w, world.breaks(), |step| {
                test.stage_at(step).name().to_owned()
            })
        })?;
    }
    let summary = summary(&scene, &world, &test, &history, seconds, failure.as_deref());
    write_summary(out, &summary)?;
    eprintln!(
        "{}: {} steps in {seconds:.1} s, stage {}; outputs in {}",
        scene.name,
        world.step_count(),
        test.stage().name(),
        out.display()
    );
    outcome(failure, out)
}

/// summary.json of a biaxial test: the run, the peak sin φ and the strain at it, the final
/// value of every history column, breaks by mode and by stage, and the stages' steps.
fn summary(
    scene: &Scene,
    world: &crumble::sim::World,
    test: &Biaxial,
    history: &History,
    seconds: f64,
    failure: Option<&str>,
) -> serde_json::Value {
    let column = |name: &str| history.column(name).unwrap_or_default();
    let (sin_phi, strain) = (column("sin_phi"), column("axial_strain"));
    let shear_rows: Vec<usize> = (0..history.rows().len())
        .filter(|&k| history.stage(k) == Some(Stage::Shear))
        .collect();
    let peak = shear_rows
        .iter()
        .copied()
        .max_by(|&a, &b| sin_phi[a].total_cmp(&sin_phi[b]));
    let mut last = serde_json::Map::new();
    if let Some(row) = history.rows().last() {
        for (name, value) in history.columns().iter().zip(row) {
            last.insert(name.clone(), serde_json::json!(value));
        }
        if let Some(stage) = history.stage(history.rows().len() - 1) {
            last.insert("stage".to_owned(), serde_json::json!(stage.name()));
        }
    }
    let mut breaks = serde_json::Map::new();
    for mode in BreakMode::ALL {
        let mut by_stage = serde_json::Map::new();
        for stage in [Stage::Compaction, Stage::Confinement, Stage::Shear] {
            let count = world
                .breaks()
                .iter()
                .filter(|e| e.mode == mode && test.stage_at(e.step) == stage)
                .count();
            by_stage.insert(stage.name().to_owned(), serde_json::json!(count));
        }
        breaks.insert(mode.name().to_owned(), serde_json::Value::Object(by_stage));
    }
    let stages: Vec<serde_json::Value> = test
        .spans()
        .iter()
        .map(|s| serde_json::json!({"stage": s.stage.name(), "start": s.start, "end": s.end}))
        .collect();
    serde_json::json!({
        "scene": scene.name,
        "seed": scene.seed,
        "steps": world.step_count(),
        "wall_clock_seconds": seconds,
        "steps_per_second": world.step_count() as f64 / seconds.max(1e-9),
        "peak_sin_phi": peak.map(|k| sin_phi[k]),
        "axial_strain_at_peak": peak.map(|k| strain[k]),
        "final": last,
        "breaks": breaks,
        "stages": stages,
        "stopped": if failure.is_some() { "error" } else if test.stage() == Stage::Done { "done" } else { "steps" },
        "error": failure,
    })
}
