//! `summary.json`: what a run did and where it ended up, as JSON.

use crate::analysis::History;
use crate::analysis::biaxial::{AXIAL_STRAIN, SIN_PHI};
use crate::analysis::gradation::{BreakageIndices, sieves_for};
use crate::analysis::history::STAGE;
use crate::protocol::Stage;
use crate::scene::Scene;
use crate::sim::{BreakMode, snapshot};
use crate::simulation::Simulation;
use serde_json::{Map, Value, json};
use std::io::{self, Write};

/// The file a run's summary is written to, in its output folder.
pub const FILE: &str = "summary.json";

/// Why a run ended before its steps or its protocol did.
#[derive(Clone, Debug)]
pub enum EarlyEnd {
    /// A step failed (a stability error), with the error.
    Failed(String),
    /// The user pressed Ctrl-C, at the step the run had reached.
    Interrupted,
}

/// `stopped` of the summary of a run that the user interrupted (Ctrl-C, SIGTERM): it did not
/// finish.
pub const INTERRUPTED: &str = "interrupted";

/// `stopped` of the summary of a run that a step failed (a stability error).
pub const FAILED: &str = "error";

/// `stopped` of the summary of a run that ran its steps (to its step limit).
pub const AT_LIMIT: &str = "end";

/// The summary of a run: scene (and its [`fingerprint`](super::checkpoint::fingerprint)),
/// seed, steps, wall-clock time and speed, the final state (bodies, bonds, particles,
/// contacts, energy, time step, a hash of the state), how it stopped (`early`, if it ended
/// before its steps or its protocol did);
/// for a protocol with stages also the final value of every history column, breaks by mode and
/// by stage, and the stages' steps; for a history with sin φ the peak in shear and the axial
/// strain at it.
pub fn of_run(
    scene: &Scene,
    simulation: &Simulation,
    steps_run: u64,
    seconds: f64,
    early: Option<&EarlyEnd>,
) -> Value {
    let world = &simulation.world;
    let (stopped, failure) = match early {
        Some(EarlyEnd::Failed(error)) => (FAILED, Some(error.as_str())),
        Some(EarlyEnd::Interrupted) => (INTERRUPTED, None),
        None if simulation.stage() == Some(Stage::Done) => ("done", None),
        None if simulation.finished() => ("all bonds broken", None),
        None => (AT_LIMIT, None),
    };
    let mut summary = json!({
        "scene": scene.name,
        "scene_fingerprint": super::checkpoint::fingerprint(scene),
        "seed": scene.seed,
        "steps": world.step_count(),
        "steps_run": steps_run,
        "time": world.time(),
        "wall_clock_seconds": seconds,
        "steps_per_second": steps_run as f64 / seconds.max(1e-9),
        "bodies": world.bodies().len(),
        "bonds": world.bonds().len(),
        "bonds_broken": world.breaks().len(),
        "particles": world.clusters().count(),
        "contacts": world.contacts().len(),
        "wall_contacts": world.wall_contacts().len(),
        "kinetic_energy": world.kinetic_energy(),
        "dt": world.params().dt,
        "dt_crit": world.critical_time_step(),
        "dt_fraction": world.dt_fraction(),
        "stability_limit": world.stability_limit().time_step,
        "dt_ratio": world.dt_ratio(),
        "state_hash": format!("{:016x}", snapshot::state_hash(world)),
        "stopped": stopped,
        "error": failure,
    });
    if let Value::Object(map) = &mut summary {
        if !simulation.protocol.stages().is_empty() {
            map.extend(stages(simulation));
        }
        if let Some(peak) = peak_sin_phi(&simulation.history) {
            map.extend(peak);
        }
        if !world.bonds().is_empty() {
            map.insert("gradation".to_owned(), gradations(simulation));
        }
    }
    summary
}

/// The gradation of the base particles (step 0), at the end of each stage the run went
/// through, and now: the sieves, the percentage passing each, D₁₀, D₅₀, D₆₀ and the breakage
/// indices against the base particles.
fn gradations(simulation: &Simulation) -> Value {
    let states = simulation.gradation_states("end of run");
    let initial = &states[0].gradation;
    let sieves = sieves_for(states.iter().map(|s| &s.gradation));
    let entries: Vec<Value> = states
        .iter()
        .map(|state| {
            let gradation = &state.gradation;
            let breakage = BreakageIndices::between(initial, gradation);
            json!({
                "at": state.label,
                "step": state.step,
                "particles": gradation.count(),
                "passing_percent": sieves.iter().map(|&d| 100.0 * gradation.passing(d)).collect::<Vec<_>>(),
                "d10": gradation.size_at(0.1),
                "d50": gradation.size_at(0.5),
                "d60": gradation.size_at(0.6),
                "breakage_marsal": breakage.marsal,
                "breakage_hardin": breakage.hardin,
            })
        })
        .collect();
    json!({ "sieves": sieves, "states": entries })
}

/// For a protocol with stages: the final value of every history column (the stage by name),
/// the breaks by mode and stage, and when each stage began and ended.
fn stages(simulation: &Simulation) -> Map<String, Value> {
    let (history, protocol) = (&simulation.history, &simulation.protocol);
    let mut last = Map::new();
    if let Some(row) = history.rows().last() {
        for (column, value) in history.columns().iter().zip(row) {
            last.insert(column.name.to_string(), json!(value));
        }
        if let Some(stage) = history.stage(history.rows().len() - 1) {
            last.insert(STAGE.to_owned(), json!(stage.name()));
        }
    }
    let mut breaks = Map::new();
    for mode in BreakMode::ALL {
        let mut by_stage = Map::new();
        for &stage in protocol.stages() {
            let count = simulation
                .world
                .breaks()
                .iter()
                .filter(|e| e.mode == mode && protocol.stage_at(e.step) == Some(stage))
                .count();
            by_stage.insert(stage.name().to_owned(), json!(count));
        }
        breaks.insert(mode.name().to_owned(), Value::Object(by_stage));
    }
    let spans: Vec<Value> = protocol
        .spans()
        .iter()
        .map(|s| json!({"stage": s.stage.name(), "start": s.start, "end": s.end}))
        .collect();
    let mut map = Map::new();
    map.insert("final".to_owned(), Value::Object(last));
    map.insert("breaks".to_owned(), Value::Object(breaks));
    map.insert("stages".to_owned(), Value::Array(spans));
    map
}

/// For a history with sin φ and the axial strain: the peak sin φ during shear and the axial
/// strain at it (null before shear).
fn peak_sin_phi(history: &History) -> Option<Map<String, Value>> {
    let (sin_phi, strain) = (history.column(SIN_PHI)?, history.column(AXIAL_STRAIN)?);
    let peak = (0..history.rows().len())
        .filter(|&k| history.stage(k) == Some(Stage::Shear))
        .max_by(|&a, &b| sin_phi[a].total_cmp(&sin_phi[b]));
    let mut map = Map::new();
    map.insert("peak_sin_phi".to_owned(), json!(peak.map(|k| sin_phi[k])));
    map.insert(
        "axial_strain_at_peak".to_owned(),
        json!(peak.map(|k| strain[k])),
    );
    Some(map)
}

/// Writes a summary as pretty-printed JSON with a final newline.
pub fn write(out: &mut impl Write, summary: &Value) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut *out, summary).map_err(io::Error::other)?;
    writeln!(out)
}
