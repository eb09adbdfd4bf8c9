//! Files written by runs: CSV time series and the JSON summary.

pub mod csv;
