//! `crumble presets`, `crumble check SCENE` and `crumble run SCENE --out DIR`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::pictures::{self, PeriodicOptions, PeriodicOutputs};
use super::{continuation, interrupt, video};
use crate::analysis::stress::{ContactRecord, contact_records};
use crate::export::csv::{write_breaks, write_contacts, write_history};
use crate::export::{
    checkpoint, create_folder, make_room_for, read_text_file, remove_if_there, summary,
    summary::EarlyEnd, to_file, write_file,
};
use crate::protocol::BiaxialSpec;
use crate::scene::{self, Scene, presets};
use crate::shown;
use crate::sim::contact::NormalLaw;
use crate::simulation::Simulation;

/// Prints the embedded presets, one a line: the name, then the description.
pub fn presets() {
    let width = presets::PRESETS
        .iter()
        .map(|preset| preset.name.chars().count())
        .max()
        .unwrap_or(0);
    for preset in presets::PRESETS {
        let description = scene::spec_from_toml(preset.name, preset.text)
            .ok()
            .and_then(|spec| spec.description)
            .unwrap_or_default();
        say!("{:<width$}  {description}", preset.name);
    }
}

/// The most threads `--threads` takes per core of the machine: the pool's threads wait for
/// work without sleeping, so threads beyond the cores slow a run down (100,000 of them did
/// not finish the 658 steps of `collision` in 100 s on 2 cores).
#[cfg(feature = "parallel")]
const THREADS_PER_CORE: usize = 4;

/// Sets up `threads` worker threads (with the `parallel` feature, from 1 to
/// [`THREADS_PER_CORE`] × the machine's cores; without it only 1 is accepted). `None` leaves
/// the default.
pub fn configure_threads(threads: Option<usize>) -> Result<(), String> {
    let Some(threads) = threads else {
        return Ok(());
    };
    #[cfg(feature = "parallel")]
    {
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let most = (THREADS_PER_CORE * cores).max(2);
        if !(1..=most).contains(&threads) {
            return Err(format!(
                "--threads {threads}: from 1 to {most} on this machine ({THREADS_PER_CORE} × its \
                 {cores} cores: threads beyond the cores only wait on each other, spinning)"
            ));
        }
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
                "--threads {threads}: this build is single-threaded (it was built without the `parallel` feature)"
            ))
        }
    }
}

/// Checks a scene and prints its resolved parameters, the critical time step and the body
/// count, with the `--set` overrides `set` applied; the error lists every problem of a bad
/// scene.
pub fn check(scene_arg: &str, set: &[String]) -> Result<(), String> {
    let scene = load_with_overrides(scene_arg, set)?;
    let world = &scene.world;
    let params = world.params();
    let spec = &scene.spec;
    say!("scene        {}", scene.name);
    if !scene.description.is_empty() {
        say!("description  {}", scene.description);
    }
    say!("seed         {}", scene.seed);
    say!("bodies       {}", world.bodies().len());
    say!("walls        {}", world.walls().len());
    say!("thickness    {} m", shown::number(params.thickness));
    say!(
        "density      {} kg/m³",
        shown::number(spec.material.density)
    );
    say!(
        "gravity      ({}, {}) m/s²",
        shown::number(params.gravity.x),
        shown::number(params.gravity.y)
    );
    let line_of_action = match params.contact.law {
        NormalLaw::AreaOverChord => format!("force at the {}", params.contact.point.name()),
        NormalLaw::OverlapPotential => "force on its own line of action".to_owned(),
    };
    say!(
        "contact      {} law, k_n = {:e} N/m, k_t = {:e} N/m, μ = {}, {line_of_action}",
        params.contact.law.name(),
        params.contact.normal_stiffness,
        params.contact.tangential_stiffness,
        shown::number(params.contact.friction),
    );
    say!(
        "damping      c_t = {} 1/s, c_r = {} 1/s",
        shown::number(params.damping.translational),
        shown::number(params.damping.rotational)
    );
    let dt_crit = world.critical_time_step();
    say!("dt_crit      {dt_crit:.4e} s");
    say!(
        "dt           {:.4e} s = {} × dt_crit",
        params.dt,
        shown::decimals(params.dt / dt_crit, 3)
    );
    let limit = world.stability_limit();
    say!(
        "stability    limit of the springs at step 0: {}",
        match limit.body {
            Some(body) => format!(
                "{:.4e} s (dt = {} × it; fastest mode in body {body})",
                limit.time_step,
                shown::decimals(params.dt / limit.time_step, 3)
            ),
            None => "none yet (no contacts or bonds)".to_owned(),
        }
    );
    if let Some(fidelity) = spec.fidelity {
        say!("fidelity     {} ({})", fidelity.name(), fidelity.describe());
    }
    match (scene.end, &scene.biaxial) {
        (Some(end), _) => say!(
            "end          after {}",
            shown::count(end.steps(params.dt), "step")
        ),
        (None, Some((test, _))) => say!("end          {}", biaxial_end(test, params.dt)),
        (None, None) => say!("end          none (give --steps to `run`)"),
    }
    say!(
        "output       a history row every {}",
        shown::count(scene.output_every, "step")
    );
    for note in &scene.notes {
        say!("note         {note}");
    }
    Ok(())
}

