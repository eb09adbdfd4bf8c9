//! Runs of whole tests for the reports (`compare-paper`, `strength-study`): each scene run to
//! the end of its protocol on its own thread, kept as a [`Test`] to be read.

use crate::analysis::History;
use crate::analysis::biaxial::AXIAL_STRAIN;
use crate::analysis::gradation::Gradation;
use crate::analysis::record::{BONDS_TOTAL, broken_name};
use crate::analysis::stress::contact_records;
use crate::analysis::wedging::wedged;
use crate::protocol::Stage;
use crate::scene::Scene;
use crate::sim::{BondStrength, BondStresses, BreakMode, Utilisation, World};
use crate::simulation::Simulation;

/// The contacts between particles counted two ways, at one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pairs {
    /// Particles (clusters of bonded sub-particles).
    pub particles: usize,
    /// Contacts between bodies of different particles.
    pub contacts: usize,
    /// Pairs of particles that touch (at one contact or more).
    pub pairs: usize,
}

impl Pairs {
    /// The contacts between the particles of `world` now.
    pub fn of(world: &World) -> Self {
        let mut pairs: Vec<(i64, i64)> = contact_records(world)
            .iter()
            .filter(|r| !r.is_wall())
            .map(|r| (r.particle_i, r.particle_j))
            .collect();
        let contacts = pairs.len();
        pairs.sort_unstable();
        pairs.dedup();
        Self {
            particles: world.clusters().count(),
            contacts,
            pairs: pairs.len(),
        }
    }

    /// Z counting one contact per pair of touching particles, 2·N_pairs/N_p.
    pub fn z_of_pairs(&self) -> f64 {
        2.0 * self.pairs as f64 / self.particles.max(1) as f64
    }

    /// Contacts per pair of touching particles, N_c/N_pairs.
    pub fn contacts_per_pair(&self) -> f64 {
        self.contacts as f64 / self.pairs.max(1) as f64
    }
}

/// A bond failure of a finished test.
#[derive(Clone, Copy, Debug)]
pub struct Failure {
    /// The stage it happened in.
    pub stage: Option<Stage>,
    /// Its mode.
    pub mode: BreakMode,
    /// The bond's section stresses when it failed.
    pub stresses: BondStresses,
    /// Those stresses over the bond's strength, for every mode.
    pub utilisation: Utilisation,
    /// Whether a neighbour pressed on one of the bonded pieces at a cut end when it failed
    /// ([`wedged`]).
    pub wedged: bool,
}

/// One finished test: its scene's name and bond strength, its history, and the contacts
/// between particles when shear began.
pub struct Test {
    /// The scene's name.
    pub name: String,
    /// The bond strength of the scene (its `[bonds]`).
    pub strength: BondStrength,
    /// Its history, one row per output step.
    pub history: History,
    /// The contacts between particles at the history's first row in shear, if it was reached.
    pub pairs_at_shear_start: Option<Pairs>,
    /// The particles' gradation of the base particles, at the end of each stage and at the
    /// end of the run, each with what it is of (`base particles`, `end of confinement`, …).
    pub gradations: Vec<(String, Gradation)>,
    /// Every bond failure, in order.
    pub failures: Vec<Failure>,
}

impl Test {
    /// Column `name` over the shear stage, paired with the axial strain.
    pub fn shear_series(&self, name: &str) -> Vec<(f64, f64)> {
        let strain = self.history.column(AXIAL_STRAIN).unwrap_or_default();
        let values = self.history.column(name).unwrap_or_default();
        (0..strain.len().min(values.len()))
            .filter(|&k| self.history.stage(k) == Some(Stage::Shear))
            .map(|k| (strain[k], values[k]))
            .collect()
    }

    /// Column `name` on the last row of a stage.
    pub fn at_end_of(&self, stage: Stage, name: &str) -> Option<f64> {
        let values = self.history.column(name)?;
        (0..values.len())
            .rev()
            .find(|&k| self.history.stage(k) == Some(stage))
            .map(|k| values[k])
    }

    /// The largest value of column `name` over the rows of the given stages (0 without any).
    pub fn largest_in(&self, stages: &[Stage], name: &str) -> f64 {
        let values = self.history.column(name).unwrap_or_default();
        (0..values.len())
            .filter(|&k| self.history.stage(k).is_some_and(|s| stages.contains(&s)))
            .map(|k| values[k])
            .fold(0.0, f64::max)
    }

    /// Broken bonds by mode at the end of `stage`, in the order of [`BreakMode::ALL`] (zeros
    /// before any row of it).
    pub fn broken_at_end_of(&self, stage: Stage) -> [f64; 3] {
        BreakMode::ALL.map(|mode| self.at_end_of(stage, &broken_name(mode)).unwrap_or(0.0))
    }

    /// The number of bonds (intact and broken) of the sample.
    pub fn bonds(&self) -> f64 {
        self.history
            .column(BONDS_TOTAL)
            .and_then(|c| c.first().copied())
            .unwrap_or(0.0)
    }
}

/// Runs every scene to the end of its test, each on its own thread; the tests in order.
pub fn run_all(scenes: &[Scene]) -> Result<Vec<Test>, String> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|scene| scope.spawn(move || run_to_end(scene)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a run panicked".to_owned()))
            })
            .collect()
    })
}

/// Runs a scene until its protocol's test is over.
pub fn run_to_end(scene: &Scene) -> Result<Test, String> {
    run_to_end_with(scene, u64::MAX, |_| {})
}

/// Runs a scene until its protocol's test is over, handing `at_shear_start` the simulation at
/// the history's first row in shear; an error if the test is not over after `max_steps` steps
/// (a sample whose compaction never ends), naming the stage it was in.
pub fn run_to_end_with(
    scene: &Scene,
    max_steps: u64,
    mut at_shear_start: impl FnMut(&Simulation),
) -> Result<Test, String> {
    let mut simulation = Simulation::new(scene);
    if !simulation.protocol.ends_by_itself() {
        return Err(format!(
            "{}: the scene has no test that ends by itself (a [biaxial] table)",
            scene.name
        ));
    }
    let mut pairs_at_shear_start = None;
    let mut failures = Vec::new();
    while !simulation.finished() {
        if simulation.world.step_count() >= max_steps {
            return Err(format!(
                "{}: the test was not over after {max_steps} steps (stage: {})",
                scene.name,
                simulation.stage().map_or("none", |s| s.name())
            ));
        }
        let recorded = simulation
            .advance()
            .map_err(|e| format!("{}: {e}", scene.name))?;
        let world = &simulation.world;
        for event in &world.breaks()[failures.len()..] {
            failures.push(Failure {
                stage: simulation.stage(),
                mode: event.mode,
                stresses: event.stresses,
                utilisation: world.bonds()[event.bond].utilisation(&event.stresses),
                wedged: wedged(world, event.bond),
            });
        }
        // At the step of the history's first row in shear, so that the two counts agree.
        if recorded && pairs_at_shear_start.is_none() && simulation.stage() == Some(Stage::Shear) {
            pairs_at_shear_start = Some(Pairs::of(&simulation.world));
            at_shear_start(&simulation);
        }
    }
    let gradations = simulation
        .gradation_states("end of run")
        .into_iter()
        .map(|state| (state.label, state.gradation))
        .collect();
    Ok(Test {
        name: scene.name.clone(),
        strength: scene.spec.bonds.strength(),
        history: simulation.history,
        pairs_at_shear_start,
        gradations,
        failures,
    })
}
