//! The engine: rigid convex polygons, soft contacts with Coulomb friction, walls, damping and
//! central-difference time integration. No GUI code; compiles for wasm32; f64 throughout.

pub mod body;
pub mod broadphase;
pub mod contact;
pub mod geometry;
pub mod integrate;
pub mod snapshot;
pub mod stability;
pub mod wall;
pub mod world;

pub use body::SubParticle;
pub use contact::{Contact, ContactLaw, ContactPoint};
pub use integrate::Damping;
pub use stability::StepError;
pub use wall::{Wall, WallControl, WallSpan};
pub use world::{World, WorldParams};
