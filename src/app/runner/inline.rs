//! The web's runner (one thread): the simulation advances inside each frame, for a
//! [`FrameBudget`] of wall-clock time that adapts to the measured frame time: the frame rate
//! holds near [`FrameBudget::TARGET_FRAME_S`] while drawing is cheap, and stepping gets half of
//! each frame when it is not (a software renderer).
//!
//! Every step is [`take_step`], the step a headless run takes.

use web_time::{Duration, Instant};

use super::stepper::Shown;
use super::{RunStatus, Runner};
use crate::app::export::Recording;
use crate::app::rate::{Pacer, RateMeter};
use crate::app::run_control::{Outcome, Request, RunControl, take_step};
use crate::app::session::Banner;
use crate::simulation::Simulation;

/// The time a frame may spend stepping: what is left of a target frame time once the rest of
/// the frame (the UI, tessellation, the browser's drawing) is paid for, as measured over the
/// last frames, and never less than that rest itself. Where drawing alone takes more than half
/// the target (WebGL drawn by the CPU, as in a browser without a GPU), the target cannot be
/// held, and the run gets half of each frame rather than crawling at a fixed least budget
/// (`docs/viewer-fps.md` has the web viewer's measured rates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameBudget {
    /// The smoothed time of a frame apart from its stepping, s.
    rest_s: f64,
}

impl FrameBudget {
    /// The frame time aimed at, s (25 frames per second).
    pub const TARGET_FRAME_S: f64 = 0.040;
    /// The most a frame steps for, s, however slow the drawing: the UI answers within it.
    pub const MAX_S: f64 = 0.250;
    /// Weight of the newest frame in the smoothed rest of the frame.
    const SMOOTHING: f64 = 0.2;

    /// The budget until the first frames are measured: half the target frame.
    pub fn new() -> Self {
        Self {
            rest_s: 0.5 * Self::TARGET_FRAME_S,
        }
    }

    /// Counts a frame that took `frame_s` in all, `stepping_s` of it stepping.
    pub fn observe(&mut self, frame_s: f64, stepping_s: f64) {
        let rest = (frame_s - stepping_s).max(0.0);
        if rest.is_finite() {
            self.rest_s += Self::SMOOTHING * (rest - self.rest_s);
        }
    }

    /// How long the next frame may step, s.
    pub fn seconds(&self) -> f64 {
        (Self::TARGET_FRAME_S - self.rest_s)
            .max(self.rest_s)
            .min(Self::MAX_S)
    }
}

impl Default for FrameBudget {
    fn default() -> Self {
        Self::new()
    }
}

/// The most steps one frame takes, so that a trivially cheap scene (or a clock that does not
/// move, as under a headless browser's virtual time) still yields to the UI.
const MAX_STEPS_PER_FRAME: u64 = 100_000;

/// The simulation, stepped in the frame.
pub struct Inline {
    /// The simulation and its run (its status is the control's, live).
    shown: Shown,
    control: RunControl,
    recording: Option<Recording>,
    budget: FrameBudget,
    pacer: Pacer,
    meter: RateMeter,
    ctx: egui::Context,
    /// When the last frame that stepped started, and how long it stepped.
    last_stepping: Option<(Instant, Duration)>,
}

impl Inline {
    /// The runner on `simulation`, paused; `ctx` is asked to repaint while it runs.
    pub fn new(simulation: Simulation, ctx: &egui::Context) -> Self {
        Self {
            shown: Shown::new(simulation),
            control: RunControl::default(),
            recording: None,
            budget: FrameBudget::new(),
            pacer: Pacer::default(),
            meter: RateMeter::default(),
            ctx: ctx.clone(),
            last_stepping: None,
        }
    }

    /// Takes this frame's steps, starting at `start`: as many as the budget allows (at a
    /// chosen speed, no more than are due). Returns why the run halted, if it did.
    fn advance(&mut self, start: Instant) -> Option<Banner> {
        let most = match self.control.pace() {
            Some(rate) => self.pacer.due(start, rate),
            None => MAX_STEPS_PER_FRAME,
        };
        let budget = self.budget.seconds();
        let mut taken = 0;
        let mut news = None;
        while taken < most && self.control.is_active() {
            match take_step(
                &mut self.shown.simulation,
                &mut self.control,
                &mut self.recording,
            ) {
                Outcome::Stepped => taken += 1,
                Outcome::Halted(halted) => {
                    news = halted;
                    break;
                }
            }
            if start.elapsed().as_secs_f64() >= budget {
                break;
            }
        }
        self.pacer.stepped(taken);
        self.meter.count(taken);
        news
    }
}

