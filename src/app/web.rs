//! The browser entry point (wasm32): `web/index.html` loads the module that `web/build.sh`
//! writes and calls [`start`] with its canvas. The viewer opens on the default scene, paused;
//! the address can ask it to start running at once:
//! - `?run`: at max speed (as many steps as the adaptive frame budget allows);
//! - `?run=N`: at N steps per second;
//! - `?bench`: at max speed, and after [`BENCH_SECONDS`] (or at the end of the test, if
//!   sooner) the simulation's steps per second and the frame rate over that time are logged
//!   to the browser's console, as
//!   `bench: <steps/s> steps/s, <fps> fps, …` (`web/smoke-test.sh` reads it);
//! - `?bench=empty`: an empty eframe window instead of the viewer, its frame rate logged the
//!   same way after the same time: the ceiling of any egui app in this browser.
//!
//! The simulation steps in a Web Worker ([`super::runner::browser`], `web/worker.js`), on a
//! core of its own, while the page draws. It draws through egui's glow renderer into the
//! page's WebGL context, and paints the specimen and the roses on the CPU
//! ([`CanvasRenderer::Raster`]) where the browser's WebGL renderer is itself CPU code
//! (SwiftShader: Chromium without a GPU).
//!
//! Whatever stops the viewer — no WebGL, a missing canvas, a panic later on — is
//! written into the page's `#message` element, so a visitor sees why the canvas stays empty.
//!
//! The page has no folders: exports are offered as downloads ([`download`]) and scene files
//! are opened with the browser's file dialog ([`pick_file`], [`read_file`]) or by dropping.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::prelude::*;
use web_time::Instant;

use super::CrumbleApp;
use super::canvas::CanvasRenderer;
use super::command::Command;
use super::run_control::Speed;

/// How long `?bench` measures, s.
pub const BENCH_SECONDS: f64 = 10.0;

/// The id of the page element that shows why the viewer is not running.
const MESSAGE_ID: &str = "message";

/// Runs the viewer on the default scene in `canvas`: paused, or running if the page's query
/// string asks for it (`run`, `run=N` or `bench`, see the [module docs](self)).
///
/// The promise resolves once the viewer draws; it rejects with a readable message (also shown
/// in the page) when it cannot start, e.g. because the browser offers no WebGL.
#[wasm_bindgen]
pub async fn start(canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
    // Installed first, the hook runs after eframe's (which logs the panic to the console).
    std::panic::set_hook(Box::new(|info| {
        show_message(&format!(
            "The viewer stopped: {info}. Reload the page to start again; the browser's \
             console has the details."
        ));
    }));
    single_sampled_context(&canvas);
    let runner = eframe::WebRunner::new();
    let probe = canvas.clone();
    let started = runner
        .start(
            canvas,
            eframe::WebOptions {
                renderer: eframe::Renderer::Glow,
                ..eframe::WebOptions::default()
            },
            Box::new(move |creation| {
                let start = requested_start();
                if start == Start::BenchEmpty {
                    return Ok(Box::new(EmptyBench::default()) as Box<dyn eframe::App>);
                }
                let mut app = CrumbleApp::with_default_scene(creation);
                if let Some(name) = webgl_renderer_name(&probe) {
                    app.canvas.renderer = CanvasRenderer::for_renderer_name(&name);
                }
                if let Some(speed) = start.speed() {
                    app.run_command(Command::SetSpeed(speed));
                    app.run_command(Command::TogglePlay);
                }
                Ok(match start {
                    Start::Bench => Box::new(Bench::new(app)) as Box<dyn eframe::App>,
                    _ => Box::new(app),
                })
            }),
        )
        .await;
    match started {
        Ok(()) => {
            hide_message();
            Ok(())
        }
        Err(error) => {
            let message = format!(
                "The viewer could not start: {}. It needs a browser with WebGL \
                 enabled (check hardware acceleration in the browser's settings).",
                describe(&error)
            );
            show_message(&message);
            Err(JsValue::from_str(&message))
        }
    }
}

/// How the page's query string asks the viewer to start.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Start {
    /// Paused (no query).
    Paused,
    /// Running at this speed (`run`, `run=N`).
    Run(Speed),
    /// Running at max speed, measured (`bench`).
    Bench,
    /// An empty window instead of the viewer, measured (`bench=empty`).
    BenchEmpty,
}

