//! Fidelity presets (scene key `fidelity`, CLI `--fidelity`): named sets of the knobs that
//! trade speed for accuracy, measured against a fine reference by `crumble trade-study`
//! (docs/speed-accuracy.md).

use serde::{Deserialize, Serialize};

use super::spec::{DEFAULT_DT_FRACTION, SceneSpec, TimeSpec};

/// A named set of speed/accuracy knobs. It replaces the scene's `time.dt` and
/// `time.dt_fraction` (draft keeps the scene's own step where that is the larger) and scales
/// its biaxial strain rate; everything else is the scene's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fidelity {
    /// dt = 0.6·dt_crit, or the scene's own step where that is larger, and 2.5× the scene's
    /// strain rate (the inertial number stays below the quasi-static bound 1e-3 for the paper's
    /// presets): for a first look, never a smaller step than the scene's own. At 0.9·dt_crit
    /// the step guard refuses paper-a-small once it is confined (the stability limit of its
    /// springs is lower; docs/speed-accuracy.md). The full `paper-b` takes 0.8·dt_crit; at
    /// 0.6 its compaction did not settle (one fragment kept vibrating under the
    /// area-over-chord law until `biaxial.max_stage_time` stopped it), at its own 0.8 and at
    /// balanced's 0.5 it does.
    Draft,
    /// dt = 0.5·dt_crit at the scene's strain rate.
    Balanced,
    /// dt = 0.1·dt_crit at the scene's strain rate: the trade study's reference.
    Accurate,
}

impl Fidelity {
    /// Every preset, fastest first.
    pub const ALL: [Self; 3] = [Self::Draft, Self::Balanced, Self::Accurate];

    /// The name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Draft => "draft",
            Self::Balanced => "balanced",
            Self::Accurate => "accurate",
        }
    }

    /// The preset's time step as a fraction of the a-priori dt_crit (for draft, the least:
    /// [`Self::dt_fraction_for`]).
    pub fn dt_fraction(self) -> f64 {
        match self {
            Self::Draft => 0.6,
            Self::Balanced => 0.5,
            Self::Accurate => 0.1,
        }
    }

    /// The factor on the scene's axial strain rate.
    pub fn strain_rate_factor(self) -> f64 {
        match self {
            Self::Draft => 2.5,
            Self::Balanced | Self::Accurate => 1.0,
        }
    }

    /// The time step fraction this preset gives a scene whose own step is `time` (with
    /// a-priori critical step `dt_crit`): draft never takes a smaller step than the scene's own.
    pub fn dt_fraction_for(self, time: &TimeSpec, dt_crit: f64) -> f64 {
        match self {
            Self::Draft => {
                let own = match (time.dt, time.dt_fraction) {
                    (Some(dt), _) => dt / dt_crit,
                    (None, fraction) => fraction.unwrap_or(DEFAULT_DT_FRACTION),
                };
                self.dt_fraction().max(own)
            }
            Self::Balanced | Self::Accurate => self.dt_fraction(),
        }
    }

    /// What the preset sets, in words (for `check` and the reports).
    pub fn describe(self) -> String {
        let or_own = match self {
            Self::Draft => " or the scene's own step if larger",
            Self::Balanced | Self::Accurate => "",
        };
        format!(
            "dt = {} × dt_crit{or_own}, strain rate × {}",
            self.dt_fraction(),
            self.strain_rate_factor()
        )
    }

    /// `spec` with this preset's strain rate in place of its own. The time step is set as the
    /// world is built, from the critical step ([`Self::dt_fraction_for`]).
    pub fn apply(self, mut spec: SceneSpec) -> SceneSpec {
        if let Some(biaxial) = &mut spec.biaxial {
            biaxial.axial_strain_rate *= self.strain_rate_factor();
        }
        spec
    }
}
