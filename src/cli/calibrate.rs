//! `crumble calibrate`: the one free parameter of the parallel bond, its patch fraction λ,
//! bisected on one number of the paper — the broken bonds at the start of shear as a share of
//! all bonds (Fig. 5 as its text reads: about 35 % in shear and 13 % in tension, so about 48 %)
//! — for each glue stiffness; then one whole test at the chosen λ, whose every other breakage
//! figure is reported as a prediction beside the paper's (docs/calibration.md).
//!
//! The share falls as λ grows (a wider glue patch has lower stresses at the same forces), so a
//! bisection on log λ between a bracket that straddles the target converges; the bracket is
//! widened by factors of 2 until it does.

use std::fmt::Write as _;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::batch::{
    Resume, SAVE_EVERY, Test, run_to_end_with, state_flag, stop_tests_on_ctrl_c, stopped_by_ctrl_c,
};
use super::interrupt;
use crate::analysis::biaxial::{AXIAL_STRAIN, SIN_PHI, VOLUMETRIC_STRAIN};
use crate::analysis::record::{BONDS_TOTAL, broken_name};
use crate::export::checkpoint::SceneMark;
use crate::protocol::Stage;
use crate::scene::{self, FieldPath, Scene, overrides};
use crate::sim::bond::BondStresses;
use crate::sim::{BreakMode, GlueStiffness, World};
use crate::simulation::Simulation;

/// The paper's broken share at the start of shear (Fig. 5: 35 % shear + 13 % tension).
pub const PAPER_SHARE_AT_SHEAR_START: f64 = 0.48;
/// The paper's tension share at the start of shear (Fig. 5).
const PAPER_TENSION_AT_SHEAR_START: f64 = 0.13;
/// The paper's shear share at the end of confinement (Fig. 5).
const PAPER_SHEAR_AT_SHEAR_START: f64 = 0.35;
/// The paper's tension share at the end of shear ("just below 40 %").
const PAPER_TENSION_AT_END: f64 = 0.40;
/// Widenings of the bracket allowed before giving up.
const MAX_WIDENINGS: usize = 4;
/// How far above the target (a share of all bonds) a trial's broken share may climb before the
/// trial stops: bonds never heal, so its share at the start of shear is above the target too,
/// and the bisection needs no more. Such a sample is also the one whose loose pieces may keep
/// compaction from ending.
const STOP_ABOVE_TARGET: f64 = 0.15;
/// Simulated time a trial may take to reach shear, in steps of the scene as given (its own
/// bond model and time step): a trial whose stiffer glue lowers dt gets proportionally more
/// steps, so that every trial is judged over the same simulated time. One that has not reached
/// shear by then counts the bonds broken so far.
const MAX_STEPS_TO_SHEAR: u64 = 150_000;
/// Steps the whole test at the chosen λ may take unless `--whole-test-steps` says otherwise.
/// The test is not run when its estimate (the trial's steps to shear plus the shear stage's
/// duration over dt) exceeds the cap.
pub const MAX_STEPS_WHOLE_TEST: u64 = 1_500_000;

/// The starting bracket of λ for a glue stiffness when `--bracket` is not given.
///
/// - `contact`: 0.005 breaks most bonds of `paper-b` before shear, 0.02 few.
/// - `modulus`: the glue's spring grows with its patch (k̄·λ·L·t), so a given share needs a
///   wider patch than with the contact glue: on `paper-b-small` the target lies between
///   0.16 and 0.32 (docs/calibration-small.md); on `paper-b` 0.32 gives 48.2 %, just over
///   it (docs/calibration.md, where `--tolerance 0.01` takes it).
pub fn default_bracket(glue: GlueStiffness) -> (f64, f64) {
    match glue {
        GlueStiffness::Contact => (0.005, 0.02),
        GlueStiffness::Modulus => (0.16, 0.32),
    }
}

/// What `calibrate` is asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The breakable biaxial scene (a file or a preset).
    pub scene: String,
    /// The share of bonds broken at the start of shear to match, in (0, 1).
    pub target: f64,
    /// The starting bracket of λ, (low, high), for every glue; `None`: each glue's
    /// [`default_bracket`].
    pub bracket: Option<(f64, f64)>,
    /// Bisection steps after the bracket straddles the target.
    pub iterations: usize,
    /// A trial whose share is within this of the target (a fraction: 0.01 is one point)
    /// ends the search at once; 0 runs every bisection.
    pub tolerance: f64,
    /// The most steps the whole test at the chosen λ may take.
    pub whole_test_steps: u64,
    /// The glue stiffnesses to calibrate, each on its own thread.
    pub glues: Vec<GlueStiffness>,
    /// The Markdown report.
    pub report: std::path::PathBuf,
    /// Where the trials and the whole test's state are kept between runs, if anywhere.
    pub state: Option<std::path::PathBuf>,
}

