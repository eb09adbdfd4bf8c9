//! `crumble stability`: the stability matrix. A small bonded biaxial sample (`paper-b-small`
//! with fewer grains) is run a fixed number of steps with one knob at an extreme per case —
//! time step, contact stiffness, friction, confining stress, grain sizes, damping, bond
//! strength, sample size, contact law — and each outcome is classified: it ran to its end with
//! a finite state, or it stopped at once (the scene refused, or a step was refused) with an
//! error that names the cause. A NaN, a panic or a run that neither ends nor stops is a
//! failure. tests/stability.rs runs the same matrix; `docs/stability.md` is its table.

use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use super::run::load_with_overrides;
use crate::simulation::Simulation;

/// The base sample: `paper-b-small` (parallel bonds, Table 2 strengths) with this many grains.
const BASE_GRAINS: usize = 30;
/// Steps each case runs (through compaction, into confinement for the base sample).
pub const CASE_STEPS: u64 = 20_000;

/// One case: its name and the `--set` overrides on the base sample.
#[derive(Clone, Debug)]
pub struct Case {
    /// What is at its extreme.
    pub name: String,
    /// The overrides, `key=value`.
    pub set: Vec<String>,
    /// Steps to run (fewer for the largest sample).
    pub steps: u64,
}

/// How a case ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Ran its steps; the state is finite. `energy_error` is the relative error of the energy
    /// balance at the end.
    Completed {
        /// Relative energy balance error at the end.
        energy_error: f64,
        /// Bonds broken by the end, of all bonds.
        broken: (usize, usize),
        /// Bodies (sub-particles) of the sample.
        bodies: usize,
        /// The stage at the end.
        stage: String,
        /// Simulated time, s.
        time: f64,
    },
    /// Stopped with an error naming the cause: the scene was refused (`at_step` None) or a
    /// step was.
    Stopped {
        /// The step that was refused (None: the scene was).
        at_step: Option<u64>,
        /// The error.
        message: String,
    },
    /// A failure of the engine: a non-finite state, or a panic.
    Failed {
        /// What went wrong.
        message: String,
    },
}

impl Outcome {
    /// How the case ended, as the report's outcome column says it.
    fn headline(&self) -> String {
        match self {
            Self::Completed { .. } => "ran to its end, state finite".to_owned(),
            Self::Stopped {
                at_step: None,
                message,
            } => format!("scene refused: {message}"),
            Self::Stopped {
                at_step: Some(step),
                message,
            } => format!("stopped at step {step}: {message}"),
            Self::Failed { message } => format!("FAILED: {message}"),
        }
    }
}

/// The outcome as a line of the matrix's progress: the headline, with the figures of a case
/// that ran to its end.
impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.headline())?;
        if let Self::Completed {
            energy_error,
            broken,
            bodies,
            stage,
            time,
        } = self
        {
            write!(
                f,
                " ({bodies} bodies, stage {stage} at t = {time:.4} s; energy balance error {:.2} %; \
                 {} of {} bonds broken)",
                100.0 * energy_error,
                broken.0,
                broken.1
            )?;
        }
        Ok(())
    }
}

/// A case and its outcome.
#[derive(Clone, Debug)]
pub struct Row {
    /// The case.
    pub case: Case,
    /// How it ended.
    pub outcome: Outcome,
    /// Wall time, s.
    pub seconds: f64,
}

