//! Runs of whole tests for the reports (`compare-paper`, the studies, `calibrate`'s whole test):
//! each scene run to the end of its protocol on its own thread, kept as a [`Test`] to be read;
//! with a `--state` folder each keeps its state there to go on from, after Ctrl-C or a stopped
//! process.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::interrupt;
use crate::analysis::History;
use crate::analysis::biaxial::AXIAL_STRAIN;
use crate::analysis::gradation::Gradation;
use crate::analysis::record::{BONDS_TOTAL, broken_name};
use crate::analysis::stress::contact_records;
use crate::analysis::wedging::wedged;
use crate::export::checkpoint::{self, SceneMark};
use crate::protocol::Stage;
use crate::scene::Scene;
use crate::sim::{BondStrength, BondStresses, BreakMode, Utilisation, World};
use crate::simulation::Simulation;

/// The contacts between particles counted two ways, at one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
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

/// Runs every scene to the end of its test, each on its own thread, keeping each test's state
/// in the folder `state` if one is given ([`run_kept`]); each test or its run's error, in
/// order.
pub fn run_each(scenes: &[Scene], state: Option<&Path>) -> Vec<Result<Test, String>> {
    each_on_its_thread(
        scenes
            .iter()
            .map(|scene| move || run_kept(scene, u64::MAX, state))
            .collect(),
    )
}

/// Runs every job on a thread of its own; their results in order (a job that panicked is an
/// error saying so).
pub fn each_on_its_thread<T: Send>(
    jobs: Vec<impl FnOnce() -> Result<T, String> + Send>,
) -> Vec<Result<T, String>> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = jobs.into_iter().map(|job| scope.spawn(job)).collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a run panicked".to_owned()))
            })
            .collect()
    })
}

/// Steps between two writes of a test's state kept in a `--state` folder (a few minutes of
/// `paper-b` on this machine; a write takes well under a second). Ctrl-C writes it at once.
pub const SAVE_EVERY: u64 = 100_000;

/// The file in the `--state` folder `folder` that keeps the state of the test of `scene`: named
/// after the scene (with what a file name should not hold written as `_`) and its
/// [`fingerprint`](checkpoint::fingerprint), so that the tests of a batch, which differ in
/// their scenes, have files of their own, and a test of a scene changed since starts afresh.
fn state_file(folder: &Path, scene: &Scene) -> PathBuf {
    let name: String = scene
        .name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    folder.join(format!(
        "test-{name}-{}.json",
        checkpoint::fingerprint(scene)
    ))
}

/// [`run_to_end_with`], keeping the test's state in the folder `state` if one is given
/// ([`state_file`], written every [`SAVE_EVERY`] steps and when Ctrl-C stops the test).
pub fn run_kept(scene: &Scene, max_steps: u64, state: Option<&Path>) -> Result<Test, String> {
    let path = state.map(|folder| state_file(folder, scene));
    let resume = path.as_deref().map(|path| Resume {
        path,
        every: SAVE_EVERY,
    });
    run_to_end_with(scene, max_steps, resume)
}

/// The flag `--state DIR` as a report's command line quotes it (nothing without a folder).
pub fn state_flag(state: Option<&Path>) -> String {
    state
        .map(|folder| format!(" --state {}", folder.display()))
        .unwrap_or_default()
}

/// Catches Ctrl-C for a command that runs tests to their end ([`interrupt::catch`]): the
/// first press stops every test after its step, keeping its state if there is a folder
/// `state` to keep it in.
pub fn stop_tests_on_ctrl_c(state: Option<&Path>) {
    interrupt::catch(match state {
        Some(folder) => format!(
            "the tests stop after this step, keeping their states in {}",
            folder.display()
        ),
        None => "the tests stop after this step".to_owned(),
    });
}

/// What a command whose tests Ctrl-C stopped ([`stop_tests_on_ctrl_c`]) says in place of
/// writing its report (`None` if Ctrl-C was not pressed): where the tests' states are kept and
/// that the same command goes on from them, or, without a `--state` folder, that the work is
/// lost and how to keep it next time; then a line for each of `tests` (its label in the
/// command's words, and its result): finished, or where it stopped.
pub fn stopped_by_ctrl_c<'a>(
    state: Option<&Path>,
    tests: impl IntoIterator<Item = (String, &'a Result<Test, String>)>,
) -> Option<String> {
    if !interrupt::pressed() {
        return None;
    }
    let signals = interrupt::SIGNALS;
    let headline = match state {
        Some(folder) => format!(
            "interrupted ({signals}) before the report was written; each test's state is kept \
             in {}: the same command run again goes on from there",
            folder.display()
        ),
        None => format!(
            "interrupted ({signals}) before the report was written, and the tests' work is \
             lost: with --state DIR each test keeps its state in DIR, and the same command run \
             again goes on from there"
        ),
    };
    let lines = tests.into_iter().map(|(label, result)| match result {
        Ok(_) => format!("\n- {label}: finished"),
        Err(why) => format!("\n- {label}: {why}"),
    });
    Some(std::iter::once(headline).chain(lines).collect())
}