impl Runner for Inline {
    fn request(&mut self, request: Request) {
        self.control.apply(request);
        self.pacer.restart();
        self.ctx.request_repaint();
    }

    fn restart(&mut self, simulation: Simulation) {
        self.shown.restart(simulation);
        self.recording = None;
        self.control.apply(Request::Pause);
    }

    fn record(&mut self, recording: Option<Recording>) {
        self.recording = recording;
    }

    fn update(&mut self) -> Option<Banner> {
        let start = Instant::now();
        if !self.control.is_active() {
            self.meter.reset();
            self.last_stepping = None;
            return None;
        }
        if let Some((previous, stepping)) = self.last_stepping {
            let frame = start.duration_since(previous);
            self.budget
                .observe(frame.as_secs_f64(), stepping.as_secs_f64());
        }
        let news = self.advance(start);
        self.last_stepping = Some((start, start.elapsed()));
        if self.control.is_active() {
            self.ctx.request_repaint();
        } else {
            self.meter.reset();
        }
        news
    }

    fn shown(&self) -> &Shown {
        &self.shown
    }

    fn place(&self) -> &'static str {
        "the page's thread, within the frame"
    }

    /// Live: the steps are taken here, so the control and the meter are as of the state on
    /// screen.
    fn status(&self) -> RunStatus {
        RunStatus {
            mode: self.control.mode(),
            speed: self.control.speed(),
            steps_per_second: self.meter.rate(),
            recorded: self.recording.as_ref().map(|r| r.written),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::run_control::RunMode;
    use crate::scene;
    use crate::sim::snapshot::state_hash;

    /// The budget after many frames whose drawing (the rest of the frame) took `rest_s`.
    fn settled(rest_s: f64) -> f64 {
        let mut budget = FrameBudget::new();
        for _ in 0..200 {
            budget.observe(rest_s + 0.001, 0.001);
        }
        budget.seconds()
    }

    #[test]
    fn the_budget_is_what_the_rest_of_the_frame_leaves_or_half_the_frame() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        assert!(close(FrameBudget::new().seconds(), 0.020));
        // Cheap drawing: the target frame time holds (10 ms drawing leaves 30 ms).
        assert!(close(settled(0.010), 0.030), "{}", settled(0.010));
        assert!(close(settled(0.0), FrameBudget::TARGET_FRAME_S));
        // Drawing of more than half the target: stepping takes as long as drawing, so half
        // of each frame steps (the frame rate falls below the target).
        assert!(close(settled(0.030), 0.030), "{}", settled(0.030));
        assert!(close(settled(0.190), 0.190), "{}", settled(0.190));
        // However slow the drawing, a frame steps no longer than the cap.
        assert_eq!(settled(2.0), FrameBudget::MAX_S);
    }

    #[test]
    fn stepping_n_takes_exactly_n_steps_across_frames_as_a_headless_run() {
        let scene = scene::load("pile").unwrap();
        let mut runner = Inline::new(Simulation::new(&scene), &egui::Context::default());
        runner.request(Request::Step(30));
        let mut frames = 0;
        while runner.status().mode != RunMode::Paused {
            assert_eq!(runner.update(), None);
            frames += 1;
            assert!(frames < 10_000, "30 steps never finished");
        }
        let mut headless = Simulation::new(&scene);
        for _ in 0..30 {
            headless.advance().unwrap();
        }
        assert_eq!(runner.simulation().world.step_count(), 30);
        assert_eq!(
            state_hash(&runner.simulation().world),
            state_hash(&headless.world)
        );
        assert_eq!(runner.simulation().history.rows(), headless.history.rows());
        // Paused: no more steps, however many frames.
        runner.update();
        assert_eq!(runner.simulation().world.step_count(), 30);
    }

    #[test]
    fn a_restart_runs_the_new_simulation_paused() {
        let scene = scene::load("pile").unwrap();
        let mut runner = Inline::new(Simulation::new(&scene), &egui::Context::default());
        runner.request(Request::TogglePlay);
        runner.update();
        assert!(runner.simulation().world.step_count() > 0);
        runner.restart(Simulation::new(&scene));
        assert_eq!(runner.run_id(), 1);
        assert_eq!(runner.status().mode, RunMode::Paused);
        runner.update();
        assert_eq!(runner.simulation().world.step_count(), 0);
    }
}