/// One run up to the start of shear at one λ.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Trial {
    /// The patch fraction.
    lambda: f64,
    /// Bonds of the sample.
    bonds: usize,
    /// Broken bonds by mode at the start of shear ([`BreakMode::ALL`] order).
    broken: [usize; 3],
    /// The time step the scene used, s.
    dt: f64,
    /// Steps to the start of shear, or to where the trial stopped.
    steps: u64,
    /// Where the trial stopped short of shear (the stage it was in and why), if it did.
    stopped: Option<String>,
    /// The bond-stress ratios of its intact bonds where it ended: the end of confinement,
    /// the same step as the whole test's (the runs are deterministic).
    ratios: StressRatios,
}

impl Trial {
    /// The broken share at the start of shear.
    fn share(&self) -> f64 {
        self.broken.iter().sum::<usize>() as f64 / self.bonds.max(1) as f64
    }

    /// The share, in %, of bonds broken in `mode` at the start of shear.
    fn mode_share(&self, mode: BreakMode) -> f64 {
        let k = BreakMode::ALL.iter().position(|&m| m == mode).unwrap_or(0);
        100.0 * self.broken[k] as f64 / self.bonds.max(1) as f64
    }
}

/// The calibration of one glue stiffness: every trial, the chosen λ, the whole test at it and
/// its bond-stress ratios at the end of confinement.
struct Calibration {
    glue: GlueStiffness,
    /// The starting bracket of λ.
    bracket: (f64, f64),
    trials: Vec<Trial>,
    chosen: Trial,
    /// The whole test at the chosen λ, or why it did not end.
    test: Result<Test, String>,
    ratios: StressRatios,
}

/// Runs the calibration and writes the report.
pub fn run(options: &Options) -> Result<(), String> {
    if let Some((low, high)) = options.bracket
        && !(low > 0.0 && low < high && high <= 1.0)
    {
        return Err(format!(
            "--bracket must be 0 < low < high ≤ 1 (patch fractions), got {low},{high}"
        ));
    }
    if !(options.target > 0.0 && options.target < 1.0) {
        return Err(format!(
            "--target must lie strictly between 0 and 1 (a share of all bonds), got {}",
            options.target
        ));
    }
    if !(options.tolerance >= 0.0 && options.tolerance < 1.0) {
        return Err(format!(
            "--tolerance must be at least 0 and below 1 (a share of all bonds), got {}",
            options.tolerance
        ));
    }
    if options.glues.is_empty() {
        return Err("--glue needs at least one of contact, modulus".to_owned());
    }
    crate::export::make_room_for(&options.report, "the report")?;
    let (origin, text) = scene::read(&options.scene).map_err(|e| e.to_string())?;
    let base = scene::from_toml(&origin, &text).map_err(|e| e.to_string())?;
    if base.world.bonds().is_empty() || base.biaxial.is_none() {
        return Err(format!(
            "{}: calibrate needs a breakable biaxial scene (bonds and a [biaxial] test)",
            options.scene
        ));
    }
    let (origin, text) = (origin.as_str(), text.as_str());
    let state = options.state.as_deref();
    stop_tests_on_ctrl_c(state);
    let (calibrations, bond_only) = std::thread::scope(|scope| {
        let handles: Vec<_> = options
            .glues
            .iter()
            .map(|&glue| scope.spawn(move || calibrate(origin, text, glue, options)))
            .collect();
        let bond_only = scope.spawn(move || bond_only_ratios(origin, text));
        let calibrations = handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a calibration panicked".to_owned()))
            })
            .collect::<Result<Vec<_>, String>>();
        let bond_only = bond_only
            .join()
            .unwrap_or_else(|_| Err("the bond-only run panicked".to_owned()));
        (calibrations, bond_only)
    });
    if let Some(stopped) = stopped_by_ctrl_c(state, []) {
        return Err(stopped);
    }
    let (calibrations, bond_only) = (calibrations?, bond_only?);
    let report = write_report(options, &calibrations, &bond_only);
    crate::export::write_file(&options.report, report)?;
    for c in &calibrations {
        say!(
            "{}: λ = {:.5} gives {:.1} % broken at the start of shear (target {:.1} %)",
            c.glue.name(),
            c.chosen.lambda,
            100.0 * c.chosen.share(),
            100.0 * options.target
        );
    }
    say!("wrote {}", options.report.display());
    Ok(())
}

/// The scene with the parallel bond of patch fraction `lambda` and glue `glue`, its time step
/// a fraction of the critical one (the element's springs lower it).
fn parallel_scene(
    origin: &str,
    text: &str,
    glue: GlueStiffness,
    lambda: f64,
) -> Result<Scene, String> {
    let bonds = FieldPath::key("bonds");
    let assignments = [
        (bonds.field("model"), toml::Value::from("parallel")),
        (bonds.field("patch_fraction"), toml::Value::from(lambda)),
        (
            bonds.field("glue_stiffness"),
            toml::Value::from(glue.name()),
        ),
    ];
    let text = overrides::apply(text, &assignments)?;
    scene::from_toml(&format!("{origin} λ={lambda:.5} {}", glue.name()), &text)
        .map_err(|e| e.to_string())
}

