//! The stability guard: what makes a step fail, and the watch on the kinetic energy.

use crate::shown;
use serde::{Deserialize, Serialize};

/// Why a step was refused. The World keeps the state it had before the step.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The time step is above the critical step of central differences.
    #[error(
        "refused to step at step {step}: dt = {:.3} × dt_crit (dt = {dt:.4e} s, dt_crit = {dt_crit:.4e} s, the highest natural frequency of the springs{}); central differences are unstable above dt_crit: lower dt or dt_fraction",
        dt / dt_crit,
        body.map_or(String::new(), |b| format!(", in body {b}"))
    )]
    TimeStepAboveCritical {
        /// The step that was refused.
        step: u64,
        /// The time step, s.
        dt: f64,
        /// The stability limit of the springs at that step, s.
        dt_crit: f64,
        /// The body that moves most in the highest mode.
        body: Option<usize>,
    },
    /// A velocity became NaN or infinite.
    #[error(
        "unstable at step {step}: body {body} has a non-finite velocity; {}",
        time_step
    )]
    NonFinite {
        /// The step that failed.
        step: u64,
        /// The body.
        body: usize,
        /// The time step it was taken with.
        time_step: StepSize,
    },
    /// A body would move a large part of its size in one step.
    #[error(
        "unstable at step {step}: body {body} would move {travel:.3e} m in one step ({} its radius {radius:.3e} m); {}",
        share_of(travel / radius),
        time_step
    )]
    RunawayMotion {
        /// The step that failed.
        step: u64,
        /// The body.
        body: usize,
        /// Distance its farthest vertex would travel, m.
        travel: f64,
        /// Its radius, m.
        radius: f64,
        /// The time step it was taken with.
        time_step: StepSize,
    },
    /// The kinetic energy grew by more than half every step for many steps.
    #[error(
        "unstable at step {step}: kinetic energy grew ×{growth:.3e} over the last {steps} steps; {}",
        time_step
    )]
    EnergyBlowUp {
        /// The step that failed.
        step: u64,
        /// Growth factor over the streak.
        growth: f64,
        /// Length of the streak, steps.
        steps: u32,
        /// The time step it was taken with.
        time_step: StepSize,
    },
    /// A body has gone more than half its radius into a wall.
    #[error(
        "unstable at step {step}: body {body} is {depth:.3e} m into wall {wall:?}, more than half its radius {radius:.3e} m; the contact is far too soft for the load or the run is unstable; {}",
        time_step
    )]
    WallOverlap {
        /// The step that failed.
        step: u64,
        /// The body.
        body: usize,
        /// The wall's name.
        wall: String,
        /// The wall's index among the world's walls.
        wall_index: usize,
        /// Equivalent depth, m.
        depth: f64,
        /// The body's radius, m.
        radius: f64,
        /// The time step it was taken with.
        time_step: StepSize,
    },
    /// Two bodies overlap by more than half the smaller one's radius.
    #[error(
        "unstable at step {step}: bodies {body_i} and {body_j} overlap by {depth:.3e} m, more than half the radius {radius:.3e} m of the smaller; the contact is far too soft for the load or the run is unstable; {}",
        time_step
    )]
    ExcessiveOverlap {
        /// The step that failed.
        step: u64,
        /// First body.
        body_i: usize,
        /// Second body.
        body_j: usize,
        /// Equivalent depth, m.
        depth: f64,
        /// Radius of the smaller body, m.
        radius: f64,
        /// The time step it was taken with.
        time_step: StepSize,
    },
    /// An intact bond's two points have moved apart by more than half the smaller body's
    /// radius.
    #[error(
        "unstable at step {step}: bond {bond} between bodies {body_i} and {body_j} is deformed by Δn = {opening:.3e} m across and Δs = {sliding:.3e} m along its edge, more than half the radius {radius:.3e} m of the smaller body; the bond is far too soft for the load or the run is unstable; {}",
        time_step
    )]
    BondOverstretched {
        /// The step that failed.
        step: u64,
        /// The bond.
        bond: usize,
        /// Its first body.
        body_i: usize,
        /// Its second body.
        body_j: usize,
        /// Δn, m.
        opening: f64,
        /// Δs, m.
        sliding: f64,
        /// Radius of the smaller body, m.
        radius: f64,
        /// The time step it was taken with.
        time_step: StepSize,
    },
}

/// A travel of `ratio` times a radius as a failure quotes it: a percentage of it (`640% of`), or
/// for a runaway far beyond it, a multiple (`1.4e150 times`, not a hundred and fifty digits).
fn share_of(ratio: f64) -> String {
    if 100.0 * ratio < 1e6 {
        format!("{:.0}% of", 100.0 * ratio)
    } else {
        format!("{ratio:.1e} times")
    }
}

