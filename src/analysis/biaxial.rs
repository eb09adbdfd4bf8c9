//! The measurements of a biaxial test, one row of [`BIAXIAL_COLUMNS`] per output step
//! (DESIGN §4; compression positive, angles in degrees).

use super::coordination::Coordination;
use super::fabric::Fabric;
use super::stress::{ContactRecord, Tensor2, contact_records, love_stress};
use crate::protocol::Biaxial;
use crate::sim::{BreakMode, World};

/// The columns of a biaxial test's history, in order.
pub const BIAXIAL_COLUMNS: [&str; 32] = [
    "step",
    "time",
    "stage",
    "axial_strain",
    "volumetric_strain",
    "sigma_xx",
    "sigma_yy",
    "sigma_xy",
    "sigma_1",
    "sigma_3",
    "sin_phi",
    "wall_sigma_1",
    "wall_sigma_3",
    "wall_sin_phi",
    "coordination",
    "coordination_nonrattler",
    "a",
    "theta_a",
    "a_n",
    "theta_n",
    "a_t",
    "theta_t",
    "sin_phi_sff",
    "particles",
    "bonds_total",
    "broken_tension",
    "broken_compression",
    "broken_shear",
    "bond_utilisation_max",
    "kinetic_energy",
    "unbalanced_force",
    "dt",
];

/// Mobilised friction from two principal stresses: sin φ = (σ₁ − σ₃)/(σ₁ + σ₃) (eq. 2).
pub fn sin_phi_mobilised(sigma_1: f64, sigma_3: f64) -> f64 {
    if sigma_1 + sigma_3 > 0.0 {
        (sigma_1 - sigma_3) / (sigma_1 + sigma_3)
    } else {
        0.0
    }
}

/// The largest stress/strength ratio of any intact bond, over the three criteria (0 without
/// bonds): how close the sample is to its next break.
pub fn largest_bond_utilisation(world: &World) -> f64 {
    (0..world.bonds().len())
        .filter(|&k| world.bonds()[k].is_intact())
        .map(|k| {
            world.bonds()[k]
                .strength
                .utilisation(&world.bond_stresses(k))
                .governing()
                .1
        })
        .fold(0.0, f64::max)
}

/// The contact stress of the sample in its box: Love's formula over every contact (walls
/// included), σ = (1/V)·Σ f ⊗ l.
pub fn sample_stress(world: &World, test: &Biaxial, records: &[ContactRecord]) -> Tensor2 {
    love_stress(records, test.volume(world))
}

/// One row of [`BIAXIAL_COLUMNS`], and the contact records it was measured from. The `stage`
/// value is the stage's index (0 compaction … 3 done); the history writes its name.
pub fn measure(world: &World, test: &Biaxial) -> (Vec<f64>, Vec<ContactRecord>) {
    let records = contact_records(world);
    let stress = sample_stress(world, test, &records);
    let (sigma_1, sigma_3) = stress.principal();
    let (wall_axial, wall_lateral) = test.wall_stresses(world);
    let (wall_1, wall_3) = (wall_axial.max(wall_lateral), wall_axial.min(wall_lateral));
    let clusters = world.clusters();
    let coordination = Coordination::of(&records, clusters.count());
    let fabric = Fabric::of(&records);
    let bonds = world.bonds();
    let broken = |mode: BreakMode| bonds.iter().filter(|b| b.broken == Some(mode)).count() as f64;
    let row = vec![
        world.step_count() as f64,
        world.time(),
        test.stage() as u8 as f64,
        test.axial_strain(world),
        test.volumetric_strain(world),
        stress.xx,
        stress.yy,
        stress.xy,
        sigma_1,
        sigma_3,
        stress.sin_phi(),
        wall_1,
        wall_3,
        sin_phi_mobilised(wall_1, wall_3),
        coordination.z,
        coordination.z_without_rattlers,
        fabric.a,
        fabric.theta_a.to_degrees(),
        fabric.a_n,
        fabric.theta_n.to_degrees(),
        fabric.a_t,
        fabric.theta_t.to_degrees(),
        fabric.sin_phi_sff(),
        clusters.count() as f64,
        bonds.len() as f64,
        broken(BreakMode::Tension),
        broken(BreakMode::Compression),
        broken(BreakMode::Shear),
        largest_bond_utilisation(world),
        world.kinetic_energy(),
        world.unbalanced_force_ratio(),
        world.params().dt,
    ];
    (row, records)
}
