//! [`RunControl`]: the run mode as a pure state machine — paused, running, or a number of
//! steps still to take — and the speed of a running simulation. Both runners (the worker
//! thread and the web's frame-budgeted loop) keep one, and [`take_step`] is the one step
//! they take.

use serde::{Deserialize, Serialize};

use super::export::Recording;
use super::session::Banner;
use crate::simulation::Simulation;

/// What the simulation is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RunMode {
    /// No steps are taken.
    Paused,
    /// Steps are taken at the chosen [`Speed`] until paused.
    Running,
    /// This many steps remain to be taken (as fast as possible), then the run pauses.
    Stepping(u64),
}

/// How fast a running simulation goes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Speed {
    /// As fast as the machine allows (on the web: as many steps as fit in the frame budget).
    Max,
    /// At most this many steps per second of wall-clock time (≥ 1).
    StepsPerSecond(u32),
}

/// A change of the run mode or speed that the user asks for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Request {
    /// Paused → running; running or stepping → paused.
    TogglePlay,
    /// Pause, whatever the mode.
    Pause,
    /// From any mode, take exactly this many steps (at least one), then pause.
    Step(u64),
    /// Run at this speed from now on.
    SetSpeed(Speed),
}

/// The run mode and the speed.
#[derive(Clone, Debug, PartialEq)]
pub struct RunControl {
    mode: RunMode,
    speed: Speed,
}

impl Default for RunControl {
    /// Paused, at max speed.
    fn default() -> Self {
        Self {
            mode: RunMode::Paused,
            speed: Speed::Max,
        }
    }
}

impl RunControl {
    /// The current mode.
    pub fn mode(&self) -> RunMode {
        self.mode
    }

    /// The speed while running.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// Whether any steps are due (running or stepping).
    pub fn is_active(&self) -> bool {
        self.mode != RunMode::Paused
    }

    /// The pace of the steps now: `None` while paused or at max speed (stepping always
    /// goes at max speed); steps per second while running at a chosen speed.
    pub fn pace(&self) -> Option<u32> {
        match (self.mode, self.speed) {
            (RunMode::Running, Speed::StepsPerSecond(rate)) => Some(rate.max(1)),
            _ => None,
        }
    }

    /// Carries out `request`.
    pub fn apply(&mut self, request: Request) {
        match request {
            Request::TogglePlay => {
                self.mode = match self.mode {
                    RunMode::Paused => RunMode::Running,
                    RunMode::Running | RunMode::Stepping(_) => RunMode::Paused,
                }
            }
            Request::Pause => self.mode = RunMode::Paused,
            Request::Step(n) => self.mode = RunMode::Stepping(n.max(1)),
            Request::SetSpeed(speed) => self.speed = speed,
        }
    }

    /// Counts one step taken: a stepping run counts it down and pauses when none remain.
    fn completed_one(&mut self) {
        if let RunMode::Stepping(n) = self.mode {
            self.mode = match n.saturating_sub(1) {
                0 => RunMode::Paused,
                left => RunMode::Stepping(left),
            };
        }
    }
}

/// What came of [`take_step`].
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A step was taken; the run goes on (or, stepping, has just taken its last step).
    Stepped,
    /// The run has paused because it cannot go on: a step failed (the world keeps its last
    /// good state) or the test is done. The banner says so (`None` when the test was already
    /// done before this step was asked for).
    Halted(Option<Banner>),
}

