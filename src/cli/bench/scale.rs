//! `crumble bench scale`: the cost of a step per body at 1,500 to 100,000 sub-particles, on one
//! and two threads, on a dense packing built the same way at every size, and whether the
//! thread counts give the same state bit for bit.
//!
//! The packing: a square lattice of squares (side 2 cm ± 1 %, each turned by up to ±0.05 rad,
//! spaced at 99.5 % of the side, so that every grain presses on its neighbours) in a box of four
//! fixed walls, with the `pile` preset's material, no gravity and dt = ½ the stability limit of its springs. Every
//! row of the lattice is full, so that no size has room to relax into that another lacks, and
//! the grains push apart and rearrange for [`SETTLE_STEPS`] steps before they are timed, so
//! that every size is timed in the same settled state.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec2;

use super::phases::{PhaseClock, SizedClock};
use super::{
    ROUNDS, build_sentence, fastest_rounds_of, machine_line, phases, program, room_for_report,
    thread_counts, time_steps,
};
use crate::scene::rng::Rng;
use crate::sim::snapshot::state_hash;
use crate::sim::stiffness::POWER_ITERATIONS;
use crate::sim::world::LIMIT_REFRESH_STEPS;
use crate::sim::{
    ContactLaw, Damping, NormalLaw, SubParticle, Wall, WallControl, WallSpan, World, WorldParams,
};

/// The grains' side, m.
const SIDE: f64 = 0.02;
/// Lattice spacing as a fraction of the side.
const SPACING: f64 = 0.995;
/// Steps each packing takes before it is timed: by then its contacts per body have stopped
/// growing, at 1,500 sub-particles as at 100,000.
const SETTLE_STEPS: u64 = 200;
/// Body-steps timed at each size (the step count is this over the body count, rounded up by
/// [`steps_at`]).
pub const DEFAULT_BODY_STEPS: u64 = 3_000_000;
/// The size whose step is also timed phase by phase (the one nearest it of those asked for):
/// that of the two-thread goal.
const BREAKDOWN_BODIES: usize = 20_000;

/// Two copies of one size stepped at the same time, each on one thread: what the machine
/// gives two threads that share nothing but its memory and caches.
struct Ceiling {
    bodies: usize,
    micros_per_step_each: f64,
}

/// One size on one thread count.
struct Row {
    bodies: usize,
    threads: usize,
    steps: u64,
    contacts_per_body: f64,
    micros_per_step: f64,
    hash: u64,
}

impl Row {
    fn micros_per_body_step(&self) -> f64 {
        self.micros_per_step / self.bodies as f64
    }

    fn micros_per_contact_step(&self) -> f64 {
        self.micros_per_body_step() / self.contacts_per_body.max(f64::MIN_POSITIVE)
    }
}

/// Steps timed at a size of `bodies`: about `body_steps` over the body count, rounded up to
/// whole intervals of [`LIMIT_REFRESH_STEPS`] (at least one). The stability limit is estimated
/// once per interval, so every size's window then holds the same share of those estimates:
/// a window of 30 steps would hold one estimate or none, and its phase table would show the
/// power iteration at 5/3 of its share or at nothing, by chance.
fn steps_at(bodies: usize, body_steps: u64) -> u64 {
    (body_steps / bodies.max(1) as u64)
        .max(1)
        .div_ceil(LIMIT_REFRESH_STEPS)
        * LIMIT_REFRESH_STEPS
}

/// One observed step of a world, for the phase clocks.
fn observed_step(world: &mut World, clock: &mut PhaseClock) -> Result<(), String> {
    world.step_observed(clock).map_err(|e| e.to_string())
}

/// One size, built and settled: the world to time and the steps to time it for.
struct Packing {
    world: World,
    steps: u64,
}