/// The matrix of cases, each one knob at an extreme on the base sample.
pub fn cases() -> Vec<Case> {
    let case = |name: &str, set: &[&str]| Case {
        name: name.to_owned(),
        set: set.iter().map(|s| (*s).to_owned()).collect(),
        steps: CASE_STEPS,
    };
    let mut cases = vec![case("base sample (paper-b-small, 30 grains)", &[])];
    for fraction in ["0.5", "0.9", "0.99", "1.1", "2.0"] {
        // "dt = 0.5 × dt_crit" is LAW_PAIR[0].
        cases.push(case(
            &format!("dt = {fraction} × dt_crit"),
            &[&format!("time.dt_fraction={fraction}")],
        ));
    }
    for stiffness in ["1.0e4", "1.0e6", "1.0e8", "1.0e10"] {
        cases.push(case(
            &format!("k_n = k_t = {stiffness} N/m"),
            &[
                &format!("contact.normal_stiffness={stiffness}"),
                &format!("contact.tangential_stiffness={stiffness}"),
            ],
        ));
    }
    cases.push(case("μ = 0", &["contact.friction=0.0"]));
    cases.push(case("μ = 10", &["contact.friction=10.0"]));
    cases.push(case("σ₃ = 1 kPa", &["biaxial.confining_stress=1.0e3"]));
    cases.push(case("σ₃ = 100 MPa", &["biaxial.confining_stress=1.0e8"]));
    cases.push(case(
        "grains from 0.45 m down to 100× smaller",
        &["generate[0].size=[0.0045, 0.45]"],
    ));
    cases.push(case(
        "no damping",
        &["damping.translational=0.0", "damping.rotational=0.0"],
    ));
    cases.push(case(
        "bond strength ≈ 0 (1 Pa: everything breaks at once)",
        &[
            "bonds.tensile_strength=1.0",
            "bonds.compressive_strength=10.0",
            "bonds.cohesion=1.0",
        ],
    ));
    cases.push(case(
        "bond strength 1e12 Pa (nothing breaks)",
        &[
            "bonds.tensile_strength=1.0e12",
            "bonds.compressive_strength=1.0e13",
            "bonds.cohesion=1.0e12",
        ],
    ));
    cases.push(case(
        "2 bodies (2 rigid grains)",
        &["generate[0].count=2", "material.breakage=false"],
    ));
    cases.push(case(
        "overlap-potential contact law",
        &["contact.law=\"overlap-potential\""],
    ));
    cases.push(case(
        LAW_PAIR[1],
        &["contact.law=\"overlap-potential\"", "time.dt_fraction=0.5"],
    ));
    let mut large = case(
        "about 20,000 bodies (6,700 grains in a 40 m box)",
        &[
            "generate[0].count=6700",
            "generate[0].max=[40.0, 40.0]",
            "biaxial.width=40.0",
            "biaxial.height=40.0",
        ],
    );
    large.steps = 300;
    cases.push(large);
    cases
}

/// Runs one case.
pub fn run_case(case: &Case) -> Row {
    let started = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| outcome_of(case))).unwrap_or_else(|panic| {
        let message = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_else(|| "a panic".to_owned());
        Outcome::Failed {
            message: format!("panicked: {message}"),
        }
    });
    Row {
        case: case.clone(),
        outcome,
        seconds: started.elapsed().as_secs_f64(),
    }
}

fn outcome_of(case: &Case) -> Outcome {
    let mut set = vec![format!("generate[0].count={BASE_GRAINS}")];
    set.extend(case.set.iter().cloned());
    let scene = match load_with_overrides("paper-b-small", &set) {
        Ok(scene) => scene,
        Err(message) => {
            return Outcome::Stopped {
                at_step: None,
                message,
            };
        }
    };
    let mut simulation = Simulation::new(&scene);
    while simulation.world.step_count() < case.steps && !simulation.finished() {
        if let Err(error) = simulation.advance() {
            return Outcome::Stopped {
                at_step: Some(simulation.world.step_count()),
                message: error.to_string(),
            };
        }
    }
    let world = &simulation.world;
    let finite = world.bodies().iter().all(|b| {
        b.position.is_finite()
            && b.angle.is_finite()
            && b.velocity.is_finite()
            && b.angular_velocity.is_finite()
    });
    if !finite {
        return Outcome::Failed {
            message: format!("non-finite state at step {}", world.step_count()),
        };
    }
    let bonds = world.bonds();
    Outcome::Completed {
        energy_error: world.energy_balance_error(),
        broken: (bonds.iter().filter(|b| !b.is_intact()).count(), bonds.len()),
        bodies: world.bodies().len(),
        stage: simulation
            .stage()
            .map_or("none".to_owned(), |stage| stage.name().to_owned()),
        time: world.time(),
    }
}

/// Runs the matrix, each case on its own, in order.
pub fn run_matrix() -> Vec<Row> {
    cases().iter().map(run_case).collect()
}

