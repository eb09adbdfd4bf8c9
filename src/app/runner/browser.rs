//! The browser's runner: the simulation advances in a Web Worker (a [`Stepper`] in a second
//! instance of this module, on a core of its own), and the page draws the latest state the
//! worker published, as the desktop's worker thread does ([`super::worker`]).
//!
//! The two share no memory, so they talk in messages of [`transfer`] bytes: the page sends
//! [`ToWorker`] (requests, restarts with the whole simulation, and "taken" when it has taken
//! a snapshot), the worker sends [`FromWorker`] (ready, snapshots, and why it stopped).
//! `web/worker.js` is the worker's script: it instantiates the compiled module the page
//! sends first and calls [`simulation_worker`].
//!
//! The worker steps in slices of [`SLICE_MS`], handing control back to its event loop
//! between them (through a message channel, which the browser does not throttle as it does
//! timeouts), so that the page's messages are answered within a slice. It publishes a
//! snapshot only once the page has taken the last one, so the page is never sent more
//! snapshots than it draws.
//!
//! A worker that never comes up (its script did not load, or the browser refused it) leaves
//! the page stepping the simulation itself: the runner hands over to the [`Inline`] runner,
//! with the requests made while the worker was awaited.
//!
//! The browser has no folders to record into, so this runner offers no recording (the Export
//! menu shows no Record there).

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use serde::{Deserialize, Serialize};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::js_sys::{Array, Uint8Array};
use web_time::Instant;

use super::inline::Inline;
use super::stepper::{Outbox, Shown, Snapshot, Stepper};
use super::{Runner, transfer};
use crate::app::export::Recording;
use crate::app::run_control::Request;
use crate::app::session::Banner;
use crate::simulation::Simulation;

/// The worker's script, relative to the page.
const WORKER_SCRIPT: &str = "worker.js";

/// How long the worker steps before it answers its messages, ms.
pub const SLICE_MS: f64 = 8.0;

/// What the page sends the worker.
#[derive(Serialize, Deserialize)]
enum ToWorker {
    /// Change the run mode or speed.
    Request(Request),
    /// Run this simulation instead (the first one too), paused, as run number `run`.
    Restart {
        run: u64,
        simulation: Box<Simulation>,
    },
    /// The page has taken the last snapshot: the next one is wanted.
    Taken,
}

/// What the worker sends the page.
#[derive(Serialize, Deserialize)]
enum FromWorker {
    /// The worker's module is up and listens.
    Ready,
    /// The state now.
    Snapshot(Box<Snapshot>),
    /// The worker has stopped: why (a panic).
    Stopped(String),
}

/// Posts `bytes` through `post` (a worker's or the worker scope's `postMessage` with a
/// transfer list), handing over their buffer rather than copying it.
fn post_bytes(bytes: &[u8], post: impl FnOnce(&JsValue, &JsValue) -> Result<(), JsValue>) {
    let array = Uint8Array::from(bytes);
    // Fails only if the other side is gone, which its own end reports.
    let _ = post(&array, &Array::of1(&array.buffer()));
}

/// The bytes of a message event's data (a `Uint8Array`).
fn bytes_of(event: &web_sys::MessageEvent) -> Vec<u8> {
    Uint8Array::new(&event.data()).to_vec()
}

/// What has come from the worker since the page last looked.
#[derive(Default)]
struct Inbox {
    /// Whether the worker listens; until it does, the page's messages wait here.
    ready: bool,
    waiting: Vec<Vec<u8>>,
    /// The latest snapshot not taken (merged with any before it).
    latest: Option<Snapshot>,
    /// Why the worker stopped, until told.
    stopped: Option<String>,
}

/// A Web Worker running this module's [`simulation_worker`], and what came from it.
struct Link {
    worker: web_sys::Worker,
    inbox: Rc<RefCell<Inbox>>,
    /// The worker's handlers, kept as long as the worker.
    _handlers: [Closure<dyn FnMut(JsValue)>; 2],
}

