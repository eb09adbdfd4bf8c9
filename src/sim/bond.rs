//! [`Bond`]: the glue between two sub-particles of a breakable base particle (the paper's §3.2
//! and eq. 1; docs/ARCHITECTURE.md "Bonds").
//!
//! A bond sits at the midpoint of the common edge (length L). The relative displacement of the
//! two bodies at that point is split into Δn (across the edge, opening positive), Δs (along it)
//! and Δθ. Two load paths, chosen by [`BondModel`]:
//! - `bond-only`: three springs are the only link, F_n = K_n·L·Δn, F_s = K_s·L·Δs, M = K_θ·Δθ,
//!   and the section stresses are over the whole edge (thickness t): σ = F_n/(L·t) (tension
//!   positive), σ_b = 6|M|/(L²·t), τ = |F_s|/(L·t).
//! - `parallel` (PFC's parallel bond): the pieces also touch through a *contact part* over the
//!   whole edge — two compression-only normal springs k_e at the edge's ends (so the pieces
//!   rock and one end can lift off), each half the face contact the contact law would make
//!   over the edge (k_n/2 for area-over-chord) and a tangential spring k_t with stored slip and Coulomb
//!   friction μ·F_c (μ the grains' material friction) — and the *glue* is a patch of width w = λ·L at the midpoint that
//!   resists opening (tension only), sliding and rotation with its own springs, and whose stresses
//!   are over the patch: σ = F_g/(w·t) ≥ 0, σ_b = 6|M_g|/(w²·t), τ = |S_g|/(w·t).
//!
//! Either way the bond fails by its [`FailureCriterion`] (Table 2's strengths).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::body::SubParticle;
use super::contact::{ContactLaw, coulomb_cap, pair_key, slip_work};
use super::stiffness::SpringSet;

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
    /// The pressure of a parallel bond's contact part over the whole edge, F_c/(L·t), Pa
    /// (≥ 0; 0 for a bond-only bond, whose σ already carries the compression).
    #[serde(default)]
    pub contact_pressure: f64,
}

/// How close a bond is to each criterion: stress over strength (1 = failing).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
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
}

/// The paper's modulus of elasticity of the rock (Table 2: 9.0e4 MN/m²), Pa.
pub const PAPER_MODULUS: f64 = 9.0e10;

/// How a bond's section stresses are judged against its strength (scene key
/// `bonds.criterion`). Every judgement goes through [`FailureCriterion::utilisation`], which
/// dispatches on this choice in one place; a new criterion is a new variant, its arm there, its
/// scene key and its tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FailureCriterion {
    /// `coulomb-capped` (the paper's, the default): Coulomb in shear with a tension cut-off and a
    /// compression cap. Tension (σ + σ_b)/σ_t; compression (−σ + σ_b)/σ_c; shear
    /// τ/(c + μ_b·σ_nc) with the compressive normal stress σ_nc = −σ clamped to [−σ_t, σ_c].
    #[default]
    CoulombCapped,
    /// `coulomb-joint`: as `coulomb-capped`, but the Coulomb term takes the joint's normal
    /// stress, σ_nc = p_c − σ, with p_c the contact part's pressure on the edge (which presses
    /// on the glue patch too, as confinement presses on a cemented rock joint), clamped alike.
    /// For a bond-only bond p_c = 0 and it is `coulomb-capped`.
    CoulombJoint,
}

impl FailureCriterion {
    /// Every criterion, in the order a scene's documentation lists them.
    pub const ALL: [Self; 2] = [Self::CoulombCapped, Self::CoulombJoint];

    /// The criterion's name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Self::CoulombCapped => "coulomb-capped",
            Self::CoulombJoint => "coulomb-joint",
        }
    }

    /// Stress over strength for each failure mode (1 = failing).
    pub fn utilisation(self, strength: &BondStrength, s: &BondStresses) -> Utilisation {
        let normal_compression = match self {
            Self::CoulombCapped => -s.sigma,
            Self::CoulombJoint => s.contact_pressure - s.sigma,
        }
        .clamp(-strength.tensile, strength.compressive);
        let shear_strength = strength.cohesion + strength.friction * normal_compression;
        Utilisation {
            tension: (s.sigma + s.sigma_bending) / strength.tensile,
            compression: (-s.sigma + s.sigma_bending) / strength.compressive,
            shear: if shear_strength > 0.0 {
                s.tau / shear_strength
            } else {
                f64::INFINITY
            },
        }
    }

    /// The failure mode if any criterion is exceeded; when several are, the one with the
    /// largest ratio of stress to strength.
    pub fn failure(self, strength: &BondStrength, stresses: &BondStresses) -> Option<BreakMode> {
        let (mode, ratio) = self.utilisation(strength, stresses).governing();
        (ratio > 1.0).then_some(mode)
    }
}

