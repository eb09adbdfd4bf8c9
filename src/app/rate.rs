//! Rates in wall-clock time: [`RateMeter`] measures events per second (frames, steps) over
//! windows of about half a second; [`Pacer`] says how many steps a run at a chosen speed owes.

use web_time::{Duration, Instant};

/// Counts events and reports their rate over the last completed window.
#[derive(Clone, Copy, Debug, Default)]
pub struct RateMeter {
    window_start: Option<Instant>,
    count: u64,
    rate: f64,
}

impl RateMeter {
    /// The length of a measuring window, s.
    const WINDOW_S: f64 = 0.5;

    /// Counts `events` that happened now.
    pub fn count(&mut self, events: u64) {
        self.count_at(Instant::now(), events);
    }

    /// Counts `events` that happened at `now`.
    fn count_at(&mut self, now: Instant, events: u64) {
        let start = *self.window_start.get_or_insert(now);
        self.count += events;
        let elapsed = now.duration_since(start).as_secs_f64();
        if elapsed >= Self::WINDOW_S {
            self.rate = self.count as f64 / elapsed;
            self.window_start = Some(now);
            self.count = 0;
        }
    }

    /// Events per second over the last completed window (0 before the first).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Starts again from nothing (the rate reads 0): the events have stopped.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// The clock of a run at a chosen number of steps per second.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pacer {
    /// When the clock started (at the first question after a restart).
    start: Option<Instant>,
    /// Steps taken since.
    steps: u64,
}

impl Pacer {
    /// The most a run may fall behind its pace, s: beyond it (a slow machine, a hidden browser
    /// tab) the clock starts again rather than rushing to catch up.
    const MAX_LAG_S: f64 = 0.25;

    /// The steps due at `now` at `rate` steps per second that have not been taken.
    pub fn due(&mut self, now: Instant, rate: u32) -> u64 {
        let rate = f64::from(rate.max(1));
        let start = *self.start.get_or_insert(now);
        // A millionth of a step is forgiven, against the rounding of the seconds.
        let owed = (now.duration_since(start).as_secs_f64() * rate + 1e-6) as u64;
        let due = owed.saturating_sub(self.steps);
        let most = (Self::MAX_LAG_S * rate).max(1.0) as u64;
        if due > most {
            // The clock set so that `most` steps are owed now.
            let lag = Duration::from_secs_f64(most as f64 / rate);
            self.start = Some(now.checked_sub(lag).unwrap_or(now));
            self.steps = 0;
            return most;
        }
        due
    }

    /// How long from `now` until the next step is due at `rate` (zero when one is due).
    pub fn wait(&mut self, now: Instant, rate: u32) -> Duration {
        if self.due(now, rate) > 0 {
            return Duration::ZERO;
        }
        let next = (self.steps + 1) as f64 / f64::from(rate.max(1));
        let start = self.start.unwrap_or(now);
        (start + Duration::from_secs_f64(next)).saturating_duration_since(now)
    }

    /// Counts `steps` taken.
    pub fn stepped(&mut self, steps: u64) {
        self.steps += steps;
    }

    /// Starts the clock again at the next question (the run resumed or its speed changed).
    pub fn restart(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_is_the_count_over_a_completed_window() {
        let start = Instant::now();
        let mut meter = RateMeter::default();
        meter.count_at(start, 0);
        for k in 1..=10 {
            meter.count_at(start + Duration::from_millis(40 * k), 3);
            assert_eq!(meter.rate(), 0.0, "the window is not over at {k}");
        }
        // The window closes with the first count after 0.5 s: 33 events in 0.52 s.
        meter.count_at(start + Duration::from_millis(520), 3);
        assert!(
            (meter.rate() - 33.0 / 0.52).abs() < 1e-9,
            "{}",
            meter.rate()
        );
        meter.reset();
        assert_eq!(meter.rate(), 0.0);
    }

    #[test]
    fn a_paced_run_owes_its_rate_times_the_time_and_no_more_than_its_lag() {
        let start = Instant::now();
        let at = |ms| start + Duration::from_millis(ms);
        let mut pacer = Pacer::default();
        assert_eq!(pacer.due(start, 100), 0, "the clock starts now");
        assert_eq!(pacer.due(at(105), 100), 10);
        pacer.stepped(10);
        assert_eq!(pacer.due(at(105), 100), 0);
        // The 11th step is due at 110 ms.
        let wait = pacer.wait(at(105), 100);
        assert!((wait.as_secs_f64() - 0.005).abs() < 1e-6, "{wait:?}");
        // Two seconds late: a quarter of a second's steps, and the clock starts again.
        assert_eq!(pacer.due(at(2_105), 100), 25);
        pacer.stepped(25);
        assert_eq!(pacer.due(at(2_105), 100), 0);
        assert_eq!(pacer.due(at(2_155), 100), 5);
        pacer.restart();
        assert_eq!(pacer.due(at(3_000), 100), 0);
    }
}
