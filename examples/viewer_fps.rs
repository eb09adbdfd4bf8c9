//! The viewer's speed goals, measured in one run so that each ratio means something on a noisy
//! machine: frames per second of the viewer (paused and running) against those of an empty
//! eframe window on this display, and the steps per second its simulation thread takes
//! against a headless run of the same scene.
//!
//! ```sh
//! web/build.sh && RUNS=5 web/bench.sh /tmp/web-bench.txt
//! xvfb-run -s "-screen 0 1280x800x24" cargo run --release --example viewer_fps -- \
//!     --web-bench /tmp/web-bench.txt --report docs/viewer-fps.md
//! ```
//!
//! `--web-bench FILE` adds the lines `web/bench.sh` wrote (the web viewer in headless
//! Chromium, one line per run: `RUNS=5 web/bench.sh FILE`) to the report, with the medians
//! against their goals; `--web-empty FILE` those of an empty eframe window in the same browser
//! (`EMPTY=1 RUNS=5 web/bench.sh FILE`), the ceiling the viewer's frame rate is set beside.
//!
//! Each window (1280 × 800) runs for `--seconds` (default 10) in its own process (winit allows
//! one event loop per process) and repaints continuously; the running viewer runs its default
//! scene at "max speed" on its simulation thread. A run whose test ends sooner (on a fast
//! machine the default scene's whole test takes about 10 s) is measured up to its end. The
//! empty window is the ceiling any egui app reaches here: on a machine without a GPU it is set
//! by the software rasteriser. The headless run steps the same scene for the same time in a
//! process of its own, with no window. The
//! running viewer is measured once more with its canvas tessellated for the GPU
//! (`--measure viewer-mesh`), beside the renderer it chose (painted on the CPU on a CPU
//! adapter), and the empty window and the running viewer once more with Mesa's software
//! rasteriser on one thread (`LP_NUM_THREADS=1`), which leaves the simulation a core on a
//! machine of two. Every run is made `--repeats` times (default 3), in rounds, and the medians
//! are reported.

use std::process;
use std::time::Instant;

use crumble::app::CrumbleApp;
use crumble::app::canvas::CanvasRenderer;
use crumble::app::command::Command;

/// Counts frames (and the simulation's steps) from the first frame and quits after the
/// measuring time, or once the simulation on screen has finished its test (a viewer that has
/// stopped stepping would count its idle time against its rate), printing `fps <value>` and
/// `steps <value>` (per second).
struct FrameCounter {
    /// When the first frame was drawn, and the step on screen then.
    start: Option<(Instant, u64)>,
    frames: u32,
    seconds: f64,
}

impl FrameCounter {
    /// Counts one frame showing step `step`, of a simulation that has `finished` its test or
    /// not; true when the time is up or the test is over (the rates are printed).
    fn frame(&mut self, step: u64, finished: bool) -> bool {
        let (start, first_step) = *self.start.get_or_insert_with(|| (Instant::now(), step));
        self.frames += 1;
        let elapsed = start.elapsed().as_secs_f64();
        if elapsed >= self.seconds || finished {
            println!("fps {:.2}", f64::from(self.frames) / elapsed);
            println!("steps {:.1}", (step - first_step) as f64 / elapsed);
            return true;
        }
        false
    }
}

/// An empty window, or the viewer, under a frame counter.
struct Measured {
    counter: FrameCounter,
    viewer: Option<CrumbleApp>,
}

impl eframe::App for Measured {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        if let Some(viewer) = &mut self.viewer {
            viewer.logic(ctx, frame);
        }
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        // The empty window's central panel covers the whole of it.
        self.viewer
            .as_ref()
            .map_or([0.0; 4], |viewer| viewer.clear_color(visuals))
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        match &mut self.viewer {
            Some(viewer) => viewer.ui(ui, frame),
            None => {
                egui::CentralPanel::default().show(ui, |ui| ui.label("empty window"));
            }
        }
        let (step, finished) = self.viewer.as_ref().map_or((0, false), |viewer| {
            let simulation = viewer.simulation();
            (simulation.world.step_count(), simulation.finished())
        });
        if self.counter.frame(step, finished) {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ui.ctx().request_repaint();
    }
}

