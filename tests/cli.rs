//! The command line: `presets`, `check`, `run` (outputs, end conditions, checkpoints, errors).

mod common;

use std::process::Command;

use common::{crumble, scratch, succeeded_saying, text};

#[test]
fn presets_lists_one_preset_a_line_name_first() {
    let out = crumble(&["presets"]);
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    let names: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(
        names,
        [
            "pile",
            "collision",
            "servo-box",
            "crush-single",
            "brazilian",
            "paper-a",
            "paper-b",
            "paper-b-bond-only",
            "paper-a-small",
            "paper-b-small"
        ]
    );
    assert!(
        stdout.lines().all(|l| l.split_whitespace().count() > 2),
        "each line has a description"
    );
    // The descriptions stand in one column, past the longest name ("paper-b-bond-only").
    let columns: Vec<usize> = stdout
        .lines()
        .map(|l| {
            let name = l.split_whitespace().next().unwrap_or_default();
            name.len() + l[name.len()..].len() - l[name.len()..].trim_start().len()
        })
        .collect();
    assert!(
        columns
            .iter()
            .all(|&c| c == columns[0] && c > "paper-b-bond-only".len()),
        "descriptions start at columns {columns:?}:\n{stdout}"
    );
}

#[test]
fn check_prints_resolved_parameters_and_the_critical_step() {
    let out = crumble(&["check", "collision"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("bodies       2"), "{stdout}");
    assert!(stdout.contains("dt_crit"), "{stdout}");
    assert!(stdout.contains("0.050 × dt_crit"), "{stdout}");
    // The contact law and point by their names in scene files.
    assert!(
        stdout.contains("area-over-chord law") && stdout.contains("force at the overlap-centroid"),
        "{stdout}"
    );
    let out = crumble(&[
        "check",
        "collision",
        "--set",
        "contact.law=\"overlap-potential\"",
    ]);
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("overlap-potential law") && stdout.contains("own line of action"),
        "{stdout}"
    );
}

/// `crumble view SCENE --set … [--resume CKPT]` checks the scene (and the checkpoint) before it
/// opens a window: a bad change, or a checkpoint of another scene, is refused with the reason,
/// and a good one gets as far as the window (which, with no display here, cannot open: the
/// error says so, and points to the headless commands).
#[test]
fn view_checks_its_scene_before_it_opens_a_window() {
    let view = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_crumble"))
            .arg("view")
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .output()
            .expect("the binary runs")
    };
    let bad = view(&["servo-box", "--set", "contact.friction=-1"]);
    assert!(!bad.status.success());
    let stderr = text(&bad.stderr);
    assert!(
        stderr.contains("contact.friction: the friction coefficient"),
        "{stderr}"
    );
    assert!(!stderr.contains("viewer window"), "{stderr}");
    let good = view(&["servo-box", "--set", "contact.friction=0.2"]);
    assert!(!good.status.success());
    let stderr = text(&good.stderr);
    assert!(stderr.contains("cannot open the viewer window"), "{stderr}");
    assert!(stderr.contains("crumble --help"), "{stderr}");
    // A checkpoint to open at: refused for another scene, taken for its own.
    let ckpt = servo_box_checkpoint(&scratch("view-resume"));
    let other = view(&["pile", "--resume", &ckpt]);
    let stderr = text(&other.stderr);
    assert!(
        stderr.contains("saved from the scene servo-box"),
        "{stderr}"
    );
    assert!(!stderr.contains("viewer window"), "{stderr}");
    let own = view(&["servo-box", "--resume", &ckpt]);
    let stderr = text(&own.stderr);
    assert!(stderr.contains("cannot open the viewer window"), "{stderr}");
}

