//! The cost of each phase of a step: a [`PhaseObserver`] that reads the clock as each phase
//! ends, and the table a report prints from it.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use super::{fastest_rounds, on_threads};
use crate::sim::{Phase, PhaseObserver};

/// The time spent in each [`Phase`] over the steps observed.
pub struct PhaseClock {
    last: Instant,
    totals: [Duration; Phase::ALL.len()],
}

impl Default for PhaseClock {
    fn default() -> Self {
        Self {
            last: Instant::now(),
            totals: [Duration::ZERO; Phase::ALL.len()],
        }
    }
}

impl PhaseObserver for PhaseClock {
    fn phase_done(&mut self, phase: Phase) {
        let now = Instant::now();
        self.totals[phase.index()] += now - self.last;
        self.last = now;
    }
}

impl PhaseClock {
    /// Starts the clock of the next step (time between steps belongs to no phase).
    pub fn start_step(&mut self) {
        self.last = Instant::now();
    }

    /// µs per step spent in `phase` over `steps` steps.
    fn micros_per_step(&self, phase: Phase, steps: u64) -> f64 {
        self.totals[phase.index()].as_secs_f64() * 1e6 / steps.max(1) as f64
    }

    /// µs per step over all phases.
    fn total_micros_per_step(&self, steps: u64) -> f64 {
        Phase::ALL
            .iter()
            .map(|&phase| self.micros_per_step(phase, steps))
            .sum()
    }
}

/// What each phase of `steps` steps of `state` costs on each thread count of
/// [`thread_counts`](super::thread_counts) (each from a copy of the same state; the fastest of
/// [`ROUNDS`](super::ROUNDS) rounds in all, the thread counts taking turns, as [`fastest_rounds`] takes
/// them, so that one slow spell of the machine does not make a phase), as a Markdown table: µs per step on
/// each, the share of the total on one thread and, with more than one, the speed-up of the
/// last thread count over one thread, phase by phase (which phases the threads share, which
/// stay serial); then the bounds it sets ([`bounds`]). `step` takes one step, telling the
/// clock as each phase ends.
pub fn breakdown<S: Clone + Send>(
    state: &S,
    steps: u64,
    step: impl Fn(&mut S, &mut PhaseClock) -> Result<(), String> + Sync,
) -> Result<String, String> {
    let clocks = fastest_rounds(
        |&threads| Ok((threads, clock_on(threads, state, steps, &step)?.0)),
        |(_, clock)| clock.total_micros_per_step(steps),
    )?;
    Ok(table(&clocks, steps) + &bounds(&clocks, steps))
}

/// The phases of `steps` steps of a copy of `state` on `threads` threads, and the state
/// they leave.
pub fn clock_on<S: Clone + Send>(
    threads: usize,
    state: &S,
    steps: u64,
    step: &(impl Fn(&mut S, &mut PhaseClock) -> Result<(), String> + Sync),
) -> Result<(PhaseClock, S), String> {
    let mut each = state.clone();
    on_threads(threads, || -> Result<(PhaseClock, S), String> {
        let mut clock = PhaseClock::default();
        for _ in 0..steps {
            clock.start_step();
            step(&mut each, &mut clock)?;
        }
        Ok((clock, each))
    })?
}

/// One size's phases on one thread, for [`growth`]: its clock, the steps it timed, the
/// bodies it has and how many of those steps built the broad phase's candidate list.
pub struct SizedClock {
    /// Sub-particles in the world timed.
    pub bodies: usize,
    /// Steps timed.
    pub steps: u64,
    /// The phases of those steps.
    pub clock: PhaseClock,
    /// Candidate lists built in those steps.
    pub candidate_builds: u64,
}

impl SizedClock {
    fn micros_per_body_step(&self, phase: Phase) -> f64 {
        self.clock.micros_per_step(phase, self.steps) / self.bodies.max(1) as f64
    }

    /// µs per step over all phases (to pick the fastest of several rounds).
    pub fn micros_per_step(&self) -> f64 {
        self.clock.total_micros_per_step(self.steps)
    }
}