/// Bisects λ for one glue stiffness, then runs the whole test at the chosen λ.
fn calibrate(
    origin: &str,
    text: &str,
    glue: GlueStiffness,
    options: &Options,
) -> Result<Calibration, String> {
    let base_dt = scene::from_toml(origin, text)
        .map_err(|e| e.to_string())?
        .world
        .params()
        .dt;
    let limits = |scene: &Scene| TrialLimits {
        steps: (MAX_STEPS_TO_SHEAR as f64 * base_dt / scene.world.params().dt).ceil() as u64,
        share: options.target + STOP_ABOVE_TARGET,
    };
    let cache = options
        .state
        .as_deref()
        .map(|dir| TrialCache::open(dir, glue))
        .transpose()?;
    let cache = std::cell::RefCell::new(cache);
    let trial = |lambda: f64| -> Result<Trial, String> {
        let scene = parallel_scene(origin, text, glue, lambda)?;
        let limits = limits(&scene);
        let key = TrialKey {
            made_from: SceneMark::of(&scene),
            lambda,
            limits,
        };
        let cached = cache.borrow().as_ref().and_then(|c| c.get(&key));
        let trial = match cached {
            Some(trial) => trial,
            None => {
                let trial = run_to_shear(&scene, lambda, limits)?;
                if let Some(cache) = cache.borrow_mut().as_mut() {
                    cache.put(key, trial.clone())?;
                }
                trial
            }
        };
        eprintln!(
            "calibrate {}: λ = {lambda:.5}: {:.1} % broken at {}",
            glue.name(),
            100.0 * trial.share(),
            trial.stopped.as_deref().unwrap_or("the start of shear")
        );
        Ok(trial)
    };
    let bracket = options.bracket.unwrap_or(default_bracket(glue));
    let (mut trials, chosen) = bisect(
        trial,
        bracket,
        options.target,
        options.iterations,
        options.tolerance,
    )
    .map_err(|e| format!("{}: {e}", glue.name()))?;
    trials.sort_by(|a, b| a.lambda.total_cmp(&b.lambda));
    let scene = parallel_scene(origin, text, glue, chosen.lambda)?;
    let estimate = estimated_whole_test_steps(&scene, &chosen);
    let cap = options.whole_test_steps;
    let test = if estimate > cap {
        Err(format!(
            "at dt = {:.3e} s it would take about {estimate} steps, above the cap of \
             {cap} (`--whole-test-steps {estimate}` runs it; with `--state DIR` it can be \
             stopped and resumed, its state written every {SAVE_EVERY} steps)",
            chosen.dt
        ))
    } else {
        let path = options
            .state
            .as_ref()
            .map(|dir| dir.join(format!("whole-test-{}.json", glue.name())));
        let resume = path.as_deref().map(|path| Resume {
            path,
            every: SAVE_EVERY,
        });
        run_to_end_with(&scene, cap, resume)
    };
    let ratios = chosen.ratios.clone();
    Ok(Calibration {
        glue,
        bracket,
        trials,
        chosen,
        test,
        ratios,
    })
}

/// Bisects λ on log λ for the broken share `target`, from `bracket` (widened by factors of 2,
/// the bracket moving on, until it straddles the target), with `iterations` bisections, or
/// until a trial lies within `tolerance` of the target: every trial in the order run, and the
/// one closest to the target. `trial` runs one λ.
fn bisect(
    mut trial: impl FnMut(f64) -> Result<Trial, String>,
    bracket: (f64, f64),
    target: f64,
    iterations: usize,
    tolerance: f64,
) -> Result<(Vec<Trial>, Trial), String> {
    let close = |t: &Trial| (t.share() - target).abs() <= tolerance;
    let closest = |trials: &[Trial]| {
        trials
            .iter()
            .min_by(|a, b| {
                (a.share() - target)
                    .abs()
                    .total_cmp(&(b.share() - target).abs())
            })
            .cloned()
            .expect("at least two trials")
    };
    let (mut low, mut high) = (trial(bracket.0)?, trial(bracket.1)?);
    let mut trials = vec![low.clone(), high.clone()];
    if trials.iter().any(close) {
        let chosen = closest(&trials);
        return Ok((trials, chosen));
    }
    // A smaller λ breaks more: the bracket straddles the target when low breaks more than it.
    // A widening moves the bracket on: the end that did not straddle becomes the other end.
    for _ in 0..MAX_WIDENINGS {
        if low.share() < target {
            high = low;
            low = trial(high.lambda / 2.0)?;
            trials.push(low.clone());
            if close(&low) {
                return Ok((trials, low));
            }
        } else if high.share() > target {
            low = high;
            high = trial((low.lambda * 2.0).min(1.0))?;
            trials.push(high.clone());
            if close(&high) {
                return Ok((trials, high));
            }
        } else {
            break;
        }
    }
    if low.share() < target || high.share() > target {
        return Err(format!(
            "no λ in [{}, {}] brackets a broken share of {:.1} % (they give {:.1} % and {:.1} %)",
            low.lambda,
            high.lambda,
            100.0 * target,
            100.0 * low.share(),
            100.0 * high.share()
        ));
    }
    for _ in 0..iterations {
        let middle = trial((low.lambda * high.lambda).sqrt())?;
        trials.push(middle.clone());
        if close(&middle) {
            return Ok((trials, middle));
        }
        if middle.share() >= target {
            low = middle;
        } else {
            high = middle;
        }
    }
    let chosen = closest(&trials);
    Ok((trials, chosen))
}

