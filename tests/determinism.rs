//! Determinism: the same scene gives the same history bit for bit — run twice, on one thread or
//! two, and across a checkpoint save/load.

use crumble::scene;
use crumble::sim::{World, snapshot};

/// A 300-body pile falling into a box under gravity (the `pile` preset, scaled down); 20,000
/// steps (0.33 s) bring the lower rows into contact with each other and the floor.
fn pile_300() -> World {
    let text = scene::presets::find("pile").expect("preset").text;
    let text = text
        .replace("count = 1500", "count = 300")
        .replace("max = [0.8, 1.0]", "max = [0.36, 0.45]")
        .replace("point = [0.8, 0.0]", "point = [0.36, 0.0]");
    scene::from_toml("pile-300", &text)
        .expect("valid scene")
        .world
}

fn run(world: &mut World, steps: u64) -> u64 {
    for _ in 0..steps {
        world.step().expect("stable");
    }
    snapshot::state_hash(world)
}

/// Two runs of the same scene end in the same state, and the state did change (so the hash is
/// not trivially equal), with contacts formed.
#[test]
fn same_scene_same_hash() {
    let mut a = pile_300();
    let start = snapshot::state_hash(&a);
    let hash_a = run(&mut a, 20_000);
    let hash_b = run(&mut pile_300(), 20_000);
    assert_eq!(hash_a, hash_b);
    assert_ne!(hash_a, start);
    assert!(
        !a.contacts().is_empty(),
        "the pile should have formed contacts"
    );
}

/// Saving at step k, loading and continuing ends in the same state as never stopping; the
/// checkpoint also round-trips exactly.
#[test]
fn checkpoint_resume_is_bit_identical() {
    let mut uninterrupted = pile_300();
    let expected = run(&mut uninterrupted, 20_000);

    let mut first_half = pile_300();
    run(&mut first_half, 11_000);
    let saved = snapshot::save(&first_half);
    let mut resumed = snapshot::load(&saved).expect("loads");
    assert_eq!(
        snapshot::state_hash(&resumed),
        snapshot::state_hash(&first_half)
    );
    assert_eq!(
        snapshot::save(&resumed),
        saved,
        "save → load → save is the identity"
    );
    assert_eq!(run(&mut resumed, 9_000), expected);
}

/// With the `parallel` feature, one and two worker threads give the same state.
#[cfg(feature = "parallel")]
#[test]
fn thread_count_does_not_change_the_history() {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| run(&mut pile_300(), 20_000))
    };
    assert_eq!(on(1), on(2));
}
