//! Fidelity presets (scene key `fidelity`, CLI `--fidelity`): named sets of the knobs that
//! trade speed for accuracy, measured against a fine reference by `crumble trade-study`
//! (docs/speed-accuracy.md).

use serde::{Deserialize, Serialize};

use super::spec::SceneSpec;

/// A named set of speed/accuracy knobs. It replaces the scene's `time.dt` and
/// `time.dt_fraction` and scales its biaxial strain rate; everything else is the scene's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fidelity {
    /// dt = 0.6·dt_crit and 2.5× the scene's strain rate (the inertial number stays below
    /// the quasi-static bound 1e-3 for the paper's presets): for a first look. At 0.9·dt_crit
    /// the step guard refuses paper-a-small once it is confined (the stability limit of its
    /// springs is lower; docs/speed-accuracy.md). Its step is smaller than the full
    /// `paper-b`'s own (0.8·dt_crit), whose compaction then does not settle (one fragment keeps
    /// vibrating under the area-over-chord law) until `biaxial.max_stage_time` stops it.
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

    /// The time step as a fraction of the a-priori dt_crit.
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

    /// `spec` with this preset's knobs in place of its own.
    pub fn apply(self, mut spec: SceneSpec) -> SceneSpec {
        spec.time.dt = None;
        spec.time.dt_fraction = Some(self.dt_fraction());
        if let Some(biaxial) = &mut spec.biaxial {
            biaxial.axial_strain_rate *= self.strain_rate_factor();
        }
        spec
    }
}
