//! Measurements taken from a World at output steps, collected into a [`History`].

pub mod history;

pub use history::History;