/// The steps the whole test of `scene` takes by estimate: the trial's steps to shear, then the
/// shear stage's duration (its strain over its rate) over the time step.
fn estimated_whole_test_steps(scene: &Scene, trial: &Trial) -> u64 {
    let shear = scene.biaxial.as_ref().map_or(0.0, |(spec, _)| {
        spec.max_axial_strain / spec.axial_strain_rate / trial.dt
    });
    trial.steps + shear.ceil() as u64
}

/// Where a trial stops short of shear.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct TrialLimits {
    /// Steps.
    steps: u64,
    /// The broken share of all bonds.
    share: f64,
}

/// What a trial is a trial of: the scene (its name says the glue and λ, its
/// [`fingerprint`](crate::export::checkpoint::fingerprint) everything else), the exact λ and
/// the limits. The runs are deterministic, so a trial of the same key has the same result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TrialKey {
    #[serde(flatten)]
    made_from: SceneMark,
    lambda: f64,
    limits: TrialLimits,
}

/// The trials of one glue stiffness already run, kept in the `--state` folder (a JSON file
/// rewritten after each new trial).
struct TrialCache {
    path: PathBuf,
    trials: Vec<(TrialKey, Trial)>,
}

impl TrialCache {
    /// The cache of `glue`'s trials in `dir` (created if missing; empty if it has no file).
    fn open(dir: &Path, glue: GlueStiffness) -> Result<Self, String> {
        crate::export::create_folder(dir)?;
        let path = dir.join(format!("trials-{}.json", glue.name()));
        let trials = match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a file of trials: {e}", path.display()))?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        Ok(Self { path, trials })
    }

    /// The trial of `key`, if it was run.
    fn get(&self, key: &TrialKey) -> Option<Trial> {
        let same = |kept: &TrialKey| {
            (kept.lambda, kept.limits) == (key.lambda, key.limits)
                && kept.made_from.differs_from(&key.made_from).is_none()
        };
        self.trials
            .iter()
            .find(|(kept, _)| same(kept))
            .map(|(_, trial)| trial.clone())
    }

    /// Keeps `trial`, the result of `key`.
    fn put(&mut self, key: TrialKey, trial: Trial) -> Result<(), String> {
        self.trials.push((key, trial));
        let text = serde_json::to_string(&self.trials).expect("trials always serialise");
        crate::export::write_file(&self.path, text)
    }
}

/// Runs `scene` to its first step in shear: the trial, with the stress ratios of its intact
/// bonds there (the end of confinement). It stops short, with the bonds broken by then, at
/// `limits`.
fn run_to_shear(scene: &Scene, lambda: f64, limits: TrialLimits) -> Result<Trial, String> {
    let mut simulation = Simulation::new(scene);
    let bonds = simulation.world.bonds().len().max(1) as f64;
    let mut stopped = None;
    loop {
        if simulation.finished() {
            return Err(format!("{}: the test ended before shear", scene.name));
        }
        if interrupt::pressed() {
            return Err(format!("{}: stopped by {}", scene.name, interrupt::SIGNALS));
        }
        let stage = simulation.stage().map_or("none", |s| s.name());
        if simulation.world.step_count() >= limits.steps {
            stopped = Some(format!("{stage}: no shear after {} steps", limits.steps));
        } else if simulation.world.breaks().len() as f64 / bonds > limits.share {
            stopped = Some(format!(
                "{stage}: more than {:.0} % broken",
                100.0 * limits.share
            ));
        }
        if let Some(why) = &stopped {
            eprintln!("{}: stopped in {why}", scene.name);
            break;
        }
        let recorded = simulation
            .advance()
            .map_err(|e| format!("{}: {e}", scene.name))?;
        // The history's first row in shear, where `compare-paper` also reads the start of shear.
        if recorded && simulation.stage() == Some(Stage::Shear) {
            break;
        }
    }
    let mut trial = shear_start(&simulation, lambda);
    trial.stopped = stopped;
    Ok(trial)
}

/// The trial's figures, with the bond-stress ratios, of `simulation` now.
fn shear_start(simulation: &Simulation, lambda: f64) -> Trial {
    let world = &simulation.world;
    let mut broken = [0usize; 3];
    for bond in world.bonds() {
        if let Some(mode) = bond.broken {
            broken[BreakMode::ALL.iter().position(|&m| m == mode).unwrap_or(0)] += 1;
        }
    }
    Trial {
        lambda,
        bonds: world.bonds().len(),
        broken,
        dt: world.params().dt,
        steps: world.step_count(),
        stopped: None,
        ratios: StressRatios::of(world),
    }
}

