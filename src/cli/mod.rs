//! The command line (feature `cli`): every subcommand of `crumble`, each in its own module.
//!
//! - `check SCENE`, `run SCENE --out DIR …`, `presets` ([`run`]): check, run and list scenes;
//!   with frames, roses and VTK files every K steps and a video ([`pictures`], [`video`]);
//! - `snapshot SCENE --at STEP --out FILE` ([`pictures`]): a frame as PNG or SVG;
//! - `compare-paper` ([`compare`]): the paper's tests A and B against its statements;
//! - `strength-study` ([`study`]): breakage with the bond strengths divided by factors;
//! - `mode-study` ([`modes`]): the mix of failure modes with one model choice changed at a time;
//! - `calibrate` ([`calibrate`]): the parallel bond's patch fraction λ bisected on the paper's
//!   broken share at the start of shear, and the model's other breakage figures as predictions;
//! - `stability` ([`stability`]): the stability matrix, one knob at an extreme per case;
//! - `trade-study` ([`trade`]): speed against accuracy, one knob at a time from a fine reference;
//! - `bench` and `bench-draw` ([`bench`]): the speed of the engine and of drawing a frame.
//!
//! With no subcommand the program opens the viewer (see `src/main.rs`).

/// Writes a line to standard output as `println!` does, but through [`say_line`]: a reader that
/// has gone (`crumble presets | head -3`) does not stop the command.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::say_line(format_args!($($arg)*))
    };
}

pub mod batch;
pub mod bench;
pub mod calibrate;
pub mod compare;
pub mod continuation;
pub mod interrupt;
pub mod modes;
pub mod pictures;
pub mod run;
pub mod stability;
pub mod study;
pub mod sweep;
pub mod trade;
pub mod video;

use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::sim::GlueStiffness;

/// Writes `line` and a line break to standard output. A reader that has gone (a closed pipe)
/// is not an error: the line is dropped and the command goes on, so its files are still
/// written (`println!` would panic). Any other failure to write is said on standard error.
pub fn say_line(line: std::fmt::Arguments<'_>) {
    use std::io::Write;
    if let Err(error) = writeln!(std::io::stdout().lock(), "{line}")
        && error.kind() != std::io::ErrorKind::BrokenPipe
    {
        eprintln!("error: writing to standard output: {error}");
    }
}

/// Crumble: 2D DEM of breakable angular grains.
#[derive(Parser, Debug)]
#[command(version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Where the commands that run tests to their end (`compare-paper`, the studies) keep them.
#[derive(Args, Debug, Clone)]
pub struct StateArgs {
    /// A folder that keeps each test's state (written as the test goes, and when Ctrl-C stops
    /// it; created if missing): the same command run again goes on from there, and a finished
    /// test gives its result at once.
    #[arg(long, value_name = "DIR")]
    pub state: Option<PathBuf>,
}

/// How frames are drawn (`run --frames-every`, `snapshot`).
#[derive(Args, Debug, Clone)]
pub struct FrameArgs {
    /// The frame's size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1280x960")]
    pub frame_size: String,
    /// The optional layers to draw, comma-separated: bonds, force-chains, contact-normals,
    /// particle-ids (default: bonds only, as in the viewer).
    #[arg(long, value_delimiter = ',')]
    pub layers: Vec<String>,
}