/// Runs one window (`empty`, `paused`: the viewer drawing without stepping, or `viewer`) and
/// prints its frame rate.
fn measure(which: &str, seconds: f64) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let counter = FrameCounter {
        start: None,
        frames: 0,
        seconds,
    };
    eframe::run_native(
        "viewer-fps",
        options,
        Box::new(move |creation| {
            let viewer = (which != "empty").then(|| {
                let mut app = CrumbleApp::with_default_scene(creation);
                if which.starts_with("viewer") {
                    app.run_command(Command::TogglePlay);
                }
                if which.ends_with("-mesh") {
                    app.canvas.renderer = CanvasRenderer::Mesh;
                }
                println!("renderer {:?}", app.canvas.renderer);
                app
            });
            Ok(Box::new(Measured { counter, viewer }))
        }),
    )
}

/// Steps the default scene headless for `seconds`, or until its test is over (an advance
/// after that takes no step), and prints `steps <per second>`.
fn headless(seconds: f64) {
    let scene = crumble::app::session::Session::default_scene().scene;
    let mut simulation = crumble::simulation::Simulation::new(&scene);
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds && !simulation.finished() {
        simulation.advance().expect("the default scene is stable");
    }
    let steps = simulation.world.step_count();
    println!("steps {:.1}", steps as f64 / start.elapsed().as_secs_f64());
}

/// What one measuring process printed: frames and simulation steps per second, and how the
/// viewer drew its canvas (`Mesh` or `Raster`; none for the empty window and the headless run).
struct Rates {
    fps: f64,
    steps: f64,
    renderer: Option<String>,
    /// The least and the most of the runs a median was taken of (equal for one run).
    fps_range: (f64, f64),
    steps_range: (f64, f64),
}

impl Rates {
    /// The frame rate as a report's cell: the median, and the range of the runs.
    fn fps_cell(&self) -> String {
        format!(
            "{:.1} ({:.1}–{:.1})",
            self.fps, self.fps_range.0, self.fps_range.1
        )
    }

    /// The step rate as a report's cell: the median, and the range of the runs.
    fn steps_cell(&self) -> String {
        format!(
            "{:.0} ({:.0}–{:.0})",
            self.steps, self.steps_range.0, self.steps_range.1
        )
    }
}

/// Each of `kinds` measured `repeats` times ([`rates_of`]), in rounds of every kind in turn;
/// the median frame and step rates of each kind.
fn median_rates<const N: usize>(
    kinds: [&str; N],
    seconds: f64,
    repeats: usize,
) -> Result<[Rates; N], String> {
    let mut runs: [Vec<Rates>; N] = std::array::from_fn(|_| Vec::new());
    for _ in 0..repeats {
        for (kind, runs) in kinds.iter().zip(&mut runs) {
            runs.push(rates_of(kind, seconds)?);
        }
    }
    Ok(runs.map(|runs| {
        let (fps, fps_range) = median_and_range(runs.iter().map(|r| r.fps).collect());
        let (steps, steps_range) = median_and_range(runs.iter().map(|r| r.steps).collect());
        Rates {
            fps,
            steps,
            renderer: runs[0].renderer.clone(),
            fps_range,
            steps_range,
        }
    }))
}

/// The median of `values` (not empty) and their range.
fn median_and_range(mut values: Vec<f64>) -> (f64, (f64, f64)) {
    values.sort_by(f64::total_cmp);
    (
        values[values.len() / 2],
        (values[0], values[values.len() - 1]),
    )
}

/// The suffix of a run made with Mesa's software rasteriser (llvmpipe) on one thread
/// (`LP_NUM_THREADS=1`; other drivers ignore it).
const ONE_RASTER_THREAD: &str = "+lp1";

/// Runs this program with `--measure WHICH` (WHICH without [`ONE_RASTER_THREAD`], which sets
/// `LP_NUM_THREADS=1` for the run) and reads the rates it prints.
fn rates_of(which: &str, seconds: f64) -> Result<Rates, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut command = process::Command::new(exe);
    let which = match which.strip_suffix(ONE_RASTER_THREAD) {
        Some(base) => {
            command.env("LP_NUM_THREADS", "1");
            base
        }
        None => which,
    };
    let output = command
        .args(["--measure", which, "--seconds", &seconds.to_string()])
        .output()
        .map_err(|e| e.to_string())?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let rate = |key: &str| {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(key).and_then(|v| v.trim().parse().ok()))
    };
    match (rate("fps "), rate("steps ")) {
        (fps, Some(steps)) if fps.is_some() || which == "headless" => Ok(Rates {
            fps: fps.unwrap_or(0.0),
            steps,
            renderer: stdout
                .lines()
                .find_map(|l| l.strip_prefix("renderer "))
                .map(str::to_owned),
            fps_range: (fps.unwrap_or(0.0), fps.unwrap_or(0.0)),
            steps_range: (steps, steps),
        }),
        _ => Err(format!(
            "the {which} run did not report its rates (a display is needed):\n{}",
            String::from_utf8_lossy(&output.stderr)
        )),
    }
}

