//! Central-difference (leapfrog) time integration with global mass-proportional damping, as in
//! DISC/POLY: the damping force −c_t·m·v and moment −c_r·I·ω are taken at mid-step, which
//! gives the semi-implicit update
//!
//! v(t + dt/2) = [v(t − dt/2)·(1 − c·dt/2) + (F/m)·dt] / (1 + c·dt/2),
//! x(t + dt) = x(t) + v(t + dt/2)·dt.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Mass-proportional viscous damping coefficients, 1/s (a scene's `[damping]` table; a
/// coefficient left out is 0: no damping).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Damping {
    /// Translational coefficient c_t, 1/s.
    pub translational: f64,
    /// Rotational coefficient c_r, 1/s.
    pub rotational: f64,
}

/// One central-difference velocity update with damping coefficient `c` (1/s):
/// v⁺ = [v⁻·(1 − c·dt/2) + a·dt] / (1 + c·dt/2).
pub fn damped_velocity(previous: f64, acceleration: f64, damping: f64, dt: f64) -> f64 {
    let half = 0.5 * damping * dt;
    (previous * (1.0 - half) + acceleration * dt) / (1.0 + half)
}

/// [`damped_velocity`] for a vector.
pub fn damped_velocity_vec(previous: DVec2, acceleration: DVec2, damping: f64, dt: f64) -> DVec2 {
    let half = 0.5 * damping * dt;
    (previous * (1.0 - half) + acceleration * dt) / (1.0 + half)
}