impl Link {
    /// Starts a worker; `ctx` is asked to repaint when something comes from it. `None` if the
    /// browser cannot start a module worker.
    fn start(ctx: &egui::Context) -> Option<Self> {
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        let worker = web_sys::Worker::new_with_options(WORKER_SCRIPT, &options).ok()?;
        let inbox = Rc::new(RefCell::new(Inbox::default()));
        let on_message = {
            let (inbox, worker, ctx) = (Rc::clone(&inbox), worker.clone(), ctx.clone());
            Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
                let event: web_sys::MessageEvent = event.unchecked_into();
                receive(&mut inbox.borrow_mut(), &bytes_of(&event), &worker);
                ctx.request_repaint();
            })
        };
        let on_error = {
            let (inbox, ctx) = (Rc::clone(&inbox), ctx.clone());
            Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
                // An error in the worker has a message; a script that failed to load has none.
                let message = web_sys::js_sys::Reflect::get(&event, &JsValue::from_str("message"))
                    .ok()
                    .and_then(|message| message.as_string())
                    .unwrap_or_else(|| format!("{WORKER_SCRIPT} did not load"));
                let mut inbox = inbox.borrow_mut();
                if inbox.stopped.is_none() {
                    inbox.stopped = Some(format!("its worker failed: {message}"));
                }
                ctx.request_repaint();
            })
        };
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        // The module first, compiled already: the worker instantiates it without a download.
        worker.post_message(&wasm_bindgen::module()).ok()?;
        Some(Self {
            worker,
            inbox,
            _handlers: [on_message, on_error],
        })
    }

    /// Sends `message` to the worker, or keeps it until the worker listens.
    fn send(&self, message: &ToWorker) {
        let bytes = transfer::encode(message);
        let mut inbox = self.inbox.borrow_mut();
        if inbox.ready {
            post_bytes(&bytes, |m, t| self.worker.post_message_with_transfer(m, t));
        } else {
            inbox.waiting.push(bytes);
        }
    }
}

impl Drop for Link {
    /// Ends the worker at once.
    fn drop(&mut self) {
        self.worker.terminate();
    }
}

/// The page's end of the simulation worker.
pub struct BrowserWorker {
    link: Link,
    /// Whether the worker has stopped (a new one starts at the next restart).
    stopped: bool,
    /// The requests made since the last restart while the worker had not said it is ready:
    /// what the inline runner must carry out if it never does.
    awaited: Vec<Request>,
    /// The page's own runner, once the worker failed to come up: every call goes to it.
    fallback: Option<Inline>,
    shown: Shown,
    ctx: egui::Context,
}

impl BrowserWorker {
    /// Starts the worker on `simulation`, paused (it steps once its module is up; until then
    /// the page shows `simulation`). `ctx` is asked to repaint when a snapshot arrives. `None`
    /// if the browser cannot start a module worker.
    pub fn spawn(simulation: Simulation, ctx: &egui::Context) -> Option<Self> {
        let link = Link::start(ctx)?;
        link.send(&ToWorker::Restart {
            run: 0,
            simulation: Box::new(simulation.clone()),
        });
        Some(Self {
            link,
            stopped: false,
            awaited: Vec::new(),
            fallback: None,
            shown: Shown::new(simulation),
            ctx: ctx.clone(),
        })
    }

    /// Hands the run over to the page's own runner, from the state on screen, with the
    /// requests made while the worker was awaited; the banner says why.
    fn fall_back(&mut self, reason: &str) -> Banner {
        let mut inline = Inline::new(self.shown.simulation.clone(), &self.ctx);
        for request in self.awaited.drain(..) {
            inline.request(request);
        }
        self.fallback = Some(inline);
        Banner::Slower(format!(
            "The simulation's Web Worker did not start ({reason}); it steps in the page \
             instead, more slowly."
        ))
    }
}

