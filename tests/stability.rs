//! The stability limit of central differences, measured against the blow-up it predicts.

use crumble::protocol::Stage;
use crumble::scene;
use crumble::sim::{Damping, StepError, World};
use crumble::simulation::Simulation;

/// Steps a trial time step must survive to count as stable. Above the limit the highest mode
/// grows by a factor of order e per step or two, so a blow-up shows within tens of steps.
const TRIAL_STEPS: u32 = 4000;

/// `paper-b-small` (bonded, parallel bonds) compacted and confined at 2 MPa: the world at the
/// first step of shear, with its contacts and bonds loaded.
fn confined_bonded_sample() -> World {
    let scene = scene::load("paper-b-small").expect("preset");
    let mut simulation = Simulation::new(&scene);
    while simulation.stage() != Some(Stage::Shear) {
        simulation
            .advance()
            .expect("stable compaction and confinement");
    }
    simulation.world
}

/// Whether `world`, undamped, at dt = `multiple` × `limit`, runs [`TRIAL_STEPS`] steps.
fn survives(world: &World, limit: f64, multiple: f64) -> bool {
    let mut trial = world.clone();
    trial.set_dt_unchecked(multiple * limit);
    trial.set_damping(Damping {
        translational: 0.0,
        rotational: 0.0,
    });
    (0..TRIAL_STEPS).all(|_| trial.step().is_ok())
}

/// Central differences on M·ẍ = −K·x blow up above dt = 2/ω_max. On a confined bonded sample
/// (about 1,000 bodies, 600 contacts and the intact parallel bonds), undamped from there:
/// - dt at 0.95× and 1.0× the stability limit (power iteration on the springs) runs
///   4,000 steps;
/// - the smallest multiple of 1.05, 1.10, …, 1.30 that blows up exists: the limit brackets the
///   measured blow-up within 1.0–1.3× (the contact laws are not linear springs: a vertex
///   contact of the area-over-chord law is softer than k_n, so the true limit sits a little
///   above the estimate);
/// - Gershgorin's row-sum bound is safe (below the limit) but loose: its ω² is over 1.5× the
///   power estimate's, which is why it is not the guard.
#[test]
fn stability_limit_brackets_the_blow_up_of_a_confined_bonded_sample() {
    let world = confined_bonded_sample();
    let limit = world.stability_limit();
    let estimate = world.springs().largest_frequency(&mut Vec::new(), 200);
    assert!(
        (limit.time_step / estimate.time_step - 1.0).abs() < 0.01,
        "the refreshed estimate {:.4e} s is within 1 % of a converged one {:.4e} s",
        limit.time_step,
        estimate.time_step
    );
    let gershgorin = world.springs().gershgorin();
    let squared_ratio = (limit.time_step / gershgorin.time_step).powi(2);
    assert!(
        squared_ratio > 1.5,
        "Gershgorin's ω² is {squared_ratio:.2}× the estimate's"
    );
    for stable in [0.95, 1.0] {
        assert!(
            survives(&world, limit.time_step, stable),
            "dt = {stable} × the limit must be stable"
        );
    }
    let blow_up = [1.05, 1.1, 1.15, 1.2, 1.25, 1.3]
        .into_iter()
        .find(|&m| !survives(&world, limit.time_step, m));
    assert!(
        blow_up.is_some(),
        "no blow-up up to 1.3 × the limit {:.4e} s: the estimate is too low",
        limit.time_step
    );
}