/// The bond-only model's stress ratios at the end of confinement of the scene as it is.
fn bond_only_ratios(origin: &str, text: &str) -> Result<StressRatios, String> {
    let bonds = FieldPath::key("bonds");
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("{origin}: {e}"))?;
    // The parallel bond's own keys do not apply to a bond-only bond.
    for key in ["patch_fraction", "glue_stiffness"] {
        overrides::remove(&mut table, &bonds.field(key));
    }
    let assignments = [(bonds.field("model"), toml::Value::from("bond-only"))];
    let text = overrides::apply(&table.to_string(), &assignments)?;
    let scene =
        scene::from_toml(&format!("{origin} bond-only"), &text).map_err(|e| e.to_string())?;
    let limits = TrialLimits {
        steps: MAX_STEPS_TO_SHEAR,
        share: f64::INFINITY,
    };
    Ok(run_to_shear(&scene, 1.0, limits)?.ratios)
}

/// Histograms over the intact bonds of log₁₀(τ/σ) and log₁₀(σ_b/τ): which criterion a bond
/// nears. Bonds with σ ≤ 0 (compressed or unloaded glue) have no finite τ/σ and are counted
/// apart, as are bonds with τ = 0.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct StressRatios {
    /// Intact bonds.
    bonds: usize,
    /// Counts of log₁₀(τ/σ) per bin of [`RATIO_BINS`], with σ > 0.
    tau_over_sigma: Vec<usize>,
    /// Bonds with σ ≤ 0 (no tension on the glue).
    sigma_not_positive: usize,
    /// Counts of log₁₀(σ_b/τ) per bin, with τ > 0.
    bending_over_tau: Vec<usize>,
    /// Bonds with τ = 0.
    tau_zero: usize,
}

/// The bins of the ratio histograms: edges of log₁₀(ratio), with open ends.
const RATIO_EDGES: [f64; 7] = [-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0];

/// The bin of `value` among [`RATIO_EDGES`] (0: below the first edge; 7: above the last).
fn ratio_bin(value: f64) -> usize {
    RATIO_EDGES
        .iter()
        .take_while(|&&edge| value >= edge)
        .count()
}

impl StressRatios {
    fn of(world: &World) -> Self {
        let bins = RATIO_EDGES.len() + 1;
        let mut ratios = Self {
            tau_over_sigma: vec![0; bins],
            bending_over_tau: vec![0; bins],
            ..Self::default()
        };
        for k in 0..world.bonds().len() {
            if !world.bonds()[k].is_intact() {
                continue;
            }
            ratios.bonds += 1;
            let BondStresses {
                sigma,
                sigma_bending,
                tau,
                ..
            } = world.bond_stresses(k);
            if sigma > 0.0 {
                ratios.tau_over_sigma[ratio_bin((tau / sigma).log10())] += 1;
            } else {
                ratios.sigma_not_positive += 1;
            }
            if tau > 0.0 {
                ratios.bending_over_tau[ratio_bin((sigma_bending / tau).log10())] += 1;
            } else {
                ratios.tau_zero += 1;
            }
        }
        ratios
    }
}

/// The label of histogram bin `k` of [`RATIO_EDGES`].
fn bin_label(k: usize) -> String {
    // Three significant digits: 0.316 and 3.16 for the half decades.
    let edge = |e: f64| {
        let value = 10f64.powf(e);
        let decimals = (2.0 - value.log10().floor()).max(0.0) as usize;
        let text = format!("{value:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            text
        }
    };
    match k {
        0 => format!("< {}", edge(RATIO_EDGES[0])),
        k if k == RATIO_EDGES.len() => format!("≥ {}", edge(RATIO_EDGES[k - 1])),
        k => format!("{} – {}", edge(RATIO_EDGES[k - 1]), edge(RATIO_EDGES[k])),
    }
}

/// A share as a percentage with one decimal.
fn percent(part: f64, whole: f64) -> String {
    format!("{:.1} %", 100.0 * part / whole.max(1.0))
}

/// Breakage of a whole test read from its history.
struct Breakage<'a> {
    test: &'a Test,
    bonds: f64,
}

impl<'a> Breakage<'a> {
    fn of(test: &'a Test) -> Self {
        let bonds = test
            .history
            .column(BONDS_TOTAL)
            .and_then(|c| c.first().copied())
            .unwrap_or(0.0);
        Self { test, bonds }
    }

    /// The share of bonds broken in `mode` at the end of `stage`.
    fn share(&self, stage: Stage, mode: BreakMode) -> f64 {
        let k = BreakMode::ALL.iter().position(|&m| m == mode).unwrap_or(0);
        self.test.broken_at_end_of(stage)[k] / self.bonds.max(1.0)
    }

    /// Broken bonds (all modes) per unit axial strain over thirds of the shear stage, as shares
    /// of all bonds: how the breakage rate evolves.
    fn rate_by_third(&self) -> [f64; 3] {
        let strain = self.test.shear_series(AXIAL_STRAIN);
        let broken: Vec<f64> = {
            let columns: Vec<Vec<(f64, f64)>> = BreakMode::ALL
                .iter()
                .map(|&m| self.test.shear_series(&broken_name(m)))
                .collect();
            (0..strain.len())
                .map(|k| columns.iter().map(|c| c[k].1).sum())
                .collect()
        };
        let Some(&(_, end)) = strain.last() else {
            return [0.0; 3];
        };
        let at = |target: f64| -> f64 {
            let k = strain
                .iter()
                .position(|&(e, _)| e >= target)
                .unwrap_or(strain.len() - 1);
            broken[k]
        };
        let third = end / 3.0;
        let before_shear = self
            .test
            .broken_at_end_of(Stage::Confinement)
            .iter()
            .sum::<f64>();
        let marks = [before_shear, at(third), at(2.0 * third), at(end)];
        [0, 1, 2].map(|k| (marks[k + 1] - marks[k]) / self.bonds.max(1.0) / third.max(1e-12))
    }
}