/// The rates in the lines `web/bench.sh` wrote, one per run (`bench: <steps/s> steps/s, <fps>
/// fps, …`): steps/s, fps, and the lines as a Markdown list.
fn bench_lines(text: &str) -> Result<(Vec<f64>, Vec<f64>, String), String> {
    let (mut steps, mut fps, mut list) = (Vec::new(), Vec::new(), Vec::new());
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |k: usize| {
            words
                .get(k)
                .and_then(|w| w.trim_end_matches(',').parse::<f64>().ok())
        };
        let (Some(s), Some(f)) = (number(1), number(3)) else {
            return Err(format!("not a line of web/bench.sh: {line:?}"));
        };
        steps.push(s);
        fps.push(f);
        list.push(format!("- `{line}`"));
    }
    if list.is_empty() {
        return Err("a file of web/bench.sh holds no line".to_owned());
    }
    Ok((steps, fps, list.join("\n")))
}

/// The report's section on the web viewer, from the lines `web/bench.sh` wrote for the viewer
/// and, if given, for the empty window (`EMPTY=1`): the median of each rate, with its range.
fn web_section(viewer: &str, empty: Option<&str>) -> Result<String, String> {
    let (steps, fps, lines) = bench_lines(viewer)?;
    let runs = steps.len();
    let (steps, steps_range) = median_and_range(steps);
    let (fps, fps_range) = median_and_range(fps);
    let mut text = format!(
        "\n## The web viewer\n\n\
         `web/bench.sh` (headless Chromium, WebGL 2 from SwiftShader drawn through egui's glow \
         renderer, the default scene at max speed for 10 s) logged, over {runs} runs:\n\n\
         {lines}\n\n\
         | goal | measured (median of {runs}, range) | |\n| --- | ---: | --- |\n\
         | ≥ 2,000 steps/s | {steps:.0} ({:.0}–{:.0}) | {} |\n\
         | ≥ 20 fps | {fps:.1} ({:.1}–{:.1}) | {} |\n",
        steps_range.0,
        steps_range.1,
        verdict(steps, 2_000.0),
        fps_range.0,
        fps_range.1,
        verdict(fps, 20.0),
    );
    if let Some(empty) = empty {
        let (_, empty_fps, empty_lines) = bench_lines(empty)?;
        let empty_runs = empty_fps.len();
        let (empty_fps, empty_range) = median_and_range(empty_fps);
        text.push_str(&format!(
            "\nAn empty eframe window in the same browser (`?bench=empty`: a central panel with \
             one label, the ceiling of any egui app there) logged, over {empty_runs} runs:\n\n\
             {empty_lines}\n\n\
             Its median is {empty_fps:.1} fps ({:.1}–{:.1}): the running web viewer draws \
             {:.2} × the frame rate of the empty window.\n",
            empty_range.0,
            empty_range.1,
            fps / empty_fps,
        ));
    }
    Ok(text)
}

