//! The two ends of a simulation that advances apart from the UI — on the desktop's worker
//! thread ([`super::worker`]) or in the browser's Web Worker ([`super::browser`]):
//! - [`Stepper`], the stepping end: it takes the steps and answers the UI's requests and
//!   restarts, and publishes [`Snapshot`]s of its state into an [`Outbox`] whenever the UI has
//!   taken the previous one, at once after every request, and whenever the run halts;
//! - [`Shown`], the UI's end: the state on screen, brought up to date by each snapshot taken.
//!
//! How the snapshots travel (a one-slot mailbox between threads, messages between workers)
//! and how the stepping end waits is each platform's own.
//!
//! Every step is [`take_step`], the step a headless run takes: the history of a run in the
//! viewer is that of the same scene run headless for the same steps, bit for bit.

use serde::{Deserialize, Serialize};
use web_time::{Duration, Instant};

use super::RunStatus;
use crate::analysis::History;
use crate::app::export::Recording;
use crate::app::rate::{Pacer, RateMeter};
use crate::app::run_control::{Outcome, Request, RunControl, RunMode, take_step};
use crate::app::session::Banner;
use crate::protocol::{Protocol, Stage};
use crate::sim::World;
use crate::sim::stiffness::LimitEstimate;
use crate::simulation::Simulation;

/// One history row and the stage it was measured in.
pub type Row = (Vec<f64>, Option<Stage>);

/// What the stepping end publishes: the state at one step, with what the UI has not had yet.
#[derive(Serialize, Deserialize)]
pub struct Snapshot {
    /// The run it belongs to.
    pub run: u64,
    /// The world at the step.
    pub world: World,
    /// The protocol's state at the step.
    pub protocol: Protocol,
    /// The history rows added since the last snapshot the UI took.
    pub rows: Vec<Row>,
    /// The run mode and the measured speed.
    pub status: RunStatus,
    /// Why the run halted, if it just did.
    pub news: Option<Banner>,
    /// The world's last estimate of its stability limit, which the world's serde leaves out:
    /// a page that takes the snapshot from a web worker gets it only so, and would otherwise
    /// estimate the limit afresh for the status bar at every frame.
    pub limit: LimitEstimate,
}

impl Snapshot {
    /// This snapshot, published while `older` was still waiting for the UI: `older`'s rows
    /// come first, and its news unless this one has its own. Returns the merged snapshot and
    /// what is left of `older` (for the caller to free where it likes).
    pub fn after(mut self, older: Option<Self>) -> (Self, Option<Self>) {
        match older {
            Some(mut older) if older.run == self.run => {
                older.rows.append(&mut self.rows);
                std::mem::swap(&mut self.rows, &mut older.rows);
                self.news = self.news.or(older.news.take());
                (self, Some(older))
            }
            older => (self, older),
        }
    }
}

/// Where the stepping end puts its snapshots for the UI.
pub trait Outbox {
    /// Whether the UI has taken the last snapshot put in (and so would draw a new one).
    fn wanted(&self) -> bool;

    /// Hands `snapshot` to the UI (merged with one it has not taken yet, see
    /// [`Snapshot::after`]) and asks it to draw.
    fn put(&mut self, snapshot: Snapshot);
}

/// The stepping end: the simulation and how to run it.
pub struct Stepper<O> {
    simulation: Simulation,
    run: u64,
    control: RunControl,
    recording: Option<Recording>,
    /// History rows already published.
    published_rows: usize,
    meter: RateMeter,
    pacer: Pacer,
    outbox: O,
}

impl<O: Outbox> Stepper<O> {
    /// Runs `simulation` as run number `run`, paused, publishing into `outbox` (the first
    /// snapshot at once).
    pub fn new(simulation: Simulation, run: u64, outbox: O) -> Self {
        let mut stepper = Self {
            published_rows: simulation.history.rows().len(),
            simulation,
            run,
            control: RunControl::default(),
            recording: None,
            meter: RateMeter::default(),
            pacer: Pacer::default(),
            outbox,
        };
        stepper.publish(None);
        stepper
    }

