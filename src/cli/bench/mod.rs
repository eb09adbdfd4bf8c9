//! `crumble bench …` and `crumble bench-draw`: how fast the engine steps and a frame draws,
//! each measured in one run so that its ratios are fair, and written as a report in `docs/`.
//!
//! - [`pile`]: a settled pile, one and two threads, the cost of each phase of a step, the
//!   narrow phase's census of its pairs ([`census`]), and YADE's discs timed in the same run
//!   when `yade` is installed ([`yade`]);
//! - [`paper`]: a biaxial scene confined, timed through its shear stage (and optionally the
//!   whole test);
//! - [`scale`]: dense packings of 1,500 to 100,000 sub-particles, one and two threads;
//! - [`draw`]: the draw list, the fill mesh and egui's tessellation per frame;
//! - [`drift`]: how far the machine's own speed moved during a run, in every report's last
//!   sentences.

pub mod census;
pub mod draw;
pub mod drift;
pub mod paper;
pub mod phases;
pub mod pile;
pub mod scale;
pub mod yade;

use std::path::Path;
use std::time::Instant;

use crate::sim::World;

/// Runs `body` on a rayon pool of `threads` threads (with the `parallel` feature; without it,
/// on this thread).
pub fn on_threads<R: Send>(threads: usize, body: impl FnOnce() -> R + Send) -> Result<R, String> {
    #[cfg(feature = "parallel")]
    {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())
            .map(|pool| pool.install(body))
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = threads;
        Ok(body())
    }
}

/// Times `steps` steps of `world` on `threads` threads, counting its contacts (body–body and
/// wall) at every step.
pub fn time_steps(world: &mut World, steps: u64, threads: usize) -> Result<Timing, String> {
    let (seconds, contacts) = on_threads(threads, || -> Result<(f64, usize), String> {
        let mut contacts = 0;
        let started = Instant::now();
        for _ in 0..steps {
            world.step().map_err(|e| e.to_string())?;
            contacts += world.contacts().len() + world.wall_contacts().len();
        }
        Ok((started.elapsed().as_secs_f64(), contacts))
    })??;
    Ok(Timing {
        threads,
        micros_per_step: seconds * 1e6 / steps.max(1) as f64,
        contacts: contacts as f64 / steps.max(1) as f64,
    })
}

/// One timed thread count.
pub struct Timing {
    /// Threads of the pool.
    pub threads: usize,
    /// Wall time per step, µs.
    pub micros_per_step: f64,
    /// Mean contacts (body–body and wall) per step.
    pub contacts: f64,
}

/// Rounds of timing on each thread count: the fastest counts.
pub const ROUNDS: usize = 3;

/// `measure(threads)` on every thread count of [`thread_counts`], [`ROUNDS`] times with the
/// counts taking turns (each call from the same state); the fastest round of each, as told
/// by `micros` (a slow spell of the machine falls on one round).
pub fn fastest_rounds<T>(
    measure: impl FnMut(&usize) -> Result<T, String>,
    micros: impl Fn(&T) -> f64,
) -> Result<Vec<T>, String> {
    fastest_rounds_of(&thread_counts(), measure, micros)
}

/// `measure(item)` on every item, [`ROUNDS`] times with the items taking turns in each round
/// (each call from the same state); the fastest round of each item, in the items' order, as
/// told by `micros`. Taking turns spreads the machine's slow spells over every item alike, so
/// that the ratios between items hold even when the absolute times do not.
pub fn fastest_rounds_of<I, T>(
    items: &[I],
    mut measure: impl FnMut(&I) -> Result<T, String>,
    micros: impl Fn(&T) -> f64,
) -> Result<Vec<T>, String> {
    let mut fastest: Vec<Option<T>> = items.iter().map(|_| None).collect();
    for _ in 0..ROUNDS {
        for (slot, item) in fastest.iter_mut().zip(items) {
            drift::probe();
            let round = measure(item)?;
            if slot
                .as_ref()
                .is_none_or(|best| micros(&round) < micros(best))
            {
                *slot = Some(round);
            }
        }
    }
    Ok(fastest.into_iter().flatten().collect())
}

/// The thread counts a benchmark compares: 1, and 2 with the `parallel` feature.
pub fn thread_counts() -> Vec<usize> {
    if cfg!(feature = "parallel") {
        vec![1, 2]
    } else {
        vec![1]
    }
}

/// Whether this binary is the profile-guided build of `pgo/build.sh`, which sets
/// `CRUMBLE_PROFILE_GUIDED` as it compiles it.
const PROFILE_GUIDED: bool = option_env!("CRUMBLE_PROFILE_GUIDED").is_some();

/// How a report's command line starts, up to the subcommand: `cargo run --release -- ` with
/// the cargo flags that select this build's features, or `pgo/build.sh && target/pgo/crumble `
/// for the profile-guided build.
pub fn program() -> String {
    if PROFILE_GUIDED {
        "pgo/build.sh && target/pgo/crumble ".to_owned()
    } else if cfg!(feature = "parallel") {
        "cargo run --release -- ".to_owned()
    } else {
        "cargo run --release --no-default-features --features cli -- ".to_owned()
    }
}

/// What a report says of the build that wrote it: nothing for the default build; for the
/// profile-guided one, that its results are the default build's and where its speed-up is.
pub fn build_sentence() -> &'static str {
    if PROFILE_GUIDED {
        " This is the profile-guided build (`pgo/build.sh`): its results are the default \
         build's bit for bit, and `docs/profile-guided.md` times the two on the same runs."
    } else {
        ""
    }
}

/// The last sentences of a report: the machine's core count and how loaded it was, and how
/// far its speed moved during the run ([`drift`]).
pub fn machine_line() -> String {
    format!(
        "Machine: {} cores (`nproc`){}.{}\n",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        machine_load(),
        drift::sentence().map_or(String::new(), |text| format!(" {text}"))
    )
}

/// Makes room for the report a bench writes once it has timed everything, if it writes one
/// ([`crate::export::make_room_for`]): a path that cannot be written fails the bench before
/// its timings, not after them.
pub fn room_for_report(report: Option<&Path>) -> Result<(), String> {
    report.map_or(Ok(()), |path| {
        crate::export::make_room_for(path, "the report")
    })
}

/// How loaded the machine was as the report was written: the load averages over 1, 5 and 15
/// minutes from `/proc/loadavg` (Linux), as a clause of the report's last sentence; empty
/// where the file cannot be read.
fn machine_load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|text| {
            let averages: Vec<&str> = text.split_whitespace().take(3).collect();
            (averages.len() == 3).then(|| {
                format!(
                    ", load average {} (1 min), {} (5 min), {} (15 min) from `/proc/loadavg` as \
                     the report was written: the timings are only as steady as the machine",
                    averages[0], averages[1], averages[2]
                )
            })
        })
        .unwrap_or_default()
}
