//! The cost of each phase of a step: a [`PhaseObserver`] that reads the clock as each phase
//! ends, and the table a report prints from it.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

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

    /// A Markdown table of the phases that took any time: µs per step and share of the total,
    /// over `steps` steps.
    pub fn table(&self, steps: u64) -> String {
        let total: f64 = self.totals.iter().map(Duration::as_secs_f64).sum();
        let per_step = |d: Duration| d.as_secs_f64() * 1e6 / steps.max(1) as f64;
        let mut text = String::from("| phase | µs/step | share |\n|---|---:|---:|\n");
        for phase in Phase::ALL {
            let spent = self.totals[phase.index()];
            if spent.is_zero() {
                continue;
            }
            let _ = writeln!(
                text,
                "| {} | {:.1} | {:.1} % |",
                phase.description(),
                per_step(spent),
                100.0 * spent.as_secs_f64() / total.max(f64::MIN_POSITIVE)
            );
        }
        let _ = writeln!(
            text,
            "| **total** | **{:.1}** | 100 % |",
            total * 1e6 / steps.max(1) as f64
        );
        text
    }
}