/// Takes the next step of `simulation` for `control` (which is active), then lets
/// `recording` (if any) write its frame: stops at the end of the test, at a failed step or
/// at a frame that cannot be written (which ends the recording), pausing `control`.
pub fn take_step(
    simulation: &mut Simulation,
    control: &mut RunControl,
    recording: &mut Option<Recording>,
) -> Outcome {
    if simulation.finished() {
        control.apply(Request::Pause);
        return Outcome::Halted(None);
    }
    if let Err(error) = simulation.advance() {
        control.apply(Request::Pause);
        return Outcome::Halted(Some(Banner::Stopped(format!(
            "the run stopped at step {}: {error}. The last good state is shown; press R to \
             reset or change the scene.",
            simulation.world.step_count()
        ))));
    }
    control.completed_one();
    if let Some(error) = recording
        .as_mut()
        .and_then(|r| r.after_step(simulation).err())
    {
        *recording = None;
        control.apply(Request::Pause);
        return Outcome::Halted(Some(Banner::ExportFailed(format!(
            "recording stopped at step {}: {error}",
            simulation.world.step_count()
        ))));
    }
    if simulation.finished() {
        control.apply(Request::Pause);
        return Outcome::Halted(Some(Banner::Finished(format!(
            "the test is done at step {} (press R to run it again)",
            simulation.world.step_count()
        ))));
    }
    Outcome::Stepped
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    fn control_after(requests: &[Request]) -> RunControl {
        let mut control = RunControl::default();
        for &request in requests {
            control.apply(request);
        }
        control
    }

    #[test]
    fn starts_paused_at_max_speed() {
        let control = RunControl::default();
        assert_eq!(control.mode(), RunMode::Paused);
        assert_eq!(control.speed(), Speed::Max);
        assert!(!control.is_active());
        assert_eq!(control.pace(), None);
    }

    #[test]
    fn toggle_play_runs_and_pauses_and_pauses_stepping() {
        assert_eq!(
            control_after(&[Request::TogglePlay]).mode(),
            RunMode::Running
        );
        assert_eq!(
            control_after(&[Request::TogglePlay, Request::TogglePlay]).mode(),
            RunMode::Paused
        );
        assert_eq!(
            control_after(&[Request::Step(5), Request::TogglePlay]).mode(),
            RunMode::Paused
        );
    }

    #[test]
    fn step_counts_down_then_pauses() {
        let mut control = control_after(&[Request::TogglePlay, Request::Step(3)]);
        assert_eq!(control.mode(), RunMode::Stepping(3));
        control.completed_one();
        control.completed_one();
        assert_eq!(control.mode(), RunMode::Stepping(1));
        control.completed_one();
        assert_eq!(control.mode(), RunMode::Paused);
        // Running is not counted down.
        let mut running = control_after(&[Request::TogglePlay]);
        running.completed_one();
        assert_eq!(running.mode(), RunMode::Running);
    }

    #[test]
    fn a_step_of_zero_still_steps_once() {
        assert_eq!(
            control_after(&[Request::Step(0)]).mode(),
            RunMode::Stepping(1)
        );
    }

    #[test]
    fn only_a_running_paced_run_has_a_pace() {
        let paced = [Request::SetSpeed(Speed::StepsPerSecond(0))];
        assert_eq!(control_after(&paced).pace(), None, "paused");
        let running = [paced[0], Request::TogglePlay];
        assert_eq!(control_after(&running).pace(), Some(1), "at least 1 step/s");
        let stepping = [paced[0], Request::Step(10)];
        assert_eq!(
            control_after(&stepping).pace(),
            None,
            "steps go at max speed"
        );
    }

    #[test]
    fn take_step_takes_exactly_one_step() {
        let mut simulation = Simulation::new(&scene::load("pile").unwrap());
        let mut control = control_after(&[Request::Step(2)]);
        assert_eq!(
            take_step(&mut simulation, &mut control, &mut None),
            Outcome::Stepped
        );
        assert_eq!(simulation.world.step_count(), 1);
        assert_eq!(control.mode(), RunMode::Stepping(1));
        assert_eq!(
            take_step(&mut simulation, &mut control, &mut None),
            Outcome::Stepped
        );
        assert_eq!(simulation.world.step_count(), 2);
        assert_eq!(control.mode(), RunMode::Paused);
    }

    #[test]
    fn a_failed_step_pauses_with_the_error_and_keeps_the_last_good_state() {
        let mut simulation = Simulation::new(&scene::load("paper-b-small").unwrap());
        let dt = simulation.world.critical_time_step() * 10.0;
        simulation.world.set_dt_unchecked(dt);
        let mut control = control_after(&[Request::TogglePlay]);
        let outcome = loop {
            match take_step(&mut simulation, &mut control, &mut None) {
                Outcome::Stepped => assert!(simulation.world.step_count() < 100_000),
                halted => break halted,
            }
        };
        assert!(
            matches!(outcome, Outcome::Halted(Some(Banner::Stopped(_)))),
            "{outcome:?}"
        );
        assert_eq!(control.mode(), RunMode::Paused);
        assert!(
            simulation
                .world
                .bodies()
                .iter()
                .all(|b| b.position.is_finite())
        );
    }
}
