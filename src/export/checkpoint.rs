//! Checkpoints: the whole state of a [`Simulation`] — its World, the World's last estimate of
//! its stability limit (which the World's own serde leaves out, so that a scene's fingerprint
//! is not changed by it), the state of its protocol and the run's record so far (its history
//! and the gradations at the ends of its stages) — as JSON, whose f64 values round-trip
//! exactly, so that resuming gives the same future, bit for bit, as never having stopped, and
//! the resumed run's record is the whole run's. This is the one checkpoint format (`crumble
//! run --save`, `--resume`, the state a stopped run keeps, the test states of `--state DIR`).
//! A checkpoint of an older Crumble has no record: its resumed run records from where it
//! resumes. A checkpoint names the scene it was saved from ([`SceneMark`]) and is resumed only
//! by the same scene: a resumed run keeps the checkpoint's bodies, parameters and test, so
//! another scene or other `--set` overrides would otherwise be silently ignored.

use serde::{Deserialize, Serialize};

use crate::analysis::gradation::Gradation;
use crate::protocol::{Protocol, Stage};
use crate::scene::Scene;
use crate::sim::stiffness::LimitEstimate;
use crate::sim::{World, integrity};
use crate::simulation::Simulation;

/// Which scene a saved state was made from: its name and its [`fingerprint`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneMark {
    /// The scene's name.
    pub scene: String,
    /// The scene's [`fingerprint`]; none in a file of an older Crumble, which is taken on its
    /// name alone.
    #[serde(default)]
    pub fingerprint: Option<String>,
}

impl SceneMark {
    /// The mark of `scene` as it is now.
    pub fn of(scene: &Scene) -> Self {
        Self {
            scene: scene.name.clone(),
            fingerprint: Some(fingerprint(scene)),
        }
    }

    /// Why a state with this mark is not a state of the scene marked `current`, if it is not:
    /// another scene's name, or the same name with another fingerprint.
    pub fn differs_from(&self, current: &SceneMark) -> Option<String> {
        if self.scene != current.scene {
            return Some(format!("it was saved from the scene {}", self.scene));
        }
        match (&self.fingerprint, &current.fingerprint) {
            (Some(saved), Some(now)) if saved != now => Some(format!(
                "it was saved from {} with other bodies, parameters or test (the scene changed \
                 since, or other --set overrides or --fidelity)",
                self.scene
            )),
            _ => None,
        }
    }
}

/// What a run of `scene` depends on, hashed: its world at step 0 (bodies, walls, bonds and
/// every parameter), its biaxial test and its output interval. A saved state or result of the
/// same name made from a scene edited since has another.
pub fn fingerprint(scene: &Scene) -> String {
    let made_from = (
        &scene.world,
        scene.biaxial.as_ref().map(|(spec, _)| spec),
        scene.output_every,
    );
    let text = serde_json::to_string(&made_from).expect("a scene always serialises");
    format!("{:016x}", crate::sim::snapshot::bytes_hash(text.as_bytes()))
}

/// What a checkpoint holds.
#[derive(Deserialize)]
struct Checkpoint {
    /// The scene it was saved from; none in a checkpoint of an older Crumble (or a test state
    /// of one, whose file marks it).
    #[serde(default)]
    made_from: Option<SceneMark>,
    world: World,
    /// The world's last estimate of its stability limit; none in a checkpoint of an older
    /// Crumble, whose resumed run estimates afresh.
    #[serde(default)]
    stability_limit: LimitEstimate,
    protocol: Protocol,
    /// The run's record; none in a checkpoint of an older Crumble.
    #[serde(default)]
    record: Option<Record>,
}

/// [`Checkpoint`] by reference, for saving without a copy.
#[derive(Serialize)]
struct CheckpointRef<'a> {
    made_from: SceneMark,
    world: &'a World,
    stability_limit: &'a LimitEstimate,
    protocol: &'a Protocol,
    record: RecordRef<'a>,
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

