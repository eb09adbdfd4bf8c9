//! The viewer, driven headless through egui_kittest: run control by keyboard and buttons, the
//! scene panel's validation, selection by clicking, and snapshots of the window rendered
//! off-screen with wgpu (software rendering: no GPU needed).
//!
//! Every test starts the default scene paused and advances it with explicit steps, so what is
//! on screen depends on the step count only — never on the speed of the machine.

#![cfg(feature = "gui")]

use crumble::app::CrumbleApp;
use crumble::app::command::Command;
use crumble::app::run_control::RunMode;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// The window size of every test, points.
const WINDOW: [f32; 2] = [1280.0, 800.0];

/// A harness around the viewer on the default scene, paused at step 0.
fn viewer() -> Harness<'static, CrumbleApp> {
    Harness::builder()
        .with_size(WINDOW)
        .build_eframe(|_creation| CrumbleApp::with_default_scene())
}

/// The step the world is at.
fn step_of(harness: &Harness<'_, CrumbleApp>) -> u64 {
    harness.state().session.simulation.world.step_count()
}

/// Space starts the run (steps are taken every frame) and Space again pauses it (no more
/// steps, however many frames follow).
#[test]
fn space_runs_and_pauses() {
    let mut harness = viewer();
    harness.run_steps(2);
    assert_eq!(step_of(&harness), 0, "the viewer starts paused");

    harness.key_press(egui::Key::Space);
    harness.run_steps(3);
    assert_eq!(harness.state().control.mode(), RunMode::Running);
    let running = step_of(&harness);
    assert!(running > 0, "running took no steps");

    harness.key_press(egui::Key::Space);
    harness.step();
    assert_eq!(harness.state().control.mode(), RunMode::Paused);
    let paused = step_of(&harness);
    harness.run_steps(5);
    assert_eq!(step_of(&harness), paused, "steps were taken while paused");
}

/// "Step" (the button, the S key and the → key) advances exactly one step each time.
#[test]
fn step_advances_exactly_one_step() {
    let mut harness = viewer();
    harness.step();
    harness.get_by_label("Step").click();
    harness.run_steps(4);
    assert_eq!(step_of(&harness), 1);
    harness.key_press(egui::Key::S);
    harness.run_steps(4);
    assert_eq!(step_of(&harness), 2);
    harness.key_press(egui::Key::ArrowRight);
    harness.run_steps(4);
    assert_eq!(step_of(&harness), 3);
    assert_eq!(harness.state().control.mode(), RunMode::Paused);
}

/// "Step N" takes exactly N steps, then pauses.
#[test]
fn step_n_takes_n_steps() {
    let mut harness = viewer();
    harness.state_mut().control.step_n = 25;
    harness.key_press(egui::Key::N);
    // 25 steps of a 300-body scene fit in a few frames of 12 ms each on any machine that runs
    // the tests at all; 50 frames leave a wide margin.
    harness.run_steps(50);
    assert_eq!(step_of(&harness), 25);
    assert_eq!(harness.state().control.mode(), RunMode::Paused);
}

/// R resets to step 0 with the same seed: the same world as a fresh start.
#[test]
fn reset_returns_to_the_same_start() {
    let mut harness = viewer();
    let start = crumble::sim::snapshot::state_hash(&harness.state().session.simulation.world);
    harness.state_mut().control.step_n = 10;
    harness.key_press(egui::Key::N);
    harness.run_steps(20);
    assert_eq!(step_of(&harness), 10);
    harness.key_press(egui::Key::R);
    harness.step();
    assert_eq!(step_of(&harness), 0);
    let reset = crumble::sim::snapshot::state_hash(&harness.state().session.simulation.world);
    assert_eq!(reset, start);
}

/// The σ₃ field of the scene panel, as a text input.
fn confining_stress_field<'h>(harness: &'h Harness<'_, CrumbleApp>) -> egui_kittest::Node<'h> {
    harness.get_by_role_and_label(Role::TextInput, "σ₃ confining stress")
}

/// Replaces the text of σ₃ in the scene panel with `text` and presses Apply.
fn apply_confining_stress(harness: &mut Harness<'_, CrumbleApp>, text: &str) {
    let field = confining_stress_field(harness);
    field.focus();
    harness.step();
    harness.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::A]);
    confining_stress_field(harness).type_text(text);
    harness.run_steps(2);
    harness.get_by_label("Apply").click();
    harness.run_steps(2);
}

/// An invalid σ₃ (−3 MPa) in the scene panel shows the builder's message under the field and
/// does not apply: the running scene keeps σ₃ = 2 MPa and its step count. A valid one
/// (1.5 MPa) applies.
#[test]
fn an_invalid_confining_stress_shows_its_message_and_does_not_apply() {
    let mut harness = viewer();
    harness.state_mut().control.step_n = 5;
    harness.key_press(egui::Key::N);
    harness.run_steps(10);
    harness.get_by_label("Scene").click();
    harness.run_steps(2);

    apply_confining_stress(&mut harness, "-3");
    harness.get_by_label_contains("the confining stress σ₃ must be a positive number");
    let app = harness.state();
    let spec = app.session.simulation.protocol.biaxial().unwrap().spec();
    assert_eq!(spec.confining_stress, 2.0e6);
    assert_eq!(step_of(&harness), 5, "the running scene was replaced");

    apply_confining_stress(&mut harness, "1.5");
    let spec = harness
        .state()
        .session
        .simulation
        .protocol
        .biaxial()
        .unwrap()
        .spec();
    assert_eq!(spec.confining_stress, 1.5e6);
    assert_eq!(step_of(&harness), 0, "an applied edit restarts the scene");
}