/// Spring constants of one bond (for a parallel bond: of its glue).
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
    /// The springs of a beam section of width `width` (a bond-only bond: the edge length L_b;
    /// a parallel bond's glue: the patch width λ·L): normal spring `normal` (N/m), shear spring
    /// `shear_ratio`·`normal`, and (if `rotational`) the section's K_θ = `normal`·width²/12
    /// (= k̄·t·width³/12 for a stiffness k̄ per unit area).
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

/// Where a parallel bond's glue gets its normal spring (scene key `bonds.glue_stiffness`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GlueStiffness {
    /// `contact` (the default): the glue's normal spring is the bond-only bond's, K_n·L_b = the
    /// bond normal stiffness (by default the contact's k_n) for the whole glue, so λ changes only
    /// the area that carries the stress, not the stiffness.
    #[default]
    Contact,
    /// `modulus`: a stiffness per unit patch area from the rock's modulus E (Table 2),
    /// k̄_n = E/(d_i + d_j) with d the centroid-to-edge distances of the two pieces, so the glue's
    /// normal spring is k̄_n·λ·L·t.
    Modulus,
}

impl GlueStiffness {
    /// Every glue stiffness, in the order of the scene key's documentation.
    pub const ALL: [Self; 2] = [Self::Contact, Self::Modulus];

    /// The choice's name in scene files: `contact` or `modulus`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Contact => "contact",
            Self::Modulus => "modulus",
        }
    }

    /// The glue's normal spring, N/m: `bond_normal` (K_n·L_b of a bond-only bond) for
    /// [`Self::Contact`]; E/(d_i + d_j)·w·t for [`Self::Modulus`], with the patch width `width`,
    /// thickness t and the two centroid-to-edge distances.
    pub fn normal_spring(
        self,
        bond_normal: f64,
        modulus: f64,
        width: f64,
        thickness: f64,
        distances: (f64, f64),
    ) -> f64 {
        match self {
            Self::Contact => bond_normal,
            Self::Modulus => modulus / (distances.0 + distances.1) * width * thickness,
        }
    }
}

/// How a bond joins its two sub-particles (scene key `bonds.model`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum BondModel {
    /// `bond-only`: the bond's springs are the only link; they carry compression, tension, shear
    /// and the whole moment, with stresses over the whole edge.
    BondOnly,
    /// `parallel`: a contact part over the whole edge beside a glue patch (see the module doc).
    Parallel(ParallelBond),
}

/// The part of a parallel bond beyond its glue springs: the patch width and the state of the
/// contact part.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParallelBond {
    /// λ: the glue patch's width over the edge length, 0 < λ ≤ 1.
    pub patch_fraction: f64,
    /// The Coulomb friction μ of the contact part: the grains' material friction, which a
    /// protocol's change of the interparticle friction (frictionless compaction) leaves alone —
    /// the two pieces are one rock until the glue fails.
    pub friction: f64,
    /// Stored slip of the contact part's tangential spring, m: its elastic displacement is
    /// Δs − slip.
    pub slip: f64,
    /// The normal spring at each end of the contact part, N/m: half the spring of the face
    /// contact the contact law would make over the whole edge ([`ContactLaw::face_end_spring`]),
    /// so that an edge closed by δ stores what the ordinary contact that takes over would.
    pub end_stiffness: f64,
}

/// The contact part of a parallel bond under its current load.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactPartLoad {
    /// Compressive normal force F_c of the two end springs together, N (≥ 0).
    pub normal_force: f64,
    /// Elastic energy of the two end springs, J (what an ordinary contact takes over when the
    /// glue fails).
    pub normal_energy: f64,
    /// Tangential force on body j along t, N, |F_t| ≤ μ·F_c.
    pub tangential_force: f64,
    /// The stored slip after this load (the state to keep if the step is taken), m.
    pub slip: f64,
    /// Energy dissipated by slip in this load, J: F_t·(F_trial − F_t)/k_t.
    pub dissipated: f64,
    /// Force of the contact part alone on body j, N (acting at the bond's point).
    pub force_on_j: DVec2,
    /// Moment of the contact part alone on body j about the bond's point, N·m.
    pub moment_on_j: f64,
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
    /// Spring constants (of the glue, for a parallel bond).
    pub stiffness: BondStiffness,
    /// The load path: bond-only, or parallel with its contact part.
    pub model: BondModel,
    /// Strength.
    pub strength: BondStrength,
    /// How its stresses are judged against its strength.
    pub criterion: FailureCriterion,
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
    /// Elastic energy of the whole bond, J: ½K_n L_b Δn² + ½K_s L_b Δs² + ½K_θ Δθ² (only the
    /// opening counts for a parallel bond's glue), plus a parallel bond's contact part.
    pub energy: f64,
    /// A parallel bond's contact part (`None` for bond-only).
    pub contact: Option<ContactPartLoad>,
    /// Δn: how far the bond points have moved apart across the edge, m (opening positive).
    pub opening: f64,
    /// Δs: how far they have slid along the edge, m.
    pub sliding: f64,
}