/// The checkpoint of `simulation`, a run of `scene`, with its record so far, as JSON text.
pub fn save(scene: &Scene, simulation: &Simulation) -> String {
    serde_json::to_string(&CheckpointRef {
        made_from: SceneMark::of(scene),
        world: &simulation.world,
        stability_limit: simulation.world.limit_estimate(),
        protocol: &simulation.protocol,
        record: RecordRef {
            rows: simulation.history.rows(),
            stages: simulation.history.stages(),
            stage_gradations: &simulation.stage_gradations,
        },
    })
    .expect("a simulation always serialises")
}

/// The simulation of `scene` resumed from a checkpoint written by [`save`], its record as it
/// was saved (from an older Crumble's, which has none: a first history row at the step it
/// resumes from); an error if the text is not a checkpoint, or is one of another scene (or of
/// this one with other parameters).
pub fn load(scene: &Scene, text: &str) -> Result<Simulation, String> {
    let Checkpoint {
        made_from,
        mut world,
        stability_limit,
        protocol,
        record,
    } = serde_json::from_str(text).map_err(|e| format!("not a Crumble checkpoint: {e}"))?;
    if let Some(why) = made_from.and_then(|mark| mark.differs_from(&SceneMark::of(scene))) {
        return Err(format!(
            "not a checkpoint of {} as given: {why}; resume it with the scene, --set \
             overrides and --fidelity it was saved with",
            scene.name
        ));
    }
    holds_together(scene, &mut world, stability_limit, &protocol)?;
    let mut simulation = Simulation::from_state(scene, world, protocol);
    if let Some(record) = record {
        simulation.history = std::mem::take(&mut simulation.history)
            .with_rows(record.rows, record.stages)
            .map_err(|e| format!("the checkpoint's history does not fit the scene's table: {e}"))?;
        simulation.stage_gradations = record.stage_gradations;
    }
    Ok(simulation)
}

/// Whether a checkpoint's world, its stability limit's estimate (taken up by the world) and
/// its protocol hold together ([`integrity::check`], [`World::resume_limit_estimate`], the
/// protocol's walls are the world's, and its biaxial test is `scene`'s: [`same_test`]); the
/// fault, if not, as a damaged checkpoint.
fn holds_together(
    scene: &Scene,
    world: &mut World,
    estimate: LimitEstimate,
    protocol: &Protocol,
) -> Result<(), String> {
    integrity::check(world)
        .and_then(|()| world.resume_limit_estimate(estimate))
        .and_then(|()| protocol.check_walls(world))
        .and_then(|()| same_test(scene, protocol))
        .map_err(|fault| format!("a damaged checkpoint: {fault}"))
}

/// Whether `protocol` runs `scene`'s biaxial test (or, like the scene, none). A checkpoint
/// saved from the scene does (its mark says so); an edited one may not, and its test was never
/// checked as the scene's `[biaxial]` table is (a negative servo speed would panic mid-step).
/// The fault names the first parameter that differs.
fn same_test(scene: &Scene, protocol: &Protocol) -> Result<(), String> {
    let saved = protocol.biaxial().map(|test| test.spec());
    let scenes = scene.biaxial.as_ref().map(|(spec, _)| spec);
    match (saved, scenes) {
        (None, None) => Ok(()),
        (Some(_), None) => Err(format!(
            "it holds a biaxial test, and the scene {} has none",
            scene.name
        )),
        (None, Some(_)) => Err(format!(
            "it holds no biaxial test, and the scene {} has one",
            scene.name
        )),
        (Some(saved), Some(scenes)) if saved == scenes => Ok(()),
        (Some(saved), Some(scenes)) => {
            let as_table = |spec| serde_json::to_value(spec).unwrap_or_default();
            let (saved, scenes) = (as_table(saved), as_table(scenes));
            let differs = scenes.as_object().and_then(|table| {
                table
                    .iter()
                    .find(|&(key, value)| saved.get(key) != Some(value))
            });
            Err(match differs {
                Some((key, value)) => format!(
                    "its biaxial test's {key} is {}, the scene's {value}",
                    saved
                        .get(key)
                        .map_or_else(|| "missing".to_owned(), ToString::to_string)
                ),
                None => "its biaxial test is not the scene's".to_owned(),
            })
        }
    }
}
