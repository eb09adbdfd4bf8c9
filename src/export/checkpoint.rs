//! Checkpoints: the whole state of a [`Simulation`] — its World and the state of its protocol —
//! as JSON, whose f64 values round-trip exactly, so that resuming gives the same future, bit
//! for bit, as never having stopped. This is the one checkpoint format (`crumble run --save`,
//! `--resume`). Its history is not saved: a resumed run records from where it resumes. The
//! checkpoint of a run ([`save_run`], [`load_run`]: a long test that must outlive its
//! process, `crumble calibrate --state`) adds the run's record so far — its history and the
//! gradations at the ends of its stages — so that the resumed run's record is the whole run's.

use serde::{Deserialize, Serialize};

use crate::analysis::gradation::Gradation;
use crate::protocol::{Protocol, Stage};
use crate::scene::Scene;
use crate::sim::World;
use crate::simulation::Simulation;

/// What a checkpoint holds.
#[derive(Deserialize)]
struct Checkpoint {
    world: World,
    protocol: Protocol,
    /// The run's record, in the checkpoint of a run.
    #[serde(default)]
    record: Option<Record>,
}

/// [`Checkpoint`] by reference, for saving without a copy.
#[derive(Serialize)]
struct CheckpointRef<'a> {
    world: &'a World,
    protocol: &'a Protocol,
    #[serde(skip_serializing_if = "Option::is_none")]
    record: Option<RecordRef<'a>>,
}

/// A run's record so far: its history's rows and their stages, and the gradations at the ends
/// of its stages.
#[derive(Deserialize)]
struct Record {
    rows: Vec<Vec<f64>>,
    stages: Vec<Option<Stage>>,
    stage_gradations: Vec<(Stage, u64, Gradation)>,
}

/// [`Record`] by reference.
#[derive(Serialize)]
struct RecordRef<'a> {
    rows: &'a [Vec<f64>],
    stages: &'a [Option<Stage>],
    stage_gradations: &'a [(Stage, u64, Gradation)],
}

/// The checkpoint of `simulation`, as JSON text.
pub fn save(simulation: &Simulation) -> String {
    serde_json::to_string(&CheckpointRef {
        world: &simulation.world,
        protocol: &simulation.protocol,
        record: None,
    })
    .expect("a simulation always serialises")
}

/// The checkpoint of `simulation` with its record so far (its history and stage gradations).
pub fn save_run(simulation: &Simulation) -> String {
    serde_json::to_string(&CheckpointRef {
        world: &simulation.world,
        protocol: &simulation.protocol,
        record: Some(RecordRef {
            rows: simulation.history.rows(),
            stages: simulation.history.stages(),
            stage_gradations: &simulation.stage_gradations,
        }),
    })
    .expect("a simulation always serialises")
}

/// The run of `scene` resumed from a checkpoint written by [`save_run`], its record as it was
/// saved; an error if the text is not such a checkpoint of this scene's table.
pub fn load_run(scene: &Scene, text: &str) -> Result<Simulation, String> {
    let Checkpoint {
        world,
        protocol,
        record,
    } = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let record = record.ok_or("a checkpoint without the run's record (not written by save_run)")?;
    let mut simulation = Simulation::from_state(scene, world, protocol);
    simulation.history = std::mem::take(&mut simulation.history)
        .with_rows(record.rows, record.stages)
        .map_err(|e| format!("the checkpoint's history does not fit the scene's table: {e}"))?;
    simulation.stage_gradations = record.stage_gradations;
    Ok(simulation)
}

/// The simulation of `scene` resumed from a checkpoint written by [`save`], with a first
/// history row at the step it resumes from.
pub fn load(scene: &Scene, text: &str) -> Result<Simulation, serde_json::Error> {
    let Checkpoint {
        world, protocol, ..
    } = serde_json::from_str(text)?;
    Ok(Simulation::from_state(scene, world, protocol))
}
