//! [`Simulation`]: a World, the [`Protocol`] driving it and the History of its measurements —
//! what the command line runs and the viewer shows.

use crate::analysis::gradation::Gradation;
use crate::analysis::stress::ContactRecord;
use crate::analysis::{History, record};
use crate::protocol::{Protocol, Stage, StageStall};
use crate::scene::Scene;
use crate::sim::{Phase, PhaseObserver, StepError, World};
use serde::{Deserialize, Serialize};

/// Why a run cannot go on; the simulation keeps the state it had before.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A step failed: the stability guard refused it.
    #[error(transparent)]
    Step(#[from] StepError),
    /// A stage of the protocol's test has lasted its time limit without ending.
    #[error(transparent)]
    Stalled(#[from] Box<StageStall>),
}

/// The particles' gradation at one moment of a run.
#[derive(Clone, Debug)]
pub struct GradationState {
    /// What the moment is: "base particles", "end of compaction", …, or the caller's label
    /// for now.
    pub label: String,
    /// The step.
    pub step: u64,
    /// The gradation then.
    pub gradation: Gradation,
}

/// A running scene. It serializes whole (a browser hands it to its simulation worker as
/// bytes); the history's columns are not written but follow from the protocol and the world,
/// as in [`Simulation::from_state`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "SimulationData", from = "SimulationData")]
pub struct Simulation {
    /// The world.
    pub world: World,
    /// The protocol driving the walls and its state.
    pub protocol: Protocol,
    /// One row per output step, with the columns of the protocol's table.
    pub history: History,
    /// The particles' gradation at the end of each stage the run went through (since it
    /// started or resumed): the stage, the step it ended at and the gradation then.
    pub stage_gradations: Vec<(Stage, u64, Gradation)>,
    output_every: u64,
    until_all_bonds_broken: bool,
}

impl Simulation {
    /// The scene's world at step 0, its protocol started, and the history's first row.
    pub fn new(scene: &Scene) -> Self {
        let mut world = scene.world.clone();
        let protocol = Protocol::start(scene.biaxial.clone(), &mut world);
        Self::from_state(scene, world, protocol)
    }

    /// A simulation of `scene` from this world and protocol state (e.g. a checkpoint's, see
    /// `export::checkpoint`), with its first history row measured now.
    pub fn from_state(scene: &Scene, world: World, protocol: Protocol) -> Self {
        let history = History::new(record::columns(&protocol, &world));
        let mut simulation = Self {
            world,
            protocol,
            history,
            stage_gradations: Vec::new(),
            output_every: scene.output_every,
            until_all_bonds_broken: scene.until_all_bonds_broken,
        };
        simulation.record();
        simulation
    }

    /// Records a history row every `steps` steps from now on (at least 1).
    pub fn set_output_every(&mut self, steps: u64) {
        self.output_every = steps.max(1);
    }

    /// Whether the run has reached its own end: the protocol's test is over, or (if the scene
    /// asks) every bond has broken.
    pub fn finished(&self) -> bool {
        let all_broken =
            self.until_all_bonds_broken && self.world.bonds().iter().all(|b| !b.is_intact());
        self.protocol.finished() || all_broken
    }

    /// The gradations of the run: of the base particles (step 0, the reference of the breakage
    /// indices), at the end of each stage it went through, and now, labelled `now` (left out
    /// when a stage ended at this step).
    pub fn gradation_states(&self, now: &str) -> Vec<GradationState> {
        let world = &self.world;
        let mut states = vec![GradationState {
            label: "base particles".to_owned(),
            step: 0,
            gradation: Gradation::of_base_particles(world.bodies()),
        }];
        for (stage, step, gradation) in &self.stage_gradations {
            states.push(GradationState {
                label: format!("end of {}", stage.name()),
                step: *step,
                gradation: gradation.clone(),
            });
        }
        if self.stage_gradations.last().map(|s| s.1) != Some(world.step_count()) {
            states.push(GradationState {
                label: now.to_owned(),
                step: world.step_count(),
                gradation: Gradation::of(&world.clusters(), world.bodies()),
            });
        }
        states
    }

    /// The protocol's current stage, for a protocol with stages.
    pub fn stage(&self) -> Option<Stage> {
        self.protocol.stage()
    }

    /// Advances one step: the protocol sets the walls, the world steps, and a history row is
    /// added at every output interval. Returns whether a row was added. When the test has just
    /// finished, the final row is added and no step is taken.
    pub fn advance(&mut self) -> Result<bool, RunError> {
        self.advance_observed(&mut ())
    }

    /// [`Simulation::advance`], telling `observer` as each [`Phase`] ends: the protocol, the
    /// phases of the world's step, and the analysis of a history row.
    pub fn advance_observed(
        &mut self,
        observer: &mut impl PhaseObserver,
    ) -> Result<bool, RunError> {
        let stage = self.stage();
        self.protocol.update(&mut self.world)?;
        if let Some(ended) = stage.filter(|&s| Some(s) != self.stage()) {
            let gradation = Gradation::of(&self.world.clusters(), self.world.bodies());
            self.stage_gradations
                .push((ended, self.world.step_count(), gradation));
        }
        if self.finished() {
            self.record();
            return Ok(true);
        }
        observer.phase_done(Phase::Protocol);
        self.world.step_observed(observer)?;
        let due = self.world.step_count().is_multiple_of(self.output_every) || self.finished();
        if due {
            self.record();
        }
        observer.phase_done(Phase::Analysis);
        Ok(due)
    }

    /// Adds a history row measured now; returns the contact records it used (for a dump).
    pub fn record(&mut self) -> Vec<ContactRecord> {
        let (row, records) = record::measure(&self.protocol, &self.world);
        self.history.push(row, self.stage());
        records
    }

    /// The stage name of step `step`, for outputs (`none` without stages).
    pub fn stage_name_at(&self, step: u64) -> &'static str {
        self.protocol.stage_at(step).map_or("none", Stage::name)
    }
}

/// A [`Simulation`] as serialized data: its history as rows and their stages.
#[derive(Serialize, Deserialize)]
struct SimulationData {
    world: World,
    protocol: Protocol,
    rows: Vec<Vec<f64>>,
    stages: Vec<Option<Stage>>,
    stage_gradations: Vec<(Stage, u64, Gradation)>,
    output_every: u64,
    until_all_bonds_broken: bool,
}

impl From<Simulation> for SimulationData {
    fn from(simulation: Simulation) -> Self {
        let history = &simulation.history;
        let stages = (0..history.rows().len())
            .map(|i| history.stage(i))
            .collect();
        Self {
            rows: history.rows().to_vec(),
            stages,
            world: simulation.world,
            protocol: simulation.protocol,
            stage_gradations: simulation.stage_gradations,
            output_every: simulation.output_every,
            until_all_bonds_broken: simulation.until_all_bonds_broken,
        }
    }
}

impl From<SimulationData> for Simulation {
    fn from(data: SimulationData) -> Self {
        let mut history = History::new(record::columns(&data.protocol, &data.world));
        for (row, stage) in data.rows.into_iter().zip(data.stages) {
            history.push(row, stage);
        }
        Self {
            world: data.world,
            protocol: data.protocol,
            history,
            stage_gradations: data.stage_gradations,
            output_every: data.output_every,
            until_all_bonds_broken: data.until_all_bonds_broken,
        }
    }
}
