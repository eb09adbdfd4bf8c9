//! The measurements of a biaxial test ([`BiaxialSample`]) and its history table
//! ([`columns`]): strains, the contact and wall stresses, sin φ, coordination, fabric and
//! force anisotropies, breakage (`docs/ARCHITECTURE.md`, "Measurements"; compression
//! positive, angles in degrees in the history).

use super::column::Column;
use super::coordination::Coordination;
use super::fabric::Fabric;
use super::history::STAGE;
use super::record::{self, WithWorld, WorldSample};
use super::stress::{ContactRecord, Tensor2, contact_records, love_stress};
use crate::protocol::{Biaxial, Stage};
use crate::sim::World;

/// Name of the axial-strain column.
pub const AXIAL_STRAIN: &str = "axial_strain";
/// Name of the volumetric-strain column.
pub const VOLUMETRIC_STRAIN: &str = "volumetric_strain";
/// Name of the σ_xx column.
pub const SIGMA_XX: &str = "sigma_xx";
/// Name of the σ_yy column.
pub const SIGMA_YY: &str = "sigma_yy";
/// Name of the σ_xy column.
pub const SIGMA_XY: &str = "sigma_xy";
/// Name of the σ₁ column.
pub const SIGMA_1: &str = "sigma_1";
/// Name of the σ₃ column.
pub const SIGMA_3: &str = "sigma_3";
/// Name of the column of sin φ from the contact stress.
pub const SIN_PHI: &str = "sin_phi";
/// Name of the column of σ₁ from the walls.
pub const WALL_SIGMA_1: &str = "wall_sigma_1";
/// Name of the column of σ₃ from the walls.
pub const WALL_SIGMA_3: &str = "wall_sigma_3";
/// Name of the column of sin φ from the walls.
pub const WALL_SIN_PHI: &str = "wall_sin_phi";
/// Name of the coordination-number column.
pub const COORDINATION: &str = "coordination";
/// Name of the column of the coordination number without rattlers.
pub const COORDINATION_NONRATTLER: &str = "coordination_nonrattler";
/// Name of the contact-normal anisotropy column.
pub const A: &str = "a";
/// Name of the column of the direction of a.
pub const THETA_A: &str = "theta_a";
/// Name of the normal-force anisotropy column.
pub const A_N: &str = "a_n";
/// Name of the column of the direction of a_n.
pub const THETA_N: &str = "theta_n";
/// Name of the tangential-force anisotropy column.
pub const A_T: &str = "a_t";
/// Name of the column of the direction of a_t.
pub const THETA_T: &str = "theta_t";
/// Name of the stress–force–fabric sin φ column.
pub const SIN_PHI_SFF: &str = "sin_phi_sff";
/// Name of the column of the largest bond utilisation.
pub const BOND_UTILISATION_MAX: &str = "bond_utilisation_max";
/// Name of the unbalanced-force ratio column.
pub const UNBALANCED_FORCE: &str = "unbalanced_force";

/// Everything a biaxial test measures at one output step.
#[derive(Clone, Debug, PartialEq)]
pub struct BiaxialSample {
    /// The world's own quantities.
    pub world: WorldSample,
    /// The stage the test is in.
    pub stage: Stage,
    /// ε_a = −Δh/h₀ since the start of shear.
    pub axial_strain: f64,
    /// ε_v = −ΔA/A₀ since the start of shear.
    pub volumetric_strain: f64,
    /// The contact stress of the sample, Pa: Love's formula over every contact (walls
    /// included) in the box's volume.
    pub stress: Tensor2,
    /// The mean stresses of opposite walls, Pa: (axial σ_yy, lateral σ_xx).
    pub wall_stresses: (f64, f64),
    /// The coordination numbers of the particles.
    pub coordination: Coordination,
    /// The fabric and force anisotropies of the interparticle contacts.
    pub fabric: Fabric,
    /// The largest stress/strength ratio of any intact bond (0 without bonds).
    pub bond_utilisation_max: f64,
    /// The unbalanced-force ratio ([`World::unbalanced_force_ratio`]).
    pub unbalanced_force: f64,
}

impl WithWorld for BiaxialSample {
    fn world(&self) -> &WorldSample {
        &self.world
    }
}

impl BiaxialSample {
    /// The measurements of `test` on `world` now, and the contact records they were taken
    /// from.
    pub fn measure(world: &World, test: &Biaxial) -> (Self, Vec<ContactRecord>) {
        let records = contact_records(world);
        let sample = Self {
            world: WorldSample::of(world),
            stage: test.stage(),
            axial_strain: test.axial_strain(world),
            volumetric_strain: test.volumetric_strain(world),
            stress: love_stress(&records, test.volume(world)),
            wall_stresses: test.wall_stresses(world),
            coordination: Coordination::of(&records, world.clusters().count()),
            fabric: Fabric::of(&records),
            bond_utilisation_max: largest_bond_utilisation(world),
            unbalanced_force: world.unbalanced_force_ratio(),
        };
        (sample, records)
    }