/// When a biaxial test ends, in words: its shear's length in steps at the time step `dt`
/// (ε_a / ε̇ of simulated time), and the stages before it, each of which stops the run if it
/// outlasts `max_stage_time`.
fn biaxial_end(test: &BiaxialSpec, dt: f64) -> String {
    let shear_steps = (test.max_axial_strain / test.axial_strain_rate / dt).ceil();
    let stage_steps = (test.max_stage_time / dt).ceil();
    format!(
        "when its biaxial test does: shear at ε̇ = {} /s to ε_a = {} takes about {} steps at \
         this dt, after compaction and confinement at σ₃ = {:e} Pa (each at most {} s = {} \
         steps)",
        shown::number(test.axial_strain_rate),
        shown::number(test.max_axial_strain),
        shown::number(shear_steps),
        test.confining_stress,
        shown::number(test.max_stage_time),
        shown::number(stage_steps)
    )
}

/// Tells, on the standard error, what the check noticed of `scene` that does not stop it (bodies
/// that start in contact): for a run from its step 0.
pub fn tell_notes(scene: &Scene) {
    for note in &scene.notes {
        eprintln!("note: {note}");
    }
}

/// The scene `path_or_preset` with the `KEY=VALUE` changes applied, built and checked.
pub fn load_with_overrides(path_or_preset: &str, set: &[String]) -> Result<Scene, String> {
    let (origin, text) = text_with_overrides(path_or_preset, set)?;
    scene::from_toml(&origin, &text).map_err(|e| e.to_string())
}

/// The TOML text of the scene `path_or_preset` with the `KEY=VALUE` changes applied, not yet
/// built, and its origin for messages (which names the changes).
pub fn text_with_overrides(
    path_or_preset: &str,
    set: &[String],
) -> Result<(String, String), String> {
    let (origin, text) = scene::read(path_or_preset).map_err(|e| e.to_string())?;
    if set.is_empty() {
        return Ok((origin, text));
    }
    let assignments = set
        .iter()
        .map(|a| scene::overrides::parse_assignment(a))
        .collect::<Result<Vec<_>, _>>()?;
    let text = scene::overrides::apply(&text, &assignments).map_err(|e| format!("--set: {e}"))?;
    Ok((format!("{origin} with --set {}", set.join(" --set ")), text))
}

/// `--fidelity NAME` as the `--set` it means (`fidelity="NAME"`; the scene checks the name).
pub fn fidelity_set(fidelity: Option<String>) -> Vec<String> {
    fidelity
        .map(|name| format!("fidelity=\"{name}\""))
        .into_iter()
        .collect()
}

/// The checkpoint a run that stopped writes into its output folder, when `--save` names none.
pub(super) const STOPPED_CHECKPOINT: &str = "last-good-state.json";

/// The options of `crumble run` besides the scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Steps to run (default: the scene's own end).
    pub steps: Option<u64>,
    /// The output folder.
    pub out: PathBuf,
    /// A checkpoint to start from instead of step 0.
    pub resume: Option<PathBuf>,
    /// Where to write a checkpoint of the final state.
    pub save: Option<PathBuf>,
    /// A contacts dump every this many steps.
    pub contacts_every: Option<u64>,
    /// Frames, roses and VTK files every so many steps.
    pub periodic: PeriodicOptions,
    /// A video of the frames to encode with ffmpeg at the end.
    pub video: Option<PathBuf>,
    /// Whether to plot the history's columns into `plots/`.
    pub plots: bool,
    /// Go on with the run the output folder holds ([`continuation::session`]): `steps`
    /// counts from step 0, as for a run from its start.
    pub go_on: bool,
}

/// How a run went: why it ended early (a stability error, Ctrl-C), if it did, its wall-clock
/// time, and whether its last step has no history row yet.
struct Outcome {
    early: Option<EarlyEnd>,
    seconds: f64,
    unrecorded: bool,
}