/// Times each size in `sizes` on each thread count, about `body_steps` body-steps each.
///
/// Every size is built and settled first; then each timing takes [`ROUNDS`] rounds with the
/// sizes and thread counts taking turns in each (the fastest round counts), so that a slow
/// spell of the machine falls on every size alike and the ratio between sizes holds.
pub fn run(sizes: &[usize], body_steps: u64, report: Option<&Path>) -> Result<(), String> {
    if sizes.is_empty() || sizes.contains(&0) {
        return Err("--sizes: give one or more body counts above 0, e.g. 1500,5000".to_owned());
    }
    room_for_report(report)?;
    let packings = sizes
        .iter()
        .map(|&bodies| {
            let world = dense_packing(bodies)?;
            let steps = steps_at(world.bodies().len(), body_steps);
            Ok(Packing { world, steps })
        })
        .collect::<Result<Vec<Packing>, String>>()?;
    // The phases on one thread at the first and the last size, for the table of their growth.
    let ends: Vec<&Packing> = match packings.as_slice() {
        [first, .., last] => vec![first, last],
        _ => Vec::new(),
    };
    let ends = fastest_rounds_of(
        &ends,
        |packing| {
            let (clock, after) =
                phases::clock_on(1, &packing.world, packing.steps, &observed_step)?;
            Ok(SizedClock {
                bodies: packing.world.bodies().len(),
                steps: packing.steps,
                clock,
                candidate_builds: after.candidate_list_builds()
                    - packing.world.candidate_list_builds(),
            })
        },
        SizedClock::micros_per_step,
    )?;
    let mut breakdown = String::new();
    if let Some(packing) = packings
        .iter()
        .min_by_key(|packing| packing.world.bodies().len().abs_diff(BREAKDOWN_BODIES))
    {
        let table = phases::breakdown(&packing.world, packing.steps, observed_step)?;
        say!("{table}");
        breakdown = format!(
            "\n## Where a step's time goes at {} sub-particles (the same {} steps again on each thread count, the fastest of {ROUNDS} rounds with the thread counts taking turns)\n\n{table}",
            packing.world.bodies().len(),
            packing.steps
        );
    }
    let mut ceilings = Vec::new();
    if thread_counts().len() > 1 {
        let each = fastest_rounds_of(
            &packings,
            |packing| time_two_copies(&packing.world, packing.steps),
            |&micros| micros,
        )?;
        for (packing, each) in packings.iter().zip(each) {
            let bodies = packing.world.bodies().len();
            say!("{bodies} bodies, two copies at once on one thread each: {each:.1} µs/step each");
            ceilings.push(Ceiling {
                bodies,
                micros_per_step_each: each,
            });
        }
    }
    let runs: Vec<(&Packing, usize)> = packings
        .iter()
        .flat_map(|packing| thread_counts().into_iter().map(move |t| (packing, t)))
        .collect();
    let rows = fastest_rounds_of(
        &runs,
        |&(packing, threads)| time_size(packing.world.clone(), packing.steps, threads),
        |row| row.micros_per_step,
    )?;
    for row in &rows {
        let threads = row.threads;
        say!(
            "{} bodies, {}: {} steps, {:.2} contacts per body, {:.1} µs/step, {:.4} µs per body-step",
            row.bodies,
            crate::shown::count(threads, "thread"),
            row.steps,
            row.contacts_per_body,
            row.micros_per_step,
            row.micros_per_body_step()
        );
    }
    let text = summary(&rows, &ceilings);
    say!("{text}");
    let growth = match ends.as_slice() {
        [small, large] => {
            let table = phases::growth(small, large);
            say!("{table}");
            format!(
                "\n## How each phase's cost per body-step grows from {} to {} sub-particles (one thread, the same steps as above, the fastest of {ROUNDS} rounds with the two sizes taking turns)\n\n{table}",
                small.bodies, large.bodies
            )
        }
        _ => String::new(),
    };
    if let Some(path) = report {
        let sizes_arg: Vec<String> = sizes.iter().map(usize::to_string).collect();
        let report_text = format!(
            "# Scaling\n\n\
             Written by `{}bench scale --sizes {} --body-steps {body_steps} \
             --report {}`.{}\n\n\
             Each size is a square lattice of squares (side {SIDE} m ± 1 %, turned by up to \
             ±0.05 rad, spaced at {SPACING} × the side so that every grain presses on its \
             neighbours; every row full, the nearest such lattice to the size asked for) in a box \
             of four fixed walls, with the `pile` preset's material, no gravity and dt = ½ the \
             stability limit of its springs, built the same way at every size and stepped \
             {SETTLE_STEPS} times before it is timed, so that every size is timed settled. About {body_steps} \
             body-steps (rounded up to whole intervals of {LIMIT_REFRESH_STEPS} steps between two \
             estimates of the stability limit, so that each window holds its share of them) \
             are timed at each size and thread count, from the same state, in {ROUNDS} \
             rounds with the sizes and thread counts taking turns in each round, so that a \
             slow spell of the machine falls on every size alike (the fastest round of each is \
             shown); \
             and, to tell the machine's share of a two-thread speed-up from the engine's, two \
             copies of each size at once, one thread each (also the fastest of {ROUNDS}).\n\n{}\n{}{breakdown}{growth}\n{}",
            program(),
            sizes_arg.join(","),
            path.display(),
            build_sentence(),
            table(&rows),
            text,
            machine_line()
        );
        crate::export::write_file(path, &report_text)?;
    }
    Ok(())
}