/// "met" or "NOT met", of a measured ratio against its goal.
fn verdict(ratio: f64, goal: f64) -> &'static str {
    if ratio >= goal { "met" } else { "NOT met" }
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|k| args.get(k + 1))
    };
    let seconds: f64 = value("--seconds")
        .map_or(Ok(10.0), |s| s.parse())
        .map_err(|e| format!("--seconds: {e}"))?;
    if let Some(which) = value("--measure") {
        if which == "headless" {
            headless(seconds);
            return Ok(());
        }
        return measure(which, seconds).map_err(|e| e.to_string());
    }
    let repeats: usize = value("--repeats")
        .map_or(Ok(3), |s| s.parse())
        .map_err(|e| format!("--repeats: {e}"))?;
    let kinds = [
        "headless",
        "empty",
        "paused",
        "viewer",
        "viewer-mesh",
        "empty+lp1",
        "viewer+lp1",
    ];
    let [
        headless,
        empty,
        paused,
        running,
        mesh,
        empty_lp1,
        running_lp1,
    ] = median_rates(kinds, seconds, repeats.max(1))?;
    let renderer = match running.renderer.as_deref() {
        Some("Raster") => "painted on the CPU (chosen on this CPU adapter)",
        _ => "tessellated for the GPU (chosen on this adapter)",
    };
    let (lp1_steps, lp1_fps, lp1_fps_default) = (
        running_lp1.steps / headless.steps,
        running_lp1.fps / empty_lp1.fps,
        running_lp1.fps / empty.fps,
    );
    let (steps_ratio, paused_ratio, running_ratio) = (
        running.steps / headless.steps,
        paused.fps / empty.fps,
        running.fps / empty.fps,
    );
    let read = |flag: &str| -> Result<Option<String>, String> {
        value(flag)
            .map(|path| std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}")))
            .transpose()
    };
    let (web_text, empty_text) = (read("--web-bench")?, read("--web-empty")?);
    let web = match &web_text {
        Some(text) => web_section(text, empty_text.as_deref())?,
        None => String::new(),
    };
    let lines_of = |text: &Option<String>| {
        text.as_deref()
            .map_or(0, |t| t.lines().filter(|l| !l.trim().is_empty()).count())
    };
    let empty_command = value("--web-empty").map_or(String::new(), |path| {
        format!(
            "`EMPTY=1 RUNS={} web/bench.sh {path}`, ",
            lines_of(&empty_text)
        )
    });
    let command = format!(
        "{}`xvfb-run -s \"-screen 0 1280x800x24\" cargo run --release --example viewer_fps -- {}`",
        value("--web-bench").map_or(String::new(), |path| format!(
            "`web/build.sh && RUNS={} web/bench.sh {path}`, {empty_command}then ",
            lines_of(&web_text)
        )),
        args.join(" ")
    );
    let report = format!(
        "# Viewer speed\n\n\
         Written by {command} \
         on a machine of {cores} cores: each window 1280 × 800, repainting continuously for {seconds} s (a running simulation up to the end of its test if that comes sooner), each run in a process of its own, one after the other, in {repeats} rounds of every run in turn (so that a change in the machine's load falls on all alike); each figure is the median of its {repeats} runs, with their range in brackets. The goals are judged on the medians.\n\n\
         | run | frames per second | simulation steps per second |\n| --- | ---: | ---: |\n\
         | headless: the default scene stepped with no window | | {} |\n\
         | empty eframe window (the ceiling on this display) | {} | |\n\
         | the viewer, default scene paused at step 0 (drawing only), roses and inspector open | {} | |\n\
         | the viewer, default scene running at max speed on its simulation thread, roses and inspector open, canvas {renderer} | {} | {} |\n\
         | the same, its canvas tessellated for the GPU (\"CPU drawing\" off) | {} | {} |\n\n\
         | goal | measured | |\n| --- | ---: | --- |\n\
         | running viewer's steps/s ≥ 0.8 × headless | {steps_ratio:.2} | {} |\n\
         | paused viewer's fps ≥ 0.8 × empty window | {paused_ratio:.2} | {} |\n\
         | running viewer's fps ≥ 0.6 × empty window | {running_ratio:.2} | {} |\n\n\
         ## With Mesa's rasteriser on one thread\n\n\
         On a machine without a GPU, Mesa's llvmpipe rasterises on as many threads as there are \
         cores, and shares them with the viewer's simulation thread. The same runs with \
         `LP_NUM_THREADS=1` (a setting of Mesa's, read when the window opens; the viewer does not \
         set it):\n\n\
         | run | frames per second | simulation steps per second |\n| --- | ---: | ---: |\n\
         | empty eframe window | {} | |\n\
         | the viewer running, as above | {} | {} |\n\n\
         Against the headless run, its simulation takes {lp1_steps:.2} of the steps per second \
         (goal 0.8: {}); it draws {lp1_fps:.2} × the frame rate of the empty window on one raster \
         thread and {lp1_fps_default:.2} × that of the empty window as Mesa sets it up (goal 0.6: \
         {} and {}).\n{web}",
        headless.steps_cell(),
        empty.fps_cell(),
        paused.fps_cell(),
        running.fps_cell(),
        running.steps_cell(),
        mesh.fps_cell(),
        mesh.steps_cell(),
        verdict(steps_ratio, 0.8),
        verdict(paused_ratio, 0.8),
        verdict(running_ratio, 0.6),
        empty_lp1.fps_cell(),
        running_lp1.fps_cell(),
        running_lp1.steps_cell(),
        verdict(lp1_steps, 0.8),
        verdict(lp1_fps, 0.6),
        verdict(lp1_fps_default, 0.6),
        cores = std::thread::available_parallelism().map_or(1, |n| n.get()),
    );
    print!("{report}");
    if let Some(path) = value("--report") {
        std::fs::write(path, &report).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}