/// The time step a failed step was taken with: dt and its ratio to the stability limit of the
/// springs at the time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSize {
    /// The time step, s.
    pub dt: f64,
    /// dt / dt_crit: 0 when no spring bounded dt (no contact or bond acted at the last step).
    pub ratio: f64,
}

/// As a failure quotes it: the ratio, with the advice to lower dt when it is above the critical
/// step; a step no spring bounded, with dt itself (an absurd dt then shows at once).
impl std::fmt::Display for StepSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.ratio == 0.0 {
            return write!(
                f,
                "no spring bounded dt = {:.4e} s (no contact or bond acted at the last step)",
                self.dt
            );
        }
        let advice = if self.ratio >= 1.0 {
            " (above the critical step: lower dt or dt_fraction)"
        } else {
            ""
        };
        write!(
            f,
            "dt = {} × dt_crit{advice}",
            shown::decimals(self.ratio, 3)
        )
    }
}

/// Watches the kinetic energy step by step for exponential growth, the signature of a time
/// step above the stability limit (each step multiplies the energy by a constant factor).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StabilityWatch {
    last_energy: f64,
    streak: u32,
    streak_start_energy: f64,
}

impl StabilityWatch {
    /// Consecutive steps of growth by more than [`Self::GROWTH`] that count as a blow-up.
    pub const STREAK: u32 = 20;
    /// Per-step growth factor that counts towards a streak. Physical motion from rest under
    /// bounded forces grows the energy like t², i.e. by more than ×1.5 per step only in its
    /// first few steps.
    pub const GROWTH: f64 = 1.5;

    /// The watch after observing `energy`, or the total growth if it is a blow-up.
    pub fn observe(&self, energy: f64) -> Result<Self, f64> {
        let growing = self.last_energy > 0.0 && energy > Self::GROWTH * self.last_energy;
        let next = if growing {
            Self {
                last_energy: energy,
                streak: self.streak + 1,
                streak_start_energy: if self.streak == 0 {
                    self.last_energy
                } else {
                    self.streak_start_energy
                },
            }
        } else {
            Self {
                last_energy: energy,
                streak: 0,
                streak_start_energy: 0.0,
            }
        };
        if next.streak >= Self::STREAK {
            Err(energy / next.streak_start_energy)
        } else {
            Ok(next)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failure quotes dt / dt_crit readably at every size: three decimals, a tiny ratio in
    /// exponent form (not "0.000"), the advice to lower dt only above the critical step, and a
    /// ratio of 0 (no spring acted) as what it is.
    #[test]
    fn a_failure_quotes_the_time_step_ratio_at_every_size() {
        let failure = |ratio: f64| {
            StepError::WallOverlap {
                step: 7,
                body: 3,
                wall: "left".to_owned(),
                wall_index: 2,
                depth: 0.01,
                radius: 0.01,
                time_step: StepSize { dt: 2e-5, ratio },
            }
            .to_string()
        };
        assert!(
            failure(0.8).ends_with("dt = 0.800 × dt_crit"),
            "{}",
            failure(0.8)
        );
        assert!(
            failure(1e-7).ends_with("dt = 1.00e-7 × dt_crit"),
            "{}",
            failure(1e-7)
        );
        assert!(
            failure(1.5).ends_with(
                "dt = 1.500 × dt_crit (above the critical step: lower dt or dt_fraction)"
            ),
            "{}",
            failure(1.5)
        );
        assert!(
            failure(0.0).ends_with(
                "no spring bounded dt = 2.0000e-5 s (no contact or bond acted at the last step)"
            ),
            "{}",
            failure(0.0)
        );
    }

    /// A runaway's travel is quoted as a percentage of the body's radius, and one far beyond
    /// it as a multiple in exponent form (not a percentage of a hundred and fifty digits).
    #[test]
    fn a_runaway_quotes_its_travel_against_the_radius_at_every_size() {
        let failure = |travel: f64| {
            StepError::RunawayMotion {
                step: 0,
                body: 2,
                travel,
                radius: 0.01,
                time_step: StepSize {
                    dt: 1e-5,
                    ratio: 0.5,
                },
            }
            .to_string()
        };
        assert!(failure(0.064).contains("(640% of its radius 1.000e-2 m)"));
        assert!(
            failure(1.4e148).contains("(1.4e150 times its radius 1.000e-2 m)"),
            "{}",
            failure(1.4e148)
        );
    }
}