/// `check` of a biaxial scene says that `run` ends with its test (before, it said "give
/// --steps", which `run` does not need), and how long the shear lasts: ε_a / ε̇ of simulated
/// time, in steps of the dt it prints (to the 5 digits it prints dt with).
#[test]
fn check_of_a_biaxial_scene_says_when_its_test_ends() {
    let out = crumble(&[
        "check",
        "paper-b-small",
        "--set",
        "biaxial.axial_strain_rate=0.04",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let field = |name: &str| {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .unwrap_or_else(|| panic!("no {name} line in:\n{stdout}"))
            .trim()
            .to_owned()
    };
    let dt: f64 = field("dt ").split(' ').next().unwrap().parse().unwrap();
    let end = field("end ");
    assert!(!end.contains("give --steps"), "{end}");
    let steps: f64 = end
        .split("takes about ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no shear length in {end}"));
    let expected = 0.15 / 0.04 / dt;
    assert!(
        (steps / expected - 1.0).abs() < 1e-4,
        "{steps} steps, expected {expected}"
    );
}

/// `check` takes `--set` as `run` does: the resolved time step is the one the override asks
/// for, and a bad override is refused with its field named.
#[test]
fn check_applies_set_overrides_and_names_a_bad_one() {
    let out = crumble(&["check", "collision", "--set", "time.dt_fraction=0.2"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("0.200 × dt_crit"), "{stdout}");
    let out = crumble(&["check", "collision", "--set", "contact.friction=-1"]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("contact.friction: the friction"),
        "{stderr}"
    );
}

/// `--fidelity` beside a `--set` of the time step is refused, naming both (each asks for a
/// time step, and the one given last would silently win), for `run` as for `check`; with any
/// other `--set` the preset applies.
#[test]
fn fidelity_beside_a_set_time_step_is_refused_naming_both() {
    let dir = scratch("fidelity-beside-dt");
    let out_dir = dir.to_str().expect("utf-8");
    for command in ["check", "run"] {
        let mut args = vec![
            command,
            "paper-b-small",
            "--fidelity",
            "draft",
            "--set",
            "time.dt_fraction=0.3",
        ];
        if command == "run" {
            args.extend(["--out", out_dir]);
        }
        let out = crumble(&args);
        assert!(!out.status.success(), "{command}");
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains("time.dt_fraction and fidelity are both set"),
            "{command}: {stderr}"
        );
    }
    let out = crumble(&[
        "check",
        "paper-b-small",
        "--fidelity",
        "balanced",
        "--set",
        "contact.friction=0.4",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("0.500 × dt_crit"));
}

#[test]
fn check_of_a_bad_file_fails_and_lists_problems_with_lines() {
    let dir = scratch("check-bad");
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[contact]\nfriction = -1\nkn = 5\n").expect("write");
    let out = crumble(&["check", path.to_str().expect("utf-8")]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.toml:2:12: contact.friction"),
        "{stderr}"
    );
    assert!(
        stderr.contains("bad.toml:3:1: contact.kn: unknown key"),
        "{stderr}"
    );
}

#[test]
fn check_of_an_unknown_name_lists_the_presets() {
    let out = crumble(&["check", "no-such-scene"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains(
        "presets: pile, collision, servo-box, crush-single, brazilian, paper-a, paper-b, paper-b-bond-only, paper-a-small, paper-b-small"
    ));
}

/// A scene, a checkpoint or a sweep file named by a folder or a device is said to be one, not
/// read (`/dev/zero` filled the memory it was given as a checkpoint or a sweep file); a folder
/// of a preset's name stands aside for the preset.
#[test]
fn a_folder_or_a_device_is_not_read_as_a_scene_a_checkpoint_or_a_sweep() {
    let dir = scratch("a-folder-named-collision");
    let folder = dir.to_str().expect("utf-8");
    let out_dir = dir.join("out");
    let out_dir = out_dir.to_str().expect("utf-8");
    for (args, words) in [
        (vec!["check", folder], "a folder, not a scene file"),
        (
            vec!["check", "/dev/zero"],
            "a device or a socket, not a scene file",
        ),
        (
            vec!["run", "collision", "--out", out_dir, "--resume", folder],
            "cannot read the checkpoint: it is a folder",
        ),
        (
            vec![
                "run",
                "collision",
                "--out",
                out_dir,
                "--resume",
                "/dev/zero",
            ],
            "cannot read the checkpoint: it is a device, not a file",
        ),
        (
            vec!["sweep", "/dev/zero"],
            "cannot read the sweep file: it is a device, not a file",
        ),
    ] {
        let out = crumble(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(text(&out.stderr).contains(words), "{}", text(&out.stderr));
    }
    std::fs::create_dir_all(dir.join("collision")).expect("a folder named collision");
    let out = Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(["check", "collision"])
        .current_dir(&dir)
        .output()
        .expect("the binary runs");
    assert!(out.status.success(), "{}", text(&out.stderr));
}

/// A file that a command writes once its work is done (a study's or a benchmark's report, a
/// run's checkpoint, a snapshot, a sweep's report) and that cannot be written there (a folder,
/// or a path through a file) fails the command at once, naming the path and why: the command
/// prints nothing else, so none of its work was done, and a run or a sweep makes no folder.
#[test]
fn a_path_that_cannot_be_written_fails_a_command_before_its_work() {
    let dir = scratch("unwritable-paths");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "not a folder").expect("write a file");
    let out = dir.join("run").to_str().expect("utf-8").to_owned();
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        "scenes = [\"paper-a-small\"]\nsteps = 300\n[values]\n\"contact.friction\" = [0.3, 0.5]\n",
    )
    .expect("write the sweep file");
    let sweep = sweep.to_str().expect("utf-8").to_owned();
    let sweep_out = dir.join("sweep").to_str().expect("utf-8").to_owned();
    // The arguments before the path, the path in the scratch folder ("": the folder itself),
    // and what the file is.
    let cases: [(&[&str], &str, &str); 13] = [
        (&["stability", "--report"], "a-file/s.md", "the report"),
        (&["strength-study", "--report"], "a-file/s.md", "the report"),
        (&["mode-study", "--report"], "a-file/m.md", "the report"),
        (
            &["compare-paper", "--small", "--report"],
            "a-file/c.md",
            "the report",
        ),
        (&["calibrate", "--report"], "", "the report"),
        (&["trade-study", "--out"], "a-file/t", "the report"),
        (&["bench", "pile", "--report"], "", "the report"),
        (&["bench", "paper", "--report"], "", "the report"),
        (&["bench", "scale", "--report"], "", "the report"),
        (&["bench-draw", "--report"], "", "the report"),
        (
            &["run", "collision", "--out", &out, "--save"],
            "a-file/c.bin",
            "the checkpoint",
        ),
        (
            &["snapshot", "collision", "--at", "10", "--out"],
            "a-file/s.png",
            "the picture",
        ),
        (
            &["sweep", &sweep, "--out", &sweep_out, "--report"],
            "a-file/w.md",
            "the report",
        ),
    ];
    for (before, relative, what) in cases {
        let path = dir.join(relative).to_str().expect("utf-8").to_owned();
        let args = [before, &[path.as_str()]].concat();
        let ran = crumble(&args);
        assert_eq!(ran.status.code(), Some(1), "{args:?}");
        let said = text(&ran.stderr);
        // The trade study's report is OUT.md.
        let named = if before[0] == "trade-study" {
            format!("{path}.md")
        } else {
            path.clone()
        };
        let why = if relative.is_empty() {
            "it is a folder".to_owned()
        } else {
            format!("{} is a file, not a folder", blocker.display())
        };
        assert!(
            said.starts_with(&format!("error: {named}: cannot write {what}: {why}"))
                && said.lines().count() == 1
                && ran.stdout.is_empty(),
            "{args:?}: {said}{}",
            text(&ran.stdout)
        );
    }
    assert!(!dir.join("run").exists() && !dir.join("sweep").exists());
}

/// A scene piped in (`… | crumble run /dev/stdin`, or `<(…)`) is read as a file is: the run
/// is that of the same text read from its file, to the last digit of its summary.
#[test]
fn a_scene_is_read_from_a_pipe() {
    use std::io::Write;
    let scene = std::fs::read_to_string("assets/scenes/collision.toml").expect("the preset");
    let dir = scratch("scene-from-a-pipe");
    let (piped, filed) = (dir.join("piped"), dir.join("filed"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(["run", "/dev/stdin", "--out", piped.to_str().expect("utf-8")])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .expect("its stdin")
        .write_all(scene.as_bytes())
        .expect("the scene is written into the pipe");
    let out = child.wait_with_output().expect("the run ends");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = crumble(&[
        "run",
        "assets/scenes/collision.toml",
        "--out",
        filed.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let summary = |dir: &std::path::Path| {
        let json = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
        json.lines()
            .filter(|line| !["\"scene\":", "_second"].iter().any(|w| line.contains(w)))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(summary(&piped), summary(&filed));
}

#[test]
fn run_writes_history_and_summary() {
    let dir = scratch("run-collision");
    let out = crumble(&["run", "collision", "--out", dir.to_str().expect("utf-8")]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let history = std::fs::read_to_string(dir.join("history.csv")).expect("history.csv");
    let mut lines = history.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(&header[..4], ["step", "time", "kinetic_energy", "contacts"]);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    assert!(
        rows.iter()
            .all(|r| r.len() == header.len() && r.iter().all(|v| v.is_finite()))
    );
    // The collision preset runs 0.03 s at dt = 0.05·dt_crit = 4.564e-5 s: 658 steps.
    assert_eq!(rows.last().expect("rows")[0], 658.0);
    assert!(
        rows.iter().any(|r| r[3] == 1.0),
        "the squares touched at some output step"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["steps"], 658);
    assert_eq!(summary["stopped"], "end");
}

/// A reader that has gone (`crumble presets | head -1`, `crumble run … | head`) stops neither
/// command: each prints into a pipe whose reading end is closed before it starts, so that every
/// line it prints fails, and exits 0 without a panic; `run` still writes its files.
#[test]
fn a_closed_standard_output_stops_no_command() {
    let dir = scratch("run-into-a-closed-pipe");
    let out_dir = dir.to_str().expect("utf-8");
    for args in [
        vec!["presets"],
        vec!["check", "paper-b-small"],
        vec!["run", "collision", "--out", out_dir],
    ] {
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader);
        let out = Command::new(env!("CARGO_BIN_EXE_crumble"))
            .args(&args)
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .expect("the binary runs");
        let stderr = text(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    assert!(summary.contains("\"stopped\": \"end\""), "{summary}");
}

/// A run, its summary and its history.
struct Finished {
    summary: serde_json::Value,
    history: String,
}

/// `scene` run in one go (`--steps` `whole`, or to its own end), and run `first` steps saved
/// into a checkpoint, then resumed from it (`--steps` `rest`, or to its own end): the whole
/// run, the first part and the resumed run.
fn whole_and_resumed(
    dir: &std::path::Path,
    scene: &str,
    (whole, first, rest): (Option<&str>, &str, Option<&str>),
) -> [Finished; 3] {
    let d = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    fn steps(steps: Option<&str>) -> Vec<&str> {
        steps.map_or(Vec::new(), |n| vec!["--steps", n])
    }
    let checkpoint = d("ckpt.json");
    let runs = [
        ("whole", steps(whole), vec![]),
        ("a", steps(Some(first)), vec!["--save", &checkpoint]),
        ("b", steps(rest), vec!["--resume", &checkpoint]),
    ];
    runs.map(|(folder, steps, extra)| {
        let out = d(folder);
        let run = crumble(&[&["run", scene, "--out", &out][..], &steps, &extra].concat());
        assert!(run.status.success(), "{}", text(&run.stderr));
        let read = |file: &str| std::fs::read_to_string(dir.join(folder).join(file)).expect(file);
        Finished {
            summary: serde_json::from_str(&read("summary.json")).expect("json"),
            history: read("history.csv"),
        }
    })
}

/// `--steps` overrides the scene's end, and a checkpoint resumes bit for bit: 250 steps saved,
/// then 150 resumed, end in the state of 400 in one go. The checkpoint carries the run's
/// history, which the resumed run goes on with: the whole run's, without the row the first
/// run added at its last step (off the output interval).
#[test]
fn run_steps_flag_overrides_the_scene_end_and_checkpoints_resume() {
    let dir = scratch("run-resume");
    let [full, first, resumed] =
        whole_and_resumed(&dir, "servo-box", (Some("400"), "250", Some("150")));
    assert_eq!(full.summary["steps"], 400);
    assert_eq!(resumed.summary["steps"], 400);
    assert_eq!(resumed.summary["steps_run"], 150);
    assert_eq!(full.summary["state_hash"], resumed.summary["state_hash"]);
    assert!(first.history.lines().last().unwrap().starts_with("250,"));
    assert!(
        !full.history.contains("\n250,"),
        "250 is off the output interval"
    );
    assert_eq!(resumed.history, full.history);
}

/// Without `--steps` a run goes to the scene's own end (`collision`: `time.duration`), and a
/// resumed one to the same end step, not as many steps again: run 100 steps, then resumed, it
/// ends where the run in one go does, in the same state and with the same history.
#[test]
fn a_resumed_run_without_steps_ends_at_the_scenes_own_end_step() {
    let dir = scratch("resume-to-scene-end");
    let [whole, _, rest] = whole_and_resumed(&dir, "collision", (None, "100", None));
    let end = whole.summary["steps"].as_u64().expect("steps");
    assert!(end > 100, "{end}");
    assert_eq!(rest.summary["steps"], end);
    assert_eq!(rest.summary["steps_run"], end - 100);
    assert_eq!(rest.summary["state_hash"], whole.summary["state_hash"]);
    assert_eq!(rest.history, whole.history);
}

/// A run that stops keeps its last good state as a checkpoint in its folder, unasked (here
/// `pile` with contacts far too soft: a body sinks into the floor). Resumed, the checkpoint is
/// the state the summary describes (the same state hash, at the same step) and its first step
/// stops the same way, with the same words and figures, so the stop can be looked at in the
/// viewer.
#[test]
fn a_run_that_stops_keeps_its_last_good_state_as_a_checkpoint() {
    let dir = scratch("stopped-run-checkpoint");
    let d = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "run",
            "pile",
            "--set",
            "contact.normal_stiffness=1e3",
            "--steps",
            "20000",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        crumble(&args)
    };
    let stopped = run(&d("a"), &[]);
    assert_eq!(stopped.status.code(), Some(1));
    let checkpoint = d("a/last-good-state.json");
    let said = text(&stopped.stderr);
    assert!(said.contains("into wall \"floor\""), "{said}");
    assert!(said.contains(&format!("--resume {checkpoint}")), "{said}");
    let resumed = run(&d("b"), &["--resume", &checkpoint]);
    assert_eq!(resumed.status.code(), Some(1));
    let summary = |folder: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.join(folder).join("summary.json")).expect("summary"),
        )
        .expect("json")
    };
    let (first, second) = (summary("a"), summary("b"));
    assert!(first["steps"].as_u64().expect("steps") > 0);
    assert_eq!(second["steps_run"], 0);
    assert_eq!(first["steps"], second["steps"]);
    assert_eq!(first["state_hash"], second["state_hash"]);
    // The whole diagnosis, to its dt over the stability limit (the checkpoint holds the
    // limit's estimate, so the resumed run does not estimate it afresh).
    let cause = |said: &str| {
        said.lines()
            .find(|line| line.starts_with("error: "))
            .map(str::to_owned)
    };
    let first_cause = cause(&said);
    assert!(first_cause.is_some(), "{said}");
    assert_eq!(first_cause, cause(&text(&resumed.stderr)));
    // The same command with --continue runs nothing: the run would stop the same way again.
    let again = run(&d("a"), &["--continue"]);
    let said = text(&again.stderr);
    assert_eq!(again.status.code(), Some(1), "{said}");
    assert!(
        said.contains(&format!(
            "it holds this run, which stopped at step {} on a stability error",
            first["steps"]
        )),
        "{said}"
    );
    assert_eq!(summary("a"), first);
}

/// Starts `crumble` with `args`, its output piped, without waiting for it to end.
#[cfg(unix)]
fn spawn_crumble(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Sends Ctrl-C (SIGINT, by `kill -INT`) to `running` `after_ms` milliseconds after the folder
/// `folder` appears (a command makes it once it catches Ctrl-C), and waits for it to end.
#[cfg(unix)]
fn interrupt_once_made(
    running: std::process::Child,
    folder: &std::path::Path,
    after_ms: u64,
) -> std::process::Output {
    let started = std::time::Instant::now();
    while !folder.is_dir() {
        assert!(started.elapsed().as_secs() < 60, "no folder {folder:?}");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(after_ms));
    let sent = Command::new("kill")
        .args(["-INT", &running.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    running.wait_with_output().expect("the command ends")
}

/// Ctrl-C (SIGINT, sent here by `kill -INT` once the run's folder is made) stops a run after
/// its step: its outputs are written, with a history row at the step it reached, its summary
/// says it was interrupted, and its state is kept as a checkpoint. The same command run again
/// with `--continue`, as the message says, goes on from that state and ends in the state of a
/// run never interrupted, bit for bit (the same state hash at the same step), with that run's
/// outputs: the same history and breaks, byte for byte. The stopped session's state is gone
/// once the run has finished, and the command run once more leaves the finished run as it is.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_run_that_the_same_command_with_continue_finishes() {
    let dir = scratch("interrupted-run");
    let d = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let planned = 30_000.to_string();
    let run = |out: &str, extra: &[&str]| {
        spawn_crumble(
            &[
                &["run", "paper-b-small", "--steps", &planned, "--out", out][..],
                extra,
            ]
            .concat(),
        )
    };
    let running = run(&d("a"), &["--continue"]);
    let stopped = interrupt_once_made(running, &dir.join("a"), 300);
    assert_eq!(stopped.status.code(), Some(1));
    let said = text(&stopped.stderr);
    assert!(
        said.contains("error: interrupted (Ctrl-C or SIGTERM) at step "),
        "{said}"
    );
    assert!(
        said.contains("(to run on from it: the same command with --continue, whose outputs"),
        "{said}"
    );
    let summary = |folder: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.join(folder).join("summary.json")).expect("summary"),
        )
        .expect("json")
    };
    let interrupted = summary("a");
    assert_eq!(interrupted["stopped"], "interrupted");
    let reached = interrupted["steps"].as_u64().expect("steps");
    assert!(reached > 0 && reached < 30_000, "{reached}");
    let read = |path: &str| std::fs::read_to_string(dir.join(path)).expect("an output");
    let last_row = read("a/history.csv")
        .lines()
        .last()
        .expect("a row")
        .to_owned();
    assert!(last_row.starts_with(&format!("{reached},")), "{last_row}");
    assert!(dir.join("a/last-good-state.json").is_file());
    let on = run(&d("a"), &["--continue"]).wait_with_output();
    let on = on.expect("the run ends");
    succeeded_saying(
        &on,
        &format!("the run goes on from step {reached}, where it stopped"),
    );
    let whole = run(&d("c"), &[]).wait_with_output();
    let whole = whole.expect("the run ends");
    assert!(whole.status.success(), "{}", text(&whole.stderr));
    let (on, whole) = (summary("a"), summary("c"));
    assert_eq!(on["steps"], 30_000);
    assert_eq!(on["steps"], whole["steps"]);
    assert_eq!(on["state_hash"], whole["state_hash"]);
    assert_eq!(on["peak_sin_phi"], whole["peak_sin_phi"]);
    assert_eq!(read("a/history.csv"), read("c/history.csv"));
    assert_eq!(read("a/breaks.csv"), read("c/breaks.csv"));
    assert!(
        !dir.join("a/last-good-state.json").exists(),
        "the stopped session's state outlived the finished run"
    );
    let history = read("a/history.csv");
    let once_more = run(&d("a"), &["--continue"]).wait_with_output();
    let once_more = once_more.expect("the command ends");
    succeeded_saying(
        &once_more,
        "it holds this run, which ended at step 30000 (end): nothing to run",
    );
    assert_eq!(read("a/history.csv"), history);
    assert_eq!(summary("a")["state_hash"], whole["state_hash"]);
}

/// `--continue` on a folder that holds no run of the command's scene runs from step 0, saying
/// why it does not go on with what it found: another scene's run, a run stopped at or past the
/// step limit asked now, or one stopped without its state. It does not take `--resume`.
#[test]
fn continue_runs_from_step_0_what_it_cannot_go_on_with() {
    let dir = scratch("continue-stale");
    let out = dir.join("out");
    let out = out.to_str().expect("utf-8");
    let run = |scene: &str, steps: &str| {
        crumble(&["run", scene, "--steps", steps, "--out", out, "--continue"])
    };
    let first = run("collision", "40");
    assert!(first.status.success(), "{}", text(&first.stderr));
    let other = run("pile", "20");
    succeeded_saying(
        &other,
        "it holds a run of another scene or other --set values; the run starts again at step 0",
    );
    let summary = || -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.join("out/summary.json")).expect("summary"),
        )
        .expect("json")
    };
    assert_eq!(summary()["scene"], "pile");
    assert_eq!(summary()["steps"], 20);
    let longer = run("pile", "30");
    succeeded_saying(
        &longer,
        "it holds a run that ended at step 20, not at the step limit 30",
    );
    assert_eq!(summary()["steps"], 30);
    // Marked as stopped early, without the state it would go on from.
    let text_now = std::fs::read_to_string(dir.join("out/summary.json")).expect("summary");
    let marked = text_now.replace("\"stopped\": \"end\"", "\"stopped\": \"interrupted\"");
    assert_ne!(marked, text_now);
    std::fs::write(dir.join("out/summary.json"), marked).expect("mark it");
    let stateless = run("pile", "40");
    succeeded_saying(
        &stateless,
        "it holds a run stopped at step 30 that kept no last-good-state.json",
    );
    assert_eq!(summary()["steps"], 40);
    let both = crumble(&[
        "run",
        "pile",
        "--out",
        out,
        "--continue",
        "--resume",
        "x.json",
    ]);
    assert_eq!(both.status.code(), Some(2), "{}", text(&both.stderr));
    assert!(text(&both.stderr).contains("cannot be used with"));
}

/// Ctrl-C stops a study's tests after their step; with `--state DIR` each keeps its state
/// there, the report is not written (a line for each test says the step it stopped at, past the
/// start), and the same command run again goes on from the states to the report of a study never
/// interrupted: the same table, to the last digit, since a test resumed from its state runs on
/// bit for bit.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_study_whose_tests_go_on_from_their_states() {
    let dir = scratch("interrupted-study");
    let d = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let study = |report: &str, state: &[&str]| {
        let args = [
            &[
                "strength-study",
                "--scene",
                "paper-b-small",
                "--factors",
                "8",
                "--report",
                report,
            ][..],
            state,
        ]
        .concat();
        spawn_crumble(&args)
    };
    let (report, state) = (d("kept.md"), d("state"));
    let running = study(&report, &["--state", &state]);
    let stopped = interrupt_once_made(running, &dir.join("state"), 1000);
    assert_eq!(stopped.status.code(), Some(1));
    let said = text(&stopped.stderr);
    assert!(
        said.contains(&format!(
            "error: interrupted (Ctrl-C or SIGTERM) before the report was written; each test's state is \
             kept in {state}: the same command run again goes on from there"
        )),
        "{said}"
    );
    let step = said
        .split("\n- factor 8: paper-b-small: stopped by Ctrl-C or SIGTERM at step ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|n| n.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("no step said in {said}"));
    assert!(step > 0, "{said}");
    assert!(
        !dir.join("kept.md").exists(),
        "an interrupted study wrote its report"
    );
    let kept = std::fs::read_dir(dir.join("state"))
        .expect("the state folder")
        .count();
    assert_eq!(kept, 1, "one state file per test");
    let on = study(&report, &["--state", &state]).wait_with_output();
    let on = on.expect("the study ends");
    assert!(on.status.success(), "{}", text(&on.stderr));
    let whole = study(&d("whole.md"), &[]).wait_with_output();
    let whole = whole.expect("the study ends");
    assert!(whole.status.success(), "{}", text(&whole.stderr));
    let table = |name: &str| -> Vec<String> {
        std::fs::read_to_string(dir.join(name))
            .expect("the report")
            .lines()
            .filter(|line| line.starts_with('|'))
            .map(str::to_owned)
            .collect()
    };
    assert!(table("kept.md").len() > 2, "no rows in the report");
    assert_eq!(table("kept.md"), table("whole.md"));
}

/// A body that its first step would fling further than its radius is a problem of the scene,
/// at the body's table, quoting the travel, the starting velocity and dt: too fast a starting
/// velocity (1e12 m/s), or too large a dt (an absurd density of 1e300 kg/m³, which makes dt
/// √(1e300 / 2500) times the preset's, the one `check` prints for it, as no spring bounds it).
#[test]
fn a_body_flung_by_its_first_step_is_a_problem_of_the_scene() {
    let check = |set: &[&str]| crumble(&[&["check", "collision"][..], set].concat());
    let dt_of = |listed: &str| -> f64 {
        listed
            .lines()
            .find_map(|line| line.strip_prefix("dt           "))
            .and_then(|rest| rest.split(" s").next())
            .and_then(|quoted| quoted.parse().ok())
            .unwrap_or_else(|| panic!("no dt line: {listed}"))
    };
    let preset_dt = dt_of(&text(&check(&[]).stdout));
    let fast = check(&["--set", "bodies[0].velocity=[1e12, 0]"]);
    assert_eq!(fast.status.code(), Some(1));
    let said = text(&fast.stderr);
    assert!(
        said.contains(": bodies[0]: body 0 (at [-0.0600, 0.0000] m) would move ")
            && said
                .contains("its starting velocity [1e12, 0] m/s and spin 0 rad/s are far too fast"),
        "{said}"
    );
    assert!(
        said.contains(&format!("for dt = {preset_dt:.4e} s")),
        "{said}"
    );
    let heavy = check(&["--set", "material.density=1e300"]);
    let said = text(&heavy.stderr);
    let quoted: f64 = said
        .split("far too fast for dt = ")
        .nth(1)
        .and_then(|rest| rest.split(" s").next())
        .and_then(|quoted| quoted.parse().ok())
        .unwrap_or_else(|| panic!("no time step quoted: {said}"));
    let expected = preset_dt * (1e300_f64 / 2500.0).sqrt();
    assert!(
        (quoted / expected - 1.0).abs() < 1e-3,
        "quoted dt = {quoted:e} s, expected {expected:e} s: {said}"
    );
}

/// A checkpoint whose estimate of the stability limit cannot be its world's (taken after the
/// world's step, naming a body that is not there, a time step of 0) is refused as damaged,
/// with the fault; an older checkpoint without an estimate is resumed, estimating afresh.
#[test]
fn a_checkpoint_with_a_stability_estimate_not_of_its_world_is_refused() {
    let dir = scratch("resume-damaged-estimate");
    let ckpt = servo_box_checkpoint(&dir);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ckpt).unwrap()).unwrap();
    assert!(
        saved["stability_limit"]["taken"].is_array(),
        "{}",
        saved["stability_limit"]
    );
    let out = dir.join("b").to_str().expect("utf-8").to_owned();
    let resume = |estimate: serde_json::Value| {
        let mut edited = saved.clone();
        match estimate {
            serde_json::Value::Null => {
                edited.as_object_mut().unwrap().remove("stability_limit");
            }
            estimate => edited["stability_limit"] = estimate,
        }
        std::fs::write(&ckpt, edited.to_string()).unwrap();
        crumble(&resume_servo_box(&out, &ckpt))
    };
    let taken = |step: u64, time_step: f64, body: Option<usize>| serde_json::json!({"taken": [step, {"time_step": time_step, "body": body}], "mode": []});
    for (estimate, fault) in [
        (
            taken(999, 1e-5, None),
            "the stability limit was estimated at step 999, after the world's step 20",
        ),
        (
            taken(20, 1e-5, Some(5000)),
            "the stability limit names body 5000, of 200 bodies",
        ),
        (
            taken(20, 0.0, None),
            "the stability limit's time step is 0, not above 0",
        ),
    ] {
        let refused = resume(estimate);
        let said = text(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{said}");
        assert!(
            said.contains(&format!("a damaged checkpoint: {fault}")),
            "{said}"
        );
        assert!(!said.contains("panicked"), "{said}");
    }
    let older = resume(serde_json::Value::Null);
    assert!(older.status.success(), "{}", text(&older.stderr));
}

