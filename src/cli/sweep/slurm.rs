//! `crumble sweep --slurm`: the sweep as a Slurm job array. Each run becomes a scene file with
//! its overrides applied (`tasks/task-K.toml`), and `sweep.slurm` runs task
//! `$SLURM_ARRAY_TASK_ID` into the run's folder, so that `crumble sweep --collect DIR` gathers
//! the results as it does after a local sweep. A task that Slurm stops (SIGTERM, at its time
//! limit or on preemption) keeps its state, and the script submitted again goes on with it
//! (`run --continue`; a finished task then ends at once).

use std::fmt::Write as _;
use std::path::Path;

use super::plan::Plan;
use crate::export::{create_folder, write_file};
use crate::scene;

/// The job script's name in the sweep's folder.
pub const SCRIPT: &str = "sweep.slurm";

/// Writes the task scene files and the job-array script into `out`.
pub fn write(plan: &Plan, out: &Path) -> Result<(), String> {
    let tasks = out.join("tasks");
    create_folder(&tasks)?;
    create_folder(&out.join("logs"))?;
    for (k, run) in plan.runs.iter().enumerate() {
        let (_, text) = scene::read(&run.scene_source).map_err(|e| e.to_string())?;
        let assignments = run
            .overrides
            .iter()
            .map(|a| scene::overrides::parse_assignment(a))
            .collect::<Result<Vec<_>, _>>()?;
        let text = scene::overrides::apply(&text, &assignments)?;
        let header = format!(
            "# Task {k} of a Crumble sweep: {} with {}.\n",
            run.scene,
            if run.overrides.is_empty() {
                "no overrides".to_owned()
            } else {
                run.overrides.join(", ")
            }
        );
        let path = tasks.join(format!("task-{k}.toml"));
        write_file(&path, header + &text)?;
    }
    let script = out.join(SCRIPT);
    write_file(&script, script_text(plan, out)?)?;
    eprintln!(
        "wrote {} task scene(s) into {} and the job array {}; submit it with `sbatch {}`, \
         then gather the results with `crumble sweep --collect {}`",
        plan.runs.len(),
        tasks.display(),
        script.display(),
        script.display(),
        out.display()
    );
    Ok(())
}

/// How long before a task's time limit Slurm sends it SIGTERM, s: time for the run to stop
/// after its step and write its outputs and its state before the limit.
const GRACE_SECONDS: u32 = 120;

/// The job-array script: one task per run, one CPU each, `plan.jobs` at a time, each
/// `crumble run --continue` in place of the shell (`exec`: the task is the run, which the
/// SIGTERM Slurm sends the batch shell [`GRACE_SECONDS`] before the time limit stops after its
/// step), requeued on preemption, its log added to in each session.
fn script_text(plan: &Plan, out: &Path) -> Result<String, String> {
    let root = std::path::absolute(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut text = format!(
        "#!/bin/bash\n\
         # A Crumble sweep as a Slurm job array, written by `crumble sweep --slurm`.\n\
         # Submit with `sbatch {SCRIPT}`; `CRUMBLE` names the program (default: crumble on PATH).\n\
         # A task that Slurm stops (SIGTERM: {GRACE_SECONDS} s before its time limit, or on\n\
         # preemption) keeps its state; a requeued task, or the script submitted again, goes on\n\
         # from where it stopped (a finished task ends at once).\n\
         #SBATCH --job-name=crumble-sweep\n\
         #SBATCH --array=0-{}%{}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={}/logs/task-%a.log\n\
         #SBATCH --open-mode=append\n\
         #SBATCH --signal=B:TERM@{GRACE_SECONDS}\n\
         #SBATCH --requeue\n\
         set -euo pipefail\n\
         ROOT='{}'\n\
         DIRS=(\n",
        plan.runs.len().saturating_sub(1),
        plan.jobs.max(1),
        root.display(),
        root.display()
    );
    for run in &plan.runs {
        let _ = writeln!(text, "  '{}'", run.dir.replace('\'', "'\\''"));
    }
    let steps = plan
        .steps
        .map_or(String::new(), |s| format!(" --steps {s}"));
    let _ = write!(
        text,
        ")\n\
         K=\"${{SLURM_ARRAY_TASK_ID:?set by Slurm (or by hand to run one task)}}\"\n\
         exec \"${{CRUMBLE:-crumble}}\" run \"$ROOT/tasks/task-$K.toml\" --out \"$ROOT/${{DIRS[$K]}}\" --threads 1 --continue{steps}\n"
    );
    Ok(text)
}