/// Runs a scene (or a checkpoint of one) and writes its outputs: `history.csv`,
/// `summary.json`, `breaks.csv` (with breakage), a checkpoint (with `--save`; a run that
/// stopped also writes [`STOPPED_CHECKPOINT`] in the folder), contacts dumps every
/// `contacts_every` steps (each with its history row), the periodic frames, roses and VTK files, the history's plots (with `plots`), and at the end the video of the frames.
/// With `go_on`, the session [`continuation::session`] finds to run, if any.
pub fn run(scene: &Scene, options: &RunOptions) -> Result<(), String> {
    if !options.go_on {
        return run_session(scene, options);
    }
    match continuation::session(scene, options)? {
        Some(session) => run_session(scene, &session),
        None => Ok(()),
    }
}

/// [`run`] of one session: from the scene's step 0 or from `options.resume`.
fn run_session(scene: &Scene, options: &RunOptions) -> Result<(), String> {
    if options.video.is_some() && options.periodic.frames_every.is_none() {
        return Err("--video needs --frames-every K: the video is made of the frames".to_owned());
    }
    pictures::check_interval("--contacts-every", options.contacts_every)?;
    if let Some(path) = &options.save {
        make_room_for(path, "the checkpoint")?;
    }
    if let Some(path) = &options.video {
        make_room_for(path, "the video")?;
        video::check()?;
    }
    if options.resume.is_none() {
        tell_notes(scene);
    }
    let mut simulation = start(scene, options.resume.as_deref())?;
    let limit = step_limit(scene, options.steps, &simulation)?;
    let out = options.out.as_path();
    // Before the output folder is made: once it is there, Ctrl-C keeps the run's state.
    interrupt::catch("the run stops after this step and keeps its state".to_owned());
    create_folder(out)?;
    let first_step = simulation.world.step_count();
    let mut periodic = PeriodicOutputs::new(out, &scene.name, options.periodic, first_step)?;
    let outcome = advance(
        &mut simulation,
        limit,
        out,
        options.contacts_every,
        &mut periodic,
    )?;
    // A run that stopped keeps its last good state in its folder (besides --save's file), to
    // be looked at in the viewer (`view --resume`) or, interrupted, to be gone on with.
    let stopped_state = outcome
        .early
        .is_some()
        .then(|| out.join(STOPPED_CHECKPOINT));
    let checkpoints: Vec<&PathBuf> = options.save.iter().chain(&stopped_state).collect();
    // Their record is the run's history as a run that went on would have it: without the row
    // of the step it ended at when that step is off the output interval, which the outputs show.
    let saved = (!checkpoints.is_empty()).then(|| checkpoint::save(scene, &simulation));
    if outcome.unrecorded && !matches!(outcome.early, Some(EarlyEnd::Failed(_))) {
        simulation.record();
    }
    let steps_run = simulation.world.step_count() - first_step;
    let summary = summary::of_run(
        scene,
        &simulation,
        steps_run,
        outcome.seconds,
        outcome.early.as_ref(),
    );
    write_outputs(&simulation, out, &summary)?;
    if options.plots {
        pictures::write_history_plots(
            &out.join("plots"),
            &simulation.history,
            &simulation.protocol,
        )?;
    }
    if let Some(text) = saved {
        for path in checkpoints {
            write_file(path, text.clone())?;
        }
    }
    let stale_state = out.join(STOPPED_CHECKPOINT);
    if options.go_on && stopped_state.is_none() && options.save.as_ref() != Some(&stale_state) {
        // The state a session stopped with, once the run has gone on to its end.
        remove_if_there(&stale_state)?;
    }
    eprintln!(
        "{}: {} in {:.2} s ({:.0} steps/s), now at step {}{}; outputs in {}",
        scene.name,
        shown::count(steps_run, "step"),
        outcome.seconds,
        summary["steps_per_second"].as_f64().unwrap_or(0.0),
        simulation.world.step_count(),
        simulation
            .stage()
            .map_or(String::new(), |s| format!(", stage {}", s.name())),
        out.display()
    );
    if let (Some(early), Some(path)) = (outcome.early, stopped_state) {
        let path = path.display();
        let kept = format!("is in {} and in the checkpoint {path}", out.display());
        let view = format!("`crumble view` on the same scene and --set, with --resume {path}");
        return Err(match early {
            EarlyEnd::Failed(failure) => {
                format!(
                    "{failure}\nthe run stopped; its last good state {kept} (to look at it: {view})"
                )
            }
            EarlyEnd::Interrupted => format!(
                "interrupted ({}) at step {}; the run's state {kept} (to run on from it: {}, \
                 whose outputs are then the whole run's; to look at it: {view})",
                interrupt::SIGNALS,
                simulation.world.step_count(),
                if options.go_on || options.resume.is_none() {
                    "the same command with --continue".to_owned()
                } else {
                    format!(
                        "the same command with --resume {path}{}",
                        options.steps.map_or(String::new(), |steps| format!(
                            " and --steps {} (the steps still to run)",
                            steps - steps_run
                        ))
                    )
                }
            ),
        });
    }
    match &options.video {
        Some(path) => video::encode(periodic.frames(), path),
        None => Ok(()),
    }
}

