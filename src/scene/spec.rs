//! What a scene file says, as plain data (deserialised from TOML with serde).
//!
//! Unknown keys are collected (not rejected one at a time) by [`super::source`], so that a
//! scene with several mistakes reports them all. Every field is optional where a sensible
//! default exists; the defaults are the paper's (Tables 1 and 2, §4) where it gives one. Where
//! the engine has a type of the same shape, the scene deserialises into it and its default is
//! the engine's ([`Damping`], [`CutSpec`], [`BiaxialSpec`], [`BondStrength::PAPER`]). Units are
//! SI throughout.

use serde::Deserialize;

use super::fidelity::Fidelity;
use crate::protocol::BiaxialSpec;
use crate::scene::cutting::CutSpec;
use crate::sim::{BondStrength, ContactLaw, ContactPoint, Damping, NormalLaw};

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct SceneSpec {
    /// Short name, for output files and the preset list.
    #[serde(default)]
    pub name: Option<String>,
    /// One-line description.
    #[serde(default)]
    pub description: Option<String>,
    /// Seed of every random choice in the scene.
    #[serde(default)]
    pub seed: u64,
    /// Out-of-plane thickness t, m.
    #[serde(default = "default_thickness")]
    pub thickness: f64,
    /// Gravity: `true` for (0, −9.81) m/s², `false` for none, or a vector.
    #[serde(default)]
    pub gravity: GravitySpec,
    /// Grain material.
    #[serde(default)]
    pub material: MaterialSpec,
    /// Contact law parameters.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Global damping.
    #[serde(default)]
    pub damping: Damping,
    /// Time step and end condition.
    #[serde(default)]
    pub time: TimeSpec,
    /// A fidelity preset (`"draft"`, `"balanced"`, `"accurate"`): replaces `time.dt` and
    /// `time.dt_fraction` and scales the biaxial strain rate ([`Fidelity`]).
    #[serde(default)]
    pub fidelity: Option<Fidelity>,
    /// Output intervals.
    #[serde(default)]
    pub output: OutputSpec,
    /// Bond strength and stiffness (used when `material.breakage` is on).
    #[serde(default)]
    pub bonds: BondSpec,
    /// How base particles are cut into sub-particles (when `material.breakage` is on).
    #[serde(default)]
    pub cutting: CutSpec,
    /// Rigid walls.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// A biaxial test: the box (its four walls are made from it) and the protocol.
    #[serde(default)]
    pub biaxial: Option<BiaxialSpec>,
    /// Explicit polygons.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Generators of random convex polygons.
    #[serde(default)]
    pub generate: Vec<GeneratorSpec>,
}

fn default_thickness() -> f64 {
    1.0
}

/// Gravity on, off, or a given vector.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum GravitySpec {
    /// `true`: (0, −9.81) m/s²; `false`: none.
    Switch(bool),
    /// An explicit acceleration, m/s².
    Vector([f64; 2]),
}

impl Default for GravitySpec {
    fn default() -> Self {
        Self::Switch(false)
    }
}

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

impl GravitySpec {
    /// The acceleration vector, m/s².
    pub fn vector(&self) -> [f64; 2] {
        match *self {
            Self::Switch(true) => [0.0, -STANDARD_GRAVITY],
            Self::Switch(false) => [0.0, 0.0],
            Self::Vector(v) => v,
        }
    }
}

/// Grain material.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct MaterialSpec {
    /// Density ρ, kg/m³ (the paper's "unit weight" 2500).
    #[serde(default = "default_density")]
    pub density: f64,
    /// Breakable grains: each base particle is cut into bonded sub-particles. Off: each is
    /// one rigid body and no bond is stored.
    #[serde(default)]
    pub breakage: bool,
}

fn default_density() -> f64 {
    2500.0
}

impl Default for MaterialSpec {
    fn default() -> Self {
        Self {
            density: default_density(),
            breakage: false,
        }
    }
}

/// Contact law parameters (`docs/ARCHITECTURE.md`, "The contact law").
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ContactSpec {
    /// Normal stiffness k_n, N/m.
    #[serde(default = "default_stiffness")]
    pub normal_stiffness: f64,
    /// Tangential stiffness k_t, N/m.
    #[serde(default = "default_stiffness")]
    pub tangential_stiffness: f64,
    /// Coulomb friction coefficient μ between grains.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Point of action: `"overlap-centroid"` (the default, [`ContactPoint::default`]) or
    /// `"chord-midpoint"`.
    #[serde(default)]
    pub point: ContactPoint,
    /// The normal force law: `"area-over-chord"` (the default, [`NormalLaw::default`]) or the
    /// energy-conserving `"overlap-potential"` (docs/contact-law.md).
    #[serde(default)]
    pub law: NormalLaw,
}

