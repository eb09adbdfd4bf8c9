//! The headless subcommands: `check`, `run`, `presets`, `bench`.

use std::fs;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Parser, Subcommand};
use crumble::analysis::History;
use crumble::export::csv::{write_breaks, write_history};
use crumble::scene::{self, Scene, presets};
use crumble::sim::{World, snapshot};

use crate::bench;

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
        /// Start from this checkpoint (written by --save) instead of the scene's step 0.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Write a checkpoint of the final World here.
        #[arg(long)]
        save: Option<PathBuf>,
        /// Worker threads (with the `parallel` feature; results do not depend on it).
        #[arg(long)]
        threads: Option<usize>,
        /// Biaxial tests: also write DIR/contacts/contacts-<step>.csv every N steps.
        #[arg(long)]
        contacts_every: Option<u64>,
    },
    /// List the embedded preset scenes: the name, then a short description.
    Presets,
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
        } => {
            configure_threads(threads)?;
            let loaded = scene::load(&scene).map_err(|e| e.to_string())?;
            if loaded.biaxial.is_some() {
                if resume.is_some() || save.is_some() {
                    return Err(
                        "checkpoints of biaxial tests are not supported yet: drop --resume/--save"
                            .to_owned(),
                    );
                }
                crate::biaxial_run::run(loaded, steps, &out, contacts_every)
            } else {
                if contacts_every.is_some() {
                    return Err("--contacts-every is for biaxial tests".to_owned());
                }
                run(loaded, steps, &out, resume.as_deref(), save.as_deref())
            }
        }
        Command::Presets => {
            for preset in presets::PRESETS {
                let description = scene::spec_from_toml(preset.name, preset.text)
                    .ok()
                    .and_then(|spec| spec.description)
                    .unwrap_or_default();
                println!("{:<12} {description}", preset.name);
            }
            Ok(())
        }
        Command::Bench {
            which,
            bodies,
            steps,
            report,
        } => bench::run(&which, bodies, steps, report.as_deref()),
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

/// Runs a scene (or a checkpoint of one) and writes its outputs.
fn run(
    scene: Scene,
    steps: Option<u64>,
    out: &Path,
    resume: Option<&Path>,
    save: Option<&Path>,
) -> Result<(), String> {
    let mut world = match resume {
        Some(path) => {
            let text = fs::read_to_string(path)
                .map_err(|e| format!("{}: cannot read the checkpoint: {e}", path.display()))?;
            snapshot::load(&text)
                .map_err(|e| format!("{}: not a Crumble checkpoint: {e}", path.display()))?
        }
        None => scene.world.clone(),
    };
    let total = match (steps, scene.end) {
        (Some(steps), _) => steps,
        (None, Some(end)) => end.steps(world.params().dt),
        (None, None) => {
            return Err(format!(
                "{}: the scene has no end condition (time.steps or time.duration): give --steps",
                scene.name
            ));
        }
    };
    fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create the folder: {e}", out.display()))?;

    let first_step = world.step_count();
    let progress = progress_bar(total);
    let started = Instant::now();
    let mut history = History::for_world(&world);
    history.record(&world);
    let mut failure = None;
    for k in 0..total {
        if let Err(error) = world.step() {
            failure = Some(error.to_string());
            break;
        }
        let all_broken =
            scene.until_all_bonds_broken && world.bonds().iter().all(|b| !b.is_intact());
        if world.step_count() % scene.output_every == 0 || k + 1 == total || all_broken {
            history.record(&world);
        }
        if all_broken {
            break;
        }
        if let Some(bar) = &progress
            && k % 256 == 0
        {
            bar.set_position(k);
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }

    write_file(&out.join("history.csv"), |w| write_history(w, &history))?;
    if !world.bonds().is_empty() {
        // Stages arrive with the biaxial protocol; a plain run has none.
        write_file(&out.join("breaks.csv"), |w| {
            write_breaks(w, world.breaks(), |_| "none".to_owned())
        })?;
    }
    let summary = summary_json(
        &scene,
        &world,
        world.step_count() - first_step,
        seconds,
        failure.as_deref(),
    );
    write_summary(out, &summary)?;
    if let Some(path) = save {
        fs::write(path, snapshot::save(&world))
            .map_err(|e| format!("{}: cannot write the checkpoint: {e}", path.display()))?;
    }
    eprintln!(
        "{}: {} steps in {seconds:.2} s ({:.0} steps/s), now at step {}; outputs in {}",
        scene.name,
        world.step_count() - first_step,
        summary["steps_per_second"].as_f64().unwrap_or(0.0),
        world.step_count(),
        out.display()
    );
    outcome(failure, out)
}

fn summary_json(
    scene: &Scene,
    world: &World,
    steps_run: u64,
    seconds: f64,
    failure: Option<&str>,
) -> serde_json::Value {
    serde_json::json!({
        "scene": scene.name,
        "seed": scene.seed,
        "steps": world.step_count(),
        "steps_run": steps_run,
        "time": world.time(),
        "wall_clock_seconds": seconds,
        "steps_per_second": steps_run as f64 / seconds.max(1e-9),
        "bodies": world.bodies().len(),
        "bonds": world.bonds().len(),
        "bonds_broken": world.breaks().len(),
        "particles": world.clusters().count(),
        "contacts": world.contacts().len(),
        "wall_contacts": world.wall_contacts().len(),
        "kinetic_energy": world.kinetic_energy(),
        "dt": world.params().dt,
        "dt_crit": world.critical_time_step(),
        "dt_ratio": world.dt_ratio(),
        "state_hash": format!("{:016x}", snapshot::state_hash(world)),
        "stopped": match failure {
            Some(_) => "error",
            None if scene.until_all_bonds_broken && world.bonds().iter().all(|b| !b.is_intact()) => "all bonds broken",
            None => "end",
        },
        "error": failure,
    })
}

/// Writes `DIR/summary.json`, pretty-printed.
pub(crate) fn write_summary(out: &Path, summary: &serde_json::Value) -> Result<(), String> {
    write_file(&out.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, summary).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// A run's result: the stability error that stopped it, if any, with where its outputs are.
pub(crate) fn outcome(failure: Option<String>, out: &Path) -> Result<(), String> {
    match failure {
        Some(message) => Err(format!(
            "{message}\nthe run stopped; its last good state is in {}",
            out.display()
        )),
        None => Ok(()),
    }
}

pub(crate) fn write_file(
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

pub(crate) fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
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