impl BondLoad {
    /// The force on body j and moment about [`BondLoad::point`] that act once the glue has
    /// failed in this step: a parallel bond's contact part still acts (it is a contact); a
    /// bond-only bond carries nothing.
    pub fn after_glue_failure(&self) -> (DVec2, f64) {
        self.contact
            .map_or((DVec2::ZERO, 0.0), |c| (c.force_on_j, c.moment_on_j))
    }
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
        (stiffness, model): (BondStiffness, BondModel),
        (strength, criterion): (BondStrength, FailureCriterion),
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
            model,
            strength,
            criterion,
            broken: None,
        }
    }

    /// Sort key (i, j) packed like a contact's.
    pub fn key(&self) -> u64 {
        pair_key(self.i, self.j)
    }

    /// Stress over strength for each failure mode under `stresses`, by the bond's criterion.
    pub fn utilisation(&self, stresses: &BondStresses) -> Utilisation {
        self.criterion.utilisation(&self.strength, stresses)
    }

    /// The failure mode under `stresses`, if the bond's criterion says it fails.
    pub fn failure(&self, stresses: &BondStresses) -> Option<BreakMode> {
        self.criterion.failure(&self.strength, stresses)
    }

    /// Whether the bond still holds.
    pub fn is_intact(&self) -> bool {
        self.broken.is_none()
    }

    /// The bond's response at the current poses of its two bodies, given the contact law
    /// (a parallel bond's contact part uses its k_n and k_t).
    ///
    /// The bond points p_i, p_j move with their bodies; d = p_j − p_i is split along the edge
    /// normal n (body i's, turned by half the relative rotation) into Δn = d·n and Δs = d·t,
    /// and Δθ = θ_j − θ_i − θ_ref.
    pub fn load(
        &self,
        body_i: &SubParticle,
        body_j: &SubParticle,
        contact: &ContactLaw,
    ) -> BondLoad {
        self.load_turned(
            (body_i, body_i.rotation()),
            (body_j, body_j.rotation()),
            contact,
        )
    }

    /// [`Self::load`] from the two bodies with their rotations ([`SubParticle::rotation`])
    /// already computed: the World keeps each body's for the step.
    pub fn load_turned(
        &self,
        body_i: TurnedBody<'_>,
        body_j: TurnedBody<'_>,
        contact: &ContactLaw,
    ) -> BondLoad {
        let kinematics = self.kinematics(body_i, body_j);
        match self.model {
            BondModel::BondOnly => self.bond_only_load(&kinematics),
            BondModel::Parallel(parallel) => self.parallel_load(&kinematics, &parallel, contact),
        }
    }

    /// The bond points, the edge frame and Δn, Δs, Δθ at the current poses.
    fn kinematics(
        &self,
        (body_i, turn_i): TurnedBody<'_>,
        (body_j, turn_j): TurnedBody<'_>,
    ) -> BondKinematics {
        let p_i = body_i.position + turn_i.rotate(self.anchor_i);
        let p_j = body_j.position + turn_j.rotate(self.anchor_j);
        let rotation = body_j.angle - body_i.angle - self.reference_angle;
        let normal = DVec2::from_angle(body_i.angle + 0.5 * rotation).rotate(self.normal_i);
        let tangent = normal.perp();
        let d = p_j - p_i;
        BondKinematics {
            p_i,
            p_j,
            angle_i: body_i.angle,
            turn_i,
            rotation,
            normal,
            tangent,
            dn: d.dot(normal),
            ds: d.dot(tangent),
        }
    }

    /// Bond-only: the three springs on Δn, Δs, Δθ. Force on j: −(F_n·n + F_s·t), moment on
    /// j: −M.
    fn bond_only_load(&self, k: &BondKinematics) -> BondLoad {
        let s = &self.stiffness;
        let normal_force = s.normal * k.dn;
        let shear_force = s.shear * k.ds;
        let moment = s.rotational * k.rotation;
        BondLoad {
            point: 0.5 * (k.p_i + k.p_j),
            force_on_j: -(k.normal * normal_force + k.tangent * shear_force),
            moment_on_j: -moment,
            normal_force,
            shear_force,
            moment,
            energy: 0.5
                * (s.normal * k.dn * k.dn
                    + s.shear * k.ds * k.ds
                    + s.rotational * k.rotation * k.rotation),
            contact: None,
            opening: k.dn,
            sliding: k.ds,
        }
    }

    /// Parallel: the glue (tension-only normal spring on Δn, shear spring on Δs, rotational
    /// spring on Δθ) beside the contact part (compression-only springs k_e at the two edge
    /// ends, a tangential spring k_t on Δs − slip capped at μ·F_c).
    fn parallel_load(
        &self,
        k: &BondKinematics,
        parallel: &ParallelBond,
        law: &ContactLaw,
    ) -> BondLoad {
        let point = 0.5 * (k.p_i + k.p_j);
        let s = &self.stiffness;
        let opening = k.dn.max(0.0);
        let normal_force = s.normal * opening;
        let shear_force = s.shear * k.ds;
        let moment = s.rotational * k.rotation;
        let glue_force = -(k.normal * normal_force + k.tangent * shear_force);
        let glue_energy = 0.5
            * (s.normal * opening * opening
                + s.shear * k.ds * k.ds
                + s.rotational * k.rotation * k.rotation);
        let (contact, part_energy) = self.contact_part(k, parallel, law, point);
        BondLoad {
            point,
            force_on_j: glue_force + contact.force_on_j,
            moment_on_j: -moment + contact.moment_on_j,
            normal_force,
            shear_force,
            moment,
            energy: glue_energy + part_energy,
            contact: Some(contact),
            opening: k.dn,
            sliding: k.ds,
        }
    }

    /// A parallel bond's contact part and its elastic energy: at each end e = ±L/2 along the
    /// edge, the closure −Δn_e of the two end points (which rock with Δθ) pushes j away with
    /// k_e·max(−Δn_e, 0); the tangential spring −k_t·(Δs − slip) is capped at μ·F_c and the
    /// slip moves on by what exceeds the cap.
    fn contact_part(
        &self,
        k: &BondKinematics,
        parallel: &ParallelBond,
        law: &ContactLaw,
        point: DVec2,
    ) -> (ContactPartLoad, f64) {
        let end_spring = parallel.end_stiffness;
        let half = 0.5 * self.length;
        let edge_i = k.turn_i.rotate(self.normal_i.perp());
        let edge_j = DVec2::from_angle(k.angle_i + k.rotation).rotate(self.normal_i.perp());
        let mut force_on_j = DVec2::ZERO;
        let mut moment_on_j = 0.0;
        let mut normal_force = 0.0;
        let mut energy = 0.0;
        for side in [-1.0, 1.0] {
            let end_i = k.p_i + side * half * edge_i;
            let end_j = k.p_j + side * half * edge_j;
            let closure = -(end_j - end_i).dot(k.normal);
            if closure > 0.0 {
                let f = end_spring * closure;
                let force = k.normal * f;
                force_on_j += force;
                moment_on_j += (0.5 * (end_i + end_j) - point).perp_dot(force);
                normal_force += f;
                energy += 0.5 * end_spring * closure * closure;
            }
        }
        let k_t = law.tangential_stiffness;
        let trial = -k_t * (k.ds - parallel.slip);
        let tangential_force = coulomb_cap(trial, parallel.friction, normal_force);
        force_on_j += k.tangent * tangential_force;
        let normal_energy = energy;
        energy += 0.5 * tangential_force * tangential_force / k_t;
        let part = ContactPartLoad {
            normal_force,
            normal_energy,
            tangential_force,
            slip: k.ds + tangential_force / k_t,
            dissipated: slip_work(trial, tangential_force, k_t),
            force_on_j,
            moment_on_j,
        };
        (part, energy)
    }

    /// The width of the section that carries the bond's stresses, m: the edge length for
    /// bond-only, the glue patch λ·L for parallel.
    pub fn section_width(&self) -> f64 {
        match self.model {
            BondModel::BondOnly => self.length,
            BondModel::Parallel(p) => p.patch_fraction * self.length,
        }
    }

    /// The stiffest translational spring (N/m) and the rotational stiffness (N·m/rad) of the
    /// bond, for the a-priori critical time step: bond-only, its own springs; parallel, the
    /// glue and the contact part in parallel (normal 2k_e + K_n with k_e the end springs, shear
    /// k_t + K_s, rotation 2k_e·(L/2)² + K_θ from the two end springs at ±L/2).
    pub fn springs(&self, law: &ContactLaw) -> (f64, f64) {
        let s = &self.stiffness;
        match self.model {
            BondModel::BondOnly => (s.normal.max(s.shear), s.rotational),
            BondModel::Parallel(p) => (
                (2.0 * p.end_stiffness + s.normal).max(law.tangential_stiffness + s.shear),
                self.end_rotation_spring(&p) + s.rotational,
            ),
        }
    }

    /// The rotational stiffness of a parallel bond's two end springs at ±L/2, 2k_e·(L/2)²,
    /// N·m/rad.
    fn end_rotation_spring(&self, parallel: &ParallelBond) -> f64 {
        0.5 * parallel.end_stiffness * self.length * self.length
    }

    /// The springs that can act at once, for the stability limit: bond-only, its own;
    /// parallel, in the normal direction the stiffer of the contact part (2k_e, in
    /// compression) and the glue (K_n, in tension) — never both —, in shear k_t + K_s, in
    /// rotation 2k_e·(L/2)² + K_θ.
    fn acting_springs(&self, law: &ContactLaw) -> BondStiffness {
        let s = self.stiffness;
        match self.model {
            BondModel::BondOnly => s,
            BondModel::Parallel(p) => BondStiffness {
                normal: (2.0 * p.end_stiffness).max(s.normal),
                shear: law.tangential_stiffness + s.shear,
                rotational: self.end_rotation_spring(&p) + s.rotational,
            },
        }
    }

    /// Adds the bond's springs, at its current pose, to the spring set of the stability limit:
    /// normal and shear at the bond point along the edge frame, and the rotational one.
    pub fn add_springs(&self, bodies: &[SubParticle], law: &ContactLaw, springs: &mut SpringSet) {
        let (i, j) = (self.i as usize, self.j as usize);
        let (body_i, body_j) = (&bodies[i], &bodies[j]);
        let k = self.kinematics((body_i, body_i.rotation()), (body_j, body_j.rotation()));
        let point = 0.5 * (k.p_i + k.p_j);
        let s = self.acting_springs(law);
        springs.add_spring(i, Some(j), point, k.normal, s.normal);
        springs.add_spring(i, Some(j), point, k.tangent, s.shear);
        springs.add_rotational(i, j, s.rotational);
    }

    /// Keeps the state a load computed (a parallel bond's slip), once its step is taken.
    pub fn commit(&mut self, load: &BondLoad) {
        if let (BondModel::Parallel(parallel), Some(contact)) = (&mut self.model, &load.contact) {
            parallel.slip = contact.slip;
        }
    }

    /// Section stresses for a load, with out-of-plane thickness t (m), over the section of
    /// width w ([`Bond::section_width`]): σ = F_n/(w·t), σ_b = 6|M|/(w²·t), τ = |F_s|/(w·t).
    pub fn stresses(&self, load: &BondLoad, thickness: f64) -> BondStresses {
        let width = self.section_width();
        let area = width * thickness;
        BondStresses {
            sigma: load.normal_force / area,
            sigma_bending: 6.0 * load.moment.abs() / (width * width * thickness),
            tau: load.shear_force.abs() / area,
            contact_pressure: load
                .contact
                .map_or(0.0, |c| c.normal_force / (self.length * thickness)),
        }
    }
}

/// Where the two bond points are and how they have moved apart.
/// A body and the rotation of its frame at its current angle ([`SubParticle::rotation`]).
pub type TurnedBody<'a> = (&'a SubParticle, DVec2);

struct BondKinematics {
    p_i: DVec2,
    p_j: DVec2,
    /// Body i's angle, rad.
    angle_i: f64,
    /// Body i's rotation (cos θ_i, sin θ_i).
    turn_i: DVec2,
    /// Δθ = θ_j − θ_i − θ_ref, rad.
    rotation: f64,
    /// The edge normal n (from i to j), turned by half the relative rotation.
    normal: DVec2,
    /// t = n.perp().
    tangent: DVec2,
    /// Δn = (p_j − p_i)·n, m (opening positive).
    dn: f64,
    /// Δs = (p_j − p_i)·t, m.
    ds: f64,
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
