//! Determinism: the same scene gives the same history bit for bit — run twice, on one thread or
//! two, and across a checkpoint save/load.

use crumble::export::checkpoint;
use crumble::scene::{self, FieldPath, overrides};
use crumble::sim::snapshot;
use crumble::simulation::Simulation;

/// The `pile` preset scaled down to 300 bodies: the generation region and the right wall
/// brought in to 0.36 m × 0.45 m (from 0.8 m × 1.0 m) with `scene::overrides`, as
/// `crumble run --set` does. 20,000 steps (0.33 s) bring the lower rows into contact with each
/// other and the floor.
fn pile_300_scene() -> scene::Scene {
    let text = scene::presets::find("pile").expect("preset").text;
    let generate = FieldPath::key("generate").index(0);
    let assignments = [
        (generate.field("count"), toml::Value::Integer(300)),
        (generate.field("max"), toml::Value::from(vec![0.36, 0.45])),
        (
            FieldPath::key("walls").index(2).field("point"),
            toml::Value::from(vec![0.36, 0.0]),
        ),
    ];
    let edited = overrides::apply(text, &assignments).expect("the paths exist");
    let scene = scene::from_toml("pile-300", &edited).expect("valid scene");
    // The edits took: 300 bodies inside the smaller box, whose right wall is the one moved.
    assert_eq!(scene.world.bodies().len(), 300);
    let right = &scene.world.walls()[2];
    assert_eq!((right.name.as_str(), right.point.x), ("right", 0.36));
    let extent = scene
        .world
        .bodies()
        .iter()
        .map(|b| b.position.x)
        .fold(0.0, f64::max);
    assert!(
        extent < 0.36,
        "a body lies beyond the moved wall: x = {extent}"
    );
    scene
}

/// Takes `steps` steps; the hash of the state reached.
fn advance(simulation: &mut Simulation, steps: u64) -> u64 {
    for _ in 0..steps {
        simulation.advance().expect("stable");
    }
    snapshot::state_hash(&simulation.world)
}

/// Two runs of the same scene end in the same state and the same history, and the state did
/// change (so the hash is not trivially equal), with contacts formed.
#[test]
fn same_scene_same_hash() {
    let scene = pile_300_scene();
    let mut a = Simulation::new(&scene);
    let start = snapshot::state_hash(&a.world);
    let hash_a = advance(&mut a, 20_000);
    let mut b = Simulation::new(&scene);
    let hash_b = advance(&mut b, 20_000);
    assert_eq!(hash_a, hash_b);
    assert_eq!(a.history, b.history);
    assert_ne!(hash_a, start);
    assert!(
        !a.world.contacts().is_empty(),
        "the pile should have formed contacts"
    );
}

/// Saving at step k (`export::checkpoint`, the format of `crumble run --save`), loading and
/// continuing ends in the same state, with the same history, as never stopping; the checkpoint also round-trips
/// exactly. The stability limit the step guard reads (a power iteration re-estimated every
/// `LIMIT_REFRESH_STEPS` steps from the last estimate's mode) is the same to the bit too: k
/// falls between two estimates, so a resumed run that estimated afresh would take its
/// estimates at other steps, from another start.
#[test]
fn checkpoint_resume_is_bit_identical() {
    let scene = pile_300_scene();
    let mut uninterrupted = Simulation::new(&scene);
    let expected = advance(&mut uninterrupted, 20_000);
    let limit = uninterrupted.world.stability_limit();
    assert!(limit.time_step.is_finite(), "the pile has springs");

    let mut first_half = Simulation::new(&scene);
    advance(&mut first_half, 11_013);
    let saved = checkpoint::save(&scene, &first_half);
    let mut resumed = checkpoint::load(&scene, &saved).expect("loads");
    assert_eq!(
        snapshot::state_hash(&resumed.world),
        snapshot::state_hash(&first_half.world)
    );
    assert_eq!(
        resumed.world.stability_limit(),
        first_half.world.stability_limit()
    );
    assert_eq!(
        checkpoint::save(&scene, &resumed),
        saved,
        "save → load → save is the identity"
    );
    assert_eq!(advance(&mut resumed, 8_987), expected);
    assert_eq!(
        resumed.history, uninterrupted.history,
        "the checkpoint carries the history, which the resumed run goes on with"
    );
    assert_eq!(
        resumed.world.stability_limit().time_step.to_bits(),
        limit.time_step.to_bits(),
        "the resumed run's stability limit"
    );
}

/// With the `parallel` feature, one and two worker threads give the same state and history.
#[cfg(feature = "parallel")]
#[test]
fn thread_count_does_not_change_the_history() {
    let scene = pile_300_scene();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| {
                let mut simulation = Simulation::new(&scene);
                let hash = advance(&mut simulation, 20_000);
                (hash, simulation.history)
            })
    };
    assert_eq!(on(1), on(2));
}