    /// Carries out a change of the run mode or speed, and publishes.
    pub fn request(&mut self, request: Request) {
        self.control.apply(request);
        self.answered();
    }

    /// Runs `simulation` instead, paused, as run number `run` (its recording ends), and
    /// publishes.
    pub fn restart(&mut self, run: u64, simulation: Simulation) {
        self.simulation = simulation;
        self.run = run;
        self.published_rows = self.simulation.history.rows().len();
        self.recording = None;
        self.control.apply(Request::Pause);
        self.answered();
    }

    /// Records from now on (`None`: stops recording), and publishes.
    pub fn record(&mut self, recording: Option<Recording>) {
        self.recording = recording;
        self.answered();
    }

    /// After a message from the UI: the pace and the rate start again, and the UI sees the
    /// answer at once.
    fn answered(&mut self) {
        self.pacer.restart();
        if !self.control.is_active() {
            self.meter.reset();
        }
        self.publish(None);
    }

    /// How long from `now` until the next step is due: `None` while paused (nothing is due
    /// until a message comes), zero at max speed.
    pub fn next_step_in(&mut self, now: Instant) -> Option<Duration> {
        self.control.is_active().then(|| {
            self.control
                .pace()
                .map_or(Duration::ZERO, |rate| self.pacer.wait(now, rate))
        })
    }

    /// Takes one step; publishes if the UI wants a new state, the stepping is over or the
    /// run halted.
    pub fn step(&mut self) {
        match take_step(&mut self.simulation, &mut self.control, &mut self.recording) {
            Outcome::Stepped => {
                self.meter.count(1);
                self.pacer.stepped(1);
                if !self.control.is_active() {
                    self.meter.reset();
                    self.publish(None);
                } else if self.outbox.wanted() {
                    self.publish(None);
                }
            }
            Outcome::Halted(news) => {
                self.meter.reset();
                self.publish(news);
            }
        }
    }

    /// Puts the current state into the outbox.
    fn publish(&mut self, news: Option<Banner>) {
        let history = &self.simulation.history;
        let rows = new_rows(history, self.published_rows);
        self.published_rows = history.rows().len();
        self.outbox.put(Snapshot {
            run: self.run,
            world: self.simulation.world.clone(),
            protocol: self.simulation.protocol.clone(),
            rows,
            status: RunStatus {
                mode: self.control.mode(),
                speed: self.control.speed(),
                steps_per_second: self.meter.rate(),
                recorded: self.recording.as_ref().map(|r| r.written),
            },
            news,
            limit: self.simulation.world.limit_estimate().clone(),
        });
    }
}

/// The rows of `history` from `from` on, with their stages.
fn new_rows(history: &History, from: usize) -> Vec<Row> {
    history
        .rows()
        .iter()
        .enumerate()
        .skip(from)
        .map(|(index, row)| (row.clone(), history.stage(index)))
        .collect()
}

/// The UI's end: the state on screen, of the current run.
pub struct Shown {
    /// The simulation as the last snapshot taken of the current run left it.
    pub simulation: Simulation,
    /// The current run's number.
    pub run: u64,
    /// The run mode and the measured speed, as of the state on screen.
    pub status: RunStatus,
}

impl Shown {
    /// Run 0 on `simulation`, paused.
    pub fn new(simulation: Simulation) -> Self {
        Self {
            simulation,
            run: 0,
            status: RunStatus::default(),
        }
    }

    /// Shows `simulation` at once, as a new run (paused, not recording, at the speed asked
    /// last); returns the run's number, for the stepping end.
    pub fn restart(&mut self, simulation: Simulation) -> u64 {
        self.run += 1;
        self.status = RunStatus {
            speed: self.status.speed,
            ..RunStatus::default()
        };
        self.simulation = simulation;
        self.run
    }

