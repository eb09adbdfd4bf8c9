//! The viewer, driven headless through egui_kittest: run control by keyboard and buttons, the
//! worker thread's history against a headless run, the scene panel's validation, selection
//! by clicking, and snapshots of the window rendered off-screen with wgpu (software
//! rendering: no GPU needed).
//!
//! The simulation runs on the viewer's worker thread. Every test starts the default scene
//! paused and advances it with explicit steps, waiting until the worker has published the
//! step asked for, so what is on screen depends on the step count only — never on the speed
//! of the machine.

#![cfg(feature = "gui")]

use std::time::{Duration, Instant};

use crumble::analysis::fabric::rose;
use crumble::analysis::stress::contact_records;
use crumble::app::CrumbleApp;
use crumble::app::command::Command;
use crumble::app::run_control::RunMode;
use crumble::app::session::{Banner, Session};
use crumble::draw::plot::Abscissa;
use crumble::draw::rose::DEFAULT_BINS;
use crumble::draw::{DrawList, Extent};
use crumble::export::roses::{self, RoseCaption};
use crumble::export::svg;
use crumble::sim::snapshot::state_hash;
use crumble::simulation::Simulation;
use eframe::App as _;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// The window size of every test, points.
const WINDOW: [f32; 2] = [1280.0, 800.0];

/// The longest a test waits for the worker, s: generous, for a loaded machine.
const PATIENCE_S: u64 = 300;

/// A harness around the viewer on the default scene, paused at step 0.
fn viewer() -> Harness<'static, CrumbleApp> {
    Harness::builder()
        .with_size(WINDOW)
        .build_eframe(|creation| CrumbleApp::with_default_scene(creation))
}

/// The step on screen.
fn step_of(harness: &Harness<'_, CrumbleApp>) -> u64 {
    harness.state().simulation().world.step_count()
}

/// The run mode on screen.
fn mode_of(harness: &Harness<'_, CrumbleApp>) -> RunMode {
    harness.state().status().mode
}

