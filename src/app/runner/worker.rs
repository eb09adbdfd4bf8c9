//! The desktop runner: the simulation advances on its own thread (a [`Stepper`]), and the UI
//! thread draws the latest state that thread published.
//!
//! The UI sends [`Message`]s (run-control requests, restarts) over a channel. The worker
//! publishes into a one-slot [`Mailbox`]. Neither side ever waits for the other: the worker
//! checks a flag between steps and holds the slot's lock only to swap a snapshot in, the UI
//! only to take one out, and a paused worker sleeps until a message comes. Publishing asks
//! egui to repaint, so a paused viewer draws only when something changed.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::Instant;

use super::Runner;
use super::stepper::{Outbox, Shown, Snapshot, Stepper};
use crate::app::export::Recording;
use crate::app::run_control::Request;
use crate::app::session::Banner;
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

    /// Takes the latest snapshot out, if there is one.
    fn take(&self) -> Option<Snapshot> {
        let taken = lock(&self.latest).take();
        if taken.is_some() {
            self.wanted.store(true, Ordering::Release);
        }
        taken
    }
}

/// The worker thread's end of the mailbox.
struct ThreadOutbox {
    mailbox: Arc<Mailbox>,
    ctx: egui::Context,
}

impl Outbox for ThreadOutbox {
    fn wanted(&self) -> bool {
        self.mailbox.wanted.load(Ordering::Acquire)
    }

    fn put(&mut self, snapshot: Snapshot) {
        // Cleared first: if the UI takes this snapshot at once, its flag is not lost.
        self.mailbox.wanted.store(false, Ordering::Release);
        let stale = {
            let mut latest = lock(&self.mailbox.latest);
            let (merged, stale) = snapshot.after(latest.take());
            *latest = Some(merged);
            stale
        };
        drop(stale);
        self.ctx.request_repaint();
    }
}

/// Steps and answers messages until the UI is gone.
fn serve(mut stepper: Stepper<ThreadOutbox>, messages: Receiver<Message>) {
    loop {
        let message = match stepper.next_step_in(Instant::now()) {
            Some(wait) => match messages.recv_timeout(wait) {
                Ok(message) => Some(message),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return,
            },
            None => match messages.recv() {
                Ok(message) => Some(message),
                Err(_) => return,
            },
        };
        match message {
            Some(Message::Request(request)) => stepper.request(request),
            Some(Message::Restart { run, simulation }) => stepper.restart(run, *simulation),
            Some(Message::Record(recording)) => stepper.record(recording.map(|r| *r)),
            None => stepper.step(),
        }
    }
}

/// The UI's end of the worker thread.
pub struct Worker {
    messages: Sender<Message>,
    mailbox: Arc<Mailbox>,
    thread: Option<JoinHandle<()>>,
    ctx: egui::Context,
    shown: Shown,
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
            shown: Shown::new(simulation),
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
        Some(
            self.shown
                .stopped(&format!("its thread panicked: {reason}")),
        )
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
    let outbox = ThreadOutbox {
        mailbox: Arc::clone(&mailbox),
        ctx: ctx.clone(),
    };
    let thread = std::thread::Builder::new()
        .name("crumble simulation".to_owned())
        .spawn(move || serve(Stepper::new(simulation, run, outbox), inbox))
        .expect("the system can start a thread");
    (messages, mailbox, thread)
}

impl Runner for Worker {
    fn request(&mut self, request: Request) {
        // Fails only if the thread has stopped, which `update` reports.
        let _ = self.messages.send(Message::Request(request));
    }

    fn restart(&mut self, simulation: Simulation) {
        let run = self.shown.restart(simulation.clone());
        if self.thread.is_none() {
            // The thread has stopped: a new one, at the speed the UI last asked for.
            let (messages, mailbox, thread) = start_thread(simulation, run, &self.ctx);
            (self.messages, self.mailbox, self.thread) = (messages, mailbox, Some(thread));
            self.request(Request::SetSpeed(self.shown.status.speed));
        } else {
            let _ = self.messages.send(Message::Restart {
                run,
                simulation: Box::new(simulation),
            });
        }
    }

    fn record(&mut self, recording: Option<Recording>) {
        self.shown.status.recorded = recording.as_ref().map(|r| r.written);
        let _ = self.messages.send(Message::Record(recording.map(Box::new)));
    }

    fn update(&mut self) -> Option<Banner> {
        if let Some(stopped) = self.stopped() {
            return Some(stopped);
        }
        let snapshot = self.mailbox.take()?;
        self.shown.take(snapshot)
    }

    fn shown(&self) -> &Shown {
        &self.shown
    }

    fn place(&self) -> &'static str {
        "a thread of its own"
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
    use std::time::Duration;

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
}