/// Clicking the middle of a body on the canvas selects it, and the inspector shows it.
#[test]
fn clicking_a_body_selects_it() {
    let mut harness = viewer();
    harness.run_steps(2);
    let target = 17;
    let centre = harness.state().session.simulation.world.bodies()[target].position;
    let at = harness
        .state()
        .canvas
        .to_screen(centre)
        .expect("the canvas was drawn");
    click_at(&mut harness, at);
    assert_eq!(harness.state().canvas.selection, Some(target));
    harness.get_by_label(&format!("Body {target}"));
}

/// A primary click at `at`, screen points.
fn click_at(harness: &mut Harness<'_, CrumbleApp>, at: egui::Pos2) {
    harness.hover_at(at);
    harness.step();
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        harness.step();
    }
    harness.run_steps(2);
}

/// Takes `steps` steps of the harness's simulation directly (as "Step N" would, without
/// depending on the frame budget), then draws two frames.
fn advance(harness: &mut Harness<'_, CrumbleApp>, steps: u64) {
    let simulation = &mut harness.state_mut().session.simulation;
    for _ in 0..steps {
        simulation.advance().expect("the scene is stable");
    }
    harness.run_steps(2);
}

/// Hides what depends on the machine (steps/s, fps, frame time) and compares the window with
/// `tests/snapshots/NAME.png`. The tolerance is set once, in `kittest.toml`.
fn snapshot(harness: &mut Harness<'_, CrumbleApp>, name: &str) {
    for label in ["steps/s", "fps", "frame CPU"] {
        if let Some(node) = harness.query_by_label_contains(label) {
            let rect = node.rect();
            harness.mask(rect);
        }
    }
    harness.snapshot(name);
}

/// The whole window after 3,000 steps of the default scene (`paper-b-small`, seed 11):
/// compaction under way, bonds drawn by utilisation, the roses and the inspector panel.
#[test]
fn snapshot_window_after_steps() {
    let mut harness = viewer();
    advance(&mut harness, 3_000);
    snapshot(&mut harness, "window_after_3000_steps");
}

/// The default scene once breakage has started (`paper-b-small`, the parallel bond): run until
/// 40 bonds have broken, then drawn — break marks by mode, the fragments of broken grains
/// coloured apart from their parents. The scene must break within its compaction (the
/// calibrated bond breaks about half its bonds before shear), or the test fails.
#[test]
fn snapshot_default_scene_breaking() {
    let mut harness = viewer();
    {
        let simulation = &mut harness.state_mut().session.simulation;
        while simulation.world.breaks().len() < 40 {
            assert!(
                simulation.stage() == Some(crumble::protocol::Stage::Compaction),
                "no 40 breaks during compaction"
            );
            simulation.advance().expect("the scene is stable");
        }
    }
    harness.run_steps(3);
    snapshot(&mut harness, "default_scene_breaking");
}

/// The rose panel (normals, mean normal and tangential force, with their fits and figures) of
/// the default scene in shear, with the plots panel open below the canvas.
#[test]
fn snapshot_roses_and_plots_in_shear() {
    let mut harness = viewer();
    {
        let app = harness.state_mut();
        app.run_command(Command::TogglePanel("Plots"));
        app.run_command(Command::TogglePanel("Inspector"));
        let simulation = &mut app.session.simulation;
        while simulation.stage() != Some(crumble::protocol::Stage::Shear) {
            simulation.advance().expect("the scene is stable");
        }
        for _ in 0..4_000 {
            simulation.advance().expect("the scene is stable");
        }
    }
    harness.run_steps(3);
    snapshot(&mut harness, "roses_and_plots_in_shear");
}

/// `crush-single` after its first bond failures: the broken particle's fragments in fragment
/// colours, the intact bonds by utilisation, the break marked by its mode; one fragment
/// selected (its particle highlighted) and shown in the inspector.
#[test]
fn snapshot_broken_particle_selected() {
    let mut harness = viewer();
    {
        let app = harness.state_mut();
        let session = crumble::app::session::Session::from_preset("crush-single").unwrap();
        app.run_command(Command::Open(Box::new(Ok(session))));
        app.run_command(Command::TogglePanel("Roses"));
        let simulation = &mut app.session.simulation;
        while simulation.world.breaks().len() < 2 {
            assert!(
                simulation.world.step_count() < 200_000,
                "crush-single did not break"
            );
            simulation.advance().expect("the scene is stable");
        }
        let broken = simulation.world.breaks()[0].bond;
        app.canvas.selection = Some(app.session.simulation.world.bonds()[broken].i as usize);
    }
    harness.run_steps(3);
    snapshot(&mut harness, "broken_particle_selected");
}

/// An unstable run (the time step forced to 10 × dt_crit) stops with the error banner; the
/// world keeps its last good state and the run is paused. (dt_crit is a conservative bound:
/// the default scene runs on at 3 × dt_crit, and at 10 × it fails within a few steps.)
#[test]
fn snapshot_error_banner() {
    let mut harness = viewer();
    {
        let app = harness.state_mut();
        let world = &mut app.session.simulation.world;
        let dt = world.critical_time_step() * 10.0;
        world.set_dt_unchecked(dt);
        app.control.step_n = 1_000_000;
        app.control.frame_budget_s = 60.0;
        app.control.step_many();
    }
    harness.run_steps(3);
    let app = harness.state();
    assert!(
        matches!(
            app.session.banner,
            Some(crumble::app::session::Banner::Unstable(_))
        ),
        "no instability banner: {:?}",
        app.session.banner
    );
    assert_eq!(app.control.mode(), RunMode::Paused);
    assert!(
        app.session
            .simulation
            .world
            .bodies()
            .iter()
            .all(|b| b.position.is_finite())
    );
    snapshot(&mut harness, "error_banner");
}