/// Runs frames until `done` holds of the viewer: the worker thread publishes in its own time.
fn run_until(
    harness: &mut Harness<'_, CrumbleApp>,
    what: &str,
    done: impl Fn(&CrumbleApp) -> bool,
) {
    let start = Instant::now();
    loop {
        harness.step();
        if done(harness.state()) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(PATIENCE_S),
            "waited {PATIENCE_S} s for {what}; on screen: step {}, {:?}",
            step_of(harness),
            mode_of(harness)
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Runs frames until the viewer shows step `step`, paused.
fn run_until_paused_at(harness: &mut Harness<'_, CrumbleApp>, step: u64) {
    run_until(harness, &format!("step {step}, paused"), |app| {
        app.simulation().world.step_count() == step && app.status().mode == RunMode::Paused
    });
}

/// Takes `steps` steps with "Step N" and waits until they are on screen.
fn step_many(harness: &mut Harness<'_, CrumbleApp>, steps: u64) {
    let target = step_of(harness) + steps;
    harness.state_mut().step_n = steps;
    harness.key_press(egui::Key::N);
    run_until_paused_at(harness, target);
}

/// What each panel titled in `titles` has computed so far (`Panel::progress`).
fn progress_of(harness: &Harness<'_, CrumbleApp>, titles: &[&str]) -> Vec<Option<u64>> {
    titles
        .iter()
        .map(|title| {
            harness
                .state()
                .panels
                .iter()
                .find(|slot| slot.panel.title() == *title)
                .unwrap_or_else(|| panic!("no panel {title}"))
                .panel
                .progress()
        })
        .collect()
}

/// A closed panel computes nothing: with every panel closed, 300 steps of the default scene
/// (history rows at 100, 200 and 300) leave the rose and the plot series as they were; opened,
/// the rose is computed at step 300 and the plots take in every row, in the next frame.
#[test]
fn a_closed_panel_computes_nothing() {
    let computing = ["Roses", "Plots"];
    let mut harness = viewer();
    for slot in &mut harness.state_mut().panels {
        slot.open = false;
    }
    harness.run();
    let before = progress_of(&harness, &computing);
    step_many(&mut harness, 300);
    harness.run();
    assert_eq!(
        progress_of(&harness, &computing),
        before,
        "closed panels computed"
    );
    for slot in &mut harness.state_mut().panels {
        slot.open = true;
    }
    harness.run();
    let rows = harness.state().simulation().history.rows().len() as u64;
    assert_eq!(
        progress_of(&harness, &computing),
        vec![Some(300), Some(rows)],
        "opened panels catch up"
    );
}

/// Space starts the run (the worker steps on its own) and Space again pauses it (no more
/// steps, however long the UI waits).
#[test]
fn space_runs_and_pauses() {
    let mut harness = viewer();
    harness.run_steps(2);
    assert_eq!(step_of(&harness), 0, "the viewer starts paused");

    harness.key_press(egui::Key::Space);
    run_until(&mut harness, "the run to start", |app| {
        app.status().mode == RunMode::Running && app.simulation().world.step_count() > 0
    });

    harness.key_press(egui::Key::Space);
    run_until(&mut harness, "the run to pause", |app| {
        app.status().mode == RunMode::Paused
    });
    let paused = step_of(&harness);
    std::thread::sleep(Duration::from_millis(200));
    harness.run_steps(5);
    assert_eq!(step_of(&harness), paused, "steps were taken while paused");
}

/// "Step" (the button, the S key and the → key) advances exactly one step each time.
#[test]
fn step_advances_exactly_one_step() {
    let mut harness = viewer();
    harness.step();
    harness.get_by_label("Step").click();
    run_until_paused_at(&mut harness, 1);
    harness.key_press(egui::Key::S);
    run_until_paused_at(&mut harness, 2);
    harness.key_press(egui::Key::ArrowRight);
    run_until_paused_at(&mut harness, 3);
    std::thread::sleep(Duration::from_millis(100));
    harness.run_steps(3);
    assert_eq!(step_of(&harness), 3);
}

/// "Step N" takes exactly N steps, then pauses.
#[test]
fn step_n_takes_n_steps() {
    let mut harness = viewer();
    step_many(&mut harness, 25);
    std::thread::sleep(Duration::from_millis(100));
    harness.run_steps(3);
    assert_eq!(step_of(&harness), 25);
    assert_eq!(mode_of(&harness), RunMode::Paused);
}

/// A run in the viewer — stepped, then run freely on the worker thread and paused — has the
/// history and the final state of a headless run of the same scene for the same number of
/// steps, bit for bit.
#[test]
fn a_viewer_run_has_the_headless_history_bit_for_bit() {
    let mut harness = viewer();
    step_many(&mut harness, 150);
    harness.key_press(egui::Key::Space);
    run_until(&mut harness, "1,500 steps", |app| {
        app.simulation().world.step_count() >= 1_500
    });
    harness.key_press(egui::Key::Space);
    run_until(&mut harness, "the run to pause", |app| {
        app.status().mode == RunMode::Paused
    });
    let steps = step_of(&harness);

    let mut headless = Simulation::new(&Session::default_scene().scene);
    for _ in 0..steps {
        headless.advance().expect("the default scene is stable");
    }
    let shown = harness.state().simulation();
    assert_eq!(state_hash(&shown.world), state_hash(&headless.world));
    let bits = |simulation: &Simulation| -> Vec<Vec<u64>> {
        simulation
            .history
            .rows()
            .iter()
            .map(|row| row.iter().map(|v| v.to_bits()).collect())
            .collect()
    };
    assert_eq!(shown.history.rows().len(), headless.history.rows().len());
    assert_eq!(bits(shown), bits(&headless));
    assert_eq!(shown.stage(), headless.stage());
}

/// R resets to step 0 with the same seed: the same world as a fresh start.
#[test]
fn reset_returns_to_the_same_start() {
    let mut harness = viewer();
    let start = state_hash(&harness.state().simulation().world);
    step_many(&mut harness, 10);
    harness.key_press(egui::Key::R);
    harness.step();
    assert_eq!(step_of(&harness), 0);
    assert_eq!(state_hash(&harness.state().simulation().world), start);
    // The reset run goes on as a fresh one would.
    step_many(&mut harness, 10);
    let mut fresh = Simulation::new(&Session::default_scene().scene);
    for _ in 0..10 {
        fresh.advance().unwrap();
    }
    assert_eq!(
        state_hash(&harness.state().simulation().world),
        state_hash(&fresh.world)
    );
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

/// The confining stress of the biaxial test on screen, Pa.
fn confining_stress(harness: &Harness<'_, CrumbleApp>) -> f64 {
    let simulation = harness.state().simulation();
    let protocol = simulation.protocol.biaxial().expect("a biaxial test");
    protocol.spec().confining_stress
}

/// An invalid σ₃ (−3 MPa) in the scene panel shows the builder's message under the field and
/// does not apply: the running scene keeps σ₃ = 2 MPa and its step count. A valid one
/// (1.5 MPa) applies.
#[test]
fn an_invalid_confining_stress_shows_its_message_and_does_not_apply() {
    let mut harness = viewer();
    step_many(&mut harness, 5);
    harness.get_by_label("Scene").click();
    harness.run_steps(2);

    apply_confining_stress(&mut harness, "-3");
    harness.get_by_label_contains("the confining stress σ₃ must be a positive number");
    assert_eq!(confining_stress(&harness), 2.0e6);
    harness.run_steps(2);
    assert_eq!(step_of(&harness), 5, "the running scene was replaced");

    apply_confining_stress(&mut harness, "1.5");
    assert_eq!(confining_stress(&harness), 1.5e6);
    assert_eq!(step_of(&harness), 0, "an applied edit restarts the scene");
    step_many(&mut harness, 2);
    assert_eq!(
        confining_stress(&harness),
        1.5e6,
        "the worker runs the edit"
    );
}

/// The world's fit box (what "Follow" keeps in view) as drawn in the last frame.
fn specimen_on_screen(harness: &Harness<'_, CrumbleApp>) -> (Extent, egui::Rect) {
    let app = harness.state();
    let list = DrawList::of_world(&app.simulation().world, &app.canvas.layers, None);
    let extent = list.extent.expect("the default scene has bodies");
    let corner = |p| app.canvas.to_screen(p).expect("a frame was drawn");
    (
        extent,
        egui::Rect::from_two_pos(corner(extent.min), corner(extent.max)),
    )
}

/// "Follow" is on at start: as the specimen compacts, the view is fitted to it every frame
/// (its box stays centred on the canvas and fills it along the same side, to half a point,
/// where the first frame's view would be off by points). A zoom turns it off (the view stays
/// put while the specimen moves); F turns it back on.
#[test]
fn the_camera_follows_the_specimen_until_a_zoom_and_again_after_f() {
    let mut harness = viewer();
    harness.run_steps(2);
    assert!(harness.state().canvas.follow, "Follow is on at start");
    let (extent_0, screen_0) = specimen_on_screen(&harness);
    // Where the first frame's view would put world point p.
    let stale = |p: glam::DVec2| {
        let scale = f64::from(screen_0.width()) / extent_0.size().x;
        let d = (p - extent_0.min) * scale;
        egui::pos2(screen_0.min.x + d.x as f32, screen_0.max.y - d.y as f32)
    };
    let fitted = |screen: egui::Rect| {
        (screen.center() - screen_0.center()).length() < 0.5
            && ((screen.width() - screen_0.width()).abs() < 0.5
                || (screen.height() - screen_0.height()).abs() < 0.5)
    };

    step_many(&mut harness, 3_000);
    harness.run_steps(2);
    let (extent, screen) = specimen_on_screen(&harness);
    let off = stale(extent.min).distance(screen.left_bottom())
        + stale(extent.max).distance(screen.right_top());
    assert!(off > 2.0, "the specimen hardly moved: {off} points");
    assert!(
        fitted(screen),
        "not followed: {screen:?} against {screen_0:?}"
    );

    harness.hover_at(screen.center());
    harness.event(egui::Event::Zoom(1.5));
    harness.run_steps(2);
    assert!(!harness.state().canvas.follow, "a zoom turns Follow off");
    let anchor = harness.state().canvas.to_screen(extent.centre()).unwrap();
    step_many(&mut harness, 500);
    harness.run_steps(2);
    assert_eq!(
        harness.state().canvas.to_screen(extent.centre()).unwrap(),
        anchor,
        "the view moved without Follow"
    );

    harness.key_press(egui::Key::F);
    harness.run_steps(2);
    assert!(harness.state().canvas.follow, "F turns Follow on");
    let (_, screen) = specimen_on_screen(&harness);
    assert!(
        fitted(screen),
        "F did not fit: {screen:?} against {screen_0:?}"
    );
}

/// Clicking the middle of a body on the canvas selects it, and the inspector shows it.
#[test]
fn clicking_a_body_selects_it() {
    let mut harness = viewer();
    harness.run_steps(2);
    let target = 17;
    let centre = harness.state().simulation().world.bodies()[target].position;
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

/// Hides what depends on the machine (steps/s, fps, frame time) and compares the window with
/// `tests/snapshots/NAME.png`. The tolerance is set once, in `kittest.toml`.
///
/// kittest renders over a transparent target, where eframe clears the window to the viewer's
/// clear colour (its background: the panels are unfilled), so the render is composited over
/// that colour first, as the blending eframe's renderer does (premultiplied, gamma space).
fn snapshot(harness: &mut Harness<'_, CrumbleApp>, name: &str) {
    for label in ["steps/s", "fps", "frame CPU"] {
        if let Some(node) = harness.query_by_label_contains(label) {
            let rect = node.rect();
            harness.mask(rect);
        }
    }
    let clear = harness
        .state()
        .clear_color(&harness.ctx.global_style().visuals);
    let mut image = harness.render().expect("the window renders off-screen");
    for pixel in image.pixels_mut() {
        let cover = 1.0 - f32::from(pixel[3]) / 255.0;
        for (channel, background) in pixel.0.iter_mut().zip(clear) {
            *channel = (f32::from(*channel) + 255.0 * background * cover).round() as u8;
        }
    }
    if let Err(error) = egui_kittest::try_image_snapshot(&image, name) {
        panic!("{error}");
    }
}

/// The viewer on `simulation` (of the scene on screen, run headless to the state wanted),
/// drawn until it shows it.
fn show_simulation(harness: &mut Harness<'_, CrumbleApp>, simulation: Simulation) {
    let step = simulation.world.step_count();
    harness.state_mut().run_simulation(simulation);
    run_until_paused_at(harness, step);
    harness.run_steps(2);
}

/// The whole window after 3,000 steps of the default scene (`paper-b-small`, seed 11):
/// compaction under way, bonds drawn by utilisation, the roses and the inspector panel.
#[test]
fn snapshot_window_after_steps() {
    let mut harness = viewer();
    step_many(&mut harness, 3_000);
    harness.run_steps(2);
    snapshot(&mut harness, "window_after_3000_steps");
}

/// The default scene once breakage has started (`paper-b-small`, the parallel bond): run until
/// 40 bonds have broken, then drawn — break marks by mode, the fragments of broken grains
/// coloured apart from their parents. The scene must break within its compaction (the
/// calibrated bond breaks about half its bonds before shear), or the test fails.
#[test]
fn snapshot_default_scene_breaking() {
    let mut harness = viewer();
    let mut simulation = Simulation::new(&Session::default_scene().scene);
    while simulation.world.breaks().len() < 40 {
        assert!(
            simulation.stage() == Some(crumble::protocol::Stage::Compaction),
            "no 40 breaks during compaction"
        );
        simulation.advance().expect("the scene is stable");
    }
    show_simulation(&mut harness, simulation);
    snapshot(&mut harness, "default_scene_breaking");
}

/// The rose panel (normals, mean normal and tangential force, with their fits and figures) of
/// the default scene in shear, with the plots panel open below the canvas and its gradation
/// plot shown (the base particles, the end of compaction and of confinement, now; B_g, B_r).
#[test]
fn snapshot_roses_and_plots_in_shear() {
    let mut harness = viewer();
    harness
        .state_mut()
        .run_command(Command::TogglePanel("Plots"));
    harness
        .state_mut()
        .run_command(Command::TogglePanel("Inspector"));
    let mut simulation = Simulation::new(&Session::default_scene().scene);
    while simulation.stage() != Some(crumble::protocol::Stage::Shear) {
        simulation.advance().expect("the scene is stable");
    }
    for _ in 0..4_000 {
        simulation.advance().expect("the scene is stable");
    }
    show_simulation(&mut harness, simulation);
    harness.get_by_label("gradation (% passing)").click();
    harness.run_steps(2);
    snapshot(&mut harness, "roses_and_plots_in_shear");
}

/// A plot's legend names its lines only when it has more than one (the plot's title names a
/// single line), and a plot narrower than the viewer's limit writes it in the small text style,
/// so that four plots across the window keep their axis labels clear: with the three default
/// plots shown, sin φ's entries are listed and lower than with sin φ alone across the panel,
/// and ε_v's and the kinetic energy's lone lines have none.
#[test]
fn plot_legends_list_more_than_one_line_and_shrink_on_narrow_plots() {
    let mut harness = viewer();
    step_many(&mut harness, 200);
    harness.get_by_label("Plots").click();
    harness.run_steps(2);
    let entry_height =
        |harness: &Harness<'_, CrumbleApp>| harness.get_by_label("walls").rect().height();
    let narrow = entry_height(&harness);
    for lone in ["ε_v", "E_k"] {
        assert!(
            harness.query_by_label(lone).is_none(),
            "a legend entry for the lone line {lone}"
        );
    }
    for plot in ["ε_v (%)", "kinetic energy (J, log scale)"] {
        harness.get_by_role_and_label(Role::CheckBox, plot).click();
    }
    harness.run_steps(2);
    let wide = entry_height(&harness);
    assert!(
        narrow < 0.9 * wide,
        "legend entry {narrow} points high on three plots, {wide} on one"
    );
}

/// The Export menu open over the default scene at step 0: the folder, the frame size and the
/// legend switch, one button per export, and Record with its K.
#[test]
fn snapshot_export_menu_open() {
    let mut harness = viewer();
    harness.run_steps(2);
    harness.get_by_label("Export").click();
    harness.run_steps(2);
    snapshot(&mut harness, "export_menu_open");
}

/// The status bar's dt/dt_crit: a number once the bodies have springs (the default scene's
/// bonds), and words before the first contact of a scene without bonds (`servo-box` at step 0,
/// where the limit of its springs is still infinite and the ratio would read 0.00).
#[test]
fn the_status_bar_says_when_there_is_no_spring_to_limit_dt() {
    let mut harness = viewer();
    harness.run_steps(2);
    harness.get_by_label_contains("dt/dt_crit = 0.");
    let session = Session::from_preset("servo-box").unwrap();
    assert!(session.scene.world.bonds().is_empty());
    harness
        .state_mut()
        .run_command(Command::Open(Box::new(Ok(session))));
    harness.run_steps(2);
    harness.get_by_label("dt/dt_crit: no springs yet");
}

/// `crush-single` after its first bond failures: the broken particle's fragments in fragment
/// colours, the intact bonds by utilisation, the break marked by its mode; one fragment
/// selected (its particle highlighted) and shown in the inspector.
#[test]
fn snapshot_broken_particle_selected() {
    let mut harness = viewer();
    let session = Session::from_preset("crush-single").unwrap();
    let mut simulation = Simulation::new(&session.scene);
    while simulation.world.breaks().len() < 2 {
        assert!(
            simulation.world.step_count() < 200_000,
            "crush-single did not break"
        );
        simulation.advance().expect("the scene is stable");
    }
    let broken = simulation.world.breaks()[0].bond;
    let selected = simulation.world.bonds()[broken].i as usize;
    {
        let app = harness.state_mut();
        app.run_command(Command::Open(Box::new(Ok(session))));
        app.run_command(Command::TogglePanel("Roses"));
    }
    show_simulation(&mut harness, simulation);
    harness.state_mut().canvas.selection = Some(selected);
    harness.run_steps(3);
    snapshot(&mut harness, "broken_particle_selected");
}

/// An unstable run (the time step forced to 10 × dt_crit) stops with the error banner; the
/// world keeps its last good state and the run is paused. (dt_crit is a conservative bound:
/// the default scene runs on at 3 × dt_crit, and at 10 × it fails within a few steps.)
#[test]
fn snapshot_error_banner() {
    let mut harness = viewer();
    let mut simulation = Simulation::new(&Session::default_scene().scene);
    let dt = simulation.world.critical_time_step() * 10.0;
    simulation.world.set_dt_unchecked(dt);
    harness.state_mut().run_simulation(simulation);
    harness.state_mut().step_n = 1_000_000;
    harness.key_press(egui::Key::N);
    run_until_stopped(&mut harness);
    let app = harness.state();
    assert!(app.simulation().world.step_count() < 1_000_000);
    assert!(
        app.simulation()
            .world
            .bodies()
            .iter()
            .all(|b| b.position.is_finite())
    );
    harness.run_steps(2);
    snapshot(&mut harness, "error_banner");
}

/// A biaxial stage that cannot end (an unbalanced-force limit no sample reaches, and a time
/// limit of 0.032 s: 100 steps of `paper-a-small`'s dt) stops the viewer's run at that limit
/// with the banner that says why, naming the limit; the run is paused there.
#[test]
fn a_stalled_stage_stops_the_viewer_with_its_reason() {
    let mut harness = viewer();
    let (_, text) = crumble::scene::read("paper-a-small").unwrap();
    let text = text.replace(
        "[biaxial]\n",
        "[biaxial]\nunbalanced_force_limit = 1e-12\nmax_stage_time = 0.032\n",
    );
    let session = Session::from_toml("a stalling paper-a-small", &text).unwrap();
    harness
        .state_mut()
        .run_command(Command::Open(Box::new(Ok(session))));
    harness.state_mut().step_n = 1_000_000;
    harness.key_press(egui::Key::N);
    run_until_stopped(&mut harness);
    let app = harness.state();
    let message = app.session.banner.as_ref().unwrap().message();
    assert!(message.contains("biaxial.max_stage_time"), "{message}");
    assert!(message.contains("compaction has lasted"), "{message}");
    assert_eq!(app.simulation().world.step_count(), 100);
}

/// Runs the viewer until its run has stopped with the banner that says why, and paused.
fn run_until_stopped(harness: &mut Harness<'_, CrumbleApp>) {
    run_until(harness, "the banner of a stopped run", |app| {
        matches!(app.session.banner, Some(Banner::Stopped(_)))
    });
    run_until(harness, "the run to pause", |app| {
        app.status().mode == RunMode::Paused
    });
}

/// A fresh folder under the system's temporary folder for test `name`.
fn scratch_folder(name: &str) -> std::path::PathBuf {
    let folder = std::env::temp_dir().join(format!("crumble-ui-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    folder
}

/// Opens the Export menu and clicks its item `label`.
fn export(harness: &mut Harness<'_, CrumbleApp>, label: &str) {
    harness.get_by_label("Export").click();
    harness.run_steps(2);
    harness.get_by_label(label).click();
    harness.run_steps(2);
}

/// The Export menu's "Frame as PNG" writes `frame-<step>.png` of the state on screen into the
/// chosen folder, at the chosen size, and it decodes as a PNG of that size.
#[test]
fn the_export_menu_writes_a_png_that_decodes() {
    let folder = scratch_folder("export");
    let mut harness = viewer();
    harness.state_mut().exports.folder = folder.display().to_string();
    harness.state_mut().exports.size = (320, 240);
    step_many(&mut harness, 20);
    export(&mut harness, "Frame as PNG");
    let path = folder.join("frame-20.png");
    let png = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).expect("a PNG");
    assert_eq!((pixmap.width(), pixmap.height()), (320, 240));
    let last = harness.state().last_export.clone().unwrap_or_default();
    assert!(last.contains("frame-20.png"), "{last}");
    std::fs::remove_dir_all(&folder).unwrap();
}

/// The Export menu's roses are drawn with the rose panel's bin count: with the panel's slider
/// set to 36 bins, "Roses (SVG and PNG)" writes the SVG of the 36-bin rose of the state on
/// screen, which is another document than the default 18 bins give.
#[test]
fn exported_roses_have_the_rose_panels_bin_count() {
    let folder = scratch_folder("roses");
    let mut harness = viewer();
    harness.state_mut().exports.folder = folder.display().to_string();
    step_many(&mut harness, 400);
    harness
        .get_by_role_and_label(Role::Slider, "bins")
        .set_value_accesskit(36.0);
    harness.run_steps(2);
    export(&mut harness, "Roses (SVG and PNG)");
    let path = folder.join("roses-400.svg");
    let svg = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let simulation = harness.state().simulation();
    let caption = RoseCaption {
        step: 400,
        stage: simulation.stage().map(|s| s.name()),
    };
    let svg_of = |bins| roses::to_svg(&rose(&contact_records(&simulation.world), bins), &caption);
    assert!(
        svg == svg_of(36),
        "the exported roses are not the panel's 36 bins"
    );
    assert!(
        svg != svg_of(DEFAULT_BINS),
        "the test needs 36 bins to draw another picture"
    );
    std::fs::remove_dir_all(&folder).unwrap();
}

/// The Export menu's "Plots (SVG)" writes the plot panel's plots of the history on screen
/// against the panel's horizontal axis: with the panel open and "t (s)" chosen, the files of
/// every plot the history has columns for, each the SVG of that plot against time. At step
/// 5400 the default scene is in shear (from step 5200), so against ε_a they would differ.
#[test]
fn exported_plots_are_against_the_plot_panels_axis() {
    const STEP: u64 = 5400;
    let folder = scratch_folder("plots");
    let mut harness = viewer();
    harness.state_mut().exports.folder = folder.display().to_string();
    step_many(&mut harness, STEP);
    harness.get_by_label("Plots").click();
    harness.run_steps(2);
    harness.get_by_label("t (s)").click();
    harness.run_steps(2);
    export(&mut harness, "Plots (SVG)");
    let simulation = harness.state().simulation();
    let (history, protocol) = (&simulation.history, &simulation.protocol);
    let expected = svg::history_plots(history, protocol, Abscissa::Time).unwrap();
    let against_strain = svg::history_plots(history, protocol, Abscissa::AxialStrain).unwrap();
    assert!(expected.len() >= 5, "{} plots", expected.len());
    for ((id, svg), (_, other)) in expected.into_iter().zip(against_strain) {
        let path = folder.join(format!("plot-{id}-{STEP}.svg"));
        let written =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(written == svg, "{id}: not the plot against time");
        assert!(
            other != svg,
            "{id}: the test needs plots against ε_a to differ"
        );
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

/// Record writes a frame at every K-th step of a run, and only there (K = 40, 130 steps:
/// steps 40, 80 and 120), and the status counts them; stopping it writes no more.
#[test]
fn record_writes_a_frame_every_k_steps() {
    let folder = scratch_folder("record");
    let mut harness = viewer();
    {
        let app = harness.state_mut();
        app.exports.folder = folder.display().to_string();
        app.exports.size = (160, 120);
        app.exports.record_every = 40;
        app.run_command(Command::ToggleRecord);
    }
    step_many(&mut harness, 130);
    run_until(&mut harness, "three frames counted", |app| {
        app.status().recorded == Some(3)
    });
    harness.state_mut().run_command(Command::ToggleRecord);
    step_many(&mut harness, 50);
    let mut written: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(written, ["frame-120.png", "frame-40.png", "frame-80.png"]);
    for name in &written {
        let png = std::fs::read(folder.join(name)).unwrap();
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).expect("a PNG");
        assert_eq!((pixmap.width(), pixmap.height()), (160, 120));
    }
    assert_eq!(harness.state().status().recorded, None);
    std::fs::remove_dir_all(&folder).unwrap();
}

/// The canvas painted on the CPU (`canvas_raster`, the renderer chosen on a CPU adapter) shows
/// what the tessellated canvas shows: over the specimen after 3,000 steps, fewer than 3 % of
/// the pixels differ between the two by more than a fifth of the colour range (both are drawn
/// without anti-aliasing; they differ at edges only, where a pixel goes to one polygon or its
/// neighbour). A picture shifted by one pixel, flipped, scaled or missing a layer differs at
/// far more: the test checks that too, comparing the tessellated canvas with itself shifted
/// by a pixel.
#[test]
fn the_cpu_painted_canvas_shows_what_the_tessellated_canvas_shows() {
    use crumble::app::canvas::CanvasRenderer;
    let mut harness = viewer();
    step_many(&mut harness, 3_000);
    let mut render = |renderer| {
        harness.state_mut().canvas.renderer = renderer;
        harness.run_steps(2);
        harness.render().expect("the window renders off-screen")
    };
    let (mesh, raster) = (render(CanvasRenderer::Mesh), render(CanvasRenderer::Raster));
    let (_, specimen) = specimen_on_screen(&harness);
    let ppp = harness.ctx.pixels_per_point();
    let pixels = specimen.shrink(2.0) * ppp;
    let width = mesh.width();
    let differing = |a: &[u8], b: &[u8], shift: u32| {
        let (mut count, mut of) = (0usize, 0usize);
        for y in pixels.min.y as u32..pixels.max.y as u32 {
            for x in pixels.min.x as u32..pixels.max.x as u32 {
                let at = |x: u32| 4 * (y * width + x) as usize;
                let (p, q) = (&a[at(x)..at(x) + 4], &b[at(x + shift)..at(x + shift) + 4]);
                let apart = p.iter().zip(q).map(|(&u, &v)| u.abs_diff(v)).max();
                count += usize::from(apart.unwrap_or(0) > 51);
                of += 1;
            }
        }
        count as f64 / of as f64
    };
    let between = differing(&mesh, &raster, 0);
    let shifted = differing(&mesh, &mesh, 1);
    assert!(
        between < 0.03,
        "{:.1} % of the specimen's pixels differ between the renderers",
        100.0 * between
    );
    assert!(
        shifted > 2.0 * between.max(0.01),
        "a one-pixel shift differs at only {:.1} % (the renderers at {:.1} %): the test cannot \
         tell a misplaced picture",
        100.0 * shifted,
        100.0 * between
    );
}