/// The Markdown report.
fn write_report(
    options: &Options,
    calibrations: &[Calibration],
    bond_only: &StressRatios,
) -> String {
    let glues: Vec<&str> = calibrations.iter().map(|c| c.glue.name()).collect();
    let bracket = options
        .bracket
        .map(|(low, high)| format!(" --bracket {low},{high}"))
        .unwrap_or_default();
    let cap = if options.whole_test_steps == MAX_STEPS_WHOLE_TEST {
        String::new()
    } else {
        format!(" --whole-test-steps {}", options.whole_test_steps)
    };
    let state = state_flag(options.state.as_deref());
    let tolerance = if options.tolerance > 0.0 {
        format!(" --tolerance {}", options.tolerance)
    } else {
        String::new()
    };
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Calibration of the parallel bond's patch fraction λ on `{scene}`\n\n\
         Written by `cargo run --release -- calibrate --scene {scene} --target {target}\
         {bracket} --iterations {iterations}{tolerance}{cap} --glue {glues} --report {report}{state}`.\n\n\
         The parallel bond (docs/ARCHITECTURE.md, \"Bonds\") has one free parameter, the \
         fraction λ of the common edge that is glued. It is bisected on one number of the \
         paper, the bonds broken at the start of shear as a share of all bonds: {paper:.0} % \
         (Fig. 5 as its text reads: about {paper_shear:.0} % in shear and {paper_tension:.0} % \
         in tension, none in compression). Every other figure below is a prediction of the \
         model at the chosen λ, beside the paper's.\n\n\
         A trial stops short of shear, counting the bonds broken by then, once more than the \
         target plus {margin:.0} points of its bonds have broken (bonds never heal, so its share \
         at the start of shear would be above the target too; such a sample is also the one \
         whose loose pieces can keep compaction from ending), or when it has run as long in \
         simulated time as {max_trial} steps of the scene as given (a stiffer glue lowers dt and \
         gets proportionally more steps). The whole test is run only if its estimate (steps to \
         shear plus the shear stage's duration over dt) is at most {max_whole} steps.\n",
        scene = options.scene,
        target = options.target,
        iterations = options.iterations,
        glues = glues.join(","),
        report = options.report.display(),
        paper = 100.0 * PAPER_SHARE_AT_SHEAR_START,
        paper_shear = 100.0 * PAPER_SHEAR_AT_SHEAR_START,
        paper_tension = 100.0 * PAPER_TENSION_AT_SHEAR_START,
        max_trial = MAX_STEPS_TO_SHEAR,
        margin = 100.0 * STOP_ABOVE_TARGET,
        max_whole = options.whole_test_steps,
    );
    for c in calibrations {
        write_calibration(&mut text, options, c);
    }
    let _ = writeln!(
        text,
        "## Bond stresses at the end of confinement\n\n\
         Over the intact bonds at the first step of shear: how many have each ratio of shear \
         to tensile stress τ/σ (bonds whose glue carries no tension, σ ≤ 0, apart) and of \
         bending to shear stress σ_b/τ. The bond-only model (the scene's `[bonds]` with \
         `model = \"bond-only\"`) beside each calibrated parallel model.\n"
    );
    let mut models: Vec<(String, &StressRatios)> = vec![("bond-only".to_owned(), bond_only)];
    for c in calibrations {
        models.push((
            format!(
                "parallel, {} glue, λ = {:.5}",
                c.glue.name(),
                c.chosen.lambda
            ),
            &c.ratios,
        ));
    }
    let header: Vec<&str> = models.iter().map(|(name, _)| name.as_str()).collect();
    for (title, pick, apart) in [("τ/σ", 0, "σ ≤ 0"), ("σ_b/τ", 1, "τ = 0")] {
        let _ = writeln!(text, "| {title} | {} |", header.join(" | "));
        let _ = writeln!(text, "| --- |{}", " --- |".repeat(models.len()));
        for k in 0..=RATIO_EDGES.len() {
            let cells: Vec<String> = models
                .iter()
                .map(|(_, r)| {
                    let counts = if pick == 0 {
                        &r.tau_over_sigma
                    } else {
                        &r.bending_over_tau
                    };
                    percent(counts[k] as f64, r.bonds as f64)
                })
                .collect();
            let _ = writeln!(text, "| {} | {} |", bin_label(k), cells.join(" | "));
        }
        let cells: Vec<String> = models
            .iter()
            .map(|(_, r)| {
                let n = if pick == 0 {
                    r.sigma_not_positive
                } else {
                    r.tau_zero
                };
                percent(n as f64, r.bonds as f64)
            })
            .collect();
        let _ = writeln!(text, "| {apart} | {} |", cells.join(" | "));
        let cells: Vec<String> = models.iter().map(|(_, r)| r.bonds.to_string()).collect();
        let _ = writeln!(text, "| intact bonds | {} |\n", cells.join(" | "));
    }
    text
}

