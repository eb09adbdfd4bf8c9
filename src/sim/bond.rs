//! [`Bond`]: the glue between two sub-particles of a breakable base particle (DESIGN §3 "Bonds",
//! the paper's §3.2 and eq. 1).
//!
//! A bond sits at the midpoint of the common edge (length L_b). The relative displacement of the
//! two bodies at that point is split into Δn (across the edge), Δs (along it) and Δθ, resisted
//! by three springs: F_n = K_n·L_b·Δn, F_s = K_s·L_b·Δs, M = K_θ·Δθ. Its section stresses
//! (thickness t) are σ = F_n/(L_b·t) (tension positive), σ_b = 6|M|/(L_b²·t) and
//! τ = |F_s|/(L_b·t); it fails in tension, compression or shear by the criteria of
//! [`BondStrength::failure`].

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::body::SubParticle;
use super::contact::pair_key;

/// How a bond failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BreakMode {
    /// σ + σ_b exceeded the tensile strength σ_t.
    Tension,
    /// −σ + σ_b exceeded the compressive strength σ_c.
    Compression,
    /// τ exceeded the Coulomb strength c + μ_b·σ_nc.
    Shear,
}

impl BreakMode {
    /// All modes, in the order of the output columns.
    pub const ALL: [Self; 3] = [Self::Tension, Self::Compression, Self::Shear];

    /// The mode's name in files: `tension`, `compression` or `shear`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tension => "tension",
            Self::Compression => "compression",
            Self::Shear => "shear",
        }
    }
}

/// Strength of a bond: Coulomb in shear with a tension cut-off and a compression cap.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondStrength {
    /// Tensile strength σ_t (Brazilian), Pa.
    pub tensile: f64,
    /// Compressive strength σ_c (unconfined), Pa.
    pub compressive: f64,
    /// Cohesion (shear intercept) c, Pa.
    pub cohesion: f64,
    /// Friction coefficient μ_b of the shear criterion.
    pub friction: f64,
}

/// Section stresses of a bond, Pa.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct BondStresses {
    /// Normal stress σ = F_n/(L_b·t), tension positive.
    pub sigma: f64,
    /// Bending stress σ_b = 6|M|/(L_b²·t) (the extreme fibre), ≥ 0.
    pub sigma_bending: f64,
    /// Shear stress τ = |F_s|/(L_b·t), ≥ 0.
    pub tau: f64,
}

/// How close a bond is to each criterion: stress over strength (1 = failing).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Utilisation {
    /// (σ + σ_b)/σ_t.
    pub tension: f64,
    /// (−σ + σ_b)/σ_c.
    pub compression: f64,
    /// τ/(c + μ_b·σ_nc).
    pub shear: f64,
}

impl Utilisation {
    /// The largest of the three ratios and its mode.
    pub fn governing(&self) -> (BreakMode, f64) {
        let mut best = (BreakMode::Tension, self.tension);
        for (mode, ratio) in [
            (BreakMode::Compression, self.compression),
            (BreakMode::Shear, self.shear),
        ] {
            if ratio > best.1 {
                best = (mode, ratio);
            }
        }
        best
    }
}

impl BondStrength {
    /// The paper's rock (Table 2): σ_c = 350 MPa, σ_t = 35 MPa, c = 75 MPa, μ_b = 1.60.
    pub const PAPER: Self = Self {
        tensile: 35.0e6,
        compressive: 350.0e6,
        cohesion: 75.0e6,
        friction: 1.60,
    };

    /// Stress over strength for each criterion:
    /// tension (σ + σ_b)/σ_t; compression (−σ + σ_b)/σ_c; shear τ/(c + μ_b·σ_nc) with the
    /// compressive normal stress σ_nc = −σ clamped to [−σ_t, σ_c].
    pub fn utilisation(&self, s: &BondStresses) -> Utilisation {
        let normal_compression = (-s.sigma).clamp(-self.tensile, self.compressive);
        let shear_strength = self.cohesion + self.friction * normal_compression;
        Utilisation {
            tension: (s.sigma + s.sigma_bending) / self.tensile,
            compression: (-s.sigma + s.sigma_bending) / self.compressive,
            shear: if shear_strength > 0.0 {
                s.tau / shear_strength
            } else {
                f64::INFINITY
            },
        }
    }

    /// The failure mode if any criterion is exceeded; when several are, the one with the
    /// largest ratio of stress to strength.
    pub fn failure(&self, stresses: &BondStresses) -> Option<BreakMode> {
        let (mode, ratio) = self.utilisation(stresses).governing();
        (ratio > 1.0).then_some(mode)
    }
}

/// Spring constants of one bond.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondStiffness {
    /// Normal spring K_n·L_b, N/m.
    pub normal: f64,
    /// Shear spring K_s·L_b, N/m.
    pub shear: f64,
    /// Rotational spring K_θ, N·m/rad (0: no rotational spring).
    pub rotational: f64,
}