/// Where a long test keeps its state, so that a run stopped with its process resumes where it
/// was: the file, and how often (in steps) it is written (each write is reported on stderr,
/// the progress of a run that may take hours).
#[derive(Clone, Copy, Debug)]
pub struct Resume<'a> {
    /// The state file: read at the start if it is there, written every `every` steps and at
    /// the end (a finished test's file gives its result at once).
    pub path: &'a Path,
    /// Steps between two writes (≥ 1).
    pub every: u64,
}

/// The state of a test under way, as a [`Resume`] file holds it.
#[derive(Serialize, Deserialize)]
struct TestState {
    /// The scene it is a state of, checked on resuming.
    #[serde(flatten)]
    made_from: SceneMark,
    /// The run's checkpoint, with its record ([`checkpoint::save`]).
    run: String,
    pairs_at_shear_start: Option<Pairs>,
    failures: Vec<Failure>,
}

/// A test under way: the simulation, and what the [`Test`] collects as it goes.
struct TestRun {
    simulation: Simulation,
    pairs_at_shear_start: Option<Pairs>,
    failures: Vec<Failure>,
}

impl TestState {
    /// Writes the state of `run`, the test of `scene`, to `path`, through a temporary file
    /// renamed over it (a process stopped while writing leaves the last whole state).
    fn save(path: &Path, scene: &Scene, run: &TestRun) -> Result<(), String> {
        let state = Self {
            made_from: SceneMark::of(scene),
            run: checkpoint::save(scene, &run.simulation),
            pairs_at_shear_start: run.pairs_at_shear_start,
            failures: run.failures.clone(),
        };
        let text = serde_json::to_string(&state).expect("a test state always serialises");
        let temporary = path.with_extension("partial");
        std::fs::write(&temporary, text)
            .and_then(|()| std::fs::rename(&temporary, path))
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The test of `scene` as the file at `path` left it, if there is one.
    fn load(path: &Path, scene: &Scene) -> Result<Option<TestRun>, String> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        let bad = |e: String| {
            format!(
                "{}: not a test state of {}: {e}",
                path.display(),
                scene.name
            )
        };
        let state: Self = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        if let Some(why) = state.made_from.differs_from(&SceneMark::of(scene)) {
            return Err(bad(why));
        }
        Ok(Some(TestRun {
            simulation: checkpoint::load(scene, &state.run).map_err(bad)?,
            pairs_at_shear_start: state.pairs_at_shear_start,
            failures: state.failures,
        }))
    }
}