impl Start {
    /// The speed to run at from the start, if any.
    fn speed(self) -> Option<Speed> {
        match self {
            Self::Paused | Self::BenchEmpty => None,
            Self::Run(speed) => Some(speed),
            Self::Bench => Some(Speed::Max),
        }
    }
}

/// What the page's query string asks for: `run` at max speed, `run=N` at N steps per second
/// (N ≥ 1; a malformed N runs at max speed), `bench`, `bench=empty`; paused otherwise.
fn requested_start() -> Start {
    let Some(search) = web_sys::window().and_then(|w| w.location().search().ok()) else {
        return Start::Paused;
    };
    search
        .trim_start_matches('?')
        .split('&')
        .find_map(|parameter| match parameter.split_once('=') {
            None if parameter == "bench" => Some(Start::Bench),
            Some(("bench", "empty")) => Some(Start::BenchEmpty),
            None if parameter == "run" => Some(Start::Run(Speed::Max)),
            Some(("run", steps)) => Some(Start::Run(
                steps
                    .parse::<u32>()
                    .ok()
                    .filter(|&steps| steps > 0)
                    .map_or(Speed::Max, Speed::StepsPerSecond),
            )),
            _ => None,
        })
        .unwrap_or(Start::Paused)
}

/// Frames counted from the first, and the moment [`BENCH_SECONDS`] after it, once.
#[derive(Default)]
struct BenchClock {
    /// When the first frame was counted.
    start: Option<Instant>,
    frames: u64,
    reported: bool,
}

impl BenchClock {
    /// Counts a frame: the seconds since the first frame, once, when they reach
    /// [`BENCH_SECONDS`] or the simulation has `finished` its test (it steps no more, and a
    /// viewer that stops stepping is not repainted: on a fast machine the default scene's
    /// test ends within the measuring time, and the line was never logged).
    fn frame(&mut self, finished: bool) -> Option<f64> {
        let start = *self.start.get_or_insert_with(Instant::now);
        self.frames += 1;
        let elapsed = start.elapsed().as_secs_f64();
        (!self.reported && (elapsed >= BENCH_SECONDS || finished)).then(|| {
            self.reported = true;
            elapsed
        })
    }
}

/// The viewer under `?bench`: it counts frames and simulation steps from its first frame and,
/// after [`BENCH_SECONDS`] (or at the end of the test, if sooner), logs their rates to the
/// console once, with where the simulation stepped and where a frame's time went: the app's
/// logic (taking the latest state in; with the one-thread runner, the frame's stepping), its
/// UI (the panels, the draw list and the canvas's picture), and the rest (egui's
/// tessellation, WebGL, the browser, and any wait for the next frame).
struct Bench {
    app: CrumbleApp,
    clock: BenchClock,
    /// The step at the first frame.
    first_step: Option<u64>,
    /// Time spent in the app's logic since the first frame, s.
    logic_s: f64,
    /// Time spent in the app's UI since the first frame, s.
    ui_s: f64,
}

impl Bench {
    fn new(app: CrumbleApp) -> Self {
        Self {
            app,
            clock: BenchClock::default(),
            first_step: None,
            logic_s: 0.0,
            ui_s: 0.0,
        }
    }
}

impl eframe::App for Bench {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        let logic = Instant::now();
        self.app.logic(ctx, frame);
        if self.first_step.is_some() {
            self.logic_s += logic.elapsed().as_secs_f64();
        }
        let simulation = self.app.simulation();
        let (step, finished) = (simulation.world.step_count(), simulation.finished());
        let first_step = *self.first_step.get_or_insert(step);
        if let Some(elapsed) = self.clock.frame(finished) {
            let steps = step - first_step;
            let frames = self.clock.frames;
            let per_frame_ms = |s: f64| 1e3 * s / frames as f64;
            web_sys::console::log_1(&JsValue::from_str(&format!(
                "bench: {:.0} steps/s, {:.1} fps, over {elapsed:.1} s ({steps} steps, {frames} \
                 frames, the default scene from step {first_step}{}, stepped in {}, canvas \
                 renderer {:?}; per frame {:.1} ms logic, {:.1} ms UI, {:.1} ms the rest)",
                steps as f64 / elapsed,
                frames as f64 / elapsed,
                if finished {
                    " to the end of its test"
                } else {
                    ""
                },
                self.app.stepped_in(),
                self.app.canvas.renderer,
                per_frame_ms(self.logic_s),
                per_frame_ms(self.ui_s),
                per_frame_ms(elapsed - self.logic_s - self.ui_s),
            )));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let start = Instant::now();
        self.app.ui(ui, frame);
        self.ui_s += start.elapsed().as_secs_f64();
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        self.app.clear_color(visuals)
    }
}