/// k_n and k_t of the paper's Table 1, N/m.
fn default_stiffness() -> f64 {
    2.0e7
}

/// μ of the paper's Table 1.
fn default_friction() -> f64 {
    0.5
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self {
            normal_stiffness: default_stiffness(),
            tangential_stiffness: default_stiffness(),
            friction: default_friction(),
            point: ContactPoint::default(),
            law: NormalLaw::default(),
        }
    }
}

impl ContactSpec {
    /// The engine's contact law with these parameters.
    pub fn contact_law(&self) -> ContactLaw {
        ContactLaw {
            law: self.law,
            normal_stiffness: self.normal_stiffness,
            tangential_stiffness: self.tangential_stiffness,
            friction: self.friction,
            point: self.point,
        }
    }
}

/// Bond strength and stiffness (`docs/ARCHITECTURE.md`, "Bonds"). The strengths default to the
/// paper's Table 2, [`BondStrength::PAPER`].
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct BondSpec {
    /// Tensile strength σ_t, Pa.
    #[serde(default = "default_tensile")]
    pub tensile_strength: f64,
    /// Compressive strength σ_c, Pa.
    #[serde(default = "default_compressive")]
    pub compressive_strength: f64,
    /// Shear intercept c, Pa.
    #[serde(default = "default_cohesion")]
    pub cohesion: f64,
    /// Friction coefficient μ_b of the bond's shear criterion.
    #[serde(default = "default_bond_friction")]
    pub friction: f64,
    /// Normal spring K_n·L_b, N/m (default: the contact's k_n).
    #[serde(default)]
    pub normal_stiffness: Option<f64>,
    /// K_s/K_n (default: the contact's k_t/k_n).
    #[serde(default)]
    pub shear_ratio: Option<f64>,
    /// Whether bonds have the rotational spring K_θ = K_n·L_b³/12.
    #[serde(default = "default_true")]
    pub rotational: bool,
    /// The failure criterion: `"coulomb-capped"` (default, the paper's) or `"coulomb-joint"`
    /// (the Coulomb term takes the contact part's pressure on the edge too).
    #[serde(default)]
    pub criterion: crate::sim::FailureCriterion,
    /// The load path: `"bond-only"` (default) or `"parallel"`.
    #[serde(default)]
    pub model: BondModelSpec,
    /// λ: a parallel bond's glue patch width over the edge length, 0 < λ ≤ 1 (required with
    /// `model = "parallel"`).
    #[serde(default)]
    pub patch_fraction: Option<f64>,
    /// Where a parallel bond's glue gets its normal spring: `"contact"` (default) or
    /// `"modulus"`.
    #[serde(default)]
    pub glue_stiffness: crate::sim::GlueStiffness,
    /// E, Pa, for `glue_stiffness = "modulus"` (default: Table 2's 9.0e10).
    #[serde(default = "default_modulus")]
    pub modulus: f64,
}

/// The scene's choice of bond model (its parameters are separate keys of `[bonds]`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BondModelSpec {
    /// `bond-only`: the bond is the only link.
    #[default]
    BondOnly,
    /// `parallel`: a contact part beside a glue patch of width λ·L.
    Parallel,
}

fn default_modulus() -> f64 {
    crate::sim::bond::PAPER_MODULUS
}

fn default_tensile() -> f64 {
    BondStrength::PAPER.tensile
}

fn default_compressive() -> f64 {
    BondStrength::PAPER.compressive
}

fn default_cohesion() -> f64 {
    BondStrength::PAPER.cohesion
}

fn default_bond_friction() -> f64 {
    BondStrength::PAPER.friction
}

fn default_true() -> bool {
    true
}

impl Default for BondSpec {
    fn default() -> Self {
        Self {
            tensile_strength: default_tensile(),
            compressive_strength: default_compressive(),
            cohesion: default_cohesion(),
            friction: default_bond_friction(),
            normal_stiffness: None,
            shear_ratio: None,
            rotational: default_true(),
            criterion: crate::sim::FailureCriterion::default(),
            model: BondModelSpec::default(),
            patch_fraction: None,
            glue_stiffness: crate::sim::GlueStiffness::default(),
            modulus: default_modulus(),
        }
    }
}