/// How each phase's cost per body-step grows from a small world to a large one (both on one
/// thread), as a Markdown table: µs per body-step at each size, their ratio, and the phase's
/// share of the growth of the whole step's cost per body-step; then the phases that make
/// most of that growth. O(N) is a ratio of 1 in every row.
pub fn growth(small: &SizedClock, large: &SizedClock) -> String {
    let per_body = |sized: &SizedClock| -> f64 {
        Phase::ALL
            .iter()
            .map(|&phase| sized.micros_per_body_step(phase))
            .sum()
    };
    let excess = per_body(large) - per_body(small);
    let mut text = format!(
        "| phase | µs per body-step at {} | at {} | ratio | share of the growth |\n\
         |---|---:|---:|---:|---:|\n",
        small.bodies, large.bodies
    );
    let mut shares = Vec::new();
    for phase in Phase::ALL {
        let (at_small, at_large) = (
            small.micros_per_body_step(phase),
            large.micros_per_body_step(phase),
        );
        if at_small == 0.0 && at_large == 0.0 {
            continue;
        }
        let share = (at_large - at_small) / excess;
        let ratio = if at_small > 0.0 {
            format!("{:.2}×", at_large / at_small)
        } else {
            String::new()
        };
        let share_text = if excess > 0.0 {
            format!("{:.0} %", 100.0 * share)
        } else {
            String::new()
        };
        let _ = writeln!(
            text,
            "| {} | {at_small:.4} | {at_large:.4} | {ratio} | {share_text} |",
            phase.description(),
        );
        shares.push((share, phase));
    }
    let _ = writeln!(
        text,
        "| **total** | **{:.4}** | **{:.4}** | **{:.2}×** | {} |",
        per_body(small),
        per_body(large),
        per_body(large) / per_body(small).max(f64::MIN_POSITIVE),
        if excess > 0.0 { "100 %" } else { "" }
    );
    let builds = |sized: &SizedClock| {
        format!(
            "{} in {} at {}",
            crate::shown::count(sized.candidate_builds, "time"),
            crate::shown::count(sized.steps, "step"),
            sized.bodies
        )
    };
    let _ = writeln!(
        text,
        "\nThe broad phase built its candidate list {} and {} (it is built again as soon \
         as any one body has moved half its skin since the last).",
        builds(small),
        builds(large)
    );
    if excess <= 0.0 {
        let _ = writeln!(
            text,
            "\nThe step costs no more per body-step at {} than at {}: nothing grows to share.",
            large.bodies, small.bodies
        );
    } else {
        shares.sort_by(|a, b| b.0.total_cmp(&a.0));
        let named: Vec<String> = shares
            .iter()
            .take(3)
            .map(|(share, phase)| format!("{} ({:.0} %)", phase.description(), 100.0 * share))
            .collect();
        let _ = writeln!(text, "\nThe phases that grow most: {}.", named.join(", "));
    }
    text
}

/// What the one-thread column bounds: the most a faster broad phase could save (the whole
/// phase), and the speed-up that the phases kept on one thread ([`Phase::is_serial`]) allow
/// the last thread count by Amdahl's law, every other phase shared perfectly.
fn bounds(clocks: &[(usize, PhaseClock)], steps: u64) -> String {
    let Some((_, first)) = clocks.first() else {
        return String::new();
    };
    let total = first.total_micros_per_step(steps);
    if total <= 0.0 {
        return String::new();
    }
    let share = |phase: Phase| first.micros_per_step(phase, steps) / total;
    let mut text = format!(
        "\nAt most, from the one-thread column: a faster broad phase would save its {:.1} % of \
         the step",
        100.0 * share(Phase::BroadPhase)
    );
    if let Some(&(threads, _)) = clocks.last().filter(|_| clocks.len() > 1) {
        let serial: Vec<Phase> = Phase::ALL
            .into_iter()
            .filter(|&p| p.is_serial() && share(p) > 0.0)
            .collect();
        let serial_share: f64 = serial.iter().map(|&p| share(p)).sum();
        let names: Vec<&str> = serial.iter().map(|p| p.description()).collect();
        let cap = 1.0 / (serial_share + (1.0 - serial_share) / threads as f64);
        let _ = write!(
            text,
            "; the phases kept on one thread whatever the pool, wholly or in their sums ({}: \
             {:.1} % of the step), allow {threads} threads at most {cap:.2}× one thread's speed \
             (Amdahl's law, every other phase shared perfectly, those not at all)",
            names.join(", "),
            100.0 * serial_share
        );
    }
    text.push_str(".\n");
    text
}

