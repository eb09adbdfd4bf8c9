//! The browser entry point (wasm32): `web/index.html` loads the module that `web/build.sh`
//! writes and calls [`start`] with its canvas. The viewer opens on the default scene, paused;
//! the address can ask it to start running at once: `?run` at the default speed (steps in a
//! frame budget), `?run=N` at N steps per frame (a pace that does not depend on the clock, as
//! the smoke test's virtual time needs).
//!
//! Whatever stops the viewer — no WebGL or WebGPU, a missing canvas, a panic later on — is
//! written into the page's `#message` element, so a visitor sees why the canvas stays empty.

use wasm_bindgen::prelude::*;

use super::CrumbleApp;
use super::run_control::Speed;

/// The id of the page element that shows why the viewer is not running.
const MESSAGE_ID: &str = "message";

/// Runs the viewer on the default scene in `canvas`: paused, or running if the page's query
/// string asks for it (`run` or `run=N`, see the [module docs](self)).
///
/// The promise resolves once the viewer draws; it rejects with a readable message (also shown
/// in the page) when it cannot start, e.g. because the browser offers neither WebGL 2 nor
/// WebGPU.
#[wasm_bindgen]
pub async fn start(canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
    // Installed first, the hook runs after eframe's (which logs the panic to the console).
    std::panic::set_hook(Box::new(|info| {
        show_message(&format!(
            "The viewer stopped: {info}. Reload the page to start again; the browser's \
             console has the details."
        ));
    }));
    let runner = eframe::WebRunner::new();
    let started = runner
        .start(
            canvas,
            eframe::WebOptions::default(),
            Box::new(|_creation| {
                let mut app = CrumbleApp::with_default_scene();
                if let Some(speed) = requested_run(app.control.speed) {
                    app.control.speed = speed;
                    app.control.toggle_play();
                }
                Ok(Box::new(app))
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
                "The viewer could not start: {}. It needs a browser with WebGL 2 or WebGPU \
                 enabled (check hardware acceleration in the browser's settings).",
                describe(&error)
            );
            show_message(&message);
            Err(JsValue::from_str(&message))
        }
    }
}

/// The speed the page's query string asks to start running at: `run` at `default`, `run=N`
/// at N steps per frame (N ≥ 1; a malformed N runs at `default`); `None` to stay paused.
fn requested_run(default: Speed) -> Option<Speed> {
    let search = web_sys::window()?.location().search().ok()?;
    search
        .trim_start_matches('?')
        .split('&')
        .find_map(|parameter| match parameter.split_once('=') {
            None if parameter == "run" => Some(default),
            Some(("run", steps)) => Some(
                steps
                    .parse::<u32>()
                    .ok()
                    .filter(|&steps| steps > 0)
                    .map_or(default, Speed::StepsPerFrame),
            ),
            _ => None,
        })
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
