//! The desktop runner: the simulation advances on its own thread, and the UI thread draws the
//! latest state that thread published.
//!
//! The UI sends [`Message`]s (run-control requests, restarts) over a channel. The worker
//! publishes a [`Snapshot`] — the world, the protocol, the history rows the UI has not had,
//! the run status — into a one-slot [`Mailbox`] whenever the UI has taken the previous one,
//! and at once after every request and whenever the run halts. Neither side ever waits for
//! the other: the worker checks a flag between steps and holds the slot's lock only to swap
//! a snapshot in, the UI only to take one out, and a paused worker sleeps until a message
//! comes. Publishing asks egui to repaint, so a paused viewer draws only when something
//! changed.
//!
//! Every step is [`take_step`], the step a headless run takes: the history of a run in the
//! viewer is that of the same scene run headless for the same steps, bit for bit.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{RunStatus, Runner};
use crate::analysis::History;
use crate::app::export::Recording;
use crate::app::rate::{Pacer, RateMeter};
use crate::app::run_control::{Outcome, Request, RunControl, take_step};
use crate::app::session::Banner;
use crate::protocol::{Protocol, Stage};
use crate::sim::World;
use crate::simulation::Simulation;

/// What the UI sends the worker.
enum Message {
    /// Change the run mode or speed.
    Request(Request),
    /// Run this simulation instead, paused, as run number `run`.
    Restart {
        run: u64,
        simulation: Box<Simulation>,
    },
    /// Record from now on, or stop recording.
    Record(Option<Box<Recording>>),
}

/// One history row and the stage it was measured in.
type Row = (Vec<f64>, Option<Stage>);

/// What the worker publishes: the state at one step, with what the UI has not had yet.
struct Snapshot {
    /// The run it belongs to.
    run: u64,
    world: World,
    protocol: Protocol,
    /// The history rows added since the last snapshot the UI took.
    rows: Vec<Row>,
    status: RunStatus,
    /// Why the run halted, if it just did.
    news: Option<Banner>,
}