impl BondSpec {
    /// The engine's bond strength with these parameters.
    pub fn strength(&self) -> BondStrength {
        BondStrength {
            tensile: self.tensile_strength,
            compressive: self.compressive_strength,
            cohesion: self.cohesion,
            friction: self.friction,
        }
    }
}

/// Mass-proportional damping coefficients, 1/s.
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
pub struct DampingSpec {
    /// Translational c_t, 1/s.
    #[serde(default)]
    pub translational: f64,
    /// Rotational c_r, 1/s.
    #[serde(default)]
    pub rotational: f64,
}

/// Time step and end condition.
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
pub struct TimeSpec {
    /// Time step, s. Give this or `dt_fraction`.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Time step as a fraction of the critical step (default 0.2 when `dt` is absent).
    #[serde(default)]
    pub dt_fraction: Option<f64>,
    /// End after this many steps.
    #[serde(default)]
    pub steps: Option<u64>,
    /// End after this much simulated time, s.
    #[serde(default)]
    pub duration: Option<f64>,
    /// Also end as soon as every bond has broken.
    #[serde(default)]
    pub until_all_bonds_broken: bool,
}

/// Default time step as a fraction of the critical step.
pub const DEFAULT_DT_FRACTION: f64 = 0.2;

/// How often results are written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct OutputSpec {
    /// A history row every this many steps.
    #[serde(default = "default_output_every")]
    pub every: u64,
}

fn default_output_every() -> u64 {
    100
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            every: default_output_every(),
        }
    }
}

/// A rigid straight wall: the half-plane behind `point` along −`normal` is solid.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct WallSpec {
    /// Name (unique), used by `span` and in outputs.
    pub name: String,
    /// A point on the face, m.
    pub point: [f64; 2],
    /// Normal pointing into the free side (normalised on load).
    pub normal: [f64; 2],
    /// Friction coefficient with grains (default 0: frictionless).
    #[serde(default)]
    pub friction: f64,
    /// Constant velocity, m/s (velocity control). Absent with neither this nor `servo`: fixed.
    #[serde(default)]
    pub velocity: Option<[f64; 2]>,
    /// Stress control.
    #[serde(default)]
    pub servo: Option<ServoSpec>,
    /// Loaded length for the stress, m …
    #[serde(default)]
    pub length: Option<f64>,
    /// … or the names of two walls whose distance is the loaded length.
    #[serde(default)]
    pub span: Option<[String; 2]>,
}

/// A stress servo: v_n = clamp(gain·(σ_target − σ), ±max_speed).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ServoSpec {
    /// Target normal stress, Pa (compression positive).
    pub target_stress: f64,
    /// Gain, m/(s·Pa).
    pub gain: f64,
    /// Largest speed, m/s.
    pub max_speed: f64,
}

/// One explicit polygon, or (breakable) one base particle given as its sub-particles.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct BodySpec {
    /// Vertices in world coordinates, counter-clockwise, convex, m.
    #[serde(default)]
    pub vertices: Option<Vec<[f64; 2]>>,
    /// Instead of `vertices`, for a breakable material: the sub-particles (each convex,
    /// counter-clockwise); bonds go on every edge two of them share.
    #[serde(default)]
    pub pieces: Option<Vec<Vec<[f64; 2]>>>,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 2],
    /// Initial angular velocity, rad/s.
    #[serde(default)]
    pub angular_velocity: f64,
    /// Breakage lines (each through two points), for a breakable material; without them the
    /// body is cut at random by `[cutting]`.
    #[serde(default)]
    pub cuts: Option<Vec<[[f64; 2]; 2]>>,
}

/// Random convex polygons placed without overlap in a rectangle.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct GeneratorSpec {
    /// How many polygons.
    pub count: usize,
    /// Lower-left corner of the region, m.
    pub min: [f64; 2],
    /// Upper-right corner of the region, m.
    pub max: [f64; 2],
    /// Range of the polygon size (diameter of the circumscribed circle), m.
    pub size: [f64; 2],
    /// Range of vertex counts (inclusive).
    #[serde(default = "default_vertex_range")]
    pub vertices: [usize; 2],
    /// Largest elongation: vertices lie on an ellipse whose minor/major axis ratio is drawn
    /// from [1 − elongation, 1].
    #[serde(default = "default_elongation")]
    pub elongation: f64,
    /// Seed for this generator (default: the scene seed).
    #[serde(default)]
    pub seed: Option<u64>,
}

fn default_vertex_range() -> [usize; 2] {
    [4, 6]
}

fn default_elongation() -> f64 {
    0.3
}
