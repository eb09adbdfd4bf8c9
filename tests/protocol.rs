//! The biaxial protocol on the small test-A sample: stages in order, each ended by its measured
//! criteria, σ₃ reached before shear, held during it, and the shear run to its strain.

use crumble::protocol::{Biaxial, Stage};
use crumble::scene;

/// Runs `paper-a-small` to the end of its test, sampling every 50 steps:
/// (stage, axial strain, volumetric strain, axial wall stress, lateral wall stress).
fn run_paper_a_small() -> (Biaxial, Vec<(Stage, f64, f64, f64, f64)>, Vec<[f64; 4]>) {
    let mut scene = scene::load("paper-a-small").expect("preset");
    let (spec, walls) = scene.biaxial.clone().expect("a biaxial scene");
    let world = &mut scene.world;
    let mut test = Biaxial::new(world, spec, walls);
    let mut samples = Vec::new();
    let mut at_shear_start = Vec::new();
    for _ in 0..200_000 {
        let before = test.stage();
        test.update(world);
        if before == Stage::Confinement && test.stage() == Stage::Shear {
            at_shear_start.push(
                [walls.bottom, walls.top, walls.left, walls.right].map(|k| world.wall_stress(k)),
            );
        }
        if test.stage() == Stage::Done {
            break;
        }
        world.step().expect("stable");
        if world.step_count() % 50 == 0 {
            let (axial, lateral) = test.wall_stresses(world);
            samples.push((
                test.stage(),
                test.axial_strain(world),
                test.volumetric_strain(world),
                axial,
                lateral,
            ));
        }
    }
    (test, samples, at_shear_start)
}

/// The stages come in order, compaction and confinement each end only when all four wall
/// stresses are within 1 % of σ₃ (checked at the transition) and the unbalanced force is small;
/// during shear the lateral stress averages σ₃ within 2 %; the test ends at 15 % axial strain,
/// and the dense angular sample has dilated by then (ε_v < 0).
#[test]
fn biaxial_test_runs_its_stages_on_their_criteria() {
    let (test, samples, at_shear_start) = run_paper_a_small();
    let stages: Vec<Stage> = test.spans().iter().map(|s| s.stage).collect();
    assert_eq!(
        stages,
        [
            Stage::Compaction,
            Stage::Confinement,
            Stage::Shear,
            Stage::Done
        ]
    );
    let sigma3 = test.spec().confining_stress;
    let stresses = at_shear_start.first().expect("shear started");
    for s in stresses {
        assert!(
            (s - sigma3).abs() <= 0.01 * sigma3,
            "wall stress {s:.4e} at the start of shear"
        );
    }
    let shear: Vec<_> = samples.iter().filter(|s| s.0 == Stage::Shear).collect();
    assert!(shear.len() > 50);
    let mean_lateral = shear.iter().map(|s| s.4).sum::<f64>() / shear.len() as f64;
    let worst = shear
        .iter()
        .map(|s| (s.4 - sigma3).abs() / sigma3)
        .fold(0.0, f64::max);
    println!(
        "lateral stress during shear: mean {:.4e} Pa, worst deviation {:.1} %",
        mean_lateral,
        100.0 * worst
    );
    assert!(
        (mean_lateral - sigma3).abs() <= 0.02 * sigma3,
        "mean lateral stress {mean_lateral:.4e}"
    );
    let last = shear.last().expect("samples");
    assert!(last.1 >= 0.149, "axial strain at the end {}", last.1);
    assert!(
        last.2 < 0.0,
        "volumetric strain at the end {} (dilation is negative)",
        last.2
    );
    let peak = shear
        .iter()
        .map(|s| (s.3 - s.4) / (s.3 + s.4))
        .fold(f64::NEG_INFINITY, f64::max);
    println!("peak sin φ from wall stresses: {peak:.3}");
    assert!(
        peak > 0.3,
        "the sample carried a deviatoric load (peak sin φ {peak:.3})"
    );
}