/// The arguments of a run of 5 steps of `servo-box` into `out`, resumed from `checkpoint`.
fn resume_servo_box<'a>(out: &'a str, checkpoint: &'a str) -> [&'a str; 8] {
    [
        "run",
        "servo-box",
        "--steps",
        "5",
        "--out",
        out,
        "--resume",
        checkpoint,
    ]
}

/// A checkpoint of `servo-box` at step 20, written by `run --save` into `dir`; its path.
fn servo_box_checkpoint(dir: &std::path::Path) -> String {
    checkpoint_at_step_20("servo-box", dir)
}

/// A checkpoint of `scene` at step 20, written by `run --save` into `dir`; its path.
fn checkpoint_at_step_20(scene: &str, dir: &std::path::Path) -> String {
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let ckpt = path("ckpt.json");
    let saved = crumble(&[
        "run",
        scene,
        "--steps",
        "20",
        "--out",
        &path("a"),
        "--save",
        &ckpt,
    ]);
    assert!(saved.status.success(), "{}", text(&saved.stderr));
    ckpt
}

/// A resumed run keeps the checkpoint's bodies, parameters and test, so a checkpoint is
/// resumed only by the scene it was saved from: another scene, or the same one with another
/// `--set`, is refused with the reason (before, the checkpoint's state silently won).
#[test]
fn a_checkpoint_is_resumed_only_by_the_scene_it_was_saved_from() {
    let dir = scratch("resume-other-scene");
    let ckpt = servo_box_checkpoint(&dir);
    let out = dir.join("b").to_str().expect("utf-8").to_owned();
    let resume = |extra: &[&str]| {
        let mut args = vec!["run"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--steps", "5", "--out", &out, "--resume", &ckpt]);
        crumble(&args)
    };
    let other = resume(&["pile"]);
    assert!(!other.status.success());
    assert!(
        text(&other.stderr).contains("saved from the scene servo-box"),
        "{}",
        text(&other.stderr)
    );
    let changed = resume(&["servo-box", "--set", "contact.friction=0.1"]);
    assert!(!changed.status.success());
    assert!(
        text(&changed.stderr).contains("with other bodies, parameters or test"),
        "{}",
        text(&changed.stderr)
    );
    let same = resume(&["servo-box"]);
    assert!(same.status.success(), "{}", text(&same.stderr));
}

/// A damaged checkpoint (here one whose first body has lost a vertex but two, as a hand
/// edit could leave it) is refused with the fault, by `run --resume` and by `view --resume`
/// before a window opens; it used to panic in the first step.
#[test]
fn a_damaged_checkpoint_is_refused_with_its_fault_not_a_panic() {
    let dir = scratch("resume-damaged");
    let ckpt = servo_box_checkpoint(&dir);
    let mut saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ckpt).unwrap()).unwrap();
    saved["world"]["bodies"][0]["local_vertices"]
        .as_array_mut()
        .unwrap()
        .truncate(2);
    std::fs::write(&ckpt, saved.to_string()).unwrap();
    let out = dir.join("b").to_str().expect("utf-8").to_owned();
    for command in [
        &resume_servo_box(&out, &ckpt)[..],
        &["view", "servo-box", "--resume", &ckpt][..],
    ] {
        let refused = crumble(command);
        let said = text(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{command:?}: {said}");
        assert!(
            said.contains("a damaged checkpoint: body 0's polygon has 2 vertices"),
            "{command:?}: {said}"
        );
        assert!(!said.contains("panicked"), "{said}");
    }
}

