//! `crumble bench pile`: the engine on a settled dense pile — one and two threads, the cost of
//! each phase of a step, and YADE's discs in the same run when `yade` is installed.

use std::fmt::Write as _;
use std::path::Path;

use super::{
    ROUNDS, Timing, build_sentence, fastest_rounds_of, machine_line, program, room_for_report,
    thread_counts, time_steps, yade,
};
use super::{census, phases};
use crate::scene::{self, build, source::SceneSource};
use crate::sim::World;

/// What `bench pile` measures.
pub struct PileOptions {
    /// Polygons in the pile.
    pub bodies: usize,
    /// Steps timed on each thread count.
    pub steps: u64,
    /// Whether to time YADE's discs too (when `yade` is installed).
    pub yade: bool,
}

/// Builds the pile preset scaled to `options.bodies` polygons, settles it, then times
/// `options.steps` steps on each thread count and once more phase by phase.
pub fn run(options: &PileOptions, report: Option<&Path>) -> Result<(), String> {
    room_for_report(report)?;
    let (world, grains) =
        settled_pile(options.bodies).map_err(|e| format!("--bodies {}: {e}", options.bodies))?;
    eprintln!(
        "settled: {} bodies, {} contacts, {} broad-phase candidate pairs, kinetic energy {:.3e} J after {} steps",
        world.bodies().len(),
        world.contacts().len(),
        world.candidate_pairs().len(),
        world.kinetic_energy(),
        world.step_count()
    );
    // YADE settles first (nothing else running), then its rounds take turns with Crumble's.
    let mut discs = options
        .yade
        .then(|| yade::SettledDiscs::start(options.bodies, options.steps));
    let mut contenders: Vec<Contender> = thread_counts()
        .into_iter()
        .map(Contender::Crumble)
        .collect();
    if let Some(Ok(_)) = &discs {
        contenders.push(Contender::Yade);
    }
    let rounds = fastest_rounds_of(
        &contenders,
        |contender| match contender {
            Contender::Crumble(threads) => {
                time_steps(&mut world.clone(), options.steps, *threads).map(Round::Crumble)
            }
            Contender::Yade => Ok(Round::Yade(match &mut discs {
                Some(Ok(discs)) => discs.time_round(),
                _ => Err("YADE was not started".to_owned()),
            })),
        },
        Round::micros_per_step,
    )?;
    let mut lines = String::new();
    let mut timings = Vec::new();
    let mut yade_micros = None;
    for round in rounds {
        let t = match round {
            Round::Crumble(t) => t,
            Round::Yade(micros) => {
                yade_micros = Some(micros);
                continue;
            }
        };
        let line = format!(
            "{}: {:.1} µs/step, {:.0} contacts, {:.4} µs per contact-step",
            crate::shown::count(t.threads, "thread"),
            t.micros_per_step,
            t.contacts,
            t.micros_per_step / t.contacts.max(1.0)
        );
        say!("{line}");
        let _ = writeln!(lines, "- {line}");
        timings.push(t);
    }
    let breakdown = phases::breakdown(&world, options.steps, |world, clock| {
        world.step_observed(clock).map_err(|e| e.to_string())
    })?;
    say!("{breakdown}");
    let census = census_text(&census::take(&world), timings[0].micros_per_step);
    say!("{census}");
    let yade_text = match (discs, yade_micros) {
        (None, _) => "YADE was not timed (run with `--yade`).\n".to_owned(),
        (Some(Ok(discs)), Some(Ok(micros))) => {
            yade_comparison(options, &discs, micros, timings[0].micros_per_step)
        }
        (Some(Err(why)), _) | (_, Some(Err(why))) => format!("YADE was not timed: {why}.\n"),
        (Some(Ok(_)), None) => "YADE was not timed: it timed no round.\n".to_owned(),
    };
    say!("{yade_text}");
    if let Some(path) = report {
        let text = format!(
            "# Benchmarks\n\n\
             Written by `{}bench pile --bodies {} --steps {}{} --report {}`.{}\n\n\
             ## Settled pile\n\n\
             {} random convex polygons{grains} settled under gravity in a box (the `pile` \
             preset, scaled), then {} more steps timed from the same state on each thread \
             count, in {ROUNDS} rounds with the thread counts (and YADE, when it is timed) \
             taking turns (the fastest round of each is shown); {} contacts (body–body) when timing began, dt = {:.3e} s = {:.2} × the \
             stability limit of its springs.\n\n{lines}\n\
             With two threads a loop runs in parallel only when it is long enough to pay for \
             handing chunks to the other thread, which waits for them without sleeping while \
             the step runs (`sim::threads`): the narrow phase, the broad phase's \
             pair search and the bonds from {} pairs, boxes or bonds; the bodies' world vertices and boxes from {} \
             bodies; the wall contacts, the velocities with each body's energy terms, \
             the starting values of the force sums and the pose update from {} bodies; and each \
             contact's force and moments before they are summed from {} contacts. The overlap and \
             motion checks are made as the contacts and velocities are, on their threads, and the \
             failing contact or body is looked for in order only in a step that fails. The sums \
             themselves (kept in the contacts' and the bodies' order so that the result does not \
             depend on the thread count) stay serial. \
             The cost of the narrow phase per pair is measured in `docs/narrow-phase.md` \
             (`cargo run --release --features parry-comparison --example overlap_vs_parry`).\n\n\
             ### Where a step's time goes (the same {} steps again on each thread count, the fastest of {ROUNDS} rounds with the thread counts taking turns)\n\n{breakdown}\n\
             ### The narrow phase's pairs\n\n{census}\n\
             ## Against YADE\n\n{yade_text}\n{}",
            program(),
            options.bodies,
            options.steps,
            if options.yade { " --yade" } else { "" },
            path.display(),
            build_sentence(),
            options.bodies,
            options.steps,
            world.contacts().len(),
            world.params().dt,
            world.dt_ratio(),
            2 * crate::sim::threads::PAIR_CHUNK,
            2 * crate::sim::threads::GEOMETRY_CHUNK,
            2 * crate::sim::threads::BODY_CHUNK,
            2 * crate::sim::threads::PAIR_CHUNK,
            options.steps,
            machine_line(),
        );
        crate::export::write_file(path, &text)?;
    }
    Ok(())
}

