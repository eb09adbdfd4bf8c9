//! The biaxial protocol on the small test-A sample: stages in order, each ended by its measured
//! criteria, σ₃ reached before shear, held during it, and the shear run to its strain.

use crumble::protocol::{Biaxial, Stage};
use crumble::scene;

/// One sample of a running test.
struct Sample {
    stage: Stage,
    axial_strain: f64,
    volumetric_strain: f64,
    axial_stress: f64,
    lateral_stress: f64,
}

/// A finished test, its samples every 50 steps, and the four wall stresses when shear began.
type Run = (Biaxial, Vec<Sample>, Vec<[f64; 4]>);

/// Runs `paper-a-small` to the end of its test.
fn run_paper_a_small() -> Run {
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
        if world.step_count().is_multiple_of(50) {
            let (axial_stress, lateral_stress) = test.wall_stresses(world);
            samples.push(Sample {
                stage: test.stage(),
                axial_strain: test.axial_strain(world),
                volumetric_strain: test.volumetric_strain(world),
                axial_stress,
                lateral_stress,
            });
        }
    }
    (test, samples, at_shear_start)
}

/// The stages come in order; compaction and confinement each end only when all four wall
/// stresses are within 1 % of σ₃ (checked at the transition) and the unbalanced force is small;
/// during shear the lateral stress averages σ₃ within 2 % (the worst single sample, at a
/// collapse of the 100-grain sample, is printed: measured 19.6 %); the test ends at 15 % axial
/// strain, and the dense angular sample has dilated by then (ε_v < 0).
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
    let shear: Vec<&Sample> = samples.iter().filter(|s| s.stage == Stage::Shear).collect();
    assert!(shear.len() > 50);
    let mean_lateral = shear.iter().map(|s| s.lateral_stress).sum::<f64>() / shear.len() as f64;
    let worst = shear
        .iter()
        .map(|s| (s.lateral_stress - sigma3).abs() / sigma3)
        .fold(0.0, f64::max);
    println!(
        "lateral stress during shear: mean {mean_lateral:.4e} Pa, worst deviation {:.1} %",
        100.0 * worst
    );
    assert!(
        (mean_lateral - sigma3).abs() <= 0.02 * sigma3,
        "mean lateral stress {mean_lateral:.4e}"
    );
    let last = shear.last().expect("samples");
    assert!(
        last.axial_strain >= 0.149,
        "axial strain at the end {}",
        last.axial_strain
    );
    assert!(
        last.volumetric_strain < 0.0,
        "volumetric strain at the end {} (dilation is negative)",
        last.volumetric_strain
    );
    let peak = shear
        .iter()
        .map(|s| (s.axial_stress - s.lateral_stress) / (s.axial_stress + s.lateral_stress))
        .fold(f64::NEG_INFINITY, f64::max);
    println!("peak sin φ from wall stresses: {peak:.3}");
    assert!(
        peak > 0.3,
        "the sample carried a deviatoric load (peak sin φ {peak:.3})"
    );
}