/// A checkpoint's biaxial test must be the scene's: one whose servo speed limit was edited to
/// a negative number (which panicked mid-step, the servo's clamp reversed) is refused naming
/// the parameter and both values, as is a checkpoint without the scene's test.
#[test]
fn a_checkpoint_whose_biaxial_test_is_not_the_scenes_is_refused() {
    let dir = scratch("resume-other-test");
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let ckpt = checkpoint_at_step_20("paper-a-small", &dir);
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ckpt).unwrap()).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let edits: [(Edit, &str); 2] = [
        (
            |c| c["protocol"]["Biaxial"]["spec"]["servo_max_speed"] = (-2.0).into(),
            "a damaged checkpoint: its biaxial test's servo_max_speed is -2.0, the scene's 2.0",
        ),
        (
            |c| c["protocol"] = "Free".into(),
            "a damaged checkpoint: it holds no biaxial test, and the scene paper-a-small has one",
        ),
    ];
    for (edit, words) in edits {
        let mut damaged = original.clone();
        edit(&mut damaged);
        let edited = path("edited.json");
        std::fs::write(&edited, damaged.to_string()).unwrap();
        let refused = crumble(&[
            "run",
            "paper-a-small",
            "--steps",
            "5",
            "--out",
            &path("b"),
            "--resume",
            &edited,
        ]);
        let said = text(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{said}");
        assert!(said.contains(words), "{said}");
    }
}

