//! `crumble sweep SWEEP.toml`: a grid of `--set` overrides of one or more scenes, run as
//! parallel processes on this machine (resumable: a run whose `summary.json` exists is
//! skipped, and one that Ctrl-C interrupted goes on from the state it kept), or written as a
//! Slurm job array (`--slurm`) for a cluster to run; then every run's summary collected into
//! `sweep.csv`, with plots of peak sin φ and breakage against each swept value (`--collect
//! DIR` collects a folder a cluster filled).

pub mod collect;
pub mod plan;
pub mod slurm;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use plan::{Plan, PlannedRun};

use super::continuation::{self, Held};
use super::interrupt;
use crate::export::summary;

/// What `crumble sweep` was asked to do.
pub struct SweepOptions {
    /// The sweep file (not needed with `collect`).
    pub file: Option<PathBuf>,
    /// The sweep's folder.
    pub out: PathBuf,
    /// Write a Slurm job array instead of running.
    pub slurm: bool,
    /// Only collect the results already in `out`.
    pub collect: bool,
    /// Also write the Markdown report here (its plots go into the folder of the same name).
    pub report: Option<PathBuf>,
}

/// Runs `crumble sweep`.
pub fn run(options: &SweepOptions) -> Result<(), String> {
    if let Some(report) = &options.report {
        crate::export::make_room_for(report, "the report")?;
    }
    if options.collect {
        let plan = Plan::load(&options.out)?;
        return collect::collect(&plan, &options.out, options.report.as_deref());
    }
    let file = options
        .file
        .as_deref()
        .ok_or("give the sweep file (SWEEP.toml), or --collect DIR")?;
    let plan = Plan::from_file(file)?;
    plan.save(&options.out)?;
    if options.slurm {
        return slurm::write(&plan, &options.out);
    }
    run_locally(&plan, &options.out)?;
    collect::collect(&plan, &options.out, options.report.as_deref())
}

/// How a run of the sweep ended, as its summary says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ended {
    /// It wrote its summary, and finished.
    Finished,
    /// Ctrl-C (or SIGTERM) stopped it: its summary says so, and it goes on from its state (or,
    /// without one, runs again) when the sweep runs again.
    Interrupted,
    /// It wrote no summary that reads.
    WithoutSummary,
}

/// How the run `run` of the sweep in `out` ended.
fn ended(out: &Path, run: &PlannedRun) -> Ended {
    match summary_of(out, run) {
        Some(summary) if summary["stopped"] == summary::INTERRUPTED => Ended::Interrupted,
        Some(_) => Ended::Finished,
        None => Ended::WithoutSummary,
    }
}

/// The summary a run of the sweep in `out` wrote, if it wrote one that reads as JSON, with
/// `wall_clock_seconds` the time of all its sessions (a run interrupted and then gone on with
/// ran in several).
fn summary_of(out: &Path, run: &PlannedRun) -> Option<serde_json::Value> {
    continuation::summary_of_sessions(&out.join(&run.dir))
}

/// What the folder of `run` holds of the run the plan asks for now ([`continuation::held`]):
/// of the same scene with its overrides, to the plan's step limit or the scene's own end
/// (`None` if the scene does not build now; its run will say why).
fn held(out: &Path, plan: &Plan, run: &PlannedRun) -> Option<Held> {
    let scene = super::run::load_with_overrides(&run.scene_source, &run.overrides).ok()?;
    let limit = continuation::step_limit(&scene, plan.steps);
    Some(continuation::held(&out.join(&run.dir), &scene, limit))
}