/// Makes `canvas`'s WebGL 2 context before eframe asks for one (which then gets this one):
/// without multisampling, nor depth and stencil buffers. egui smooths its edges itself (its
/// meshes are feathered) and draws no depth, so these only cost — most where the browser's
/// WebGL is CPU code, which shades each sample. A browser without WebGL 2 gets no context here,
/// and eframe falls back as it would.
fn single_sampled_context(canvas: &web_sys::HtmlCanvasElement) {
    use web_sys::js_sys::{Object, Reflect};
    let attributes = Object::new();
    for name in ["antialias", "depth", "stencil"] {
        // Setting a property of a new plain object does not fail.
        let _ = Reflect::set(&attributes, &JsValue::from_str(name), &JsValue::FALSE);
    }
    // A failure leaves the canvas without a context, for eframe to make as it would.
    let _ = canvas.get_context_with_context_options("webgl2", &attributes);
}

/// The renderer string of the WebGL context eframe made on `canvas`: the unmasked one
/// (`WEBGL_debug_renderer_info`) where the browser offers it, else the plain `RENDERER`.
fn webgl_renderer_name(canvas: &web_sys::HtmlCanvasElement) -> Option<String> {
    use wasm_bindgen::JsCast;
    // `RENDERER`, and `WEBGL_debug_renderer_info`'s `UNMASKED_RENDERER_WEBGL`.
    const RENDERER: u32 = 0x1F01;
    const UNMASKED_RENDERER: u32 = 0x9246;
    // Asking again for the type of context the canvas has returns that context.
    let context = ["webgl2", "webgl"]
        .into_iter()
        .find_map(|kind| canvas.get_context(kind).ok().flatten())?;
    // WebGL 1 and 2 contexts both answer these, so they are called by name.
    let call = |method: &str, argument: JsValue| -> Option<JsValue> {
        let function: web_sys::js_sys::Function =
            web_sys::js_sys::Reflect::get(&context, &JsValue::from_str(method))
                .ok()?
                .dyn_into()
                .ok()?;
        function.call1(&context, &argument).ok()
    };
    let unmasked = call(
        "getExtension",
        JsValue::from_str("WEBGL_debug_renderer_info"),
    )
    .is_some_and(|extension| !extension.is_null());
    let parameter = if unmasked {
        UNMASKED_RENDERER
    } else {
        RENDERER
    };
    call("getParameter", JsValue::from(parameter))?.as_string()
}

/// `?bench=empty`: an empty eframe window (a central panel with one label, as
/// `examples/viewer_fps`'s) repainting continuously, its frame rate logged like [`Bench`]'s:
/// the most frames per second any egui app draws in this browser.
#[derive(Default)]
struct EmptyBench {
    clock: BenchClock,
}

impl eframe::App for EmptyBench {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if let Some(elapsed) = self.clock.frame(false) {
            let frames = self.clock.frames;
            web_sys::console::log_1(&JsValue::from_str(&format!(
                "bench: 0 steps/s, {:.1} fps, over {elapsed:.1} s ({frames} frames, an empty \
                 eframe window)",
                frames as f64 / elapsed,
            )));
        }
        ctx.request_repaint();
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::CentralPanel::default().show(ui, |ui| ui.label("empty window"));
    }
}

/// Now, in the visitor's local time: the date of the files of an exported archive.
pub fn now() -> crate::export::archive::Modified {
    let date = web_sys::js_sys::Date::new_0();
    // The browser's calendar fields, each well within its field's range.
    let field = |value: u32| u8::try_from(value).unwrap_or(0);
    crate::export::archive::Modified {
        year: u16::try_from(date.get_full_year()).unwrap_or(1980),
        month: field(date.get_month() + 1),
        day: field(date.get_date()),
        hour: field(date.get_hours()),
        minute: field(date.get_minutes()),
        second: field(date.get_seconds()),
    }
}

