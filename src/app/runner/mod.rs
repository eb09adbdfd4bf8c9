//! Who advances the simulation. On the desktop a [`worker`] thread steps it while the UI
//! thread draws the state it last published; in the browser a Web Worker does the same
//! ([`browser`]); both are the two ends of [`stepper`]. Where the browser cannot start a
//! worker, the [`inline`] runner steps in the page's own thread within a frame budget that
//! adapts to the measured frame time. The viewer talks to any of them through [`Runner`]:
//! requests (run, pause, step N, speed) and restarts (reset, a new scene, edits) go in, and
//! once a frame the state to draw comes out.

#[cfg(target_arch = "wasm32")]
pub mod browser;
pub mod inline;
pub mod stepper;
pub mod transfer;
#[cfg(not(target_arch = "wasm32"))]
pub mod worker;

use super::export::Recording;
use super::run_control::{Request, RunMode, Speed};
use super::session::Banner;
use crate::simulation::Simulation;
use stepper::Shown;

/// What the run is doing, as the status bar shows it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunStatus {
    /// Paused, running or stepping.
    pub mode: RunMode,
    /// The speed while running.
    pub speed: Speed,
    /// Simulation steps per second of wall-clock time, lately (0 when paused).
    pub steps_per_second: f64,
    /// The frames written by the recording, while one is on.
    pub recorded: Option<u64>,
}

impl Default for RunStatus {
    /// Paused at max speed, no steps taken.
    fn default() -> Self {
        Self {
            mode: RunMode::Paused,
            speed: Speed::Max,
            steps_per_second: 0.0,
            recorded: None,
        }
    }
}

/// Advances a simulation for the viewer.
pub trait Runner {
    /// Carries out a change of the run mode or speed.
    fn request(&mut self, request: Request);

    /// Runs `simulation` from its current state, paused: a reset, a new scene or edits. What
    /// was running before is dropped, and its recording ends; the state on screen is
    /// `simulation` at once.
    fn restart(&mut self, simulation: Simulation);

    /// Records the run from now on (`None`: stops recording): after every step, the
    /// recording writes its frame if the step is one of its own.
    fn record(&mut self, recording: Option<Recording>);

    /// Once a frame, before drawing: brings the state on screen up to date. Returns what the
    /// user must be told, if anything happened (the run halted).
    fn update(&mut self) -> Option<Banner>;

    /// The state on screen.
    fn shown(&self) -> &Shown;

    /// Where the simulation steps, in words ("a thread of its own", …).
    fn place(&self) -> &'static str;

    /// The simulation as it is on screen.
    fn simulation(&self) -> &Simulation {
        &self.shown().simulation
    }

    /// The run mode and the measured speed, as of the state on screen.
    fn status(&self) -> RunStatus {
        self.shown().status
    }

    /// Which run the state on screen belongs to: a new number after each restart, so that
    /// what is computed from a state can be kept until the step or the run changes.
    fn run_id(&self) -> u64 {
        self.shown().run
    }
}

/// The runner of this platform on `simulation`, paused; `ctx` is asked to repaint when there
/// is something new to draw.
pub fn start(simulation: Simulation, ctx: &egui::Context) -> Box<dyn Runner> {
    #[cfg(not(target_arch = "wasm32"))]
    return Box::new(worker::Worker::spawn(simulation, ctx));
    #[cfg(target_arch = "wasm32")]
    return match browser::BrowserWorker::spawn(simulation.clone(), ctx) {
        Some(worker) => Box::new(worker),
        None => Box::new(inline::Inline::new(simulation, ctx)),
    };
}
