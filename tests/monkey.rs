//! Random input never breaks the viewer: seeded sequences of clicks on its widgets (buttons,
//! check boxes, combo boxes, sliders, text fields typed into with hostile text), clicks and
//! drags anywhere, wheel scrolls and pinch zooms of every size, shortcut and other keys, and
//! window sizes down to a sliver, driven through egui_kittest.
//!
//! What fails the test: a panic of the UI thread, a panic of the simulation's worker thread (the
//! viewer's banner then says "panicked"), and a glyph that the viewer's fonts cannot draw
//! (kittest's fonts refuse one, where the window would show an empty box: how "width ∝ normal
//! force" was found). The worker steps in its own time, so the states the input meets differ from
//! run to run; the input itself is the same for a seed.

#![cfg(feature = "gui")]

use crumble::app::CrumbleApp;
use crumble::app::session::Banner;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

/// Sequences of input, and the actions in each.
const SEQUENCES: u64 = 8;
const ACTIONS: usize = 250;

/// The widgets the monkey clicks (or types into).
const WIDGETS: [Role; 10] = [
    Role::Button,
    Role::CheckBox,
    Role::ComboBox,
    Role::Slider,
    Role::TextInput,
    Role::RadioButton,
    Role::SpinButton,
    Role::Tab,
    Role::MenuItem,
    Role::Link,
];

/// What it types into a text field: blanks, signs, overflow, NaN, words, a decimal comma.
const TEXTS: [&str; 17] = [
    "",
    "0",
    "-1",
    "1e309",
    "1e-300",
    "abc",
    "NaN",
    "inf",
    "5",
    "100000000",
    "0.5",
    " ",
    "-0",
    "2e6",
    "1,5",
    "∞",
    "99999999999999999999",
];

/// The keys it presses: the viewer's shortcuts and others.
const KEYS: [egui::Key; 21] = [
    egui::Key::Space,
    egui::Key::N,
    egui::Key::S,
    egui::Key::R,
    egui::Key::F,
    egui::Key::Plus,
    egui::Key::Minus,
    egui::Key::Escape,
    egui::Key::Enter,
    egui::Key::Tab,
    egui::Key::ArrowLeft,
    egui::Key::ArrowRight,
    egui::Key::Num0,
    egui::Key::Num1,
    egui::Key::Home,
    egui::Key::Backspace,
    egui::Key::Delete,
    egui::Key::A,
    egui::Key::Z,
    egui::Key::E,
    egui::Key::P,
];

/// A xorshift generator: the same input for a seed on every machine.
struct Dice(u64);

impl Dice {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// One of `0..n`.
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// One of the items.
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }

    /// A fraction in [0, 1).
    fn fraction(&mut self) -> f32 {
        (self.next() % 1_000_000) as f32 / 1_000_000.0
    }
}

/// A press and release of `button` at `at`.
fn click(harness: &mut Harness<'_, CrumbleApp>, at: egui::Pos2, button: egui::PointerButton) {
    harness.hover_at(at);
    harness.step();
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        harness.step();
    }
}

/// A primary-button drag from `from` to `to` in four moves.
fn drag(harness: &mut Harness<'_, CrumbleApp>, from: egui::Pos2, to: egui::Pos2) {
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    harness.hover_at(from);
    harness.event(button(from, true));
    harness.step();
    for k in 1..=4 {
        harness.hover_at(from + (to - from) * (k as f32 / 4.0));
        harness.step();
    }
    harness.event(button(to, false));
}

/// Clicks one of the widgets on screen, or types into it if it takes text.
fn use_a_widget(harness: &mut Harness<'_, CrumbleApp>, dice: &mut Dice) {
    let widgets: Vec<_> = harness
        .query_all_by(|node| WIDGETS.contains(&node.role()))
        .collect();
    if widgets.is_empty() {
        return;
    }
    let widget = &widgets[dice.below(widgets.len())];
    if matches!(
        widget.accesskit_node().role(),
        Role::TextInput | Role::SpinButton
    ) {
        widget.focus();
        widget.type_text(dice.pick(&TEXTS));
    } else {
        widget.click();
    }
}

/// One random action on the viewer.
fn act(harness: &mut Harness<'_, CrumbleApp>, dice: &mut Dice) {
    let anywhere = egui::pos2(dice.fraction() * 1280.0, dice.fraction() * 800.0);
    match dice.below(10) {
        0..=2 => use_a_widget(harness, dice),
        3 => {
            let button = dice.pick(&[
                egui::PointerButton::Primary,
                egui::PointerButton::Primary,
                egui::PointerButton::Secondary,
            ]);
            click(harness, anywhere, button);
        }
        4 => {
            // To anywhere, off the window included.
            let to = egui::pos2(
                dice.fraction() * 1400.0 - 60.0,
                dice.fraction() * 900.0 - 50.0,
            );
            drag(harness, anywhere, to);
        }
        5 => {
            harness.hover_at(anywhere);
            let modifiers = dice.pick(&[egui::Modifiers::NONE, egui::Modifiers::CTRL]);
            harness.event(egui::Event::MouseWheel {
                unit: egui::MouseWheelUnit::Point,
                delta: egui::vec2(0.0, dice.pick(&[1.0, -1.0, 50.0, -50.0, 1e6, -1e6, 1e30])),
                modifiers,
                phase: egui::TouchPhase::Move,
                source: egui::MouseWheelSource::Wheel,
            });
        }
        6 => {
            harness.hover_at(anywhere);
            harness.event(egui::Event::Zoom(dice.pick(&[0.5, 2.0, 1e-6, 1e6, 0.0])));
        }
        7 | 8 => harness.key_press(dice.pick(&KEYS)),
        _ => {
            let width = dice.pick(&[1280.0, 300.0, 100.0, 2000.0, 640.0]);
            let height = dice.pick(&[800.0, 200.0, 80.0, 1500.0, 480.0]);
            harness.set_size(egui::vec2(width, height));
        }
    }
}

/// The worker thread's panic, as the viewer's banner tells it.
fn worker_panic(app: &CrumbleApp) -> Option<String> {
    match &app.session.banner {
        Some(banner @ Banner::Stopped(_)) if banner.message().contains("panicked") => {
            Some(banner.message().to_owned())
        }
        _ => None,
    }
}

#[test]
fn random_input_never_panics_the_viewer() {
    // What the monkey exports, and every folder it types into the Export menu, lands here.
    let folder = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("monkey");
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).expect("a scratch folder");
    std::env::set_current_dir(&folder).expect("into the scratch folder");
    for seed in 1..=SEQUENCES {
        let mut dice = Dice::new(seed);
        let mut harness = Harness::builder()
            .with_size([1280.0, 800.0])
            .build_eframe(|creation| CrumbleApp::with_default_scene(creation));
        harness.step();
        for action in 0..ACTIONS {
            act(&mut harness, &mut dice);
            for _ in 0..=dice.below(3) {
                harness.step();
            }
            if dice.below(8) == 0 {
                // Lets the worker get ahead of the frames now and then.
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            if let Some(message) = worker_panic(harness.state()) {
                panic!("seed {seed}, action {action}: {message}");
            }
        }
    }
}
