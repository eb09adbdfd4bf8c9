//! The engine: rigid convex polygons, bonds between the sub-particles of breakable particles,
//! soft contacts with Coulomb friction, walls, damping and central-difference time integration. No GUI code; compiles for wasm32; f64 throughout.

pub mod body;
pub mod bond;
pub mod broadphase;
pub mod cluster;
pub mod contact;
pub mod energy;
pub mod geometry;
pub mod integrate;
pub mod integrity;
pub mod overlap_potential;
pub mod phase;
pub mod separation;
pub mod snapshot;
pub mod stability;
pub mod stiffness;
pub mod threads;
pub mod wall;
pub mod world;

pub use body::SubParticle;
pub use bond::{
    Bond, BondModel, BondStiffness, BondStrength, BondStresses, BreakEvent, BreakMode,
    FailureCriterion, GlueStiffness, ParallelBond, Utilisation,
};
pub use cluster::Clusters;
pub use contact::{Contact, ContactLaw, ContactPoint, NormalLaw, PotentialPair};
pub use energy::EnergyLedger;
pub use integrate::Damping;
pub use phase::{Phase, PhaseObserver};
pub use stability::StepError;
pub use wall::{Wall, WallControl, WallSpan};
pub use world::{World, WorldParams};
