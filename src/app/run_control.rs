//! [`RunControl`]: the viewer's run mode as a pure state machine — paused, running, or a
//! number of single steps still to take — and how many steps a frame may take.

/// What the simulation is doing between frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunMode {
    /// No steps are taken.
    Paused,
    /// Steps are taken every frame, at the chosen [`Speed`].
    Running,
    /// This many steps remain to be taken (as fast as the frame budget allows), then pause.
    Stepping(u64),
}

/// How many steps a running simulation takes per frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// Exactly this many steps each frame (≥ 1).
    StepsPerFrame(u32),
    /// As many steps as fit in this share of each frame, in seconds (e.g. 0.012).
    FrameBudget(f64),
}

/// How much work one frame may do: at most `max_steps`, and (if set) no more wall-clock time
/// than `budget_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramePlan {
    /// The largest number of steps to take this frame (0: none).
    pub max_steps: u64,
    /// Stop taking steps once this many seconds have passed this frame, if set.
    pub budget_s: Option<f64>,
}

/// The viewer's run mode, the speed of a running simulation and the size of "step N".
#[derive(Clone, Debug, PartialEq)]
pub struct RunControl {
    mode: RunMode,
    /// Speed while running.
    pub speed: Speed,
    /// How many steps "step N" takes (≥ 1).
    pub step_n: u64,
    /// Wall-clock share of a frame for stepping when not running at a fixed steps per frame.
    pub frame_budget_s: f64,
}

impl Default for RunControl {
    /// Paused, budgeted at 12 ms a frame, step N = 100.
    fn default() -> Self {
        Self {
            mode: RunMode::Paused,
            speed: Speed::FrameBudget(DEFAULT_FRAME_BUDGET_S),
            step_n: 100,
            frame_budget_s: DEFAULT_FRAME_BUDGET_S,
        }
    }
}

/// The default share of a frame the simulation may take, s: 12 ms leaves room for the UI at
/// 30+ fps.
pub const DEFAULT_FRAME_BUDGET_S: f64 = 0.012;

/// The most steps a budgeted frame may take, so that a trivially cheap scene still yields to the UI.
const MAX_STEPS_PER_BUDGETED_FRAME: u64 = 100_000;

impl RunControl {
    /// The current mode.
    pub fn mode(&self) -> RunMode {
        self.mode
    }

    /// Whether any steps are due (running or stepping).
    pub fn is_active(&self) -> bool {
        self.mode != RunMode::Paused
    }

    /// Play/pause (Space): paused → running; running or stepping → paused.
    pub fn toggle_play(&mut self) {
        self.mode = match self.mode {
            RunMode::Paused => RunMode::Running,
            RunMode::Running | RunMode::Stepping(_) => RunMode::Paused,
        };
    }

    /// Runs at `speed` from now on; a frame budget also becomes the budget of stepping.
    pub fn set_speed(&mut self, speed: Speed) {
        self.speed = speed;
        if let Speed::FrameBudget(budget) = speed {
            self.frame_budget_s = budget;
        }
    }

    /// Pauses, whatever the mode.
    pub fn pause(&mut self) {
        self.mode = RunMode::Paused;
    }

    /// Step once (→ or S): from any mode, exactly one step is taken, then the run pauses.
    pub fn step_once(&mut self) {
        self.mode = RunMode::Stepping(1);
    }

    /// Step N: from any mode, [`RunControl::step_n`] steps are taken, then the run pauses.
    pub fn step_many(&mut self) {
        self.mode = RunMode::Stepping(self.step_n.max(1));
    }

    /// What this frame may do.
    pub fn plan(&self) -> FramePlan {
        match (self.mode, self.speed) {
            (RunMode::Paused, _) => FramePlan {
                max_steps: 0,
                budget_s: None,
            },
            (RunMode::Running, Speed::StepsPerFrame(n)) => FramePlan {
                max_steps: u64::from(n.max(1)),
                budget_s: None,
            },
            (RunMode::Running, Speed::FrameBudget(budget)) => FramePlan {
                max_steps: MAX_STEPS_PER_BUDGETED_FRAME,
                budget_s: Some(budget),
            },
            (RunMode::Stepping(n), _) => FramePlan {
                max_steps: n,
                budget_s: Some(self.frame_budget_s),
            },
        }
    }

    /// Reports that `taken` steps were taken this frame: a stepping run counts them down and
    /// pauses when none remain.
    pub fn completed(&mut self, taken: u64) {
        if let RunMode::Stepping(n) = self.mode {
            let left = n.saturating_sub(taken);
            self.mode = if left == 0 {
                RunMode::Paused
            } else {
                RunMode::Stepping(left)
            };
        }
    }

    /// The run cannot go on (the test is done, or a step failed): pause.
    pub fn halted(&mut self) {
        self.pause();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_paused_and_plans_no_steps() {
        let control = RunControl::default();
        assert_eq!(control.mode(), RunMode::Paused);
        assert_eq!(control.plan().max_steps, 0);
        assert!(!control.is_active());
    }

    #[test]
    fn space_toggles_between_paused_and_running() {
        let mut control = RunControl::default();
        control.toggle_play();
        assert_eq!(control.mode(), RunMode::Running);
        control.toggle_play();
        assert_eq!(control.mode(), RunMode::Paused);
    }

    #[test]
    fn space_while_stepping_pauses() {
        let mut control = RunControl::default();
        control.step_many();
        control.toggle_play();
        assert_eq!(control.mode(), RunMode::Paused);
    }

    #[test]
    fn step_once_takes_exactly_one_step_then_pauses() {
        let mut control = RunControl::default();
        control.toggle_play();
        control.step_once();
        assert_eq!(control.plan().max_steps, 1);
        control.completed(1);
        assert_eq!(control.mode(), RunMode::Paused);
        assert_eq!(control.plan().max_steps, 0);
    }

    #[test]
    fn step_n_counts_down_across_frames() {
        let mut control = RunControl {
            step_n: 250,
            ..RunControl::default()
        };
        control.step_many();
        assert_eq!(control.plan().max_steps, 250);
        assert_eq!(control.plan().budget_s, Some(DEFAULT_FRAME_BUDGET_S));
        control.completed(100);
        assert_eq!(control.mode(), RunMode::Stepping(150));
        control.completed(150);
        assert_eq!(control.mode(), RunMode::Paused);
    }

    #[test]
    fn step_n_of_zero_still_steps_once() {
        let mut control = RunControl {
            step_n: 0,
            ..RunControl::default()
        };
        control.step_many();
        assert_eq!(control.mode(), RunMode::Stepping(1));
    }

    #[test]
    fn running_plans_follow_the_speed() {
        let mut control = RunControl {
            speed: Speed::StepsPerFrame(7),
            ..RunControl::default()
        };
        control.toggle_play();
        assert_eq!(
            control.plan(),
            FramePlan {
                max_steps: 7,
                budget_s: None
            }
        );
        control.speed = Speed::FrameBudget(0.005);
        assert_eq!(control.plan().budget_s, Some(0.005));
        // Running is not counted down.
        control.completed(1_000);
        assert_eq!(control.mode(), RunMode::Running);
    }

    #[test]
    fn halting_pauses_from_every_mode() {
        for start in [
            RunControl::toggle_play,
            RunControl::step_many,
            RunControl::pause,
        ] {
            let mut control = RunControl::default();
            start(&mut control);
            control.halted();
            assert_eq!(control.mode(), RunMode::Paused);
        }
    }
}