/// The step guard refuses a dt above the stability limit of the springs and names the body
/// whose mode is the fastest; the world keeps its state.
#[test]
fn step_guard_refuses_a_step_above_the_limit_and_names_the_body() {
    let mut world = confined_bonded_sample();
    let limit = world.stability_limit();
    let before = world.step_count();
    let mut refused = world.clone();
    refused.set_dt(1.2 * limit.time_step);
    match refused.step() {
        Err(StepError::TimeStepAboveCritical { body, dt_crit, .. }) => {
            assert_eq!(body, limit.body);
            assert!(body.is_some());
            assert!((dt_crit - limit.time_step).abs() <= 1e-12 * limit.time_step);
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(refused.step_count(), before);
    world
        .step()
        .expect("the preset's own dt is below the limit");
}

/// The stability matrix (`crumble stability`, docs/stability.md) on a 30-grain bonded biaxial
/// sample, one knob at an extreme per case:
/// - no case ends in a NaN or a panic, and each either runs its steps or stops with the
///   engine's own diagnosis (a located scene error, or a refused step naming the cause);
/// - dt above the a-priori dt_crit (1.1× and 2×) is refused by the scene, naming
///   `time.dt_fraction`; 0.5, 0.9 and 0.99× run;
/// - the base sample, the one at σ₃ = 1 kPa and the one whose bonds cannot break close their
///   energy balance within 1 % (no fracture to account for, or next to none), and so do both
///   runs of the energy-conserving overlap-potential law, whose bonds do break: the fracture
///   ledger books what each failing bond's contact part hands to the ordinary contact;
/// - at dt = 0.5 × dt_crit, the area-over-chord law's own error is at least 5× the potential
///   law's on the same sample: what is left open there is the law, not the fracture ledger;
/// - bonds of strength ≈ 0 all break, bonds of 1e12 Pa none;
/// - the 20,000-body sample runs its steps.
#[test]
fn stability_matrix_cases_end_or_stop_with_a_diagnosis() {
    use crumble::cli::stability::{Outcome, run_matrix};
    let rows = run_matrix();
    let outcome = |name: &str| {
        &rows
            .iter()
            .find(|r| r.case.name.starts_with(name))
            .unwrap_or_else(|| panic!("no case {name}"))
            .outcome
    };
    for row in &rows {
        match &row.outcome {
            Outcome::Failed { message } => panic!("{}: {message}", row.case.name),
            Outcome::Stopped { at_step, message } => {
                let named = match at_step {
                    None => message.contains("problem in the scene"),
                    Some(_) => message.contains("unstable at step") || message.contains("refused"),
                };
                assert!(named, "{}: {message}", row.case.name);
            }
            Outcome::Completed { .. } => {}
        }
    }
    for refused in ["dt = 1.1", "dt = 2.0"] {
        assert!(
            matches!(outcome(refused), Outcome::Stopped { at_step: None, message } if message.contains("dt_fraction")),
            "{refused}: {:?}",
            outcome(refused)
        );
    }
    for runs in ["dt = 0.5", "dt = 0.9", "dt = 0.99", "about 20,000 bodies"] {
        assert!(
            matches!(outcome(runs), Outcome::Completed { .. }),
            "{runs}: {:?}",
            outcome(runs)
        );
    }
    for closes in [
        "base sample",
        "σ₃ = 1 kPa",
        "bond strength 1e12",
        "overlap-potential contact law",
        "overlap-potential contact law, dt = 0.5",
    ] {
        match outcome(closes) {
            Outcome::Completed { energy_error, .. } => {
                assert!(
                    *energy_error < 0.01,
                    "{closes}: energy balance error {energy_error}"
                );
            }
            other => panic!("{closes}: {other:?}"),
        }
    }
    let energy_error = |name: &str| match outcome(name) {
        Outcome::Completed { energy_error, .. } => *energy_error,
        other => panic!("{name}: {other:?}"),
    };
    let (linear, potential) = (
        energy_error("dt = 0.5"),
        energy_error("overlap-potential contact law, dt = 0.5"),
    );
    assert!(
        linear > 5.0 * potential,
        "dt = 0.5: area-over-chord {linear}, overlap-potential {potential}"
    );
    match outcome("bond strength ≈ 0") {
        Outcome::Completed { broken, .. } => assert_eq!(broken.0, broken.1),
        other => panic!("{other:?}"),
    }
    match outcome("bond strength 1e12") {
        Outcome::Completed { broken, .. } => assert_eq!(broken.0, 0),
        other => panic!("{other:?}"),
    }
}