/// The page takes in `bytes` from `worker`.
fn receive(inbox: &mut Inbox, bytes: &[u8], worker: &web_sys::Worker) {
    match transfer::decode(bytes) {
        Ok(FromWorker::Ready) => {
            inbox.ready = true;
            for bytes in inbox.waiting.drain(..) {
                post_bytes(&bytes, |m, t| worker.post_message_with_transfer(m, t));
            }
        }
        Ok(FromWorker::Snapshot(snapshot)) => {
            inbox.latest = Some(snapshot.after(inbox.latest.take()).0);
        }
        Ok(FromWorker::Stopped(reason)) => inbox.stopped = Some(reason),
        Err(error) => inbox.stopped = Some(format!("the page could not read it: {error}")),
    }
}

impl Runner for BrowserWorker {
    fn request(&mut self, request: Request) {
        if let Some(inline) = &mut self.fallback {
            return inline.request(request);
        }
        if !self.link.inbox.borrow().ready {
            self.awaited.push(request);
        }
        self.link.send(&ToWorker::Request(request));
    }

    fn restart(&mut self, simulation: Simulation) {
        if let Some(inline) = &mut self.fallback {
            return inline.restart(simulation);
        }
        self.awaited.clear();
        let run = self.shown.restart(simulation.clone());
        if self.stopped
            && let Some(link) = Link::start(&self.ctx)
        {
            // The worker has stopped: a new one, at the speed the page last asked for.
            self.link = link;
            self.stopped = false;
            self.request(Request::SetSpeed(self.shown.status.speed));
        }
        self.link.send(&ToWorker::Restart {
            run,
            simulation: Box::new(simulation),
        });
    }

    /// Not offered in the browser (no folder to record into): a recording is dropped.
    fn record(&mut self, _recording: Option<Recording>) {}

    fn update(&mut self) -> Option<Banner> {
        if let Some(inline) = &mut self.fallback {
            return inline.update();
        }
        let (snapshot, stopped, ready) = {
            let mut inbox = self.link.inbox.borrow_mut();
            (inbox.latest.take(), inbox.stopped.take(), inbox.ready)
        };
        if ready {
            self.awaited.clear();
        } else if let Some(reason) = &stopped {
            // The worker stopped before it ever listened: its script did not load.
            return Some(self.fall_back(reason));
        }
        let news = snapshot.and_then(|snapshot| {
            self.link.send(&ToWorker::Taken);
            self.shown.take(snapshot)
        });
        match stopped {
            Some(reason) => {
                self.stopped = true;
                Some(self.shown.stopped(&reason))
            }
            None => news,
        }
    }

    fn shown(&self) -> &Shown {
        match &self.fallback {
            Some(inline) => inline.shown(),
            None => &self.shown,
        }
    }

    fn place(&self) -> &'static str {
        match &self.fallback {
            Some(inline) => inline.place(),
            None => "a Web Worker",
        }
    }
}

/// The worker's end of the page: posts snapshots, and knows whether the page took the last.
struct PageOutbox {
    scope: web_sys::DedicatedWorkerGlobalScope,
    wanted: Rc<Cell<bool>>,
}

impl Outbox for PageOutbox {
    fn wanted(&self) -> bool {
        self.wanted.get()
    }

    fn put(&mut self, snapshot: Snapshot) {
        self.wanted.set(false);
        send_page(&self.scope, &FromWorker::Snapshot(Box::new(snapshot)));
    }
}

/// Sends `message` from the worker to the page.
fn send_page(scope: &web_sys::DedicatedWorkerGlobalScope, message: &FromWorker) {
    post_bytes(&transfer::encode(message), |m, t| {
        scope.post_message_with_transfer(m, t)
    });
}

/// The worker's state: the stepper once the first simulation came, and how the next slice
/// is scheduled.
struct WorkerState {
    stepper: Option<Stepper<PageOutbox>>,
    scope: web_sys::DedicatedWorkerGlobalScope,
    wanted: Rc<Cell<bool>>,
    /// Posting to it runs the next slice.
    slices: web_sys::MessagePort,
    /// Whether a slice is scheduled already.
    scheduled: bool,
}