/// The section of one glue stiffness: its trials, the chosen λ and the predictions.
fn write_calibration(text: &mut String, options: &Options, c: &Calibration) {
    let _ = writeln!(
        text,
        "## Glue stiffness `{}`\n\nStarting bracket λ = {} … {}, then up to {} bisections on log λ{}.\n\n\
         | λ | dt, s | steps | where it stopped | broken | tension / compression / shear |\n\
         | --- | --- | --- | --- | --- | --- |",
        c.glue.name(),
        c.bracket.0,
        c.bracket.1,
        options.iterations,
        if options.tolerance > 0.0 {
            format!(
                ", ending at the first trial within {:.1} points of the target",
                100.0 * options.tolerance
            )
        } else {
            String::new()
        }
    );
    for t in &c.trials {
        let modes: Vec<String> = t
            .broken
            .iter()
            .map(|&n| percent(n as f64, t.bonds as f64))
            .collect();
        let _ = writeln!(
            text,
            "| {:.5} | {:.3e} | {} | {} | {} | {} |",
            t.lambda,
            t.dt,
            t.steps,
            t.stopped.as_deref().unwrap_or("the start of shear"),
            percent(t.share() * t.bonds as f64, t.bonds as f64),
            modes.join(" / ")
        );
    }
    let _ = writeln!(
        text,
        "\nChosen: λ = {lambda:.5}, the trial closest to {target:.1} % ({got:.1} %).",
        lambda = c.chosen.lambda,
        target = 100.0 * options.target,
        got = 100.0 * c.chosen.share(),
    );
    match &c.test {
        Ok(test) => write_predictions(text, c, test),
        Err(why) => {
            let _ = writeln!(
                text,
                "\nThe whole test at this λ did not end, so its figures are not predicted: {why}.\n"
            );
        }
    }
}

