//! `crumble bench paper`: a biaxial scene (the paper's test B by default) run to the start of
//! its shear stage, then its shear steps timed on one and two threads, phase by phase with the
//! protocol and the analysis; optionally the whole test, timed from step 0 to its end.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::{
    ROUNDS, build_sentence, fastest_rounds, machine_line, on_threads, program, room_for_report,
};
use super::{drift, phases};
use crate::cli::run::{fidelity_set, load_with_overrides};
use crate::protocol::Stage;
use crate::simulation::Simulation;

/// What `bench paper` measures.
pub struct PaperOptions {
    /// The scene (a file or a preset with a biaxial test).
    pub scene: String,
    /// Shear steps timed on each thread count.
    pub steps: u64,
    /// Whether to run the whole test on to its end and report its wall time.
    pub whole: bool,
    /// Whether to time, in the same run, a settled pile of as many bodies (the engine alone:
    /// no protocol, no analysis, no bonds) against the scene's shear steps, per contact.
    pub against_pile: bool,
    /// A fidelity preset applied to the scene (`--fidelity`), or `None` for the scene's own
    /// time step and strain rate.
    pub fidelity: Option<String>,
}

/// Runs the scene to the start of shear, times the shear steps, and reports.
pub fn run(options: &PaperOptions, report: Option<&Path>) -> Result<(), String> {
    room_for_report(report)?;
    let scene = load_with_overrides(&options.scene, &fidelity_set(options.fidelity.clone()))?;
    // The preset as the scene resolved it (its time step and strain rate), for the report.
    let preset = scene.spec.fidelity.map_or(String::new(), |fidelity| {
        format!(
            " at fidelity `{}` ({}: here dt = {:.3} × the a-priori dt_crit)",
            fidelity.name(),
            fidelity.describe(),
            scene.world.dt_fraction()
        )
    });
    if scene.biaxial.is_none() {
        return Err(format!(
            "{}: `bench paper` needs a scene with a biaxial test ([biaxial])",
            options.scene
        ));
    }
    let mut simulation = Simulation::new(&scene);
    let started = Instant::now();
    while simulation.stage() != Some(Stage::Shear) {
        if simulation.finished() {
            return Err(format!("{}: the test ended before shear", options.scene));
        }
        simulation.advance().map_err(|e| e.to_string())?;
    }
    let to_shear = (
        simulation.world.step_count(),
        started.elapsed().as_secs_f64(),
    );
    let world = &simulation.world;
    let state = format!(
        "{} sub-particles, {} intact bonds of {}, {} contacts ({} with walls), dt = {:.3e} s = \
         {:.2} × the stability limit of its springs",
        world.bodies().len(),
        world.bonds().iter().filter(|b| b.is_intact()).count(),
        world.bonds().len(),
        world.contacts().len() + world.wall_contacts().len(),
        world.wall_contacts().len(),
        world.params().dt,
        world.dt_ratio()
    );
    eprintln!(
        "start of shear after {} steps ({:.1} s): {state}",
        to_shear.0, to_shear.1
    );
    let mut lines = String::new();
    let mut one_thread = 0.0;
    let timings = fastest_rounds(
        |&threads| {
            Ok((
                threads,
                time_advances(&mut simulation.clone(), options.steps, threads)?,
            ))
        },
        |&(_, micros)| micros,
    )?;
    for (threads, micros) in timings {
        if threads == 1 {
            one_thread = micros;
        }
        let line = format!(
            "{}: {micros:.1} µs/step",
            crate::shown::count(threads, "thread")
        );
        say!("{line}");
        let _ = writeln!(lines, "- {line}");
    }
    let breakdown = phase_breakdown(&simulation, options.steps)?;
    say!("{breakdown}");
    let every_step = {
        let mut each = simulation.clone();
        each.set_output_every(1);
        phase_breakdown(&each, options.steps)?
    };
    let against_pile = if options.against_pile {
        let text = pile_comparison(&simulation, one_thread, options.steps)?;
        say!("{text}");
        format!("## Against the engine alone\n\n{text}\n")
    } else {
        String::new()
    };
    let whole = if options.whole {
        let line = whole_test(&mut simulation, to_shear)?;
        say!("{line}");
        format!("## The whole test\n\n{line}\n\n")
    } else {
        String::new()
    };
    if let Some(path) = report {
        let text = format!(
            "# Benchmark: {name}{preset}\n\n\
             Written by `{}bench paper --scene {name} --steps {}{}{}{} \
             --report {}`.{}\n\n\
             ## Shear\n\n\
             `{name}`{preset} run through compaction and confinement to the start of shear ({} steps, \
             {:.1} s on the default thread count): {state}. Then {} shear steps timed from that \
             state on each thread count, each step with the protocol's wall controls and a \
             history row every {} steps, as `crumble run` takes them, in {ROUNDS} rounds with \
             the thread counts taking turns (the fastest round of each is shown).\n\n{lines}\n\
             ### Where a step's time goes (the same {} steps again on each thread count, the fastest of {ROUNDS} rounds with the thread counts taking turns)\n\n{breakdown}\n\
             The analysis runs only at a history row. The same steps with a row at every \
             step (`output.every = 1`):\n\n{every_step}\n\
             {against_pile}{whole}{}",
            program(),
            options.steps,
            if options.whole { " --whole" } else { "" },
            if options.against_pile {
                " --against-pile"
            } else {
                ""
            },
            options
                .fidelity
                .as_ref()
                .map_or(String::new(), |name| format!(" --fidelity {name}")),
            path.display(),
            build_sentence(),
            to_shear.0,
            to_shear.1,
            options.steps,
            scene.output_every,
            options.steps,
            machine_line(),
            name = options.scene,
        );
        crate::export::write_file(path, &text)?;
    }
    Ok(())
}