impl FrameArgs {
    /// The size and layers, checked.
    fn style(&self) -> Result<pictures::FrameStyle, String> {
        Ok(pictures::FrameStyle {
            size: pictures::parse_frame_size(&self.frame_size)?,
            layers: pictures::parse_layers(&self.layers)?,
        })
    }
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check a scene (a file or a preset name): list every problem, or print the resolved
    /// parameters, the critical time step and the body count.
    Check {
        /// Scene file or preset name.
        scene: String,
        /// A fidelity preset (draft, balanced, accurate): replaces the scene's time step (draft
        /// keeps the scene's own where that is larger) and scales its strain rate.
        #[arg(long)]
        fidelity: Option<String>,
        /// Change a value of the scene before it is checked (repeatable, as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run a scene headless and write DIR/history.csv and DIR/summary.json.
    Run {
        /// Scene file or preset name.
        scene: String,
        /// Number of steps to run (default: up to the scene's own end condition, also when
        /// resumed).
        #[arg(long)]
        steps: Option<u64>,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Start from this checkpoint (written by --save, or by a run that stopped, with the
        /// protocol's state and the run's history so far, which the outputs go on with) instead
        /// of the scene's step 0.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Write a checkpoint of the final World here (with the protocol's state and the run's
        /// history).
        #[arg(long)]
        save: Option<PathBuf>,
        /// Go on with the run that DIR holds: one stopped early (Ctrl-C, SIGTERM) goes on from
        /// the state it kept there, one that finished is left as it is, and anything else is
        /// run from step 0. --steps then counts from step 0, as for a run from its start, so
        /// the same command run again finishes the run, whose outputs are then the whole run's.
        #[arg(long = "continue", conflicts_with = "resume")]
        go_on: bool,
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
        /// A fidelity preset (draft, balanced, accurate): replaces the scene's time step (draft
        /// keeps the scene's own where that is larger) and scales its strain rate
        /// (docs/speed-accuracy.md).
        #[arg(long)]
        fidelity: Option<String>,
        /// Also write DIR/frames/frame-<step>.png every K steps (from the first step on).
        #[arg(long, value_name = "K")]
        frames_every: Option<u64>,
        /// Also write DIR/roses/roses-<step>.svg and .png every K steps.
        #[arg(long, value_name = "K")]
        roses_every: Option<u64>,
        /// Also write ParaView files into DIR/vtk/ every K steps: particles-<step>.vtp,
        /// links-<step>.vtp and the collection crumble.pvd.
        #[arg(long, value_name = "K")]
        vtk_every: Option<u64>,
        /// At the end, encode the frames (needs --frames-every) into this video with ffmpeg
        /// (or the program named by CRUMBLE_FFMPEG).
        #[arg(long, value_name = "FILE.mp4")]
        video: Option<PathBuf>,
        /// How frames are drawn.
        #[command(flatten)]
        frame: FrameArgs,
        /// Also plot each history column against the step into DIR/plots/<column>.svg, and
        /// the viewer's Plots panel's plots (against ε_a, stages shaded) into
        /// DIR/plots/plot-<id>.svg.
        #[arg(long)]
        plots: bool,
    },
    /// Run a scene to a step and write a frame of it as PNG or SVG (by the file's extension),
    /// with legend, scale bar and caption.
    Snapshot {
        /// Scene file or preset name.
        scene: String,
        /// The step to draw (0: the scene as built).
        #[arg(long, default_value_t = 0)]
        at: u64,
        /// The picture: FILE.png or FILE.svg.
        #[arg(long)]
        out: PathBuf,
        /// Change a value of the scene before it is built (repeatable, as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// How the frame is drawn.
        #[command(flatten)]
        frame: FrameArgs,
    },
    /// Open the viewer on a scene (a file or a preset name), with `--set` changes and a
    /// fidelity preset as for `run`; a scene that does not build is refused before the window
    /// opens. Without a command, the viewer opens on the default scene.
    #[cfg(feature = "gui")]
    View {
        /// Scene file or preset name (default: the default scene, paper-b-small).
        scene: Option<String>,
        /// Change a value of the scene before it is built (repeatable, as for `run`); the
        /// viewer's scene panel edits the changed scene.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// A fidelity preset (draft, balanced, accurate), as for `run`.
        #[arg(long)]
        fidelity: Option<String>,
        /// Open at the state of this checkpoint (written by `run --save` from the same scene,
        /// changes and preset) instead of step 0: a long run made headless, looked at.
        #[arg(long)]
        resume: Option<PathBuf>,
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
        /// Also write each test's history into this folder, as `<scene>.csv`.
        #[arg(long)]
        histories: Option<PathBuf>,
        /// Where the tests keep their states.
        #[command(flatten)]
        state: StateArgs,
    },
    /// Run a breakable biaxial scene with its bond strengths divided by each factor and
    /// tabulate the breakage by stage and mode (how much weaker the bonds must be for a
    /// stage's breakage to grow; a run that stops early is named with its diagnosis).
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
        /// Where the tests keep their states.
        #[command(flatten)]
        state: StateArgs,
    },
    /// Run a breakable biaxial scene as it is and with one model choice changed at a time (cut
    /// pattern, piece size, glue width and stiffness) and tabulate the failure modes by stage:
    /// why tension failures do not grow through shear.
    ModeStudy {
        /// The scene (file or preset).
        #[arg(long, default_value = "paper-b-small")]
        scene: String,
        /// The report.
        #[arg(long, default_value = "docs/mode-study.md")]
        report: PathBuf,
        /// Where the tests keep their states.
        #[command(flatten)]
        state: StateArgs,
    },
    /// Bisect the parallel bond's patch fraction λ on the share of bonds broken at the start of
    /// shear (the paper's Fig. 5: 48 %) for each glue stiffness, run the whole test at the
    /// chosen λ and report its other breakage figures beside the paper's.
    Calibrate {
        /// The breakable biaxial scene (file or preset).
        #[arg(long, default_value = "paper-b")]
        scene: String,
        /// The broken share at the start of shear to match.
        #[arg(long, default_value_t = calibrate::PAPER_SHARE_AT_SHEAR_START)]
        target: f64,
        /// The starting bracket of λ, low,high, for every glue (widened by factors of 2 if it
        /// does not straddle the target); without it, each glue's own
        /// (`calibrate::default_bracket`).
        #[arg(long, value_delimiter = ',')]
        bracket: Option<Vec<f64>>,
        /// Bisection steps once the bracket straddles the target.
        #[arg(long, default_value_t = 4)]
        iterations: usize,
        /// End the search at the first trial whose share is within this of the target (a
        /// fraction: 0.01 is one point); 0 runs every bisection.
        #[arg(long, default_value_t = 0.0)]
        tolerance: f64,
        /// The most steps the whole test at the chosen λ may take (it is skipped, and the
        /// report says so, when its estimate is above this).
        #[arg(long, default_value_t = calibrate::MAX_STEPS_WHOLE_TEST)]
        whole_test_steps: u64,
        /// The glue stiffnesses to calibrate (contact, modulus), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "contact,modulus")]
        glue: Vec<String>,
        /// The report.
        #[arg(long, default_value = "docs/calibration.md")]
        report: PathBuf,
        /// A folder that keeps the trials and the whole test's state, so that a calibration
        /// stopped with its process resumes where it was (created if missing).
        #[arg(long)]
        state: Option<PathBuf>,
    },
    /// Run the stability matrix (one knob at an extreme per case on a small bonded biaxial
    /// sample) and write its table of outcomes.
    Stability {
        /// The report.
        #[arg(long, default_value = "docs/stability.md")]
        report: PathBuf,
    },
    /// Speed against accuracy: a fine reference and one knob changed per run (time step,
    /// strain rate, contact law and point, damping, output interval, particle count, bond
    /// model), each timed and compared with the reference; writes OUT.md and OUT/pareto.svg.
    TradeStudy {
        /// The biaxial scenes to study (files or presets).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "paper-a-small,paper-b-small"
        )]
        scenes: Vec<String>,
        /// The report's path without `.md`; the plot goes into the folder of that name.
        #[arg(long, default_value = "docs/speed-accuracy")]
        out: PathBuf,
    },
    /// Run a grid of `--set` overrides of one or more scenes (a sweep file) as parallel
    /// processes, resumably, and collect every summary into OUT/sweep.csv with plots; or write
    /// it as a Slurm job array (`--slurm`), or collect a folder a cluster filled (`--collect`).
    Sweep {
        /// The sweep file (TOML: scenes, set, jobs, steps, [values]); not with --collect.
        file: Option<PathBuf>,
        /// The sweep's folder (runs, plan, sweep.csv; default `sweeps/<file stem>` here).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the Slurm job-array script and per-task scene files instead of running.
        #[arg(long, conflicts_with = "collect")]
        slurm: bool,
        /// Collect the results in this sweep folder (after a cluster ran the job array).
        #[arg(long, value_name = "DIR")]
        collect: Option<PathBuf>,
        /// Also write a Markdown report here (its plots go into the folder of its name).
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Measure the speed of the engine.
    Bench {
        /// Which benchmark.
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Measure the cost of drawing a frame: the draw list, its one fill mesh and the
    /// tessellation of all its shapes (median and 95th percentile over frames).
    BenchDraw {
        /// Scene file or preset name.
        #[arg(long, default_value = "paper-b")]
        scene: String,
        /// Steps to take before timing (at least one, so that contacts are listed).
        #[arg(long, default_value_t = 1, value_parser = at_least_one::<u64>)]
        steps: u64,
        /// Frames to time (at least one).
        #[arg(long, default_value_t = 200, value_parser = at_least_one::<usize>)]
        frames: usize,
        /// Also write the figures as Markdown to this file (e.g. docs/draw-benchmark.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// The engine's benchmarks (`crumble bench …`).
#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// A settled pile: one and two threads, the cost of each phase of a step, and YADE's
    /// discs in the same run (`--yade`, when `yade` is installed).
    Pile {
        /// Number of polygons in the pile.
        #[arg(long, default_value_t = 1500)]
        bodies: usize,
        /// Steps to time on each thread count (at least one).
        #[arg(long, default_value_t = 2000, value_parser = at_least_one::<u64>)]
        steps: u64,
        /// Also time YADE's discs (as many, the same steps) in this run.
        #[arg(long)]
        yade: bool,
        /// Also write the figures as Markdown to this file (e.g. docs/benchmarks.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// A biaxial scene run to the start of shear, then its shear steps timed on one and two
    /// threads and phase by phase (protocol and analysis included).
    Paper {
        /// Scene file or preset name (with a biaxial test).
        #[arg(long, default_value = "paper-b")]
        scene: String,
        /// Shear steps to time on each thread count (at least one).
        #[arg(long, default_value_t = 2000, value_parser = at_least_one::<u64>)]
        steps: u64,
        /// Also run the whole test on to its end and report its wall time.
        #[arg(long)]
        whole: bool,
        /// Also time a settled pile of as many bodies in this run (the engine alone) and
        /// compare the cost per contact-step.
        #[arg(long)]
        against_pile: bool,
        /// A fidelity preset (draft, balanced, accurate) for the scene, as `run --fidelity`.
        #[arg(long)]
        fidelity: Option<String>,
        /// Also write the figures as Markdown to this file (e.g. docs/benchmark-paper-b.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Dense packings of several sizes, one and two threads: µs per body-step, and whether the
    /// thread counts agree bit for bit.
    Scale {
        /// Sub-particle counts, comma-separated (each is timed on the nearest lattice whose
        /// rows are all full, e.g. 1482 for 1500).
        #[arg(long, value_delimiter = ',', default_value = "1500,5000,20000,100000")]
        sizes: Vec<usize>,
        /// Body-steps to time at each size (steps = this / bodies, rounded up to whole
        /// intervals between two estimates of the stability limit; at least one).
        #[arg(long, default_value_t = bench::scale::DEFAULT_BODY_STEPS, value_parser = at_least_one::<u64>)]
        body_steps: u64,
        /// Also write the figures as Markdown to this file (e.g. docs/scaling.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// A count of at least one (steps, frames), for a flag of the command line.
fn at_least_one<T>(text: &str) -> Result<T, String>
where
    T: std::str::FromStr + From<u8> + PartialOrd,
    T::Err: std::fmt::Display,
{
    match text.parse::<T>() {
        Ok(count) if count >= T::from(1) => Ok(count),
        Ok(_) => Err("must be at least 1".to_owned()),
        Err(e) => Err(e.to_string()),
    }
}

/// Runs one of the engine's benchmarks.
fn bench_run(which: BenchCommand) -> Result<(), String> {
    match which {
        BenchCommand::Pile {
            bodies,
            steps,
            yade,
            report,
        } => bench::pile::run(
            &bench::pile::PileOptions {
                bodies,
                steps,
                yade,
            },
            report.as_deref(),
        ),
        BenchCommand::Paper {
            scene,
            steps,
            whole,
            against_pile,
            fidelity,
            report,
        } => bench::paper::run(
            &bench::paper::PaperOptions {
                scene,
                steps,
                whole,
                against_pile,
                fidelity,
            },
            report.as_deref(),
        ),
        BenchCommand::Scale {
            sizes,
            body_steps,
            report,
        } => bench::scale::run(&sizes, body_steps, report.as_deref()),
    }
}

/// Runs a subcommand; the error is the message to print.
pub fn execute(command: Command) -> Result<(), String> {
    match command {
        #[cfg(feature = "gui")]
        Command::View {
            scene,
            mut set,
            fidelity,
            resume,
        } => {
            set.extend(run::fidelity_set(fidelity));
            let mut session = view_session(scene.as_deref(), &set)?;
            let simulation = resume
                .map(|path| run::resumed(&session.scene, &path))
                .transpose()?;
            // The scene's notes are of its step 0: a resumed run starts elsewhere.
            match simulation {
                Some(_) => session.banner = None,
                None => run::tell_notes(&session.scene),
            }
            crate::app::native::run(session, simulation)
                .map_err(|e| crate::app::native::window_error(&e))
        }
        Command::Check {
            scene,
            fidelity,
            mut set,
        } => {
            set.extend(run::fidelity_set(fidelity));
            run::check(&scene, &set)
        }
        Command::Run {
            scene,
            steps,
            out,
            resume,
            save,
            go_on,
            threads,
            contacts_every,
            mut set,
            fidelity,
            frames_every,
            roses_every,
            vtk_every,
            video,
            frame,
            plots,
        } => {
            run::configure_threads(threads)?;
            set.extend(run::fidelity_set(fidelity));
            let scene = run::load_with_overrides(&scene, &set)?;
            let options = run::RunOptions {
                steps,
                out,
                resume,
                save,
                contacts_every,
                periodic: pictures::PeriodicOptions {
                    frames_every,
                    roses_every,
                    vtk_every,
                    style: frame.style()?,
                },
                video,
                plots,
                go_on,
            };
            // The whole run on a thread of the pool, the pool's other threads helping
            // throughout: a large world's steps then split their loops among threads that are
            // awake (`sim::threads::on_pool`).
            crate::sim::threads::on_pool(|| run::run(&scene, &options))
        }
        Command::Snapshot {
            scene,
            at,
            out,
            set,
            frame,
        } => {
            let style = frame.style()?;
            let scene = run::load_with_overrides(&scene, &set)?;
            run::tell_notes(&scene);
            pictures::snapshot(&scene, at, &out, &style)
        }
        Command::Presets => {
            run::presets();
            Ok(())
        }
        Command::ComparePaper {
            out,
            report,
            small,
            histories,
            state,
        } => compare::run(&compare::Options {
            out,
            report,
            small,
            histories,
            state: state.state,
        }),
        Command::StrengthStudy {
            scene,
            factors,
            report,
            state,
        } => study::run(&scene, &factors, &report, state.state.as_deref()),
        Command::ModeStudy {
            scene,
            report,
            state,
        } => modes::run(&scene, &report, state.state.as_deref()),
        Command::Calibrate {
            scene,
            target,
            bracket,
            iterations,
            tolerance,
            whole_test_steps,
            glue,
            report,
            state,
        } => {
            let glues = glue
                .iter()
                .map(|name| {
                    GlueStiffness::ALL
                        .into_iter()
                        .find(|g| g.name() == name.trim())
                        .ok_or_else(|| {
                            format!("--glue: `{name}` is not a glue stiffness (contact, modulus)")
                        })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let bracket = match bracket.as_deref() {
                None => None,
                Some(&[low, high]) => Some((low, high)),
                Some(values) => {
                    return Err(format!(
                        "--bracket takes two patch fractions, low,high (e.g. 0.005,0.02), got {} values",
                        values.len()
                    ));
                }
            };
            calibrate::run(&calibrate::Options {
                scene,
                target,
                bracket,
                iterations,
                tolerance,
                whole_test_steps,
                glues,
                report,
                state,
            })
        }
        Command::Stability { report } => stability::run(&report),
        Command::TradeStudy { scenes, out } => trade::run(&scenes, &out),
        Command::Sweep {
            file,
            out,
            slurm,
            collect,
            report,
        } => {
            let out = match (&collect, out, &file) {
                (Some(dir), _, _) => dir.clone(),
                (None, Some(out), _) => out,
                (None, None, Some(file)) => {
                    Path::new("sweeps").join(file.file_stem().unwrap_or_default())
                }
                (None, None, None) => {
                    return Err("give the sweep file (SWEEP.toml), or --collect DIR".to_owned());
                }
            };
            sweep::run(&sweep::SweepOptions {
                file,
                out,
                slurm,
                collect: collect.is_some(),
                report,
            })
        }
        Command::Bench { which } => bench_run(which),
        Command::BenchDraw {
            scene,
            steps,
            frames,
            report,
        } => bench::draw::draw(&scene, steps, frames, report.as_deref()),
    }
}

/// The viewer's session on `scene` (or the default scene) with the `KEY=VALUE` changes `set`,
/// or the scene's problems.
#[cfg(feature = "gui")]
pub fn view_session(
    scene: Option<&str>,
    set: &[String],
) -> Result<crate::app::session::Session, String> {
    let name = scene.unwrap_or(crate::app::session::DEFAULT_PRESET);
    let (origin, text) = run::text_with_overrides(name, set)?;
    crate::app::session::Session::from_toml(&origin, &text).map_err(|e| e.to_string())
}

#[cfg(all(test, feature = "gui"))]
mod tests {
    use super::*;

    /// The viewer's session of `view SCENE --set …` is the changed scene: built with the change,
    /// and with the change in the text the scene panel edits and rebuilds from.
    #[test]
    fn the_viewers_session_is_the_scene_with_its_changes() {
        let set = ["contact.friction=0.2".to_owned()];
        let session = view_session(Some("servo-box"), &set).unwrap();
        assert_eq!(session.scene.world.params().contact.friction, 0.2);
        let rebuilt = session.rebuilt(|_| {}).unwrap();
        assert_eq!(rebuilt.scene.world.params().contact.friction, 0.2);
        assert!(
            session.origin.contains("--set contact.friction=0.2"),
            "{}",
            session.origin
        );
        let default = view_session(None, &[]).unwrap();
        assert_eq!(
            default.origin,
            crate::app::session::Session::default_scene().origin
        );
    }
}
