//! The headless subcommands: `check`, `run`, `presets`, `bench`, `bench-draw`.

use std::fs;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Parser, Subcommand};
use crumble::analysis::stress::{ContactRecord, contact_records};
use crumble::export::csv::{write_breaks, write_contacts, write_history};
use crumble::scene::{self, Scene, presets};
use crumble::simulation::Simulation;

use crate::{bench, summary};

/// Crumble: 2D DEM of breakable angular grains.
#[derive(Parser, Debug)]
#[command(version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a scene (a file or a preset name): list every problem, or print the resolved
    /// parameters, the critical time step and the body count.
    Check {
        /// Scene file or preset name.
        scene: String,
    },
    /// Run a scene headless and write DIR/history.csv and DIR/summary.json.
    Run {
        /// Scene file or preset name.
        scene: String,
        /// Number of steps (default: the scene's own end condition).
        #[arg(long)]
        steps: Option<u64>,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Start from this checkpoint (written by --save, with the protocol's state) instead
        /// of the scene's step 0.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Write a checkpoint of the final World here.
        #[arg(long)]
        save: Option<PathBuf>,
        /// Worker threads (with the `parallel` feature; results do not depend on it).
        #[arg(long)]
        threads: Option<usize>,
        /// Also write DIR/contacts/contacts-<step>.csv every N steps (with a history row each).
        #[arg(long)]
        contacts_every: Option<u64>,
        /// Change a value of the scene before it is built, e.g. `--set contact.friction=0.3`
        /// or `--set generate[0].count=50` (repeatable; checked like the scene itself).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the embedded preset scenes: the name, then a short description.
    Presets,
    /// Run the paper's tests A and B and compare them with its statements: SVG plots into
    /// --out and a Markdown table into --report.
    ComparePaper {
        /// Folder for the plots.
        #[arg(long, default_value = "docs/paper")]
        out: PathBuf,
        /// The comparison table.
        #[arg(long, default_value = "docs/paper-comparison.md")]
        report: PathBuf,
        /// Use the small, fast variants (paper-a-small, paper-b-small).
        #[arg(long)]
        small: bool,
    },
    /// Run a breakable biaxial scene with its bond strengths divided by each factor and
    /// tabulate the breakage by stage and mode (why test B breaks less than the paper's).
    StrengthStudy {
        /// The scene (file or preset).
        #[arg(long, default_value = "paper-b-small")]
        scene: String,
        /// The factors, comma-separated (each ≥ 1).
        #[arg(long, value_delimiter = ',', default_value = "1,8,16,32")]
        factors: Vec<f64>,
        /// The report.
        #[arg(long, default_value = "docs/strength-study.md")]
        report: PathBuf,
    },
    /// Measure the speed of the engine.
    Bench {
        /// Which benchmark (only `pile`).
        which: String,
        /// Number of polygons in the pile.
        #[arg(long, default_value_t = 1500)]
        bodies: usize,
        /// Steps to time on each thread count.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Also write the figures as Markdown to this file (e.g. docs/benchmarks.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Measure the cost of drawing a frame: the draw list, its one fill mesh and the
    /// tessellation of all its shapes (median and 95th percentile over frames).
    BenchDraw {
        /// Scene file or preset name.
        #[arg(long, default_value = "paper-b")]
        scene: String,
        /// Steps to take before timing (at least one, so that contacts are listed).
        #[arg(long, default_value_t = 1)]
        steps: u64,
        /// Frames to time.
        #[arg(long, default_value_t = 200)]
        frames: usize,
        /// Also write the figures as Markdown to this file (e.g. docs/draw-benchmark.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// Runs a subcommand; the error is the message to print.
pub fn execute(command: Command) -> Result<(), String> {
    match command {
        Command::Check { scene } => check(&scene),
        Command::Run {
            scene,
            steps,
            out,
            resume,
            save,
            threads,
            contacts_every,
            set,
        } => {
            configure_threads(threads)?;
            let loaded = load_with_overrides(&scene, &set)?;
            let options = RunOptions {
                steps,
                out: &out,
                resume: resume.as_deref(),
                save: save.as_deref(),
                contacts_every,
            };
            run(loaded, options)
        }
        Command::ComparePaper { out, report, small } => crate::compare::run(&out, &report, small),
        Command::StrengthStudy {
            scene,
            factors,
            report,
        } => crate::study::run(&scene, &factors, &report),
        Command::Presets => {
            for preset in presets::PRESETS {
                let description = scene::spec_from_toml(preset.name, preset.text)
                    .ok()
                    .and_then(|spec| spec.description)
                    .unwrap_or_default();
                println!("{:<14} {description}", preset.name);
            }
            Ok(())
        }
        Command::Bench {
            which,
            bodies,
            steps,
            report,
        } => bench::run(&which, bodies, steps, report.as_deref()),
        Command::BenchDraw {
            scene,
            steps,
            frames,
            report,
        } => bench::draw(&scene, steps, frames, report.as_deref()),
    }
}

fn configure_threads(threads: Option<usize>) -> Result<(), String> {
    let Some(threads) = threads else {
        return Ok(());
    };
    #[cfg(feature = "parallel")]
    {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|e| format!("cannot set up {threads} threads: {e}"))
    }
    #[cfg(not(feature = "parallel"))]
    {
        if threads == 1 {
            Ok(())
        } else {
            Err(format!(
                "--threads {threads}: this build is single-threaded (build with --features parallel)"
            ))
        }
    }
}

fn check(scene_arg: &str) -> Result<(), String> {
    let scene = scene::load(scene_arg).map_err(|e| e.to_string())?;
    let world = &scene.world;
    let params = world.params();
    let spec = &scene.spec;
    println!("scene        {}", scene.name);
    if !scene.description.is_empty() {
        println!("description  {}", scene.description);
    }
    println!("seed         {}", scene.seed);
    println!("bodies       {}", world.bodies().len());
    println!("walls        {}", world.walls().len());
    println!("thickness    {} m", params.thickness);
    println!("density      {} kg/m³", spec.material.density);
    println!(
        "gravity      ({}, {}) m/s²",
        params.gravity.x, params.gravity.y
    );
    println!(
        "contact      k_n = {:e} N/m, k_t = {:e} N/m, μ = {}, force at the {:?}",
        params.contact.normal_stiffness,
        params.contact.tangential_stiffness,
        params.contact.friction,
        params.contact.point
    );
    println!(
        "damping      c_t = {} 1/s, c_r = {} 1/s",
        params.damping.translational, params.damping.rotational
    );
    let dt_crit = world.critical_time_step();
    println!("dt_crit      {dt_crit:.4e} s");
    println!(
        "dt           {:.4e} s = {:.3} × dt_crit",
        params.dt,
        params.dt / dt_crit
    );
    match scene.end {
        Some(end) => println!("end          after {} steps", end.steps(params.dt)),
        None => println!("end          none (give --steps to `run`)"),
    }
    println!(
        "output       a history row every {} steps",
        scene.output_every
    );
    Ok(())
}

/// Runs a scene (or a checkpoint of one) and writes its outputs: `history.csv`,
/// `summary.json`, `breaks.csv` (with breakage), and contacts dumps every `contacts_every`
/// steps (each with its history row).
/// The scene `path_or_preset` with the `KEY=VALUE` changes applied, built and checked.
fn load_with_overrides(path_or_preset: &str, set: &[String]) -> Result<Scene, String> {
    let (origin, text) = scene::read(path_or_preset).map_err(|e| e.to_string())?;
    if set.is_empty() {
        return scene::from_toml(&origin, &text).map_err(|e| e.to_string());
    }
    let assignments = set
        .iter()
        .map(|a| scene::overrides::parse_assignment(a))
        .collect::<Result<Vec<_>, _>>()?;
    let text = scene::overrides::apply(&text, &assignments).map_err(|e| format!("--set: {e}"))?;
    let origin = format!("{origin} with --set {}", set.join(" --set "));
    scene::from_toml(&origin, &text).map_err(|e| e.to_string())
}

fn run(scene: Scene, options: RunOptions<'_>) -> Result<(), String> {
    let mut simulation = match options.resume {
        Some(path) => {
            let text = fs::read_to_string(path)
                .map_err(|e| format!("{}: cannot read the checkpoint: {e}", path.display()))?;
            Simulation::resume(&scene, &text)
                .map_err(|e| format!("{}: not a Crumble checkpoint: {e}", path.display()))?
        }
        None => Simulation::new(&scene),
    };
    let limit = match (options.steps, scene.end) {
        (Some(steps), _) => steps,
        (None, Some(end)) => end.steps(simulation.world.params().dt),
        (None, None) if scene.biaxial.is_some() => u64::MAX,
        (None, None) => {
            return Err(format!(
                "{}: the scene has no end condition (time.steps or time.duration): give --steps",
                scene.name
            ));
        }
    };
    let out = options.out;
    fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create the folder: {e}", out.display()))?;
    let dump = |records: &[ContactRecord], step: u64| -> Result<(), String> {
        let folder = out.join("contacts");
        fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        write_file(&folder.join(format!("contacts-{step}.csv")), |w| {
            write_contacts(w, records)
        })
    };

    let first_step = simulation.world.step_count();
    if options.contacts_every.is_some() {
        dump(&contact_records(&simulation.world), first_step)?;
    }
    let progress = progress_bar(if limit == u64::MAX { 0 } else { limit });
    let started = Instant::now();
    let mut failure = None;
    for k in 0..limit {
        match simulation.advance() {
            Err(error) => {
                failure = Some(error.to_string());
                break;
            }
            Ok(recorded) => {
                let step = simulation.world.step_count();
                let dump_due = options
                    .contacts_every
                    .is_some_and(|n| step.is_multiple_of(n));
                if dump_due {
                    let records = if recorded {
                        contact_records(&simulation.world)
                    } else {
                        simulation.record()
                    };
                    dump(&records, step)?;
                } else if !recorded && k + 1 == limit {
                    simulation.record();
                }
            }
        }
        if simulation.finished() {
            break;
        }
        if let Some(bar) = &progress
            && k % 256 == 0
        {
            bar.set_position(k);
            bar.set_message(simulation.stage().map_or("", |s| s.name()));
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }

    let world = &simulation.world;
    write_file(&out.join("history.csv"), |w| {
        write_history(w, &simulation.history)
    })?;
    if !world.bonds().is_empty() {
        write_file(&out.join("breaks.csv"), |w| {
            write_breaks(w, world.breaks(), |step| {
                simulation.stage_name_at(step).to_owned()
            })
        })?;
    }
    let steps_run = world.step_count() - first_step;
    let summary = summary::of_run(&scene, &simulation, steps_run, seconds, failure.as_deref());
    write_summary(out, &summary)?;
    if let Some(path) = options.save {
        fs::write(path, simulation.checkpoint())
            .map_err(|e| format!("{}: cannot write the checkpoint: {e}", path.display()))?;
    }
    eprintln!(
        "{}: {steps_run} steps in {seconds:.2} s ({:.0} steps/s), now at step {}{}; outputs in {}",
        scene.name,
        summary["steps_per_second"].as_f64().unwrap_or(0.0),
        world.step_count(),
        simulation
            .stage()
            .map_or(String::new(), |s| format!(", stage {}", s.name())),
        out.display()
    );
    outcome(failure, out)
}

/// The options of `crumble run` besides the scene.
struct RunOptions<'a> {
    steps: Option<u64>,
    out: &'a Path,
    resume: Option<&'a Path>,
    save: Option<&'a Path>,
    contacts_every: Option<u64>,
}

/// Writes `DIR/summary.json`, pretty-printed.
fn write_summary(out: &Path, summary: &serde_json::Value) -> Result<(), String> {
    write_file(&out.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, summary).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// A run's result: the stability error that stopped it, if any, with where its outputs are.
fn outcome(failure: Option<String>, out: &Path) -> Result<(), String> {
    match failure {
        Some(message) => Err(format!(
            "{message}\nthe run stopped; its last good state is in {}",
            out.display()
        )),
        None => Ok(()),
    }
}

fn write_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> std::io::Result<()>,
) -> Result<(), String> {
    let file =
        fs::File::create(path).map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
    let mut writer = BufWriter::new(file);
    write(&mut writer)
        .and_then(|()| writer.flush())
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({per_sec}, {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(bar)
}