/// The report of a run of the matrix, as Markdown.
pub fn report(rows: &[Row]) -> String {
    let mut text = format!(
        "# Stability at the extremes\n\n\
         Written by `cargo run --release -- stability --report docs/stability.md` (tests/stability.rs \
         runs the same matrix in CI). The base sample is `paper-b-small` (parallel bonds, \
         Table 2 strengths) with {BASE_GRAINS} grains; each case changes one knob with `--set` \
         and runs {CASE_STEPS} steps (unless stated) under the biaxial protocol (compaction, \
         then confinement). A case either runs to its end with a finite state, or stops with an error \
         that names the cause; a NaN, a panic or a hang fails the matrix.\n\n\
         | case | overrides | steps | outcome | bodies | stage at the end | simulated time (s) | energy balance error | broken bonds | wall time (s) |\n\
         | --- | --- | ---: | --- | ---: | --- | ---: | ---: | ---: | ---: |\n"
    );
    for row in rows {
        let details = match &row.outcome {
            Outcome::Completed {
                energy_error,
                broken,
                bodies,
                stage,
                time,
            } => format!(
                "{bodies} | {stage} | {time:.4} | {:.2} % | {} of {}",
                100.0 * energy_error,
                broken.0,
                broken.1
            ),
            Outcome::Stopped { .. } | Outcome::Failed { .. } => " | | | |".to_owned(),
        };
        let outcome = row.outcome.headline();
        let overrides = if row.case.set.is_empty() {
            "—".to_owned()
        } else {
            row.case
                .set
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(
            text,
            "| {} | {overrides} | {} | {} | {details} | {:.1} |",
            row.case.name,
            row.case.steps,
            outcome.replace('|', "\\|").replace('\n', " "),
            row.seconds
        );
    }
    text.push_str(&law_sentence(rows));
    text
}

/// The case names whose energy errors [`law_sentence`] sets side by side: the same time step
/// under each normal law.
const LAW_PAIR: [&str; 2] = [
    "dt = 0.5 × dt_crit",
    "overlap-potential contact law, dt = 0.5 × dt_crit",
];

/// A sentence on where the energy error of the area-over-chord law at dt = 0.5·dt_crit comes
/// from, from the two runs that differ only in the law (empty if either did not complete).
fn law_sentence(rows: &[Row]) -> String {
    let completed = |name: &str| {
        rows.iter()
            .find_map(|r| match (&r.outcome, r.case.name == name) {
                (
                    Outcome::Completed {
                        energy_error,
                        broken,
                        ..
                    },
                    true,
                ) => Some((*energy_error, *broken)),
                _ => None,
            })
    };
    match (completed(LAW_PAIR[0]), completed(LAW_PAIR[1])) {
        (Some((linear, broken_linear)), Some((potential, broken_potential))) => format!(
            "\nAt dt = 0.5 × dt_crit the same sample's energy balance error is {:.2} % with the \
             area-over-chord law ({} of {} bonds broken) and {:.3} % with the overlap-potential \
             law ({} of {} broken): what is left open there is the area-over-chord law's own \
             error (its force is not the gradient of an energy, so the work of every collision \
             of the loose fragments leaves a little behind), not the fracture ledger's.\n",
            100.0 * linear,
            broken_linear.0,
            broken_linear.1,
            100.0 * potential,
            broken_potential.0,
            broken_potential.1
        ),
        _ => String::new(),
    }
}

/// `crumble stability`: runs the matrix, prints each row and writes the report.
pub fn run(report_path: &std::path::Path) -> Result<(), String> {
    crate::export::make_room_for(report_path, "the report")?;
    let mut rows = Vec::new();
    for case in cases() {
        let row = run_case(&case);
        say!("{}: {} ({:.1} s)", row.case.name, row.outcome, row.seconds);
        rows.push(row);
    }
    crate::export::write_file(report_path, report(&rows))?;
    say!("wrote {}", report_path.display());
    let failed = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Failed { .. }))
        .count();
    if failed > 0 {
        return Err(format!("{failed} cases failed"));
    }
    Ok(())
}