/// The census of the settled pile's pairs, and what skipping the pairs beyond a kept
/// separating edge saves of a one-thread step of `step_micros` µs.
fn census_text(census: &census::Census, step_micros: f64) -> String {
    let percent = |part: f64, whole: f64| 100.0 * part / whole.max(f64::MIN_POSITIVE);
    format!(
        "At the start of the timed steps: {} candidate pairs in the broad phase's list, {} of \
         them with overlapping boxes (clipped by the narrow phase), {} of those overlapping. \
         The {} pairs whose boxes overlap but whose polygons do not are {:.1} % of the pairs \
         clipped. Timed on one thread in this run (fastest of {} rounds, the kinds taking \
         turns): a separated pair clips in {:.0} ns, an overlapping one in {:.0} ns. Clipping \
         the separated pairs would take {:.1} µs per step, {:.1} % of the clipping ({:.1} µs) \
         and {:.1} % of the one-thread step above.\n\n\
         Of the separated pairs, {} ({:.1} %) lie beyond an edge of the second polygon: the \
         narrow phase keeps that edge from step to step (`sim::separation`) and, while the pair \
         is still beyond it, does not clip the pair, which changes no result. Checking the edge \
         takes {:.0} ns against {:.0} ns for clipping those pairs, which saves {:.1} µs per \
         step: without it the one-thread step above would take {:.1} % longer. The others are apart only across an edge \
         of the first polygon, which cannot be shown to give the clipping's answer, and are \
         clipped.\n",
        census.candidates,
        census.boxes_overlap,
        census.overlapping,
        census.separated(),
        percent(census.separated() as f64, census.boxes_overlap as f64),
        ROUNDS,
        census.separated_nanos,
        census.overlapping_nanos,
        census.separated_micros(),
        percent(census.separated_micros(), census.clipping_micros()),
        census.clipping_micros(),
        percent(census.separated_micros(), step_micros),
        census.beyond_an_edge,
        percent(census.beyond_an_edge as f64, census.separated() as f64),
        census.beyond_check_nanos,
        census.beyond_clip_nanos,
        census.skip_saves_micros(),
        percent(census.skip_saves_micros(), step_micros),
    )
}