    /// Brings the state on screen up to `snapshot` (one of an earlier run is ignored: it was
    /// published before the stepping end had the restart). Returns its news.
    pub fn take(&mut self, snapshot: Snapshot) -> Option<Banner> {
        if snapshot.run != self.run {
            return None;
        }
        self.simulation.world = snapshot.world;
        // The world's own estimate always fits it; were it refused, the status bar would
        // estimate the limit afresh.
        let _ = self.simulation.world.resume_limit_estimate(snapshot.limit);
        self.simulation.protocol = snapshot.protocol;
        for (row, stage) in snapshot.rows {
            self.simulation.history.push(row, stage);
        }
        self.status = snapshot.status;
        snapshot.news
    }

    /// The stepping end has stopped (`reason`): the run is paused and the user is told, with
    /// the last state published still on screen.
    pub fn stopped(&mut self, reason: &str) -> Banner {
        self.status.mode = RunMode::Paused;
        self.status.steps_per_second = 0.0;
        self.status.recorded = None;
        Banner::Stopped(format!(
            "the simulation stopped ({reason}). The last state it published is shown; press \
             R to start again."
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::runner::transfer;
    use crate::scene;

    #[test]
    fn an_older_snapshot_waiting_in_the_slot_gives_its_rows_first() {
        let scene = scene::load("pile").unwrap();
        let simulation = Simulation::new(&scene);
        let snapshot = |run, rows: &[f64], news| Snapshot {
            run,
            world: simulation.world.clone(),
            protocol: simulation.protocol.clone(),
            rows: rows.iter().map(|&v| (vec![v], None)).collect(),
            status: RunStatus::default(),
            news,
            limit: LimitEstimate::default(),
        };
        let unstable = Banner::Stopped("x".to_owned());
        let (merged, _) =
            snapshot(1, &[3.0], None).after(Some(snapshot(1, &[1.0, 2.0], Some(unstable.clone()))));
        let values: Vec<f64> = merged.rows.iter().map(|(row, _)| row[0]).collect();
        assert_eq!(values, [1.0, 2.0, 3.0]);
        assert_eq!(merged.news, Some(unstable));
        // An older run's snapshot is dropped whole.
        let (merged, _) = snapshot(2, &[3.0], None).after(Some(snapshot(1, &[1.0], None)));
        assert_eq!(merged.rows.len(), 1);
        assert_eq!(merged.news, None);
    }

    /// A snapshot sent as bytes (as the web worker sends it) brings the world's estimate of
    /// its stability limit along: the screen's world has the stepping end's estimate, to the
    /// bit, and the status bar shows the guard's own limit without estimating it again.
    #[test]
    fn a_snapshot_sent_as_bytes_keeps_the_stability_estimate() {
        let scene = scene::load("paper-b-small").unwrap();
        let mut simulation = Simulation::new(&scene);
        for _ in 0..120 {
            simulation.advance().unwrap();
        }
        let estimate = simulation.world.limit_estimate().clone();
        assert!(
            estimate
                .taken
                .is_some_and(|(_, limit)| limit.time_step.is_finite()),
            "the bonds are springs: {estimate:?}"
        );
        let snapshot = Snapshot {
            run: 0,
            world: simulation.world.clone(),
            protocol: simulation.protocol.clone(),
            rows: Vec::new(),
            status: RunStatus::default(),
            news: None,
            limit: estimate.clone(),
        };
        let sent: Snapshot = transfer::decode(&transfer::encode(&snapshot)).unwrap();
        let mut shown = Shown::new(Simulation::new(&scene));
        shown.take(sent);
        assert_eq!(shown.simulation.world.limit_estimate(), &estimate);
        assert_eq!(
            shown.simulation.world.stability_limit(),
            simulation.world.stability_limit()
        );
    }
}
