//! Crumble: a 2D Discrete Element Method engine for convex polygon grains that can break.
//!
//! Data flows one way: [`scene`] → [`sim::World`] → [`protocol`] → step → [`analysis`] →
//! [`History`](analysis::History) → [`export`] and [`draw`] → screen or files
//! (`docs/ARCHITECTURE.md`).

pub mod analysis;
#[cfg(feature = "gui")]
pub mod app;
#[cfg(feature = "cli")]
pub mod cli;
pub mod draw;
pub mod export;
pub mod protocol;
pub mod scene;
pub mod shown;
pub mod sim;
pub mod simulation;
