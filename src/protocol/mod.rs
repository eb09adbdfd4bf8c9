//! Protocols: what drives a run's walls and decides when its test is over, as one
//! [`Protocol`] enum dispatched here (`docs/ARCHITECTURE.md`, "Where to add a protocol").
//!
//! - [`Protocol::Free`]: no test; the walls keep the controls the scene gave them.
//! - [`Protocol::Biaxial`]: the paper's biaxial test ([`biaxial`]); [`stall`] says why one of
//!   its stages has not ended.

pub mod biaxial;
pub mod stall;

pub use biaxial::{Biaxial, BiaxialSpec, BoxWalls, Stage, StageSpan};
pub use stall::{HotBody, StageStall};

use serde::{Deserialize, Serialize};

use crate::sim::World;

/// The protocol of a run and its state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Protocol {
    /// No test: the walls move as the scene says and the run ends at the scene's own end.
    Free,
    /// The biaxial test.
    Biaxial(Biaxial),
}

impl Protocol {
    /// The protocol a scene asks for (its `[biaxial]` test with the indices of its four walls,
    /// or none), started on `world`.
    pub fn start(biaxial: Option<(BiaxialSpec, BoxWalls)>, world: &mut World) -> Self {
        match biaxial {
            Some((spec, walls)) => Self::Biaxial(Biaxial::new(world, spec, walls)),
            None => Self::Free,
        }
    }

    /// Whether the walls the protocol drives are `world`'s (a checkpoint's protocol and world
    /// come from one file, which may be damaged); the first that is not, if any.
    pub fn check_walls(&self, world: &World) -> Result<(), String> {
        let Some(test) = self.biaxial() else {
            return Ok(());
        };
        let walls = test.walls();
        let count = world.walls().len();
        [
            ("bottom", walls.bottom),
            ("top", walls.top),
            ("left", walls.left),
            ("right", walls.right),
        ]
        .into_iter()
        .find(|&(_, index)| index >= count)
        .map_or(Ok(()), |(side, index)| {
            Err(format!(
                "the biaxial test's {side} wall is wall {index}, but the world has {count} walls"
            ))
        })
    }

    /// Checks the protocol's criteria and sets the walls' controls for the coming step. Call
    /// before every step. An error if a stage cannot end ([`Biaxial::update`]).
    pub fn update(&mut self, world: &mut World) -> Result<(), Box<StageStall>> {
        match self {
            Self::Free => Ok(()),
            Self::Biaxial(test) => test.update(world),
        }
    }

    /// Why the current stage has not ended, for a stage that ends on measured criteria.
    pub fn stall(&self, world: &World) -> Option<StageStall> {
        self.biaxial().and_then(|test| test.stall(world))
    }

    /// Whether the protocol ends the run by itself (a run without one needs an end condition).
    pub fn ends_by_itself(&self) -> bool {
        match self {
            Self::Free => false,
            Self::Biaxial(_) => true,
        }
    }

    /// Whether the protocol's test is over.
    pub fn finished(&self) -> bool {
        self.stage() == Some(Stage::Done)
    }

    /// The current stage, for a protocol with stages.
    pub fn stage(&self) -> Option<Stage> {
        match self {
            Self::Free => None,
            Self::Biaxial(test) => Some(test.stage()),
        }
    }

    /// The stage that step `step` belonged to, for a protocol with stages.
    pub fn stage_at(&self, step: u64) -> Option<Stage> {
        match self {
            Self::Free => None,
            Self::Biaxial(test) => Some(test.stage_at(step)),
        }
    }

    /// The stages in which the protocol steps the world, in order (none without stages).
    pub fn stages(&self) -> &'static [Stage] {
        match self {
            Self::Free => &[],
            Self::Biaxial(_) => &Biaxial::STEPPED_STAGES,
        }
    }

    /// When each stage so far began and ended (none without stages).
    pub fn spans(&self) -> &[StageSpan] {
        match self {
            Self::Free => &[],
            Self::Biaxial(test) => test.spans(),
        }
    }

    /// The biaxial test, if this is one.
    pub fn biaxial(&self) -> Option<&Biaxial> {
        match self {
            Self::Free => None,
            Self::Biaxial(test) => Some(test),
        }
    }
}
