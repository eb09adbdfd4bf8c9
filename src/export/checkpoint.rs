//! Checkpoints: the whole state of a [`Simulation`] — its World and the state of its protocol —
//! as JSON, whose f64 values round-trip exactly, so that resuming gives the same future, bit
//! for bit, as never having stopped. The history is not saved: a resumed run records from where
//! it resumes. This is the one checkpoint format (`crumble run --save`, `--resume`).

use serde::{Deserialize, Serialize};

use crate::protocol::Protocol;
use crate::scene::Scene;
use crate::sim::World;
use crate::simulation::Simulation;

/// What a checkpoint holds.
#[derive(Deserialize)]
struct Checkpoint {
    world: World,
    protocol: Protocol,
}

/// [`Checkpoint`] by reference, for saving without a copy.
#[derive(Serialize)]
struct CheckpointRef<'a> {
    world: &'a World,
    protocol: &'a Protocol,
}

/// The checkpoint of `simulation`, as JSON text.
pub fn save(simulation: &Simulation) -> String {
    serde_json::to_string(&CheckpointRef {
        world: &simulation.world,
        protocol: &simulation.protocol,
    })
    .expect("a simulation always serialises")
}

/// The simulation of `scene` resumed from a checkpoint written by [`save`], with a first
/// history row at the step it resumes from.
pub fn load(scene: &Scene, text: &str) -> Result<Simulation, serde_json::Error> {
    let Checkpoint { world, protocol } = serde_json::from_str(text)?;
    Ok(Simulation::from_state(scene, world, protocol))
}