/// The table of [`breakdown`] from its clocks, one per thread count (the first on one thread).
fn table(clocks: &[(usize, PhaseClock)], steps: u64) -> String {
    let plural = |threads: usize| if threads == 1 { "" } else { "s" };
    let mut text = String::from("| phase |");
    let mut rule = String::from("|---|");
    for (k, &(threads, _)) in clocks.iter().enumerate() {
        let _ = write!(text, " µs/step, {threads} thread{} |", plural(threads));
        rule.push_str("---:|");
        if k == 0 {
            text.push_str(" share |");
            rule.push_str("---:|");
        }
    }
    let last = clocks.last().filter(|_| clocks.len() > 1);
    if let Some(&(threads, _)) = last {
        let _ = write!(text, " speed-up on {threads} threads |");
        rule.push_str("---:|");
    }
    let _ = writeln!(text, "\n{rule}");
    let Some((_, first)) = clocks.first() else {
        return text;
    };
    let total = first.total_micros_per_step(steps);
    let speed_up = |one: f64, many: f64| {
        if many > 0.0 {
            format!(" {:.2}× |", one / many)
        } else {
            " |".to_owned()
        }
    };
    for phase in Phase::ALL {
        let one = first.micros_per_step(phase, steps);
        if clocks
            .iter()
            .all(|(_, c)| c.micros_per_step(phase, steps) == 0.0)
        {
            continue;
        }
        let _ = write!(text, "| {} |", phase.description());
        for (k, (_, clock)) in clocks.iter().enumerate() {
            let _ = write!(text, " {:.1} |", clock.micros_per_step(phase, steps));
            if k == 0 {
                let _ = write!(
                    text,
                    " {:.1} % |",
                    100.0 * one / total.max(f64::MIN_POSITIVE)
                );
            }
        }
        if let Some((_, clock)) = last {
            text.push_str(&speed_up(one, clock.micros_per_step(phase, steps)));
        }
        text.push('\n');
    }
    text.push_str("| **total** |");
    for (k, (_, clock)) in clocks.iter().enumerate() {
        let _ = write!(text, " **{:.1}** |", clock.total_micros_per_step(steps));
        if k == 0 {
            text.push_str(" 100 % |");
        }
    }
    if let Some((_, clock)) = last {
        text.push_str(&speed_up(total, clock.total_micros_per_step(steps)));
    }
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clock that spent `micros` µs in each phase given, over one step.
    fn clock(micros: &[(Phase, u64)]) -> PhaseClock {
        let mut clock = PhaseClock::default();
        for &(phase, us) in micros {
            clock.totals[phase.index()] = Duration::from_micros(us);
        }
        clock
    }

    /// The bounds are read off the one-thread column: a broad phase of 10 µs in a 100 µs step
    /// is 10 %, and serial phases of 20 µs (force sums 15, energy 5) cap two threads at
    /// 1/(0.2 + 0.8/2) = 1.67×; with one thread count there is no cap to give.
    #[test]
    fn bounds_follow_amdahl_on_the_serial_share() {
        let one = clock(&[
            (Phase::BroadPhase, 10),
            (Phase::NarrowPhase, 70),
            (Phase::Forces, 15),
            (Phase::Energy, 5),
        ]);
        let two = clock(&[(Phase::NarrowPhase, 40)]);
        let text = bounds(&[(1, one), (2, two)], 1);
        assert!(text.contains("its 10.0 % of the step"), "{text}");
        assert!(
            text.contains("(force and moment sums, energy ledger: 20.0 % of the step)"),
            "{text}"
        );
        assert!(text.contains("at most 1.67×"), "{text}");
        let alone = bounds(&[(1, clock(&[(Phase::BroadPhase, 10)]))], 1);
        assert!(!alone.contains("Amdahl"), "{alone}");
    }

    /// Per body-step, a narrow phase of 100 µs over 100 bodies (1 µs) that takes 3000 µs over
    /// 1000 bodies (3 µs) grows 3×, and with a broad phase going from 0.5 to 1 µs per
    /// body-step it makes 2/2.5 = 80 % of the growth of the whole step (1.5 → 4 µs, 2.67×).
    #[test]
    fn growth_shares_the_excess_per_body_step() {
        let small = SizedClock {
            bodies: 100,
            steps: 1,
            clock: clock(&[(Phase::NarrowPhase, 100), (Phase::BroadPhase, 50)]),
            candidate_builds: 0,
        };
        let large = SizedClock {
            bodies: 1000,
            steps: 1,
            clock: clock(&[(Phase::NarrowPhase, 3000), (Phase::BroadPhase, 1000)]),
            candidate_builds: 1,
        };
        let text = growth(&small, &large);
        assert!(
            text.contains("| narrow phase (body–body contacts) | 1.0000 | 3.0000 | 3.00× | 80 % |"),
            "{text}"
        );
        assert!(text.contains("| 2.00× | 20 % |"), "{text}");
        assert!(text.contains("**2.67×**"), "{text}");
        assert!(
            text.contains("grow most: narrow phase (body–body contacts) (80 %), vertices"),
            "{text}"
        );
        assert!(
            text.contains("list 0 times in 1 step at 100 and 1 time in 1 step at 1000"),
            "{text}"
        );
        let shrinking = growth(&large, &small);
        assert!(shrinking.contains("nothing grows to share"), "{shrinking}");
        assert!(!shrinking.contains('%'), "{shrinking}");
    }
}