/// How long an exported file's object URL outlives the click that downloads it, ms.
const DOWNLOAD_URL_LIFETIME_MS: i32 = 60_000;

/// The page's document.
fn document() -> Result<web_sys::Document, String> {
    web_sys::window()
        .and_then(|w| w.document())
        .ok_or_else(|| "the page has no document".to_owned())
}

/// Offers `bytes` to the visitor as the download `name`: a blob behind an object URL, clicked
/// through a link that is never added to the page. The URL is revoked a minute later.
pub fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    use web_sys::js_sys::{Array, Uint8Array};
    let parts = Array::new();
    parts.push(&Uint8Array::from(bytes));
    let blob = web_sys::Blob::new_with_u8_array_sequence(&parts).map_err(|e| describe(&e))?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|e| describe(&e))?;
    let link: web_sys::HtmlAnchorElement = document()?
        .create_element("a")
        .map_err(|e| describe(&e))?
        .dyn_into()
        .map_err(|_| "the page made no link".to_owned())?;
    link.set_href(&url);
    link.set_download(name);
    link.click();
    let revoke = Closure::once_into_js(move || {
        // Fails only on a malformed URL, which this is not.
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    web_sys::window()
        .ok_or_else(|| "the page has no window".to_owned())?
        .set_timeout_with_callback_and_timeout_and_arguments_0(
            revoke.unchecked_ref(),
            DOWNLOAD_URL_LIFETIME_MS,
        )
        .map_err(|e| describe(&e))?;
    Ok(())
}

/// The file chosen in a file dialog: empty until the visitor chooses one (and for good if the
/// dialog is closed without a choice).
pub type Picked = Rc<RefCell<Option<web_sys::File>>>;

/// Opens the browser's file dialog for files matching `accept` (an `<input type=file>`
/// `accept` list, e.g. `.toml`). The chosen file arrives in the returned slot, and `ctx` is
/// asked to repaint so that the viewer sees it.
pub fn pick_file(accept: &str, ctx: &egui::Context) -> Result<Picked, String> {
    let input: web_sys::HtmlInputElement = document()?
        .create_element("input")
        .map_err(|e| describe(&e))?
        .dyn_into()
        .map_err(|_| "the page made no file input".to_owned())?;
    input.set_type("file");
    input.set_accept(accept);
    let picked = Picked::default();
    let (slot, chooser, ctx) = (picked.clone(), input.clone(), ctx.clone());
    let on_change = Closure::once_into_js(move || {
        *slot.borrow_mut() = chooser.files().and_then(|files| files.get(0));
        ctx.request_repaint();
    });
    input.set_onchange(Some(on_change.unchecked_ref()));
    input.click();
    Ok(picked)
}

/// The contents of `file`, read by the browser.
pub async fn read_file(file: web_sys::File) -> Result<Vec<u8>, String> {
    let buffer = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
        .await
        .map_err(|e| describe(&e))?;
    Ok(web_sys::js_sys::Uint8Array::new(&buffer).to_vec())
}

/// A JavaScript error (or any thrown value) as text.
fn describe(error: &JsValue) -> String {
    if let Some(text) = error.as_string() {
        return text;
    }
    match error.dyn_ref::<web_sys::js_sys::Error>() {
        Some(error) => String::from(error.message()),
        None => format!("{error:?}"),
    }
}

/// The page's message element, if it has one.
fn message_element() -> Option<web_sys::Element> {
    web_sys::window()?.document()?.get_element_by_id(MESSAGE_ID)
}

/// Shows `text` in the page's message element, marked as an error.
fn show_message(text: &str) {
    if let Some(element) = message_element() {
        element.set_text_content(Some(text));
        // These fail only on a malformed name; the text is set either way.
        let _ = element.remove_attribute("hidden");
        let _ = element.set_attribute("class", "error");
    }
}

/// Hides the page's message element ("Loading…").
fn hide_message() {
    if let Some(element) = message_element() {
        // Fails only on a malformed name.
        let _ = element.set_attribute("hidden", "");
    }
}