#[test]
fn run_without_an_end_condition_asks_for_steps() {
    let dir = scratch("run-no-end");
    let path = dir.join("open.toml");
    std::fs::write(
        &path,
        "[[bodies]]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n",
    )
    .expect("write");
    let out = crumble(&[
        "run",
        path.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("give --steps"),
        "{}",
        text(&out.stderr)
    );
}

/// A history written as CSV: its header and its rows, each value as text.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &std::path::Path) -> Self {
        let text = std::fs::read_to_string(path).expect("history");
        let mut lines = text.lines();
        let split = |l: &str| l.split(',').map(str::to_owned).collect::<Vec<_>>();
        Self {
            header: split(lines.next().expect("header")),
            rows: lines.map(split).collect(),
        }
    }

    /// Column `name` on the rows of `stage` (every row for `None`).
    fn values(&self, name: &str, stage: Option<&str>) -> Vec<f64> {
        let at = |n: &str| self.header.iter().position(|h| h == n).expect(n);
        let (column, stages) = (at(name), at("stage"));
        self.rows
            .iter()
            .filter(|r| stage.is_none_or(|s| r[stages] == s))
            .map(|r| r[column].parse().expect("number"))
            .collect()
    }
}

/// `compare-paper --small` runs both small tests and writes the eight plots and a table of the
/// paper's statements. Its verdicts are recomputed here from the histories it wrote
/// (`--histories`): A's peak sin φ in shear against 0.5–0.7 (and its printed value), ε_v at the
/// end of shear (A below B), the coordination number at the start of shear (B below A) and
/// during it (A falls), and the breakage statements, which are "not testable" exactly when no
/// bond of B broke — then with the largest bond utilisation up to the end of confinement as
/// the reason.
#[test]
fn compare_paper_verdicts_follow_the_histories() {
    let dir = scratch("compare-paper");
    let (plots, histories) = (dir.join("plots"), dir.join("histories"));
    let report = dir.join("comparison.md");
    let out = crumble(&[
        "compare-paper",
        "--small",
        "--out",
        plots.to_str().expect("utf-8"),
        "--report",
        report.to_str().expect("utf-8"),
        "--histories",
        histories.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for name in [
        "sin-phi",
        "volumetric-strain",
        "coordination",
        "coordination-subparticle",
        "gradation",
        "anisotropy-a",
        "anisotropy-an",
        "anisotropy-at",
        "stress-force-fabric",
        "breakage",
    ] {
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).expect(name);
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline"),
            "{name}.svg has no lines"
        );
    }
    let table = std::fs::read_to_string(&report).expect("report");
    assert!(table.contains("compare-paper --small"), "{table}");
    // The table's row whose statement starts with `statement`: (measured, verdict, reason).
    let row = |statement: &str| -> (String, String, String) {
        let line = table
            .lines()
            .find(|l| l.starts_with(&format!("| {statement}")))
            .unwrap_or_else(|| panic!("no row {statement:?} in\n{table}"));
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        (
            cells[1].to_owned(),
            cells[2].to_owned(),
            cells[3].to_owned(),
        )
    };
    let verdict = |agrees: bool| if agrees { "agrees" } else { "disagrees" };
    let a = Csv::read(&histories.join("paper-a-small.csv"));
    let b = Csv::read(&histories.join("paper-b-small.csv"));

    let a_peak = a
        .values("sin_phi", Some("shear"))
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    let (measured, v, _) = row("Test A: sin φ rises quickly");
    assert_eq!(v, verdict((0.5..=0.7).contains(&a_peak)), "peak {a_peak}");
    assert!(
        measured.contains(&format!("peak {a_peak:.3}")),
        "{measured}"
    );

    let end = |csv: &Csv, name: &str| *csv.values(name, Some("shear")).last().expect(name);
    let start = |csv: &Csv, name: &str| csv.values(name, Some("shear"))[0];
    let (_, v, _) = row("A dilates more than B");
    let (ev_a, ev_b) = (end(&a, "volumetric_strain"), end(&b, "volumetric_strain"));
    assert_eq!(v, verdict(ev_a < ev_b), "ε_v A {ev_a}, B {ev_b}");
    // The definition of Z is the one whose B/A at the start of shear is closer to the paper's ¾.
    let ratio = |name: &str| start(&b, name) / start(&a, name);
    let z = ["coordination", "coordination_subparticle"]
        .into_iter()
        .min_by(|x, y| (ratio(x) - 0.75).abs().total_cmp(&(ratio(y) - 0.75).abs()))
        .expect("two definitions");
    let (_, v, reason) = row("Coordination number lower in B");
    assert!(reason.contains(&format!("Z as `{z}`")), "{reason}");
    let (z_a, z_b) = (start(&a, z), start(&b, z));
    assert_eq!(v, verdict(z_b < z_a), "Z ({z}) A {z_a}, B {z_b}");
    let (_, v, _) = row("A's coordination number falls");
    assert_eq!(v, verdict(end(&a, z) < z_a));

    let broken: f64 = ["broken_tension", "broken_compression", "broken_shear"]
        .iter()
        .map(|c| *b.values(c, None).last().expect(c))
        .sum();
    let (_, v, reason) = row("Next to no compression failures");
    if broken == 0.0 {
        let before_shear = ["compaction", "confinement"]
            .iter()
            .flat_map(|s| b.values("bond_utilisation_max", Some(s)))
            .fold(0.0, f64::max);
        assert_eq!(v, "not testable");
        assert!(reason.contains(&format!("{before_shear:.3}")), "{reason}");
    } else {
        assert_ne!(v, "not testable", "{broken} bonds broke");
    }
}