impl BondStiffness {
    /// The default rule of DESIGN §3 for a bond of length L_b: K_n·L_b = `normal`,
    /// K_s/K_n = `shear_ratio`, and (if `rotational`) the beam-section K_θ = K_n·L_b³/12.
    pub fn for_length(normal: f64, shear_ratio: f64, rotational: bool, length: f64) -> Self {
        Self {
            normal,
            shear: normal * shear_ratio,
            rotational: if rotational {
                normal * length * length / 12.0
            } else {
                0.0
            },
        }
    }
}

/// A bond between sub-particles `i < j` of one base particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bond {
    /// First body (lower index).
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// The base particle both belong to.
    pub base: u32,
    /// The bond point in body i's frame.
    pub anchor_i: DVec2,
    /// The bond point in body j's frame.
    pub anchor_j: DVec2,
    /// Unit normal of the common edge in body i's frame, from i towards j.
    pub normal_i: DVec2,
    /// Length of the common edge L_b, m.
    pub length: f64,
    /// θ_j − θ_i when the bond was made, rad.
    pub reference_angle: f64,
    /// Spring constants.
    pub stiffness: BondStiffness,
    /// Strength.
    pub strength: BondStrength,
    /// How it failed, once it has.
    pub broken: Option<BreakMode>,
}

/// The springs' response of one bond at the current positions.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BondLoad {
    /// Where the force acts (midpoint of the two bond points), m.
    pub point: DVec2,
    /// Force on body j, N (the force on i is its opposite).
    pub force_on_j: DVec2,
    /// Moment on body j, N·m (on i, its opposite).
    pub moment_on_j: f64,
    /// Normal force F_n, N, tension positive.
    pub normal_force: f64,
    /// Shear force F_s, N.
    pub shear_force: f64,
    /// Moment M, N·m.
    pub moment: f64,
    /// Elastic energy ½K_n L_b Δn² + ½K_s L_b Δs² + ½K_θ Δθ², J.
    pub energy: f64,
}

impl Bond {
    /// A bond at world point `point` on the common edge of bodies `i < j` (in their current
    /// poses), with the edge's unit normal `normal` pointing from i to j and length `length`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        (i, body_i): (u32, &SubParticle),
        (j, body_j): (u32, &SubParticle),
        point: DVec2,
        normal: DVec2,
        length: f64,
        stiffness: BondStiffness,
        strength: BondStrength,
    ) -> Self {
        let to_local = |body: &SubParticle, v: DVec2| DVec2::from_angle(-body.angle).rotate(v);
        Self {
            i,
            j,
            base: body_i.base,
            anchor_i: to_local(body_i, point - body_i.position),
            anchor_j: to_local(body_j, point - body_j.position),
            normal_i: to_local(body_i, normal),
            length,
            reference_angle: body_j.angle - body_i.angle,
            stiffness,
            strength,
            broken: None,
        }
    }

    /// Sort key (i, j) packed like a contact's.
    pub fn key(&self) -> u64 {
        pair_key(self.i, self.j)
    }

    /// Whether the bond still holds.
    pub fn is_intact(&self) -> bool {
        self.broken.is_none()
    }

    /// Spring forces at the current poses of its two bodies.
    ///
    /// The bond points p_i, p_j move with their bodies; d = p_j − p_i is split along the edge
    /// normal n (body i's, turned by half the relative rotation) into Δn = d·n and Δs = d·t,
    /// and Δθ = θ_j − θ_i − θ_ref. Force on j: −(F_n·n + F_s·t), moment on j: −M.
    pub fn load(&self, body_i: &SubParticle, body_j: &SubParticle) -> BondLoad {
        let p_i = body_i.position + DVec2::from_angle(body_i.angle).rotate(self.anchor_i);
        let p_j = body_j.position + DVec2::from_angle(body_j.angle).rotate(self.anchor_j);
        let rotation = body_j.angle - body_i.angle - self.reference_angle;
        let normal = DVec2::from_angle(body_i.angle + 0.5 * rotation).rotate(self.normal_i);
        let tangent = normal.perp();
        let d = p_j - p_i;
        let (dn, ds) = (d.dot(normal), d.dot(tangent));
        let k = &self.stiffness;
        let normal_force = k.normal * dn;
        let shear_force = k.shear * ds;
        let moment = k.rotational * rotation;
        BondLoad {
            point: 0.5 * (p_i + p_j),
            force_on_j: -(normal * normal_force + tangent * shear_force),
            moment_on_j: -moment,
            normal_force,
            shear_force,
            moment,
            energy: 0.5
                * (k.normal * dn * dn + k.shear * ds * ds + k.rotational * rotation * rotation),
        }
    }

    /// Section stresses for a load, with out-of-plane thickness t (m).
    pub fn stresses(&self, load: &BondLoad, thickness: f64) -> BondStresses {
        let area = self.length * thickness;
        BondStresses {
            sigma: load.normal_force / area,
            sigma_bending: 6.0 * load.moment.abs() / (self.length * self.length * thickness),
            tau: load.shear_force.abs() / area,
        }
    }
}

/// A bond failure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BreakEvent {
    /// The step during which it broke.
    pub step: u64,
    /// Simulated time at that step, s.
    pub time: f64,
    /// Index of the bond.
    pub bond: usize,
    /// Its base particle.
    pub base: u32,
    /// The failure mode.
    pub mode: BreakMode,
    /// The stresses at failure.
    pub stresses: BondStresses,
}