/// Runs every unfinished run of `plan`, `plan.jobs` processes at a time, each `crumble run`
/// on one thread with its log in its folder. After Ctrl-C it starts no more runs and waits for
/// those under way (which a terminal's Ctrl-C stops after their step too), then fails saying
/// how many finished.
fn run_locally(plan: &Plan, out: &Path) -> Result<(), String> {
    interrupt::catch(
        "the sweep starts no more runs and waits for those under way (a terminal's Ctrl-C \
         stops them after their step too)"
            .to_owned(),
    );
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    // Each run to do, and whether it goes on from where it stopped.
    let mut pending: Vec<(&PlannedRun, bool)> = Vec::new();
    for run in &plan.runs {
        match held(out, plan, run) {
            Some(Held::Finished { .. }) => eprintln!("skipped (finished before): {}", run.dir),
            Some(Held::Interrupted { step }) => {
                eprintln!("resumed at step {step} (interrupted before): {}", run.dir);
                pending.push((run, true));
            }
            Some(Held::Stale(reason)) => {
                eprintln!("rerun from step 0 ({reason}): {}", run.dir);
                pending.push((run, false));
            }
            Some(Held::Nothing) | None => pending.push((run, false)),
        }
    }
    let total = pending.len();
    let mut queue = pending.into_iter();
    let mut active: Vec<(&PlannedRun, Child, Instant)> = Vec::new();
    let mut failures = Vec::new();
    let mut done = 0;
    let mut interrupted = 0;
    loop {
        while active.len() < plan.jobs.max(1) && !interrupt::pressed() {
            let Some((run, resumed)) = queue.next() else {
                break;
            };
            active.push((run, spawn(&exe, plan, out, run, resumed)?, Instant::now()));
        }
        if active.is_empty() {
            break;
        }
        let mut k = 0;
        while k < active.len() {
            let status = active[k]
                .1
                .try_wait()
                .map_err(|e| format!("{}: {e}", active[k].0.dir))?;
            let Some(status) = status else {
                k += 1;
                continue;
            };
            let (run, _, started) = active.swap_remove(k);
            done += 1;
            let seconds = started.elapsed().as_secs_f64();
            match ended(out, run) {
                Ended::Finished => {
                    eprintln!("[{done}/{total}] {} ({seconds:.1} s)", run.dir);
                }
                Ended::Interrupted => {
                    eprintln!(
                        "[{done}/{total}] interrupted {} ({seconds:.1} s); it goes on from its \
                         state when the sweep runs again",
                        run.dir
                    );
                    interrupted += 1;
                }
                Ended::WithoutSummary => {
                    eprintln!(
                        "[{done}/{total}] FAILED {} ({status}); see its log.txt",
                        run.dir
                    );
                    failures.push(run.dir.clone());
                }
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    if interrupt::pressed() {
        let finished_now = done - interrupted - failures.len();
        let no_summary = if failures.is_empty() {
            String::new()
        } else {
            format!(
                ", {} wrote no summary ({})",
                failures.len(),
                failures.join(", ")
            )
        };
        return Err(format!(
            "interrupted ({}): {finished_now} of the {total} run(s) to do \
             finished{no_summary}, and the sweep was not collected; run the sweep again to run \
             the {} other(s) (finished runs are skipped, interrupted ones go on from their state)",
            interrupt::SIGNALS,
            total - finished_now
        ));
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} run(s) wrote no summary: {}; rerun the sweep to retry them (finished runs are skipped)",
            failures.len(),
            failures.join(", ")
        ))
    }
}

/// Starts one run: `crumble run SCENE --set … --out DIR --threads 1 --continue` (to the plan's
/// steps), its output into `DIR/log.txt`, which a run that goes on from where it stopped
/// (`resumed`) adds to.
fn spawn(
    exe: &Path,
    plan: &Plan,
    out: &Path,
    run: &PlannedRun,
    resumed: bool,
) -> Result<Child, String> {
    let dir = out.join(&run.dir);
    crate::export::create_folder(&dir)?;
    let log_path = dir.join("log.txt");
    let log = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .append(resumed)
        .truncate(!resumed)
        .open(&log_path)
        .map_err(|e| format!("{}: cannot create: {e}", log_path.display()))?;
    let log_err = log.try_clone().map_err(|e| e.to_string())?;
    let mut command = Command::new(exe);
    command
        .arg("run")
        .arg(&run.scene_source)
        .arg("--out")
        .arg(&dir)
        .args(["--threads", "1", "--continue"]);
    for o in &run.overrides {
        command.arg("--set").arg(o);
    }
    if let Some(steps) = plan.steps {
        command.arg("--steps").arg(steps.to_string());
    }
    command
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err)
        .spawn()
        .map_err(|e| format!("{}: cannot start `{}`: {e}", run.dir, exe.display()))
}