impl Snapshot {
    /// This snapshot, published while `older` was still waiting in the slot: `older`'s rows
    /// come first, and its news unless this one has its own. Returns the merged snapshot and
    /// what is left of `older` (to be freed outside the lock).
    fn after(mut self, older: Option<Self>) -> (Self, Option<Self>) {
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

/// The one-slot box between the threads.
struct Mailbox {
    /// The latest snapshot the UI has not taken.
    latest: Mutex<Option<Snapshot>>,
    /// Whether the UI has taken the last snapshot put in (and so would draw a new one).
    wanted: AtomicBool,
}

/// The guarded value, even if a thread panicked while holding the lock (the slot is only
/// ever swapped whole, so it is never half-written).
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Mailbox {
    fn new() -> Self {
        Self {
            latest: Mutex::new(None),
            wanted: AtomicBool::new(true),
        }
    }

    /// Puts `snapshot` in, merged with one the UI has not taken yet.
    fn put(&self, snapshot: Snapshot) {
        // Cleared first: if the UI takes this snapshot at once, its flag is not lost.
        self.wanted.store(false, Ordering::Release);
        let stale = {
            let mut latest = lock(&self.latest);
            let (merged, stale) = snapshot.after(latest.take());
            *latest = Some(merged);
            stale
        };
        drop(stale);
    }

    /// Takes the latest snapshot out, if there is one.
    fn take(&self) -> Option<Snapshot> {
        let taken = lock(&self.latest).take();
        if taken.is_some() {
            self.wanted.store(true, Ordering::Release);
        }
        taken
    }

    /// Whether the UI would draw a new snapshot.
    fn wanted(&self) -> bool {
        self.wanted.load(Ordering::Acquire)
    }
}

/// The worker thread's state: the simulation and how to run it.
struct Stepper {
    simulation: Simulation,
    run: u64,
    control: RunControl,
    recording: Option<Recording>,
    /// History rows already published.
    published_rows: usize,
    meter: RateMeter,
    pacer: Pacer,
    mailbox: Arc<Mailbox>,
    ctx: egui::Context,
}

impl Stepper {
    /// Steps and answers messages until the UI is gone.
    fn run(mut self, messages: Receiver<Message>) {
        self.publish(None);
        loop {
            let message = if self.control.is_active() {
                let wait = self
                    .control
                    .pace()
                    .map_or(Duration::ZERO, |rate| self.pacer.wait(Instant::now(), rate));
                match messages.recv_timeout(wait) {
                    Ok(message) => Some(message),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            } else {
                match messages.recv() {
                    Ok(message) => Some(message),
                    Err(_) => return,
                }
            };
            match message {
                Some(message) => {
                    self.handle(message);
                    self.publish(None);
                }
                None => self.step(),
            }
        }
    }

    fn handle(&mut self, message: Message) {
        match message {
            Message::Request(request) => self.control.apply(request),
            Message::Restart { run, simulation } => {
                self.simulation = *simulation;
                self.run = run;
                self.published_rows = self.simulation.history.rows().len();
                self.recording = None;
                self.control.apply(Request::Pause);
            }
            Message::Record(recording) => self.recording = recording.map(|r| *r),
        }
        self.pacer.restart();
        if !self.control.is_active() {
            self.meter.reset();
        }
    }

    /// Takes one step; publishes if the UI wants a new state, the stepping is over or the
    /// run halted.
    fn step(&mut self) {
        match take_step(&mut self.simulation, &mut self.control, &mut self.recording) {
            Outcome::Stepped => {
                self.meter.count(1);
                self.pacer.stepped(1);
                if !self.control.is_active() {
                    self.meter.reset();
                    self.publish(None);
                } else if self.mailbox.wanted() {
                    self.publish(None);
                }
            }
            Outcome::Halted(news) => {
                self.meter.reset();
                self.publish(news);
            }
        }
    }

    /// Puts the current state into the mailbox and asks the UI to draw it.
    fn publish(&mut self, news: Option<Banner>) {
        let history = &self.simulation.history;
        let rows = new_rows(history, self.published_rows);
        self.published_rows = history.rows().len();
        self.mailbox.put(Snapshot {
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
        });
        self.ctx.request_repaint();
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

/// The UI's end of the worker thread.
pub struct Worker {
    messages: Sender<Message>,
    mailbox: Arc<Mailbox>,
    thread: Option<JoinHandle<()>>,
    ctx: egui::Context,
    /// The state on screen: the last snapshot taken of the current run.
    shown: Simulation,
    run: u64,
    status: RunStatus,
}

impl Worker {
    /// Starts a worker thread on `simulation`, paused.
    pub fn spawn(simulation: Simulation, ctx: &egui::Context) -> Self {
        let (messages, mailbox, thread) = start_thread(simulation.clone(), 0, ctx);
        Self {
            messages,
            mailbox,
            thread: Some(thread),
            ctx: ctx.clone(),
            shown: simulation,
            run: 0,
            status: RunStatus::default(),
        }
    }

    /// Why the worker thread has stopped, if it has (only a panic stops it while the UI is
    /// there); joined, so that this is told once.
    fn stopped(&mut self) -> Option<Banner> {
        if !self.thread.as_ref()?.is_finished() {
            return None;
        }
        let panic = self.thread.take()?.join().err()?;
        let reason = panic
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".to_owned());
        self.status = RunStatus {
            speed: self.status.speed,
            ..RunStatus::default()
        };
        Some(Banner::Unstable(format!(
            "the simulation thread stopped ({reason}). The last state it published is \
             shown; press R to start again."
        )))
    }
}

/// A thread stepping `simulation` as run number `run`: the channel to it, the mailbox it
/// publishes into, and its handle.
fn start_thread(
    simulation: Simulation,
    run: u64,
    ctx: &egui::Context,
) -> (Sender<Message>, Arc<Mailbox>, JoinHandle<()>) {
    let (messages, inbox) = mpsc::channel();
    let mailbox = Arc::new(Mailbox::new());
    let published_rows = simulation.history.rows().len();
    let stepper = Stepper {
        simulation,
        run,
        control: RunControl::default(),
        recording: None,
        published_rows,
        meter: RateMeter::default(),
        pacer: Pacer::default(),
        mailbox: Arc::clone(&mailbox),
        ctx: ctx.clone(),
    };
    let thread = std::thread::Builder::new()
        .name("crumble simulation".to_owned())
        .spawn(move || stepper.run(inbox))
        .expect("the system can start a thread");
    (messages, mailbox, thread)
}

impl Runner for Worker {
    fn request(&mut self, request: Request) {
        // Fails only if the thread has stopped, which `update` reports.
        let _ = self.messages.send(Message::Request(request));
    }

    fn restart(&mut self, simulation: Simulation) {
        self.run += 1;
        self.status.mode = crate::app::run_control::RunMode::Paused;
        self.status.steps_per_second = 0.0;
        self.status.recorded = None;
        if self.thread.is_none() {
            // The thread has stopped: a new one, at the speed the UI last asked for.
            let (messages, mailbox, thread) = start_thread(simulation.clone(), self.run, &self.ctx);
            (self.messages, self.mailbox, self.thread) = (messages, mailbox, Some(thread));
            let _ = self
                .messages
                .send(Message::Request(Request::SetSpeed(self.status.speed)));
        } else {
            let _ = self.messages.send(Message::Restart {
                run: self.run,
                simulation: Box::new(simulation.clone()),
            });
        }
        self.shown = simulation;
    }

    fn record(&mut self, recording: Option<Recording>) {
        self.status.recorded = recording.as_ref().map(|r| r.written);
        let _ = self.messages.send(Message::Record(recording.map(Box::new)));
    }

    fn update(&mut self) -> Option<Banner> {
        if let Some(stopped) = self.stopped() {
            return Some(stopped);
        }
        let snapshot = self.mailbox.take()?;
        if snapshot.run != self.run {
            // Published before the worker had the restart.
            return None;
        }
        self.shown.world = snapshot.world;
        self.shown.protocol = snapshot.protocol;
        for (row, stage) in snapshot.rows {
            self.shown.history.push(row, stage);
        }
        self.status = snapshot.status;
        snapshot.news
    }

    fn simulation(&self) -> &Simulation {
        &self.shown
    }

    fn status(&self) -> RunStatus {
        self.status
    }

    fn run_id(&self) -> u64 {
        self.run
    }
}

impl Drop for Worker {
    /// Closes the channel (the thread ends after its current step) and waits for the thread.
    fn drop(&mut self) {
        let (closed, _) = mpsc::channel();
        drop(std::mem::replace(&mut self.messages, closed));
        if let Some(thread) = self.thread.take() {
            // A panic of the thread has nothing left to tell.
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::run_control::RunMode;
    use crate::scene;
    use crate::sim::snapshot::state_hash;

    /// Updates `worker` until `done` holds (the thread publishes in its own time), at most a
    /// minute.
    fn update_until(worker: &mut Worker, done: impl Fn(&Worker) -> bool) {
        let start = Instant::now();
        while !done(worker) {
            assert_eq!(worker.update(), None, "the run halted");
            assert!(start.elapsed() < Duration::from_secs(60), "timed out");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    fn paused_at(step: u64) -> impl Fn(&Worker) -> bool {
        move |worker| {
            worker.status().mode == RunMode::Paused
                && worker.simulation().world.step_count() == step
        }
    }

    #[test]
    fn the_worker_takes_exactly_the_steps_asked_as_a_headless_run() {
        let scene = scene::load("pile").unwrap();
        let mut worker = Worker::spawn(Simulation::new(&scene), &egui::Context::default());
        worker.request(Request::Step(150));
        update_until(&mut worker, paused_at(150));
        worker.request(Request::Step(1));
        update_until(&mut worker, paused_at(151));
        let mut headless = Simulation::new(&scene);
        for _ in 0..151 {
            headless.advance().unwrap();
        }
        let shown = worker.simulation();
        assert_eq!(state_hash(&shown.world), state_hash(&headless.world));
        assert_eq!(shown.history.rows(), headless.history.rows());
        // Paused: nothing more comes, however long the UI waits.
        std::thread::sleep(Duration::from_millis(50));
        worker.update();
        assert_eq!(worker.simulation().world.step_count(), 151);
    }

    #[test]
    fn a_restart_discards_the_old_run_and_pauses() {
        let scene = scene::load("pile").unwrap();
        let mut worker = Worker::spawn(Simulation::new(&scene), &egui::Context::default());
        worker.request(Request::TogglePlay);
        update_until(&mut worker, |w| w.simulation().world.step_count() > 20);
        worker.restart(Simulation::new(&scene));
        assert_eq!(worker.simulation().world.step_count(), 0, "shown at once");
        assert_eq!(worker.status().mode, RunMode::Paused);
        // Whatever the old run published after the restart is never shown.
        for _ in 0..20 {
            worker.update();
            assert_eq!(worker.simulation().world.step_count(), 0);
            std::thread::sleep(Duration::from_millis(1));
        }
        worker.request(Request::Step(3));
        update_until(&mut worker, paused_at(3));
        assert_eq!(worker.simulation().history.rows().len(), 1);
    }

    #[test]
    fn a_run_at_a_chosen_speed_keeps_to_it() {
        let scene = scene::load("collision").unwrap();
        let mut worker = Worker::spawn(Simulation::new(&scene), &egui::Context::default());
        worker.request(Request::SetSpeed(
            crate::app::run_control::Speed::StepsPerSecond(200),
        ));
        let start = Instant::now();
        worker.request(Request::TogglePlay);
        update_until(&mut worker, |w| w.status().mode == RunMode::Running);
        std::thread::sleep(Duration::from_millis(500));
        worker.request(Request::Pause);
        let elapsed = start.elapsed().as_secs_f64();
        update_until(&mut worker, |w| w.status().mode == RunMode::Paused);
        let steps = worker.simulation().world.step_count() as f64;
        // 200 steps/s for 0.5 s (and the time the messages took): 100 steps, never more
        // than the pace allows, and not far fewer on any machine (two bodies step in
        // microseconds).
        assert!(
            steps <= 200.0 * elapsed + 1.0,
            "{steps} steps in {elapsed} s"
        );
        assert!(steps >= 50.0, "{steps} steps in {elapsed} s");
    }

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
        };
        let unstable = Banner::Unstable("x".to_owned());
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
}
