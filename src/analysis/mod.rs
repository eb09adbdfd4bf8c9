//! Measurements taken from a World at output steps, collected into a [`History`] whose
//! columns are one table ([`column`]): the world's own ([`record`]) or a biaxial test's
//! ([`biaxial`]), from the stress ([`stress`]), fabric ([`fabric`]) and coordination
//! ([`coordination`]) of the contacts; and [`wedging`], at a bond's cut ends.

pub mod biaxial;
pub mod column;
pub mod coordination;
pub mod fabric;
pub mod gradation;
pub mod history;
pub mod record;
pub mod stress;
pub mod wedging;

pub use column::{Column, ColumnInfo};
pub use coordination::Coordination;
pub use fabric::{Fabric, Rose, rose, sin_phi_sff};
pub use history::History;
pub use stress::{ContactRecord, Tensor2, contact_records, love_stress};
