//! What a run's output folder holds of an earlier run of the same command, for `crumble run
//! --continue` and the sweep: nothing, the run finished, or the run stopped early (Ctrl-C,
//! SIGTERM) with its state kept, which it goes on from. A run goes on in sessions; each
//! session but the last leaves its summary in a file of its own, whose wall-clock times add
//! up to the run's.

use std::path::{Path, PathBuf};

use super::run::{RunOptions, STOPPED_CHECKPOINT};
use crate::export::checkpoint::fingerprint;
use crate::export::remove_if_there;
use crate::export::summary::{self, FILE as SUMMARY};
use crate::scene::Scene;

/// What an output folder holds of a run of a scene to a step limit ([`held`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Held {
    /// No summary that reads: the run starts at step 0.
    Nothing,
    /// The run, finished: at the step limit, or where its protocol ended, or on a stability
    /// error (which it would meet again); `stopped` is how its summary says it stopped.
    Finished {
        /// The step it ended at.
        step: u64,
        /// Its summary's `stopped`.
        stopped: String,
    },
    /// The run, stopped early at `step` (before the limit) with its state kept: it goes on
    /// from there.
    Interrupted {
        /// The step it stopped at.
        step: u64,
    },
    /// Something that cannot be gone on with, for the reason given: the run starts again at
    /// step 0.
    Stale(String),
}

/// What the folder `dir` holds of the run of `scene` to the step `limit` (`None`: to the
/// protocol's own end). A summary counts as this scene's when it has the same [`fingerprint`]
/// (an edit of the scene file or of its `--set` changes it; a summary of an older Crumble has
/// none).
pub fn held(dir: &Path, scene: &Scene, limit: Option<u64>) -> Held {
    let Some(summary) = read_summary(&dir.join(SUMMARY)) else {
        return Held::Nothing;
    };
    match summary["scene_fingerprint"].as_str() {
        Some(made_by) if made_by == fingerprint(scene) => {}
        Some(_) => {
            return Held::Stale("it holds a run of another scene or other --set values".into());
        }
        None => return Held::Stale("it holds a run its summary does not tie to a scene".into()),
    }
    let Some(step) = summary["steps"].as_u64() else {
        return Held::Stale("it holds a summary without its step".to_owned());
    };
    let stopped = summary["stopped"].as_str().unwrap_or_default().to_owned();
    let limit_text = limit.map_or(String::new(), |limit| limit.to_string());
    if stopped == summary::INTERRUPTED {
        return if limit.is_some_and(|limit| step >= limit) {
            Held::Stale(format!(
                "it holds a run stopped at step {step}, not before the step limit {limit_text}"
            ))
        } else if !dir.join(STOPPED_CHECKPOINT).is_file() {
            Held::Stale(format!(
                "it holds a run stopped at step {step} that kept no {STOPPED_CHECKPOINT}"
            ))
        } else {
            Held::Interrupted { step }
        };
    }
    if stopped == summary::AT_LIMIT && limit.is_some_and(|limit| step != limit) {
        return Held::Stale(format!(
            "it holds a run that ended at step {step}, not at the step limit {limit_text}"
        ));
    }
    Held::Finished { step, stopped }
}

/// The step a run of `scene` ends at: `steps` if given, else the scene's own end (`None`: a
/// protocol that ends by itself, or no end at all).
pub fn step_limit(scene: &Scene, steps: Option<u64>) -> Option<u64> {
    steps.or_else(|| scene.end.map(|end| end.steps(scene.world.params().dt)))
}

/// The session `crumble run --continue` runs into its output folder, as [`held`] finds it:
/// none when the run there has finished (an error if it stopped on a stability error, which
/// it would meet again); one that goes on from the kept state, with the steps still to run,
/// when the run there was stopped early; otherwise the run from step 0. The folder is readied
/// for it ([`ready`]).
pub fn session(scene: &Scene, options: &RunOptions) -> Result<Option<RunOptions>, String> {
    let dir = options.out.as_path();
    let limit = step_limit(scene, options.steps);
    match held(dir, scene, limit) {
        Held::Finished { step, stopped } if stopped == summary::FAILED => Err(format!(
            "{}: it holds this run, which stopped at step {step} on a stability error (its \
             {SUMMARY} gives it): it would stop the same way again",
            dir.display()
        )),
        Held::Finished { step, stopped } => {
            eprintln!(
                "{}: it holds this run, which ended at step {step} ({stopped}): nothing to run",
                dir.display()
            );
            Ok(None)
        }
        Held::Interrupted { step } => {
            ready(dir, Some(step))?;
            eprintln!(
                "{}: the run goes on from step {step}, where it stopped",
                dir.display()
            );
            Ok(Some(RunOptions {
                resume: Some(dir.join(STOPPED_CHECKPOINT)),
                steps: options.steps.map(|steps| steps - step),
                ..options.clone()
            }))
        }
        held => {
            if let Held::Stale(reason) = held {
                eprintln!(
                    "{}: {reason}; the run starts again at step 0",
                    dir.display()
                );
            }
            ready(dir, None)?;
            Ok(Some(options.clone()))
        }
    }
}

/// Readies `dir` for the session about to run: one that goes on from `resumed_at` keeps the
/// stopped session's summary as an earlier session's; one from step 0 loses every summary the
/// folder had.
pub fn ready(dir: &Path, resumed_at: Option<u64>) -> Result<(), String> {
    let summary = dir.join(SUMMARY);
    match resumed_at {
        Some(step) => {
            let kept = earlier_session(dir, step);
            std::fs::rename(&summary, &kept).map_err(|e| {
                let (from, to) = (summary.display(), kept.display());
                format!("{from}: cannot move it to {to}: {e}")
            })
        }
        None => earlier_sessions(dir)
            .into_iter()
            .chain([summary])
            .try_for_each(|path| remove_if_there(&path)),
    }
}

/// The summary of the run in `dir`, if it wrote one that reads as JSON, with
/// `wall_clock_seconds` the time of all its sessions.
pub fn summary_of_sessions(dir: &Path) -> Option<serde_json::Value> {
    let mut summary = read_summary(&dir.join(SUMMARY))?;
    let earlier: f64 = earlier_sessions(dir)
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

/// Where the summary of a session that stopped at `step` is kept once the run goes on.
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
