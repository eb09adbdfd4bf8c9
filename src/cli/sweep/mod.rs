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

use super::interrupt;
use super::run::STOPPED_CHECKPOINT;
use crate::export::checkpoint::fingerprint;
use crate::export::summary::{self, FILE as SUMMARY};
use crate::scene::Scene;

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

/// Whether a run has finished (its summary is written; a run that stopped on a stability
/// error has one too, and would stop the same way again; a run interrupted by Ctrl-C has not
/// finished).
pub fn finished(out: &Path, run: &PlannedRun) -> bool {
    ended(out, run) == Ended::Finished
}

/// How a run of the sweep ended, as its summary says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ended {
    /// It wrote its summary ([`finished`]).
    Finished,
    /// Ctrl-C stopped it: its summary says so, and it goes on from its state (or, without one,
    /// runs again) when the sweep runs again.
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
/// `wall_clock_seconds` the time of all its sessions: a run interrupted and then resumed by
/// the sweep ran in several, each but the last summed up in a file of its own
/// ([`earlier_session`]).
fn summary_of(out: &Path, run: &PlannedRun) -> Option<serde_json::Value> {
    let dir = out.join(&run.dir);
    let mut summary = read_summary(&dir.join(SUMMARY))?;
    let earlier: f64 = earlier_sessions(&dir)
        .iter()
        .filter_map(|path| read_summary(path)?["wall_clock_seconds"].as_f64())
        .sum();
    if earlier > 0.0
        && let Some(seconds) = summary["wall_clock_seconds"].as_f64()
    {
        summary["wall_clock_seconds"] = (seconds + earlier).into();
    }
    Some(summary)
}

/// The summary at `path`, if it reads as JSON.
fn read_summary(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// How the name of an earlier session's summary begins ([`earlier_session`]).
const EARLIER_SESSION: &str = "summary-until-step-";

/// Where the summary of a run interrupted at `step` is kept once the sweep resumes the run.
fn earlier_session(dir: &Path, step: u64) -> PathBuf {
    dir.join(format!("{EARLIER_SESSION}{step}.json"))
}

/// The summaries of a run's earlier sessions ([`earlier_session`]), if any.
fn earlier_sessions(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|entry| Some(entry.ok()?.path()))
        .filter(|path| {
            path.file_name()
                .and_then(|name| name.to_str())
                .is_some_and(|name| name.starts_with(EARLIER_SESSION))
        })
        .collect()
}

/// The step an interrupted run of the sweep goes on from, if it can: its summary says it was
/// interrupted, by the scene the plan asks for now ([`made_by_planned_scene`]), before the
/// plan's step limit, and it kept its state in its folder.
fn resume_point(out: &Path, plan: &Plan, run: &PlannedRun) -> Option<u64> {
    let summary = summary_of(out, run)?;
    made_by_planned_scene(&summary, run)?;
    let step = summary["steps"].as_u64()?;
    (summary["stopped"] == summary::INTERRUPTED
        && plan.steps.is_none_or(|limit| step < limit)
        && out.join(&run.dir).join(STOPPED_CHECKPOINT).is_file())
    .then_some(step)
}

/// The scene `run` of the plan is made by now, if the run's `summary` says it was made by it:
/// the same [`fingerprint`] of its scene file with its overrides, which an edit of the file or
/// of the sweep's fixed overrides changes (a summary of an older Crumble has none).
fn made_by_planned_scene(summary: &serde_json::Value, run: &PlannedRun) -> Option<Scene> {
    let scene = super::run::load_with_overrides(&run.scene_source, &run.overrides).ok()?;
    (summary["scene_fingerprint"].as_str() == Some(fingerprint(&scene).as_str())).then_some(scene)
}