/// Runs a scene until its protocol's test is over; an error if the test is not over after
/// `max_steps` steps (a sample whose compaction never ends), naming the stage it was in and
/// why that stage has not ended ([`crate::protocol::StageStall`]). With
/// `resume`, the run starts from the state its file holds, if any, and keeps it there.
pub fn run_to_end_with(
    scene: &Scene,
    max_steps: u64,
    resume: Option<Resume<'_>>,
) -> Result<Test, String> {
    let saved = match resume {
        Some(resume) => TestState::load(resume.path, scene)?,
        None => None,
    };
    let mut run = saved.unwrap_or_else(|| TestRun {
        simulation: Simulation::new(scene),
        pairs_at_shear_start: None,
        failures: Vec::new(),
    });
    if !run.simulation.protocol.ends_by_itself() {
        return Err(format!(
            "{}: the scene has no test that ends by itself (a [biaxial] table)",
            scene.name
        ));
    }
    let save = |run: &TestRun| match resume {
        Some(resume) => TestState::save(resume.path, scene, run),
        None => Ok(()),
    };
    while !run.simulation.finished() {
        if interrupt::pressed() {
            save(&run)?;
            let kept = resume.map_or(String::new(), |r| {
                format!(", its state kept in {}", r.path.display())
            });
            return Err(format!(
                "{}: stopped by {} at step {}{kept}",
                scene.name,
                interrupt::SIGNALS,
                run.simulation.world.step_count()
            ));
        }
        let simulation = &mut run.simulation;
        if simulation.world.step_count() >= max_steps {
            let why = match simulation.protocol.stall(&simulation.world) {
                Some(stall) => format!(": {stall}"),
                None => String::new(),
            };
            return Err(format!(
                "{}: the test was not over after {max_steps} steps (stage: {}){why}",
                scene.name,
                simulation.stage().map_or("none", |s| s.name())
            ));
        }
        let recorded = simulation
            .advance()
            .map_err(|e| format!("{}: {e}", scene.name))?;
        let world = &simulation.world;
        for event in &world.breaks()[run.failures.len()..] {
            run.failures.push(Failure {
                stage: simulation.stage(),
                mode: event.mode,
                stresses: event.stresses,
                utilisation: world.bonds()[event.bond].utilisation(&event.stresses),
                wedged: wedged(world, event.bond),
            });
        }
        // At the step of the history's first row in shear, so that the two counts agree.
        if recorded
            && run.pairs_at_shear_start.is_none()
            && simulation.stage() == Some(Stage::Shear)
        {
            run.pairs_at_shear_start = Some(Pairs::of(world));
        }
        if resume.is_some_and(|r| world.step_count().is_multiple_of(r.every.max(1))) {
            eprintln!(
                "{}: step {}, {}; state written",
                scene.name,
                world.step_count(),
                simulation.stage().map_or("no stage", |s| s.name())
            );
            save(&run)?;
        }
    }
    save(&run)?;
    let TestRun {
        simulation,
        pairs_at_shear_start,
        failures,
    } = run;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A test stopped part-way (at a step cap) with a state file and run again from that file
    /// ends as the test run in one go: the same history bit for bit, the same failures, the
    /// same contacts at the start of shear (counted after the resumption) and gradations. The
    /// sample: `paper-b-small` with 30 grains and shear cut to ε_a = 0.2 %; it is stopped
    /// before shear. A state is refused for the scene edited since, and for another scene.
    #[test]
    fn a_test_resumed_from_its_state_file_ends_as_the_test_run_in_one_go() {
        let set = [
            "generate[0].count=30".to_owned(),
            "biaxial.max_axial_strain=0.002".to_owned(),
        ];
        let scene = super::super::run::load_with_overrides("paper-b-small", &set).unwrap();
        let whole = run_to_end_with(&scene, u64::MAX, None).unwrap();
        let dir = std::env::temp_dir().join(format!("crumble-resume-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("state.json");
        let _ = std::fs::remove_file(&path);
        let resume = Resume {
            path: &path,
            every: 1_000,
        };
        // Half-way to the first row in shear, on a multiple of the writing interval.
        let steps = whole.history.column(crate::analysis::record::STEP).unwrap();
        let first_shear = (0..steps.len())
            .find(|&k| whole.history.stage(k) == Some(Stage::Shear))
            .map(|k| steps[k] as u64)
            .expect("the test reached shear");
        let cut = first_shear / 2 / 1_000 * 1_000;
        let stopped = run_to_end_with(&scene, cut, Some(resume));
        assert!(stopped.is_err(), "the test ended before step {cut}");
        let at_cut = TestState::load(&path, &scene).unwrap().unwrap();
        assert_eq!(at_cut.simulation.world.step_count(), cut);
        assert!(at_cut.pairs_at_shear_start.is_none(), "stopped in shear");
        let resumed = run_to_end_with(&scene, u64::MAX, Some(resume)).unwrap();
        assert!(whole.pairs_at_shear_start.is_some());
        assert_eq!(resumed.pairs_at_shear_start, whole.pairs_at_shear_start);
        assert_eq!(resumed.history, whole.history);
        assert_eq!(resumed.gradations, whole.gradations);
        assert_eq!(
            format!("{:?}", resumed.failures),
            format!("{:?}", whole.failures)
        );
        // The state of a finished test gives its result at once.
        let again = run_to_end_with(&scene, 0, Some(resume)).unwrap();
        assert_eq!(again.history, whole.history);
        // The same scene edited since is refused.
        let edited = super::super::run::load_with_overrides(
            "paper-b-small",
            &[
                set[0].clone(),
                set[1].clone(),
                "bonds.cohesion=70e6".to_owned(),
            ],
        )
        .unwrap();
        let Err(refused) = run_to_end_with(&edited, u64::MAX, Some(resume)) else {
            panic!("the state of the scene before an edit was taken");
        };
        assert!(refused.contains("changed"), "{refused}");
        // Another scene's state is refused, naming it.
        let other = super::super::run::load_with_overrides("paper-b-small", &set[..1]).unwrap();
        let mut renamed = other;
        renamed.name = "another".to_owned();
        let Err(refused) = run_to_end_with(&renamed, u64::MAX, Some(resume)) else {
            panic!("another scene's state was taken");
        };
        assert!(refused.contains("another"), "{refused}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