/// The table of every row.
fn table(rows: &[Row]) -> String {
    let mut text = String::from(
        "| sub-particles | threads | steps timed | contacts per body | µs/step | µs per body-step | µs per contact-step | state hash |\n\
         |---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            text,
            "| {} | {} | {} | {:.2} | {:.1} | {:.4} | {:.4} | `{:016x}` |",
            r.bodies,
            r.threads,
            r.steps,
            r.contacts_per_body,
            r.micros_per_step,
            r.micros_per_body_step(),
            r.micros_per_contact_step(),
            r.hash
        );
    }
    text
}

/// The figures the goals are about: the cost per body-step of the largest size against
/// the smallest's, the speed-up of two threads at each size beside the machine's ceiling for
/// it, and whether the thread counts agree bit for bit.
fn summary(rows: &[Row], ceilings: &[Ceiling]) -> String {
    let mut text = String::new();
    let one: Vec<&Row> = rows.iter().filter(|r| r.threads == 1).collect();
    if let (Some(small), Some(large)) = (one.first(), one.last())
        && large.bodies != small.bodies
    {
        let _ = writeln!(
            text,
            "- One thread: {:.4} µs per body-step at {} sub-particles against {:.4} at {}: {:.2}× \
             (O(N) would be 1).",
            large.micros_per_body_step(),
            large.bodies,
            small.micros_per_body_step(),
            small.bodies,
            large.micros_per_body_step() / small.micros_per_body_step()
        );
        let _ = writeln!(
            text,
            "- Per contact (body–body and wall; the contacts per body differ between sizes): {:.4} µs per contact-step at {} against {:.4} at {}: {:.2}×.",
            large.micros_per_contact_step(),
            large.bodies,
            small.micros_per_contact_step(),
            small.bodies,
            large.micros_per_contact_step() / small.micros_per_contact_step()
        );
    }
    for r in rows.iter().filter(|r| r.threads > 1) {
        if let Some(single) = one.iter().find(|s| s.bodies == r.bodies) {
            let _ = writeln!(
                text,
                "- {} sub-particles: {} threads are {:.2}× as fast as one; the state after the \
                 timed steps is {} on both.",
                r.bodies,
                r.threads,
                single.micros_per_step / r.micros_per_step,
                if single.hash == r.hash {
                    "bit-identical"
                } else {
                    "DIFFERENT"
                }
            );
            if let Some(c) = ceilings.iter().find(|c| c.bodies == r.bodies) {
                let ceiling = 2.0 * single.micros_per_step / c.micros_per_step_each;
                let _ = writeln!(
                    text,
                    "  Two copies stepped at once on one thread each took {:.1} µs/step each \
                     against {:.1} alone: two threads that share nothing but the machine's \
                     memory and caches do {ceiling:.2}× the work of one (the ceiling of any \
                     two-thread speed-up here; 2 on an ideal machine), and the two threads of \
                     one world reach {:.0} % of it.",
                    c.micros_per_step_each,
                    single.micros_per_step,
                    100.0 * single.micros_per_step / r.micros_per_step / ceiling
                );
            }
        }
    }
    text
}

/// Steps two copies of `world` at the same time, each on a thread of its own (a one-thread
/// pool each): µs per step, the mean of the two.
fn time_two_copies(world: &World, steps: u64) -> Result<f64, String> {
    let timings = std::thread::scope(|scope| {
        let copies: Vec<_> = (0..2)
            .map(|_| {
                let mut copy = world.clone();
                scope.spawn(move || time_steps(&mut copy, steps, 1))
            })
            .collect();
        copies
            .into_iter()
            .map(|copy| {
                copy.join()
                    .map_err(|_| "a timing thread panicked".to_owned())?
            })
            .collect::<Result<Vec<_>, String>>()
    })?;
    Ok(timings.iter().map(|t| t.micros_per_step).sum::<f64>() / timings.len() as f64)
}