    /// The principal stresses from the walls, (σ₁, σ₃) = the larger and the smaller of the
    /// axial and lateral wall stresses, Pa.
    pub fn wall_principal(&self) -> (f64, f64) {
        let (axial, lateral) = self.wall_stresses;
        (axial.max(lateral), axial.min(lateral))
    }
}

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
                .utilisation(&world.bond_stresses(k))
                .governing()
                .1
        })
        .fold(0.0, f64::max)
}

/// The history table of a biaxial test, in order.
pub fn columns() -> Vec<Column<BiaxialSample>> {
    let mut columns: Vec<Column<BiaxialSample>> = vec![
        record::step(),
        record::time(),
        Column::new(
            STAGE,
            "",
            "the stage (its name in files; 0 compaction, 1 confinement, 2 shear, 3 done)",
            |s| s.stage as u8 as f64,
        ),
        Column::new(
            AXIAL_STRAIN,
            "",
            "axial strain ε_a = −Δh/h₀ from the start of shear",
            |s| s.axial_strain,
        ),
        Column::new(
            VOLUMETRIC_STRAIN,
            "",
            "volumetric strain ε_v = −ΔA/A₀ from the start of shear (contraction positive)",
            |s| s.volumetric_strain,
        ),
        Column::new(SIGMA_XX, "Pa", "σ_xx from the contacts (Love)", |s| {
            s.stress.xx
        }),
        Column::new(SIGMA_YY, "Pa", "σ_yy from the contacts (Love)", |s| {
            s.stress.yy
        }),
        Column::new(SIGMA_XY, "Pa", "σ_xy from the contacts (Love)", |s| {
            s.stress.xy
        }),
        Column::new(SIGMA_1, "Pa", "major principal stress σ₁ (Love)", |s| {
            s.stress.principal().0
        }),
        Column::new(SIGMA_3, "Pa", "minor principal stress σ₃ (Love)", |s| {
            s.stress.principal().1
        }),
        Column::new(
            SIN_PHI,
            "",
            "mobilised friction sin φ = (σ₁ − σ₃)/(σ₁ + σ₃) from the contacts",
            |s| s.stress.sin_phi(),
        ),
        Column::new(WALL_SIGMA_1, "Pa", "σ₁ from the walls", |s| {
            s.wall_principal().0
        }),
        Column::new(WALL_SIGMA_3, "Pa", "σ₃ from the walls", |s| {
            s.wall_principal().1
        }),
        Column::new(WALL_SIN_PHI, "", "sin φ from the walls", |s| {
            let (sigma_1, sigma_3) = s.wall_principal();
            sin_phi_mobilised(sigma_1, sigma_3)
        }),
        Column::new(
            COORDINATION,
            "",
            "coordination number Z = 2·N_c/N_p of the particles",
            |s| s.coordination.z,
        ),
        Column::new(
            COORDINATION_NONRATTLER,
            "",
            "coordination number without rattlers",
            |s| s.coordination.z_without_rattlers,
        ),
        Column::new(A, "", "contact-normal (fabric) anisotropy a", |s| {
            s.fabric.a
        }),
        Column::new(THETA_A, "deg", "direction θ_a of a", |s| {
            s.fabric.theta_a.to_degrees()
        }),
        Column::new(A_N, "", "normal-force anisotropy a_n", |s| s.fabric.a_n),
        Column::new(THETA_N, "deg", "direction θ_n of a_n", |s| {
            s.fabric.theta_n.to_degrees()
        }),
        Column::new(A_T, "", "tangential-force anisotropy a_t", |s| s.fabric.a_t),
        Column::new(THETA_T, "deg", "direction θ_t of a_t", |s| {
            s.fabric.theta_t.to_degrees()
        }),
        Column::new(
            SIN_PHI_SFF,
            "",
            "stress–force–fabric sin φ = (a + a_n + a_t)/(2 + a·a_n)",
            |s| s.fabric.sin_phi_sff(),
        ),
        record::particles(),
        record::bonds_total(),
    ];
    columns.extend(record::broken());
    let last: [Column<BiaxialSample>; 4] = [
        Column::new(
            BOND_UTILISATION_MAX,
            "",
            "the largest stress/strength ratio of any intact bond (1: failing)",
            |s| s.bond_utilisation_max,
        ),
        record::kinetic_energy(),
        Column::new(
            UNBALANCED_FORCE,
            "",
            "unbalanced-force ratio: mean net force on a body over the mean contact force",
            |s| s.unbalanced_force,
        ),
        record::dt(),
    ];
    columns.extend(last);
    columns
}