/// Who a round of `bench pile` times: Crumble on a thread count, or YADE's discs.
enum Contender {
    Crumble(usize),
    Yade,
}

/// What a round timed.
enum Round {
    Crumble(Timing),
    /// YADE's µs per step, or why it could not be timed.
    Yade(Result<f64, String>),
}

impl Round {
    /// µs per step (a YADE round that failed counts as the slowest).
    fn micros_per_step(&self) -> f64 {
        match self {
            Round::Crumble(t) => t.micros_per_step,
            Round::Yade(micros) => *micros.as_ref().unwrap_or(&f64::INFINITY),
        }
    }
}

/// YADE's discs, their fastest round (`yade_micros`, µs per step) and the ratio to
/// `crumble_micros` (Crumble's one-thread µs/step).
fn yade_comparison(
    options: &PileOptions,
    discs: &yade::SettledDiscs,
    yade_micros: f64,
    crumble_micros: f64,
) -> String {
    format!(
        "YADE {} (`yade -j1`, the script `{}`): {} spheres held in a plane (2D discs), radius \
         9.5 mm ± 15 %, linear Cundall–Strack contacts, settled under gravity in a box for {} \
         steps, then {} steps timed in each of the {ROUNDS} rounds of the settled pile, \
         taking turns with Crumble's thread counts (the fastest shown): {:.1} µs/step with {} contacts, one thread.\n\n\
         Crumble's {} polygons on one thread: {:.1} µs/step, {:.2}× YADE's time per step \
         (below 1: Crumble is faster). Polygons cost more per contact than discs: each \
         contact clips two polygons.\n",
        discs.version,
        yade::SCRIPT_NAME,
        discs.bodies,
        discs.settle_steps,
        discs.steps,
        yade_micros,
        discs.contacts,
        options.bodies,
        crumble_micros,
        crumble_micros / yade_micros
    )
}

/// The `pile` preset with `bodies` polygons (box and generation region scaled by
/// √(bodies / the preset's count), so the packing is the same), stepped to the end of its
/// settling time; with its grains' shape as the scene gives it, for the report.
pub fn settled_pile(bodies: usize) -> Result<(World, String), String> {
    let (origin, text) = scene::read("pile").map_err(|e| e.to_string())?;
    let source = SceneSource::parse(&origin, &text).map_err(|e| e.to_string())?;
    let (mut spec, problems) = source.spec().map_err(|e| e.to_string())?;
    let preset_count: usize = spec.generate.iter().map(|g| g.count).sum();
    let scale = (bodies as f64 / preset_count.max(1) as f64).sqrt();
    let grains = spec.generate.first().map_or(String::new(), |g| {
        format!(
            " ({}–{} vertices, {}–{} m across)",
            g.vertices[0], g.vertices[1], g.size[0], g.size[1]
        )
    });
    for generator in &mut spec.generate {
        generator.count = bodies;
        generator.max = [generator.max[0] * scale, generator.max[1] * scale];
    }
    for wall in &mut spec.walls {
        wall.point = [wall.point[0] * scale, wall.point[1] * scale];
        wall.length = wall.length.map(|l| l * scale);
    }
    let scene = build::build(&source, spec, problems).map_err(|e| {
        format!(
            "the `pile` preset scaled to {bodies} polygons cannot be built (its box shrinks \
             with the count; a few dozen polygons or more fit):\n{e}"
        )
    })?;
    let mut world = scene.world;
    let steps = scene.end.map_or(0, |end| end.steps(world.params().dt));
    for _ in 0..steps {
        world.step().map_err(|e| e.to_string())?;
    }
    Ok((world, grains))
}