/// Steps `world` `steps` times on `threads` threads.
fn time_size(mut world: World, steps: u64, threads: usize) -> Result<Row, String> {
    let timing = time_steps(&mut world, steps, threads)?;
    let bodies = world.bodies().len();
    Ok(Row {
        bodies,
        threads,
        steps,
        contacts_per_body: timing.contacts / bodies as f64,
        micros_per_step: timing.micros_per_step,
        hash: state_hash(&world),
    })
}

/// The dense packing of about `bodies` squares, seeded the same at every size: the nearest
/// full lattice (columns ≈ √bodies, rows ≈ bodies / columns, every row complete). A part-filled
/// last row would leave the packing room to relax into, more of it the smaller the packing
/// (1.4 % of the box at 1,500 against 0.2 % at 100,000), so that the sizes would not be timed
/// in the same state.
fn dense_packing(bodies: usize) -> Result<World, String> {
    let columns = (bodies as f64).sqrt().round().max(1.0) as usize;
    let rows = (bodies as f64 / columns as f64).round().max(1.0) as usize;
    let bodies = columns * rows;
    let pitch = SPACING * SIDE;
    let mut world = World::new(WorldParams {
        thickness: 1.0,
        gravity: DVec2::ZERO,
        contact: ContactLaw {
            law: NormalLaw::default(),
            normal_stiffness: 2.0e7,
            tangential_stiffness: 2.0e7,
            friction: 0.5,
            point: Default::default(),
        },
        damping: Damping {
            translational: 5.0,
            rotational: 5.0,
        },
        dt: 1.0,
    });
    let mut rng = Rng::new(1);
    for k in 0..bodies {
        let centre = DVec2::new((k % columns) as f64 + 0.5, (k / columns) as f64 + 0.5) * pitch;
        let half = 0.5 * SIDE * (1.0 + 0.01 * rng.range(-1.0, 1.0));
        let turn = DVec2::from_angle(0.05 * rng.range(-1.0, 1.0));
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(x, y)| centre + turn.rotate(DVec2::new(x, y) * half));
        world.add_body(SubParticle::from_world_polygon(
            &corners, 2500.0, 1.0, k as u32,
        ));
    }
    let (width, height) = (columns as f64 * pitch, rows as f64 * pitch);
    for (name, point, normal) in [
        ("floor", DVec2::ZERO, DVec2::Y),
        ("left", DVec2::ZERO, DVec2::X),
        ("right", DVec2::new(width, 0.0), -DVec2::X),
        ("top", DVec2::new(0.0, height), -DVec2::Y),
    ] {
        let span = WallSpan::Fixed(width.max(height));
        world.add_wall(Wall::new(name, point, normal, WallControl::Fixed, span));
    }
    // The lattice's stability limit needs its contacts: one short step lists them.
    world.set_dt(0.25 * world.critical_time_step());
    world.step().map_err(|e| e.to_string())?;
    let limit = world
        .springs()
        .largest_frequency(&mut Vec::new(), POWER_ITERATIONS);
    let dt = 0.5 * limit.time_step;
    world.set_dt(dt);
    // The grains first push apart and rearrange; every size is timed after the same settling.
    for _ in 0..SETTLE_STEPS {
        world.step().map_err(|e| e.to_string())?;
    }
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each window is a whole number of the stability limit's refresh intervals (50 steps):
    /// 3,000,000 body-steps are 2000 steps at 1500 bodies (40 intervals) and 30 at 100,000,
    /// rounded up to one interval; a size larger than the body-steps still gets one.
    #[test]
    fn windows_hold_whole_refresh_intervals() {
        assert_eq!(LIMIT_REFRESH_STEPS, 50);
        assert_eq!(steps_at(1500, 3_000_000), 2000);
        assert_eq!(steps_at(5000, 3_000_000), 600);
        assert_eq!(steps_at(100_000, 3_000_000), 50);
        assert_eq!(steps_at(64, 8000), 150);
        assert_eq!(steps_at(10_000_000, 3_000_000), 50);
    }
}
