//! `crumble sweep`: a grid of overrides run as parallel processes, resumed, collected, and the
//! same grid as a Slurm job array whose tasks (run here by hand, as Slurm would) give the same
//! states bit for bit.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{crumble, scratch, succeeded_saying, text};

/// A two-run sweep of the small rigid test, 300 steps each, over the damping.
fn sweep_file(dir: &Path) -> PathBuf {
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        "scenes = [\"paper-a-small\"]\nsteps = 300\njobs = 2\n\
         [values]\n\"damping.translational\" = [50.0, 60.0]\n",
    )
    .expect("write the sweep file");
    path
}

/// The rows of a sweep.csv as (header, rows of cells).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("sweep.csv");
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect());
    (lines.next().expect("header"), lines.collect())
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).expect(name)
}

#[test]
fn a_local_sweep_runs_every_grid_point_skips_finished_runs_and_collects() {
    let dir = scratch("sweep-local");
    let file = sweep_file(&dir);
    let out = dir.join("out");
    let first = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(first.status.success(), "{}", text(&first.stderr));
    let (header, rows) = csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 2, "one row per grid point");
    let damping = column(&header, "damping.translational");
    assert_eq!(rows[0][damping], "50.0");
    assert_eq!(rows[1][damping], "60.0");
    let steps = column(&header, "steps");
    assert!(rows.iter().all(|r| r[steps] == "300"), "{rows:?}");
    let hash = column(&header, "state_hash");
    assert_ne!(
        rows[0][hash], rows[1][hash],
        "the damping changes the state"
    );

    // Rerun: both runs are skipped, their summaries untouched.
    let summary = out
        .join("runs/paper-a-small/damping.translational=50.0")
        .join("summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let again = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(
        text(&again.stderr)
            .matches("skipped (finished before)")
            .count(),
        2
    );
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        before
    );

    // A run interrupted by Ctrl-C (its summary says so) has not finished. It goes on from the
    // state kept in its folder only if it stopped before the sweep's step limit: this one says
    // it stopped at the limit (as when the sweep file's `steps` was lowered since), so it runs
    // again from its start, to the same end, and its state file is not read.
    let finished = std::fs::read_to_string(&summary).expect("summary");
    let interrupted = finished.replace("\"stopped\": \"end\"", "\"stopped\": \"interrupted\"");
    assert_ne!(interrupted, finished, "{finished}");
    std::fs::write(&summary, interrupted).expect("mark the run interrupted");
    let state = summary.with_file_name("last-good-state.json");
    std::fs::write(&state, "not a checkpoint").expect("write a state file");
    let resumed = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    let log = text(&resumed.stderr);
    assert_eq!(log.matches("skipped (finished before)").count(), 1, "{log}");
    let field = |text: &str, key: &str| -> serde_json::Value {
        serde_json::from_str::<serde_json::Value>(text).expect("json")[key].clone()
    };
    let again = std::fs::read_to_string(&summary).expect("summary");
    for key in ["stopped", "steps", "state_hash"] {
        assert_eq!(field(&again, key), field(&finished, key), "{key}");
    }

    // The sweep file edited, with a finished run of the old file not a result of the new one:
    // another fixed override (the scene's fingerprint changes), then another step limit.
    let rerun = |contents: &str| {
        std::fs::write(&file, contents).expect("edit the sweep file");
        let edited = crumble(&[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(edited.status.success(), "{}", text(&edited.stderr));
        let log = text(&edited.stderr);
        assert_eq!(log.matches("skipped (finished before)").count(), 0, "{log}");
        assert_eq!(
            log.matches("rerun from step 0 (it holds a run ").count(),
            2,
            "{log}"
        );
        csv(&out.join("sweep.csv")).1
    };
    let rubbed = rerun(
        "scenes = [\"paper-a-small\"]\nsteps = 300\njobs = 2\nset = [\"damping.rotational=40.0\"]\n\
         [values]\n\"damping.translational\" = [50.0, 60.0]\n",
    );
    assert_ne!(
        rubbed[0][hash], rows[0][hash],
        "the rotational damping changes the state"
    );
    let shorter = rerun(
        "scenes = [\"paper-a-small\"]\nsteps = 200\njobs = 2\nset = [\"damping.rotational=40.0\"]\n\
         [values]\n\"damping.translational\" = [50.0, 60.0]\n",
    );
    assert!(shorter.iter().all(|r| r[steps] == "200"), "{shorter:?}");
}

/// Ctrl-C at a terminal (SIGINT to the sweep's whole process group, as a terminal sends it)
/// stops the runs under way after their step, each writing a summary that says so and keeping
/// its state. The sweep starts no more runs, waits for those under way, and fails saying how
/// many finished and how to go on, without collecting. Run again, it resumes each interrupted
/// run from its state: the collected table is that of a sweep never interrupted, to the last
/// digit (the state hashes too), but for the wall-clock time, which adds up the runs' sessions.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_sweep_whose_interrupted_runs_then_go_on_from_their_states() {
    use std::os::unix::process::CommandExt as _;
    let dir = scratch("sweep-interrupted");
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "scenes = [\"paper-b-small\"]\nsteps = 40000\njobs = 2\n\
         [values]\n\"damping.translational\" = [50.0, 60.0, 70.0]\n",
    )
    .expect("write the sweep file");
    let out = dir.join("out");
    let sweep_into = |folder: &Path| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_crumble"));
        command.args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            folder.to_str().unwrap(),
        ]);
        command
    };
    let sweep = sweep_into(&out)
        .process_group(0)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let run = |damping: &str| {
        out.join(format!(
            "runs/paper-b-small/damping.translational={damping}"
        ))
    };
    let started = std::time::Instant::now();
    while !(run("50.0").is_dir() && run("60.0").is_dir()) {
        assert!(
            started.elapsed().as_secs() < 60,
            "the sweep started no runs"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    // Time for the runs to start stepping (and so to catch Ctrl-C).
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let group = format!("-{}", sweep.id());
    let sent = Command::new("kill")
        .args(["-INT", "--", &group])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let stopped = sweep.wait_with_output().expect("the sweep ends");
    let said = text(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(1), "{said}");
    assert!(
        said.contains(
            "error: interrupted (Ctrl-C or SIGTERM): 0 of the 3 run(s) to do finished, and the sweep was \
             not collected; run the sweep again to run the 3 other(s)"
        ),
        "{said}"
    );
    assert_eq!(said.matches("] interrupted runs/").count(), 2, "{said}");
    for damping in ["50.0", "60.0"] {
        let summary = std::fs::read_to_string(run(damping).join("summary.json")).expect("summary");
        let summary: serde_json::Value = serde_json::from_str(&summary).expect("json");
        assert_eq!(summary["stopped"], "interrupted", "{summary}");
    }
    assert!(!run("70.0").exists(), "a run started after Ctrl-C");
    assert!(
        !out.join("sweep.csv").exists(),
        "an interrupted sweep was collected"
    );
    // Collected as it stands, its runs stopped early are in the table, marked, and not plotted.
    let collected = crumble(&["sweep", "--collect", out.to_str().unwrap()]);
    let said = text(&collected.stderr);
    assert!(collected.status.success(), "{said}");
    assert!(
        said.contains("collected 2 of 3 runs into ")
            && said.contains("; 2 of them stopped early (\"interrupted\" in the stopped column"),
        "{said}"
    );
    let (header, rows) = csv(&out.join("sweep.csv"));
    let stopped = column(&header, "stopped");
    let marks: Vec<&str> = rows.iter().map(|r| r[stopped].as_str()).collect();
    assert_eq!(marks, ["interrupted", "interrupted", "not run"]);
    assert!(
        !out.join("plots").exists(),
        "runs stopped early were plotted"
    );

    let again = sweep_into(&out).output().expect("the sweep runs");
    let said = text(&again.stderr);
    assert!(again.status.success(), "{said}");
    assert_eq!(said.matches("resumed at step ").count(), 2, "{said}");
    let whole = dir.join("whole");
    let never_stopped = sweep_into(&whole).output().expect("the sweep runs");
    assert!(
        never_stopped.status.success(),
        "{}",
        text(&never_stopped.stderr)
    );
    let (header, resumed) = csv(&out.join("sweep.csv"));
    let (_, uninterrupted) = csv(&whole.join("sweep.csv"));
    let seconds = column(&header, "wall_clock_seconds");
    let without_time = |rows: &[Vec<String>]| -> Vec<Vec<String>> {
        rows.iter()
            .map(|r| [&r[..seconds], &r[seconds + 1..]].concat())
            .collect()
    };
    assert_eq!(without_time(&resumed), without_time(&uninterrupted));
    let steps = column(&header, "steps");
    assert!(resumed.iter().all(|r| r[steps] == "40000"), "{resumed:?}");
    // The interrupted session's summary is kept beside the last one, and its time counted.
    let sessions: Vec<_> = std::fs::read_dir(run("50.0"))
        .expect("the run's folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|name| name.starts_with("summary-until-step-"))
        .collect();
    assert_eq!(sessions.len(), 1, "{sessions:?}");
    let first: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run("50.0").join(&sessions[0])).expect("the earlier summary"),
    )
    .expect("json");
    let last: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run("50.0").join("summary.json")).expect("summary"),
    )
    .expect("json");
    let total: f64 = resumed[0][seconds].parse().expect("seconds");
    let sum = first["wall_clock_seconds"].as_f64().unwrap()
        + last["wall_clock_seconds"].as_f64().unwrap();
    assert!(
        (total - sum).abs() <= 0.05 + 1e-3 * sum,
        "{total} against {sum}"
    );
}