/// Readies the folder of a run that is to run: one resumed at `resume` keeps its interrupted
/// summary as an earlier session's; one run from its start loses every summary it had.
fn ready_to_run(out: &Path, run: &PlannedRun, resume: Option<u64>) -> Result<(), String> {
    let dir = out.join(&run.dir);
    let summary = dir.join(SUMMARY);
    match resume {
        Some(step) => {
            let kept = earlier_session(&dir, step);
            std::fs::rename(&summary, &kept).map_err(|e| {
                let (from, to) = (summary.display(), kept.display());
                format!("{from}: cannot move it to {to}: {e}")
            })
        }
        None => earlier_sessions(&dir)
            .into_iter()
            .chain(summary.is_file().then_some(summary))
            .try_for_each(|path| {
                std::fs::remove_file(&path)
                    .map_err(|e| format!("{}: cannot remove it: {e}", path.display()))
            }),
    }
}

/// Whether a finished run was made as the plan asks for it now: by the same scene
/// ([`made_by_planned_scene`]) and, if it stopped at its step limit, at the limit the plan or
/// the scene gives now.
fn finished_as_planned(out: &Path, plan: &Plan, run: &PlannedRun) -> bool {
    let Some(summary) = summary_of(out, run) else {
        return false;
    };
    let Some(scene) = made_by_planned_scene(&summary, run) else {
        return false;
    };
    let limit = plan
        .steps
        .or_else(|| scene.end.map(|end| end.steps(scene.world.params().dt)));
    summary["stopped"] != "end" || limit.is_none_or(|l| summary["steps"].as_u64() == Some(l))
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
    // Each run to do, and the step it resumes from (none: its start).
    let mut pending: Vec<(&PlannedRun, Option<u64>)> = Vec::new();
    for run in &plan.runs {
        if !finished(out, run) {
            let resume = resume_point(out, plan, run);
            if let Some(step) = resume {
                eprintln!("resumed at step {step} (interrupted before): {}", run.dir);
            }
            pending.push((run, resume));
        } else if finished_as_planned(out, plan, run) {
            eprintln!("skipped (finished before): {}", run.dir);
        } else {
            eprintln!(
                "rerun (finished before, but with another scene or step limit than planned now): {}",
                run.dir
            );
            pending.push((run, None));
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
            let Some((run, resume)) = queue.next() else {
                break;
            };
            ready_to_run(out, run, resume)?;
            active.push((run, spawn(&exe, plan, out, run, resume)?, Instant::now()));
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
            "interrupted (Ctrl-C): {finished_now} of the {total} run(s) to do finished{no_summary}, \
             and the sweep was not collected; run the sweep again to run the {} other(s) \
             (finished runs are skipped, interrupted ones go on from their state)",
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

/// Starts one run: `crumble run SCENE --set … --out DIR --threads 1`, its output into
/// `DIR/log.txt`; resumed at step `resume`, from the state it kept there (with `--resume`, the
/// plan's steps less those it ran, its log added to).
fn spawn(
    exe: &Path,
    plan: &Plan,
    out: &Path,
    run: &PlannedRun,
    resume: Option<u64>,
) -> Result<Child, String> {
    let dir = out.join(&run.dir);
    crate::export::create_folder(&dir)?;
    let log_path = dir.join("log.txt");
    let log = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .append(resume.is_some())
        .truncate(resume.is_none())
        .open(&log_path)
        .map_err(|e| format!("{}: cannot create: {e}", log_path.display()))?;
    let log_err = log.try_clone().map_err(|e| e.to_string())?;
    let mut command = Command::new(exe);
    command
        .arg("run")
        .arg(&run.scene_source)
        .arg("--out")
        .arg(&dir)
        .args(["--threads", "1"]);
    for o in &run.overrides {
        command.arg("--set").arg(o);
    }
    if resume.is_some() {
        command.arg("--resume").arg(dir.join(STOPPED_CHECKPOINT));
    }
    if let Some(steps) = plan.steps {
        let to_run = steps.saturating_sub(resume.unwrap_or(0));
        command.arg("--steps").arg(to_run.to_string());
    }
    command
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err)
        .spawn()
        .map_err(|e| format!("{}: cannot start `{}`: {e}", run.dir, exe.display()))
}