/// The simulation of `scene` at step 0, or resumed from the checkpoint at `resume`.
fn start(scene: &Scene, resume: Option<&Path>) -> Result<Simulation, String> {
    match resume {
        Some(path) => resumed(scene, path),
        None => Ok(Simulation::new(scene)),
    }
}

/// The simulation of `scene` resumed from the checkpoint at `path`; an error, naming the file,
/// if it cannot be read or is not a checkpoint of this scene.
pub fn resumed(scene: &Scene, path: &Path) -> Result<Simulation, String> {
    let text = read_text_file(path, "the checkpoint")?;
    checkpoint::load(scene, &text).map_err(|e| format!("{}: {e}", path.display()))
}

/// How many steps to run: `steps` if given, else up to the scene's own end (its step, whatever
/// step a resumed run starts from); a protocol that ends by itself (a biaxial test) runs until
/// it does.
fn step_limit(scene: &Scene, steps: Option<u64>, simulation: &Simulation) -> Result<u64, String> {
    match (steps, scene.end) {
        (Some(steps), _) => Ok(steps),
        (None, Some(end)) => Ok(end
            .steps(simulation.world.params().dt)
            .saturating_sub(simulation.world.step_count())),
        (None, None) if simulation.protocol.ends_by_itself() => Ok(u64::MAX),
        (None, None) => Err(format!(
            "{}: the scene has no end condition (time.steps or time.duration): give --steps",
            scene.name
        )),
    }
}

/// Advances up to `limit` steps (or to the run's own end, or Ctrl-C), with a contacts dump
/// into `out/contacts/` every `contacts_every` steps (each with its history row) and the
/// `periodic` outputs when they are due (from the first step on), showing a progress bar on
/// a terminal. The row of the step it ends at, when that step has none, is left to the caller
/// (its checkpoint is taken without it).
fn advance(
    simulation: &mut Simulation,
    limit: u64,
    out: &Path,
    contacts_every: Option<u64>,
    periodic: &mut PeriodicOutputs,
) -> Result<Outcome, String> {
    if contacts_every.is_some() {
        let records = contact_records(&simulation.world);
        dump_contacts(out, &records, simulation.world.step_count())?;
    }
    periodic.at_step(simulation)?;
    let progress = progress_bar(if limit == u64::MAX { 0 } else { limit });
    let started = Instant::now();
    let mut early = None;
    // Whether the last step taken has no history row.
    let mut unrecorded = false;
    for k in 0..limit {
        if interrupt::pressed() {
            early = Some(EarlyEnd::Interrupted);
            break;
        }
        match simulation.advance() {
            Err(error) => {
                early = Some(EarlyEnd::Failed(error.to_string()));
                break;
            }
            Ok(recorded) => {
                let step = simulation.world.step_count();
                if contacts_every.is_some_and(|n| step.is_multiple_of(n)) {
                    let records = if recorded {
                        contact_records(&simulation.world)
                    } else {
                        simulation.record()
                    };
                    dump_contacts(out, &records, step)?;
                    unrecorded = false;
                } else {
                    unrecorded = !recorded;
                }
                periodic.at_step(simulation)?;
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
    Ok(Outcome {
        early,
        seconds,
        unrecorded,
    })
}

/// Writes `out/contacts/contacts-<step>.csv`.
fn dump_contacts(out: &Path, records: &[ContactRecord], step: u64) -> Result<(), String> {
    let folder = out.join("contacts");
    create_folder(&folder)?;
    to_file(&folder.join(format!("contacts-{step}.csv")), |w| {
        write_contacts(w, records)
    })
}

/// Writes `history.csv`, `breaks.csv` (with bonds) and `summary.json` into `out`.
fn write_outputs(
    simulation: &Simulation,
    out: &Path,
    run_summary: &serde_json::Value,
) -> Result<(), String> {
    let world = &simulation.world;
    to_file(&out.join("history.csv"), |w| {
        write_history(w, &simulation.history)
    })?;
    if !world.bonds().is_empty() {
        to_file(&out.join("breaks.csv"), |w| {
            write_breaks(w, world.breaks(), |step| {
                simulation.stage_name_at(step).to_owned()
            })
        })?;
    }
    to_file(&out.join(summary::FILE), |w| summary::write(w, run_summary))
}

/// A progress bar of `total` steps (0: unknown) on a terminal; none otherwise.
pub(super) fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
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