/// A second signal ends the program at once, with the status a shell gives a program Ctrl-C
/// ended (130): here the sweep, sent SIGINT alone (not its runs, as `kill` sends it), waits
/// for its run under way after the first, and the second ends it while that run goes on.
#[cfg(unix)]
#[test]
fn a_second_signal_quits_at_once() {
    use std::os::unix::process::CommandExt as _;
    let dir = scratch("sweep-second-signal");
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "scenes = [\"paper-b-small\"]\nsteps = 4000000\njobs = 1\n\
         [values]\n\"damping.translational\" = [50.0]\n",
    )
    .expect("write the sweep file");
    let out = dir.join("out");
    let sweep = Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .process_group(0)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let group = format!("-{}", sweep.id());
    let run = out.join("runs/paper-b-small/damping.translational=50.0");
    let started = std::time::Instant::now();
    while !run.join("log.txt").is_file() {
        assert!(started.elapsed().as_secs() < 60, "the sweep started no run");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let signal = || {
        let sent = Command::new("kill")
            .args(["-INT", &sweep.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(sent.success());
        std::thread::sleep(std::time::Duration::from_millis(500));
    };
    signal();
    signal();
    let ended = sweep.wait_with_output().expect("the sweep ends");
    let run_went_on = !run.join("summary.json").exists();
    // The run, which no signal reached, is ended here.
    let _ = Command::new("kill").args(["-KILL", "--", &group]).status();
    let said = text(&ended.stderr);
    assert_eq!(ended.status.code(), Some(130), "{said}");
    assert!(
        said.contains(
            "Ctrl-C or SIGTERM: the sweep starts no more runs and waits for those under way"
        ),
        "{said}"
    );
    assert!(run_went_on, "the sweep waited for its run: {said}");
}

/// `crumble sweep FILE --out CLUSTER --slurm`, which must succeed.
fn write_job_array(file: &Path, cluster: &Path) {
    let out = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        cluster.to_str().unwrap(),
        "--slurm",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

/// Task `k` of the job array in `cluster`, run by bash as Slurm would run it.
fn slurm_task(cluster: &Path, k: usize) -> Command {
    let mut command = Command::new("bash");
    command
        .arg(cluster.join("sweep.slurm"))
        .env("SLURM_ARRAY_TASK_ID", k.to_string())
        .env("CRUMBLE", env!("CARGO_BIN_EXE_crumble"));
    command
}

#[test]
fn the_slurm_job_array_runs_the_same_grid_bit_for_bit() {
    let dir = scratch("sweep-slurm");
    let file = sweep_file(&dir);
    let (local, cluster) = (dir.join("local"), dir.join("cluster"));
    let out = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        local.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    write_job_array(&file, &cluster);
    assert!(
        !cluster.join("runs").exists(),
        "--slurm runs nothing itself"
    );
    let script = std::fs::read_to_string(cluster.join("sweep.slurm")).unwrap();
    assert!(script.contains("#SBATCH --array=0-1%2"), "{script}");
    // Slurm's SIGTERM reaches the run itself (the shell is replaced by it) before the limit.
    assert!(script.contains("#SBATCH --signal=B:TERM@120"), "{script}");
    assert!(
        script.contains("\nexec \"${CRUMBLE:-crumble}\" run "),
        "{script}"
    );
    // Each task scene is a valid scene with its override applied.
    let task = cluster.join("tasks/task-1.toml");
    let check = crumble(&["check", task.to_str().unwrap()]);
    assert!(check.status.success(), "{}", text(&check.stderr));
    assert!(std::fs::read_to_string(&task).unwrap().contains("60.0"));
    // Run the array's tasks as Slurm would.
    for k in 0..2 {
        let status = slurm_task(&cluster, k)
            .output()
            .expect("bash runs the job script");
        assert!(
            status.status.success(),
            "task {k}: {}",
            text(&status.stderr)
        );
    }
    let collect = crumble(&["sweep", "--collect", cluster.to_str().unwrap()]);
    assert!(collect.status.success(), "{}", text(&collect.stderr));
    let (header, local_rows) = csv(&local.join("sweep.csv"));
    let (_, cluster_rows) = csv(&cluster.join("sweep.csv"));
    let hash = column(&header, "state_hash");
    for (a, b) in local_rows.iter().zip(&cluster_rows) {
        assert_eq!(
            a[hash], b[hash],
            "the same run gives the same state either way"
        );
    }
    assert_eq!(local_rows.len(), cluster_rows.len());
}

/// A Slurm task stopped by SIGTERM (as Slurm stops a task at its time limit, sent here to the
/// task's process once its run's folder is made) keeps its state; the job script submitted
/// again goes on from it, to the state and history of the run never stopped, bit for bit; a
/// third submission finds the task finished and ends at once, leaving it as it is.
#[cfg(unix)]
#[test]
fn a_slurm_task_stopped_by_sigterm_goes_on_when_submitted_again() {
    let dir = scratch("sweep-slurm-sigterm");
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "scenes = [\"paper-b-small\"]\nsteps = 30000\n\
         [values]\n\"damping.translational\" = [50.0]\n",
    )
    .expect("write the sweep file");
    let cluster = dir.join("cluster");
    write_job_array(&file, &cluster);
    let task = || {
        let mut command = slurm_task(&cluster, 0);
        command
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped());
        command
    };
    let running = task().spawn().expect("bash runs the job script");
    let folder = cluster.join("runs/paper-b-small/damping.translational=50.0");
    let started = std::time::Instant::now();
    while !folder.is_dir() {
        assert!(started.elapsed().as_secs() < 60, "the task made no folder");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let sent = Command::new("kill")
        .args(["-TERM", &running.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let stopped = running.wait_with_output().expect("the task ends");
    let said = text(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(1), "{said}");
    assert!(
        said.contains("error: interrupted (Ctrl-C or SIGTERM) at step "),
        "{said}"
    );
    let summary = || -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(folder.join("summary.json")).expect("summary"),
        )
        .expect("json")
    };
    let reached = summary()["steps"].as_u64().expect("steps");
    assert!(reached > 0 && reached < 30_000, "{reached}");
    let again = task().output().expect("bash runs the job script");
    succeeded_saying(
        &again,
        &format!("the run goes on from step {reached}, where it stopped"),
    );
    let whole = dir.join("whole");
    let never_stopped = crumble(&[
        "run",
        "paper-b-small",
        "--set",
        "damping.translational=50.0",
        "--steps",
        "30000",
        "--threads",
        "1",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(
        never_stopped.status.success(),
        "{}",
        text(&never_stopped.stderr)
    );
    let read = |path: &Path| std::fs::read_to_string(path).expect("an output");
    let whole_summary: serde_json::Value =
        serde_json::from_str(&read(&whole.join("summary.json"))).expect("json");
    assert_eq!(summary()["steps"], 30_000);
    assert_eq!(summary()["state_hash"], whole_summary["state_hash"]);
    let history = read(&folder.join("history.csv"));
    assert_eq!(history, read(&whole.join("history.csv")));
    let third = task().output().expect("bash runs the job script");
    succeeded_saying(&third, "nothing to run");
    assert_eq!(read(&folder.join("history.csv")), history);
}

#[test]
fn a_misspelt_sweep_key_is_named_before_anything_runs() {
    let dir = scratch("sweep-bad");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "scenes = [\"paper-a-small\"]\n[values]\n\"contact.frictoin\" = [0.3]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let result = crumble(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!result.status.success());
    let stderr = text(&result.stderr);
    assert!(stderr.contains("frictoin"), "{stderr}");
    assert!(!out.join("runs").exists(), "nothing ran");
}

/// A sweep file's own mistakes are said as a scene file's are: at its line and column, in the
/// scene format's words ("a whole number", not serde's "u64").
#[test]
fn a_sweep_files_mistake_is_said_at_its_line_in_the_scene_formats_words() {
    let dir = scratch("sweep-bad-type");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "scenes = [\"collision\"]\nsteps = -1\n[values]\n\"contact.friction\" = [0.3]\n",
    )
    .unwrap();
    let result = crumble(&["sweep", file.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = text(&result.stderr);
    let expected = format!(
        "{}:2:9: invalid value: the whole number -1, expected a whole number, 0 or more",
        file.display()
    );
    assert!(stderr.contains(&expected), "{stderr}");
}