/// The whole test's breakage figures at the chosen λ, beside the paper's.
fn write_predictions(text: &mut String, c: &Calibration, test: &Test) {
    let b = Breakage::of(test);
    let at = |stage, mode| 100.0 * b.share(stage, mode);
    let rate = b.rate_by_third();
    let peak = test
        .shear_series(SIN_PHI)
        .iter()
        .map(|&(_, s)| s)
        .fold(f64::NAN, f64::max);
    let volumetric = test
        .at_end_of(Stage::Shear, VOLUMETRIC_STRAIN)
        .unwrap_or(f64::NAN);
    let _ = writeln!(
        text,
        "\nThe whole test at this λ:\n\n\
         | figure | this model | the paper (Fig. 5) |\n| --- | --- | --- |\n\
         | broken at the start of shear (calibrated) | {start:.1} % | about {paper:.0} % |\n\
         | tension at the start of shear | {t0:.1} % | about {paper_t0:.0} % |\n\
         | shear at the start of shear | {s0:.1} % | about {paper_s0:.0} % |\n\
         | compression, end of shear | {c1:.1} % | none |\n\
         | tension at the end of shear | {t1:.1} % | just below {paper_t1:.0} % |\n\
         | shear at the end of shear (constant through shear in the paper) | {s1:.1} % | about {paper_s0:.0} % |\n\
         | breakage rate over the thirds of shear, % of bonds per unit ε_a | {r0:.0} / {r1:.0} / {r2:.0} | highest early |\n\
         | peak sin φ | {peak:.3} | |\n\
         | ε_v at the end of shear | {volumetric:.4} | |\n",
        start = 100.0 * c.chosen.share(),
        paper = 100.0 * PAPER_SHARE_AT_SHEAR_START,
        t0 = c.chosen.mode_share(BreakMode::Tension),
        paper_t0 = 100.0 * PAPER_TENSION_AT_SHEAR_START,
        s0 = c.chosen.mode_share(BreakMode::Shear),
        paper_s0 = 100.0 * PAPER_SHEAR_AT_SHEAR_START,
        c1 = at(Stage::Shear, BreakMode::Compression),
        t1 = at(Stage::Shear, BreakMode::Tension),
        paper_t1 = 100.0 * PAPER_TENSION_AT_END,
        s1 = at(Stage::Shear, BreakMode::Shear),
        r0 = 100.0 * rate[0],
        r1 = 100.0 * rate[1],
        r2 = 100.0 * rate[2],
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial whose share falls with λ as 1000 bonds would under `share(λ)`.
    fn synthetic(lambda: f64, share: impl Fn(f64) -> f64) -> Trial {
        let bonds = 1000;
        let broken = (share(lambda) * bonds as f64).round() as usize;
        Trial {
            lambda,
            bonds,
            broken: [0, 0, broken],
            dt: 1e-4,
            steps: 1,
            stopped: None,
            ratios: StressRatios::default(),
        }
    }

    /// A trial kept in the `--state` folder is found again by a cache opened later on the
    /// same folder, for the same scene (name and fingerprint), λ and limits, and only for them.
    #[test]
    fn a_kept_trial_is_found_again_for_its_key_only() {
        let dir = std::env::temp_dir().join(format!("crumble-trials-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let key = TrialKey {
            made_from: SceneMark {
                scene: "paper-b λ=0.32000 modulus".to_owned(),
                fingerprint: Some("0123456789abcdef".to_owned()),
            },
            lambda: 0.32,
            limits: TrialLimits {
                steps: 100,
                share: 0.63,
            },
        };
        let trial = synthetic(0.32, |_| 0.48);
        let mut cache = TrialCache::open(&dir, GlueStiffness::Modulus).unwrap();
        assert!(cache.get(&key).is_none());
        cache.put(key.clone(), trial.clone()).unwrap();
        let reopened = TrialCache::open(&dir, GlueStiffness::Modulus).unwrap();
        let found = reopened.get(&key).expect("kept");
        assert_eq!((found.lambda, found.broken), (trial.lambda, trial.broken));
        let other_lambda = TrialKey {
            lambda: 0.3200000001,
            ..key.clone()
        };
        assert!(reopened.get(&other_lambda).is_none());
        let other_limits = TrialKey {
            limits: TrialLimits {
                steps: 200,
                ..key.limits
            },
            ..key.clone()
        };
        assert!(reopened.get(&other_limits).is_none());
        let edited = TrialKey {
            made_from: SceneMark {
                fingerprint: Some("fedcba9876543210".to_owned()),
                ..key.made_from.clone()
            },
            ..key.clone()
        };
        assert!(
            reopened.get(&edited).is_none(),
            "the scene was edited since"
        );
        let contact = TrialCache::open(&dir, GlueStiffness::Contact).unwrap();
        assert!(contact.trials.is_empty(), "each glue has its own file");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// On a share that falls as 1/λ (48 % at λ = 0.05), from a bracket wholly above it
    /// (0.005, 0.01): the bracket is widened upwards, moving on, until it straddles the
    /// target, no λ is tried twice, and the chosen trial is within 2 points of 48 %.
    #[test]
    fn bisection_widens_without_repeating_a_trial_and_converges() {
        let share = |lambda: f64| (0.024 / lambda).min(1.0);
        let mut tried = Vec::new();
        let (trials, chosen) = bisect(
            |lambda| {
                tried.push(lambda);
                Ok(synthetic(lambda, share))
            },
            (0.005, 0.01),
            0.48,
            4,
            0.0,
        )
        .expect("the widened bracket straddles the target");
        let mut distinct = tried.clone();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        assert_eq!(
            distinct.len(),
            tried.len(),
            "a λ was tried twice: {tried:?}"
        );
        assert_eq!(trials.len(), tried.len());
        assert!(
            (chosen.share() - 0.48).abs() < 0.02,
            "chosen λ = {}: {}",
            chosen.lambda,
            chosen.share()
        );
    }

    /// On the same 1/λ share, a tolerance of 1 point ends the search at the first trial within
    /// it: fewer trials than the four bisections, and that trial chosen.
    #[test]
    fn bisection_ends_at_a_trial_within_the_tolerance() {
        let share = |lambda: f64| (0.024 / lambda).min(1.0);
        let run = |tolerance| {
            bisect(
                |lambda| Ok(synthetic(lambda, share)),
                (0.02, 0.08),
                0.48,
                8,
                tolerance,
            )
            .expect("the bracket straddles the target")
        };
        let (all, _) = run(0.0);
        let (trials, chosen) = run(0.01);
        assert!(
            trials.len() < all.len(),
            "{} of {}",
            trials.len(),
            all.len()
        );
        assert!((chosen.share() - 0.48).abs() <= 0.01, "{}", chosen.share());
        let last = trials.last().expect("trials");
        assert_eq!(
            last.lambda, chosen.lambda,
            "the search ends at its first close trial"
        );
        assert!(
            trials[..trials.len() - 1]
                .iter()
                .all(|t| (t.share() - 0.48).abs() > 0.01),
            "no earlier trial was within the tolerance"
        );
    }

    /// The histogram's bins are labelled by their edges to three significant digits, with open
    /// ends.
    #[test]
    fn ratio_bins_are_labelled_by_their_edges() {
        let labels: Vec<String> = (0..=RATIO_EDGES.len()).map(bin_label).collect();
        assert_eq!(
            labels,
            [
                "< 0.01",
                "0.01 – 0.1",
                "0.1 – 0.316",
                "0.316 – 1",
                "1 – 3.16",
                "3.16 – 10",
                "10 – 100",
                "≥ 100"
            ]
        );
    }

    /// A share that never falls to the target within the widenings is an error naming the
    /// bracket reached.
    #[test]
    fn bisection_without_a_straddling_bracket_fails() {
        let error = bisect(|l| Ok(synthetic(l, |_| 0.9)), (0.01, 0.02), 0.48, 2, 0.0)
            .expect_err("no λ breaks less than 90 %");
        assert!(error.contains("brackets"), "{error}");
    }
}