impl WorkerState {
    /// Carries out the page's message.
    fn handle(&mut self, message: ToWorker) {
        match message {
            ToWorker::Request(request) => {
                if let Some(stepper) = &mut self.stepper {
                    stepper.request(request);
                }
            }
            ToWorker::Restart { run, simulation } => match &mut self.stepper {
                Some(stepper) => stepper.restart(run, *simulation),
                None => {
                    let outbox = PageOutbox {
                        scope: self.scope.clone(),
                        wanted: Rc::clone(&self.wanted),
                    };
                    self.stepper = Some(Stepper::new(*simulation, run, outbox));
                }
            },
            ToWorker::Taken => self.wanted.set(true),
        }
    }

    /// Steps for a slice (or until no step is due), then schedules the next slice if steps
    /// remain: at once at max speed, after the wait at a chosen speed.
    fn slice(&mut self, tick: &JsValue) {
        self.scheduled = false;
        let Some(stepper) = &mut self.stepper else {
            return;
        };
        let start = Instant::now();
        loop {
            let Some(wait) = stepper.next_step_in(Instant::now()) else {
                return;
            };
            if !wait.is_zero() {
                // Fails only for a malformed callback, which this is not.
                let _ = self
                    .scope
                    .set_timeout_with_callback_and_timeout_and_arguments_0(
                        tick.unchecked_ref(),
                        wait.as_millis().try_into().unwrap_or(i32::MAX),
                    );
                self.scheduled = true;
                return;
            }
            stepper.step();
            if start.elapsed().as_secs_f64() * 1e3 >= SLICE_MS {
                break;
            }
        }
        self.schedule();
    }

    /// Runs a slice as soon as the event loop is free, unless one is scheduled.
    fn schedule(&mut self) {
        if !self.scheduled {
            self.scheduled = true;
            // Fails only if the port is closed, which it never is.
            let _ = self.slices.post_message(&JsValue::NULL);
        }
    }
}

/// The worker's entry point (called by `web/worker.js` in the Web Worker once the module is
/// up): listens for the page's messages, steps as asked, and tells the page it is ready.
#[wasm_bindgen]
pub fn simulation_worker() -> Result<(), JsValue> {
    let scope: web_sys::DedicatedWorkerGlobalScope = web_sys::js_sys::global().dyn_into()?;
    {
        let scope = scope.clone();
        std::panic::set_hook(Box::new(move |info| {
            send_page(
                &scope,
                &FromWorker::Stopped(format!("its worker panicked: {info}")),
            );
        }));
    }
    let channel = web_sys::MessageChannel::new()?;
    let state = Rc::new(RefCell::new(WorkerState {
        stepper: None,
        scope: scope.clone(),
        wanted: Rc::new(Cell::new(true)),
        slices: channel.port2(),
        scheduled: false,
    }));
    // The slice's callback, for the channel and for timeouts alike; it hands itself on.
    let tick: Rc<RefCell<Option<JsValue>>> = Rc::default();
    let on_tick = {
        let (state, tick) = (Rc::clone(&state), Rc::clone(&tick));
        Closure::<dyn FnMut()>::new(move || {
            if let Some(tick) = tick.borrow().as_ref() {
                state.borrow_mut().slice(tick);
            }
        })
        .into_js_value()
    };
    channel.port1().set_onmessage(Some(on_tick.unchecked_ref()));
    *tick.borrow_mut() = Some(on_tick);
    let on_message = {
        let state = Rc::clone(&state);
        Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
            let event: web_sys::MessageEvent = event.unchecked_into();
            let mut state = state.borrow_mut();
            match transfer::decode(&bytes_of(&event)) {
                Ok(message) => state.handle(message),
                Err(error) => send_page(
                    &state.scope,
                    &FromWorker::Stopped(format!("its worker could not read a message: {error}")),
                ),
            }
            state.schedule();
        })
        .into_js_value()
    };
    scope.set_onmessage(Some(on_message.unchecked_ref()));
    send_page(&scope, &FromWorker::Ready);
    Ok(())
}
