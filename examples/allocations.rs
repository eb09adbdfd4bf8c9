//! How many heap allocations a step makes, and the most that fewer of them could save: the
//! idea "fewer allocations per step" of the faster-step work, measured rather than assumed.
//!
//! ```sh
//! cargo run --release --example allocations -- --report docs/allocations.md
//! ```
//!
//! This program counts every allocation through an instrumented global allocator (its own:
//! the `crumble` program keeps the system's). On one thread it counts, over `--steps` steps
//! (default 2000):
//!
//! - the settled pile of `bench pile` (1500 polygons, `World::step` alone);
//! - `paper-b-small` from the start of its shear stage, stepped as `crumble run` steps it
//!   (`Simulation::advance`: the protocol, the step and a history row every 100 steps).
//!
//! In the same run it times allocating and freeing blocks of each run's mean size, as many as
//! the run allocated, and writing a step's bytes into fresh memory rather than a reused
//! buffer, and sets that time beside the run's own: the most that removing every allocation
//! could save.

use std::alloc::System;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use crumble::cli::bench::{machine_line, on_threads, pile::settled_pile, room_for_report};
use crumble::export::write_file;
use crumble::scene;
use crumble::simulation::Simulation;
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Polygons in the pile (as `bench pile` builds it by default).
const PILE_BODIES: usize = 1500;

/// What one run allocated, and how long it took.
struct Count {
    what: String,
    steps: u64,
    seconds: f64,
    allocations: usize,
    bytes: usize,
}

impl Count {
    /// `steps` calls of `step`, counted and timed.
    fn of(
        what: String,
        steps: u64,
        mut step: impl FnMut() -> Result<(), String>,
    ) -> Result<Self, String> {
        let region = Region::new(GLOBAL);
        let started = Instant::now();
        for _ in 0..steps {
            step()?;
        }
        let seconds = started.elapsed().as_secs_f64();
        let change = region.change();
        Ok(Self {
            what,
            steps,
            seconds,
            allocations: change.allocations + change.reallocations,
            bytes: change.bytes_allocated,
        })
    }

    /// A line of the report: the counts per step and the bound on what they cost.
    fn line(&self) -> String {
        let per_step = self.allocations as f64 / self.steps as f64;
        let bytes_per_step = self.bytes / self.steps as usize;
        let mean_bytes = self.bytes / self.allocations.max(1);
        let blocks = allocation_seconds(self.allocations, mean_bytes);
        let fresh = fresh_memory_seconds(bytes_per_step, self.steps);
        let micros = |seconds: f64| seconds * 1e6 / self.steps as f64;
        format!(
            "{}: {per_step:.1} allocations per step ({bytes_per_step} bytes per step, \
             {mean_bytes} bytes each on average), {:.1} µs per step. In this run, allocating \
             and freeing as many blocks of that size took {:.2} µs per step, and writing a \
             step's bytes into fresh memory rather than a reused buffer {:.2} µs more: \
             {:.2} % of the step together, the most that fewer allocations could save.",
            self.what,
            micros(self.seconds),
            micros(blocks),
            micros(fresh),
            100.0 * (blocks + fresh) / self.seconds
        )
    }
}

/// How much longer writing `bytes` bytes into a freshly allocated block takes than into a
/// reused one, `steps` times, s (at least 0).
fn fresh_memory_seconds(bytes: usize, steps: u64) -> f64 {
    let started = Instant::now();
    for _ in 0..steps {
        let mut block: Vec<u8> = Vec::with_capacity(bytes);
        block.resize(bytes, 1);
        std::hint::black_box(&block);
    }
    let fresh = started.elapsed().as_secs_f64();
    let mut reused = vec![0u8; bytes];
    let started = Instant::now();
    for _ in 0..steps {
        reused.fill(1);
        std::hint::black_box(&reused);
    }
    (fresh - started.elapsed().as_secs_f64()).max(0.0)
}

/// The time to allocate and free `count` blocks of `bytes` bytes, one after the other, s.
fn allocation_seconds(count: usize, bytes: usize) -> f64 {
    let started = Instant::now();
    for _ in 0..count {
        let block: Vec<u8> = Vec::with_capacity(bytes.max(1));
        std::hint::black_box(&block);
    }
    started.elapsed().as_secs_f64()
}

/// The pile's steps, counted.
fn pile(steps: u64) -> Result<Count, String> {
    let (mut world, _) = settled_pile(PILE_BODIES)?;
    Count::of(
        format!("Settled pile ({PILE_BODIES} polygons, `World::step`)"),
        steps,
        || world.step().map_err(|e| e.to_string()),
    )
}

/// `paper-b-small`'s shear steps, counted.
fn paper_b_small(steps: u64) -> Result<Count, String> {
    let scene = scene::load("paper-b-small").map_err(|e| e.to_string())?;
    let mut simulation = Simulation::new(&scene);
    while simulation.stage().map(|s| s.name()) != Some("shear") {
        simulation.advance().map_err(|e| e.to_string())?;
    }
    Count::of(
        format!(
            "`paper-b-small` in shear from step {} (`Simulation::advance`, a history row every \
             100 steps)",
            simulation.world.step_count()
        ),
        steps,
        || simulation.advance().map(|_| ()).map_err(|e| e.to_string()),
    )
}

/// `--steps N` and `--report FILE` from the command line.
fn options() -> Result<(u64, Option<PathBuf>), String> {
    let mut steps = 2000;
    let mut report = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--steps" => steps = value()?.parse().map_err(|e| format!("--steps: {e}"))?,
            "--report" => report = Some(PathBuf::from(value()?)),
            _ => return Err(format!("unknown argument {arg} (--steps N, --report FILE)")),
        }
    }
    Ok((steps, report))
}

fn main() -> Result<(), String> {
    let (steps, report) = options()?;
    room_for_report(report.as_deref())?;
    let counts = on_threads(1, || -> Result<Vec<Count>, String> {
        Ok(vec![pile(steps)?, paper_b_small(steps)?])
    })??;
    let mut lines = String::new();
    for count in &counts {
        let line = count.line();
        println!("{line}");
        let _ = writeln!(lines, "- {line}");
    }
    if let Some(path) = report {
        let text = format!(
            "# Allocations per step\n\n\
             Written by `cargo run --release --example allocations -- --steps {steps} --report \
             {}`, on one thread. Every allocation and reallocation goes through an \
             instrumented global allocator (the example's own; the `crumble` program keeps the \
             system's). The cost beside each count is that of allocating and freeing as many \
             blocks of the run's mean size, plus that of writing a step's bytes into fresh \
             memory rather than a reused buffer, both timed in the same run.\n\n{lines}\n{}",
            path.display(),
            machine_line()
        );
        write_file(&path, &text)?;
    }
    Ok(())
}