/// `run --set KEY=VALUE` changes the scene before it is built: a valid change shows in the
/// summary's scene (friction 0.3 in the history's first row is not observable, so the test
/// reads the checkpoint's friction), and an invalid one fails naming the field.
#[test]
fn run_set_changes_a_value_and_checks_it() {
    let dir = scratch("run-set");
    let save = dir.join("end.json");
    let out = crumble(&[
        "run",
        "pile",
        "--steps",
        "5",
        "--set",
        "contact.friction=0.3",
        "--out",
        dir.to_str().unwrap(),
        "--save",
        save.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let checkpoint = std::fs::read_to_string(&save).unwrap();
    assert!(
        checkpoint.contains("\"friction\":0.3"),
        "friction 0.3 not in the checkpoint"
    );

    let out = crumble(&[
        "run",
        "pile",
        "--steps",
        "5",
        "--set",
        "contact.friction=-1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(stderr.contains("contact.friction"), "{stderr}");
}

/// `strength-study` refuses factors below 1 (they would make bonds stronger than Table 2's,
/// which the study does not ask about) before running anything.
#[test]
fn strength_study_refuses_factors_below_one() {
    let out = crumble(&["strength-study", "--factors", "1,0.5"]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--factors"),
        "{}",
        text(&out.stderr)
    );
}

/// `mode-study` on a scene of rigid grains (no bonds, nothing to fail) says so and names the
/// scene, before running anything.
#[test]
fn mode_study_refuses_a_scene_without_bonds() {
    let out = crumble(&["mode-study", "--scene", "paper-a-small"]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("paper-a-small") && stderr.contains("bonds"),
        "{stderr}"
    );
}

/// `calibrate` checks its arguments before running anything: a bracket that is not
/// 0 < low < high ≤ 1, a bracket of three values, an unknown glue stiffness and a scene
/// without bonds are each refused with the flag or the scene named.
#[test]
fn calibrate_refuses_bad_arguments_before_running() {
    for (args, words) in [
        (&["--bracket", "0.02,0.01"][..], "--bracket"),
        (&["--bracket", "0.01,0.02,0.03"][..], "two patch fractions"),
        (&["--glue", "epoxy"][..], "epoxy"),
        (&["--scene", "paper-a-small"][..], "paper-a-small"),
    ] {
        let out = crumble(&[&["calibrate"][..], args].concat());
        assert!(!out.status.success(), "{args:?} was accepted");
        let stderr = text(&out.stderr);
        assert!(stderr.contains(words), "{args:?}: {stderr}");
    }
}

/// The steps of the files `prefix-<step>.ext` in `folder`, sorted.
fn steps_of(folder: &std::path::Path, prefix: &str, ext: &str) -> Vec<u64> {
    let mut steps: Vec<u64> = std::fs::read_dir(folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .filter_map(|entry| {
            let name = entry.ok()?.file_name().into_string().ok()?;
            name.strip_prefix(prefix)?.strip_suffix(ext)?.parse().ok()
        })
        .collect();
    steps.sort_unstable();
    steps
}

#[test]
fn run_writes_frames_roses_and_vtk_at_the_asked_steps() {
    let dir = scratch("run-pictures");
    let out = crumble(&[
        "run",
        "paper-b-small",
        "--steps",
        "120",
        "--out",
        dir.to_str().unwrap(),
        "--frames-every",
        "40",
        "--frame-size",
        "160x120",
        "--roses-every",
        "60",
        "--vtk-every",
        "50",
        "--layers",
        "bonds,force-chains",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        steps_of(&dir.join("frames"), "frame-", ".png"),
        [0, 40, 80, 120]
    );
    let frame = std::fs::read(dir.join("frames/frame-40.png")).unwrap();
    // The PNG signature, then the IHDR chunk with the asked width and height.
    assert_eq!(&frame[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&frame[16..24], &[0, 0, 0, 160, 0, 0, 0, 120]);
    assert_eq!(steps_of(&dir.join("roses"), "roses-", ".svg"), [0, 60, 120]);
    assert_eq!(steps_of(&dir.join("roses"), "roses-", ".png"), [0, 60, 120]);
    let vtk = dir.join("vtk");
    assert_eq!(steps_of(&vtk, "particles-", ".vtp"), [0, 50, 100]);
    assert_eq!(steps_of(&vtk, "links-", ".vtp"), [0, 50, 100]);
    let pvd = std::fs::read_to_string(vtk.join("crumble.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .collect();
    assert_eq!(
        files,
        [
            "particles-0.vtp",
            "links-0.vtp",
            "particles-50.vtp",
            "links-50.vtp",
            "particles-100.vtp",
            "links-100.vtp"
        ]
    );
}

/// Without ffmpeg, a run asked for a video fails before its first step, saying how to install
/// it: no frame is drawn, no output written.
#[test]
fn video_without_ffmpeg_fails_the_run_at_once_saying_how_to_install_it() {
    let dir = scratch("run-video-no-ffmpeg");
    let out = video_run(&dir, &dir.join("no-such-ffmpeg"));
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("apt-get install ffmpeg") && stderr.contains("nothing was run"),
        "{stderr}"
    );
    assert!(!dir.join("frames").exists() && !dir.join("history.csv").exists());
}

/// `crumble run collision --steps 20 --out DIR --frames-every 10 --video DIR/run.mp4` with the
/// program `ffmpeg` as its ffmpeg.
fn video_run(dir: &std::path::Path, ffmpeg: &std::path::Path) -> std::process::Output {
    let video = dir.join("run.mp4");
    framed_run(dir, "20", &["--video", video.to_str().unwrap()])
        .env("CRUMBLE_FFMPEG", ffmpeg)
        .output()
        .expect("the binary runs")
}

/// `crumble run collision --steps STEPS --out DIR --frames-every 10` (small frames) and
/// `extra`.
fn framed_run(dir: &std::path::Path, steps: &str, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_crumble"));
    command
        .args(["run", "collision", "--steps", steps, "--out"])
        .arg(dir)
        .args(["--frames-every", "10", "--frame-size", "64x48"])
        .args(extra);
    command
}

/// An ffmpeg that runs (its `-version` succeeds) but fails to encode fails the run after it,
/// with ffmpeg's words, and keeps the frames. A run resumed into the folder of the run it goes
/// on from gives its video the frames of that run's steps too.
#[cfg(unix)]
#[test]
fn a_failing_ffmpeg_keeps_the_frames() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("run-video-failing-ffmpeg");
    let ffmpeg = dir.join("ffmpeg");
    std::fs::write(
        &ffmpeg,
        "#!/bin/sh\n[ \"$1\" = -version ] && exit 0\ncat > /dev/null\necho 'no encoder here' >&2\nexit 3\n",
    )
    .expect("write the script");
    std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let out = video_run(&dir, &ffmpeg);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(
            "--video: ffmpeg failed (exit status: 3): no encoder here; the 3 frames are kept"
        ),
        "{stderr}"
    );
    assert_eq!(steps_of(&dir.join("frames"), "frame-", ".png"), [0, 10, 20]);
    assert!(!dir.join("run.mp4").exists());
    // The run's own outputs are written before the video is tried.
    assert!(dir.join("history.csv").exists());

    let on = scratch("run-video-resumed");
    let checkpoint = on.join("ckpt.json");
    let checkpoint = checkpoint.to_str().unwrap();
    let first = framed_run(&on, "10", &["--save", checkpoint])
        .output()
        .expect("the binary runs");
    assert!(first.status.success(), "{}", text(&first.stderr));
    let video = on.join("run.mp4");
    let resumed = framed_run(&on, "20", &["--resume", checkpoint, "--video"])
        .arg(video)
        .env("CRUMBLE_FFMPEG", &ffmpeg)
        .output()
        .expect("the binary runs");
    let stderr = text(&resumed.stderr);
    assert!(stderr.contains("the 4 frames are kept"), "{stderr}");
    assert_eq!(
        steps_of(&on.join("frames"), "frame-", ".png"),
        [0, 10, 20, 30]
    );
}

#[test]
fn video_needs_frames_and_bad_output_and_thread_options_are_refused() {
    let dir = scratch("run-video-bad");
    let d = dir.to_str().unwrap();
    let out = crumble(&[
        "run",
        "collision",
        "--steps",
        "5",
        "--out",
        d,
        "--video",
        "x.mp4",
    ]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("--video needs --frames-every"));
    for (flag, value, message) in [
        (
            "--frame-size",
            "12x9000",
            "--frame-size 12x9000: expected WIDTHxHEIGHT",
        ),
        ("--layers", "bonds,rainbows", "unknown layer `rainbows`"),
        (
            "--frames-every",
            "0",
            "--frames-every 0: the interval must be at least 1",
        ),
        (
            "--contacts-every",
            "0",
            "--contacts-every 0: the interval must be at least 1",
        ),
        // 100,000 threads waiting on each other did not end this run in 100 s.
        ("--threads", "100000", "--threads 100000: from 1 to "),
        ("--threads", "0", "--threads 0: from 1 to "),
    ] {
        let out = crumble(&["run", "collision", "--steps", "5", "--out", d, flag, value]);
        assert_eq!(out.status.code(), Some(1), "{flag} {value}");
        assert!(text(&out.stderr).contains(message), "{}", text(&out.stderr));
    }
}

#[test]
fn snapshot_writes_a_png_or_an_svg_of_the_asked_step() {
    let dir = scratch("snapshot");
    let png = dir.join("at-30.png");
    let out = crumble(&[
        "snapshot",
        "collision",
        "--at",
        "30",
        "--out",
        png.to_str().unwrap(),
        "--frame-size",
        "200x100",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[16..24], &[0, 0, 0, 200, 0, 0, 0, 100]);
    let svg = dir.join("at-30.svg");
    let out = crumble(&[
        "snapshot",
        "collision",
        "--at",
        "30",
        "--out",
        svg.to_str().unwrap(),
        "--layers",
        "particle-ids",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.contains("viewBox=\"0 0 1280 960\""));
    assert!(svg.contains("<g id=\"particle-ids\">") && !svg.contains("<g id=\"bonds\">"));
    assert!(svg.contains("step 30"), "the caption names the step");
    let out = crumble(&["snapshot", "collision", "--out", "x.gif"]);
    assert!(text(&out.stderr).contains("must end in .png or .svg"));
}

#[test]
fn run_plots_writes_one_svg_per_history_column_and_the_plot_panels_plots() {
    let dir = scratch("run-plots");
    let out = crumble(&[
        "run",
        "paper-b-small",
        "--steps",
        "300",
        "--out",
        dir.to_str().unwrap(),
        "--plots",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut expected: Vec<String> = history
        .lines()
        .next()
        .unwrap()
        .split(',')
        .filter(|c| !["step", "time", "stage"].contains(c))
        .map(|c| format!("{c}.svg"))
        .collect();
    // The Plots panel's plots a biaxial history has columns for: all but the contact count
    // and the wall stresses, which only the other scenes record.
    let panel = [
        "sin-phi",
        "volumetric-strain",
        "coordination",
        "anisotropy",
        "broken-bonds",
        "kinetic-energy",
        "unbalanced-force",
    ];
    expected.extend(panel.iter().map(|id| format!("plot-{id}.svg")));
    expected.sort();
    let mut written: Vec<String> = std::fs::read_dir(dir.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    written.sort();
    assert_eq!(written, expected);
    let read = |name: &str| std::fs::read_to_string(dir.join("plots").join(name)).unwrap();
    let column = read(written.iter().find(|n| !n.starts_with("plot-")).unwrap());
    assert!(
        column.contains("<svg") && column.contains("step"),
        "{column}"
    );
    // The panel's plots are against the axial strain, as a new panel shows them, but 300
    // steps are all in compaction, where ε_a stays 0: against time, then, with the legend of
    // their three sin φ and the stage band named.
    let sin_phi = read("plot-sin-phi.svg");
    for text in ["t (s)", "walls", "contacts", "compaction"] {
        assert!(sin_phi.contains(text), "{text} missing in {sin_phi}");
    }
}

/// The report of `crumble bench scale --sizes SIZES --body-steps BODY_STEPS`, written in a
/// scratch folder of its own.
fn bench_scale_report(folder: &str, sizes: &str, body_steps: &str) -> String {
    let report = scratch(folder).join("scaling.md");
    let out = crumble(&[
        "bench",
        "scale",
        "--sizes",
        sizes,
        "--body-steps",
        body_steps,
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::read_to_string(&report).expect("report")
}

#[test]
fn bench_scale_reports_each_size_and_thread_count_with_identical_states() {
    // Determinism across thread counts on a dense packing: the report's summary says
    // "bit-identical" only when the two state hashes agree.
    let text = bench_scale_report("bench-scale", "64,400", "8000");
    assert!(
        text.contains("| 64 | 1 |") && text.contains("| 400 | 1 |"),
        "{text}"
    );
    // The growth of each phase per body-step from the first size to the last, with the
    // phases that make most of it named.
    assert!(
        text.contains("grows from 64 to 400 sub-particles")
            && (text.contains("grow most: ") || text.contains("nothing grows to share")),
        "{text}"
    );
    if cfg!(feature = "parallel") {
        assert_eq!(text.matches("bit-identical").count(), 2, "{text}");
        assert!(!text.contains("DIFFERENT"), "{text}");
    }
    // The last sentences say how far the machine's speed moved: the reference workload was
    // timed before every measurement of the rounds.
    assert!(
        text.contains("The machine's speed during this run: a fixed reference workload"),
        "{text}"
    );
}

/// The report of `crumble bench paper --scene paper-a-small --steps STEPS` with `extra`
/// arguments, written in a scratch folder of its own.
fn bench_paper_report(folder: &str, steps: &str, extra: &[&str]) -> String {
    let report = scratch(folder).join("paper.md");
    let mut args = vec![
        "bench",
        "paper",
        "--scene",
        "paper-a-small",
        "--steps",
        steps,
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--report", report.to_str().unwrap()]);
    let out = crumble(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::read_to_string(&report).expect("report")
}

#[test]
fn bench_paper_breaks_a_shear_step_into_its_phases() {
    let text = bench_paper_report("bench-paper", "50", &[]);
    // Two phase tables (the scene's output interval, and a row every step), each with the
    // narrow phase and a total.
    assert_eq!(
        text.matches("| narrow phase (body–body contacts) |")
            .count(),
        2,
        "{text}"
    );
    assert_eq!(text.matches("| **total** |").count(), 2, "{text}");
    // A fidelity preset replaces the scene's time step (paper-a-small's own is 0.365 × the
    // a-priori dt_crit, draft's 0.6 ×), and the report says which preset it timed.
    let draft = bench_paper_report("bench-paper-draft", "20", &["--fidelity", "draft"]);
    assert!(draft.contains("--fidelity draft --report"), "{draft}");
    assert!(
        draft.contains("here dt = 0.600 × the a-priori dt_crit"),
        "{draft}"
    );
    let time_step = |report: &str| -> f64 {
        let after = report.split(", dt = ").nth(1).expect("a time step");
        after[..after.find(' ').unwrap()].parse().expect("a number")
    };
    let ratio = time_step(&draft) / time_step(&text);
    assert!((ratio - 0.6 / 0.365).abs() < 0.01, "dt ratio {ratio}");
    let pile = crumble(&["bench", "paper", "--scene", "pile", "--steps", "5"]);
    assert!(
        !pile.status.success(),
        "a scene without a biaxial test is refused"
    );
    assert!(String::from_utf8_lossy(&pile.stderr).contains("biaxial"));
}

/// One and two threads give the same state when every loop of a step is split between them:
/// a lattice of 17,000 squares is above every chunk threshold of `sim::threads` that a step
/// which does not fail meets (bodies 2 × 8192, pairs far above theirs), which the small scenes
/// of the other determinism tests never reach.
#[test]
fn two_threads_split_every_loop_of_a_large_lattice_bit_identically() {
    if !cfg!(feature = "parallel") {
        return;
    }
    let text = bench_scale_report("bench-scale-large", "17000", "170000");
    assert_eq!(text.matches("bit-identical").count(), 1, "{text}");
    assert!(!text.contains("DIFFERENT"), "{text}");
}

/// A breakable sample with more intact bonds than the bond loop's chunk threshold
/// (2 × 1024): 40 steps on one and on two threads save the same checkpoint, byte for byte.
#[test]
fn two_threads_split_the_bond_loop_bit_identically() {
    if !cfg!(feature = "parallel") {
        return;
    }
    let dir = scratch("threads-bonds");
    let run = |threads: &str| {
        let save = dir.join(format!("threads-{threads}.ckpt"));
        let out = crumble(&[
            "run",
            "paper-b",
            "--set",
            "generate[0].count=1000",
            "--set",
            "biaxial.width=14.85",
            "--set",
            "biaxial.height=14.85",
            "--set",
            "generate[0].max=[14.85, 14.85]",
            "--steps",
            "40",
            "--threads",
            threads,
            "--out",
            dir.join(format!("out-{threads}")).to_str().unwrap(),
            "--save",
            save.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        std::fs::read_to_string(save).expect("checkpoint")
    };
    let one = run("1");
    let intact = one.matches("\"broken\":null").count();
    assert!(intact > 2 * 1024, "only {intact} intact bonds");
    assert!(one == run("2"), "the checkpoints differ");
}

/// The report of `crumble bench pile --bodies 60 --steps 40 --yade` with `PATH` set to
/// `path`, written in a scratch folder of its own.
fn bench_pile_with_yade_report(folder: &str, path: &std::ffi::OsStr) -> String {
    let report = scratch(folder).join("benchmarks.md");
    let out = Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args([
            "bench", "pile", "--bodies", "60", "--steps", "40", "--yade", "--report",
        ])
        .arg(&report)
        .env("PATH", path)
        .output()
        .expect("the binary runs");
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::read_to_string(&report).expect("report")
}

/// A pile too small for its scaled box (the box shrinks with √count: 10 polygons leave room
/// for 6) is refused with an error that names `--bodies` and the preset's own problem, not a
/// panic.
#[test]
fn bench_pile_names_a_body_count_too_small_for_its_box() {
    let out = crumble(&["bench", "pile", "--bodies", "10", "--steps", "5"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("--bodies 10: the `pile` preset scaled to 10 polygons cannot be built")
            && stderr.contains("generate[0].count"),
        "{stderr}"
    );
}

/// A benchmark of zero steps or frames timed nothing, and wrote a report of 0.0 µs/step as if
/// it had: each such flag is refused, naming it, before anything runs.
#[test]
fn a_benchmark_of_nothing_to_time_is_refused() {
    for (args, flag) in [
        (&["bench", "pile", "--steps", "0"][..], "--steps"),
        (&["bench", "paper", "--steps", "0"][..], "--steps"),
        (&["bench", "scale", "--body-steps", "0"][..], "--body-steps"),
        (&["bench-draw", "--frames", "0"][..], "--frames"),
        (&["bench-draw", "--steps", "0"][..], "--steps"),
    ] {
        let out = crumble(args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("invalid value '0' for '{flag}")),
            "{args:?}: {stderr}"
        );
    }
}

/// Without `yade` on the path, `bench pile --yade` still reports the pile and says why YADE
/// was not timed and how to install it.
#[test]
fn bench_pile_says_why_yade_was_not_timed() {
    let empty = scratch("bench-pile-no-yade-path");
    let text = bench_pile_with_yade_report("bench-pile-no-yade", empty.as_os_str());
    assert!(text.contains("- 1 thread: "), "{text}");
    assert!(
        text.contains("YADE was not timed: `yade` could not be started")
            && text.contains("apt-get install yade"),
        "{text}"
    );
}

/// With `yade` installed, its settled discs are timed in the pile's rounds, taking turns
/// with Crumble's thread counts, and the report gives the ratio of the two (skipped, saying
/// so, where `yade` is not installed: CI does not install it).
#[test]
fn bench_pile_times_yade_in_turns_with_crumble() {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let installed = std::env::split_paths(&path).any(|dir| dir.join("yade").is_file());
    if !installed {
        eprintln!("skipped: `yade` is not installed");
        return;
    }
    let text = bench_pile_with_yade_report("bench-pile-yade", &path);
    assert!(
        text.contains("taking turns with Crumble's thread counts (the fastest shown)"),
        "{text}"
    );
    assert!(text.contains("× YADE's time per step"), "{text}");
    assert!(!text.contains("YADE was not timed"), "{text}");
}