/// The scene's shear steps on one thread (`micros` per step, timed from `simulation`) against
/// a settled pile of as many bodies (the engine alone), per contact-step, timed now.
fn pile_comparison(simulation: &Simulation, micros: f64, steps: u64) -> Result<String, String> {
    let scene_contacts = {
        let world = &simulation.world;
        (world.contacts().len() + world.wall_contacts().len()) as f64
    };
    let bodies = simulation.world.bodies().len();
    let (mut pile, _) = super::pile::settled_pile(bodies)?;
    let engine = super::time_steps(&mut pile, steps, 1)?;
    let (scene_cost, pile_cost) = (
        micros / scene_contacts.max(1.0),
        engine.micros_per_step / engine.contacts.max(1.0),
    );
    Ok(format!(
        "On one thread: the scene's shear steps {micros:.1} µs/step with {scene_contacts:.0} \
         contacts at the start, {scene_cost:.4} µs per contact-step; a settled `pile` of \
         {bodies} polygons (no protocol, no analysis, no bonds) {:.1} µs/step with {:.0} \
         contacts, {pile_cost:.4} µs per contact-step. Ratio {:.2} (scene over pile).",
        engine.micros_per_step,
        engine.contacts,
        scene_cost / pile_cost
    ))
}

/// Continues `simulation` to the end of its test and says how long the whole of it took,
/// counting the `to_shear` (steps, seconds) it took to reach shear.
fn whole_test(simulation: &mut Simulation, to_shear: (u64, f64)) -> Result<String, String> {
    drift::probe();
    let started = Instant::now();
    while !simulation.finished() {
        simulation.advance().map_err(|e| e.to_string())?;
    }
    let seconds = to_shear.1 + started.elapsed().as_secs_f64();
    drift::probe();
    let steps = simulation.world.step_count();
    Ok(format!(
        "The whole test, step 0 to its end on the default thread count: {steps} steps in \
         {seconds:.1} s ({:.1} µs/step on average; {} steps and {:.1} s of them before shear).",
        seconds * 1e6 / steps.max(1) as f64,
        to_shear.0,
        to_shear.1
    ))
}

/// Times `steps` advances of `simulation` on `threads` threads; µs per step.
fn time_advances(simulation: &mut Simulation, steps: u64, threads: usize) -> Result<f64, String> {
    on_threads(threads, || -> Result<f64, String> {
        let started = Instant::now();
        for _ in 0..steps {
            simulation.advance().map_err(|e| e.to_string())?;
        }
        Ok(started.elapsed().as_secs_f64() * 1e6 / steps.max(1) as f64)
    })?
}

/// What each phase of `steps` advances of `simulation` costs on each thread count.
fn phase_breakdown(simulation: &Simulation, steps: u64) -> Result<String, String> {
    phases::breakdown(simulation, steps, |simulation, clock| {
        simulation
            .advance_observed(clock)
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
}
