//! Contacts between unbonded bodies and the contact force law (docs/ARCHITECTURE.md, "The physical model").
//!
//! From the overlap polygon of two bodies: its area A and the chord s₁s₂ joining the points
//! where the boundaries cross (length L). The normal n is perpendicular to the chord and points
//! from body i to body j; the equivalent depth is δ = A/L and the normal force F_n = k_n·δ.
//! The tangential force is incremental, F_t ← F_t − k_t·v_t·dt, carried from step to step in
//! the contact frame and capped at μ·F_n (Coulomb slip, [`coulomb_cap`]).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::geometry::Overlap;
use super::overlap_potential::{self, Field};

/// Where the contact force acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ContactPoint {
    /// The midpoint of the chord s₁s₂ (the line of action of a force derived from the overlap
    /// area alone). It gives a face contact no rocking stiffness: a block resting on a face
    /// rocks and hops at the slightest disturbance (see tests/physics.rs).
    ChordMidpoint,
    /// The centroid of the overlap polygon (default): the force moves towards the deeper side
    /// of a tilted face, a distributed (Winkler-like) rocking stiffness.
    #[default]
    OverlapCentroid,
}

/// How the overlap of two polygons becomes a normal force (scene key `contact.law`). Every use
/// of the law goes through [`ContactLaw`], which dispatches on this choice in one place; a new
/// law is a new variant, its arms here, its scene key and its tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum NormalLaw {
    /// `area-over-chord` (DISC/POLY, the default): the equivalent depth δ = A/L of the overlap
    /// (area A, chord length L) and a linear spring, F_n = k_n·δ. Not derived from a potential:
    /// an oblique frictionless collision can gain or lose energy (see tests/physics.rs).
    #[default]
    AreaOverChord,
    /// `overlap-potential`: the force is the gradient of an energy of the overlap,
    /// E = ∫_{A∩B}(φ_A + φ_B) dA, with φ a potential that is zero on each body's boundary and
    /// grows inwards (module [`overlap_potential`](super::overlap_potential)). Work is
    /// path-independent, so a frictionless, undamped collision keeps its energy; the force
    /// acts on its own line of action (the contact point rule does not apply), and a face
    /// contact has a distributed rocking stiffness.
    OverlapPotential,
}

impl ContactPoint {
    /// The name in scene files (`contact.point`).
    pub fn name(self) -> &'static str {
        match self {
            Self::ChordMidpoint => "chord-midpoint",
            Self::OverlapCentroid => "overlap-centroid",
        }
    }
}

impl NormalLaw {
    /// Every law, in the order a scene's documentation lists them.
    pub const ALL: [Self; 2] = [Self::AreaOverChord, Self::OverlapPotential];

    /// The law's name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Self::AreaOverChord => "area-over-chord",
            Self::OverlapPotential => "overlap-potential",
        }
    }
}

/// Parameters of the contact force law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Which normal force law.
    #[serde(default)]
    pub law: NormalLaw,
    /// Normal stiffness k_n, N/m: F_n = k_n·δ.
    pub normal_stiffness: f64,
    /// Tangential stiffness k_t, N/m.
    pub tangential_stiffness: f64,
    /// Coulomb friction coefficient μ between bodies.
    pub friction: f64,
    /// Where the force acts.
    pub point: ContactPoint,
}

/// Geometry of one contact: where it is, which way it points and how deep it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactFrame {
    /// Point of action of the contact force, m.
    pub point: DVec2,
    /// Unit normal from body i (or the wall) to body j.
    pub normal: DVec2,
    /// Equivalent depth δ = A/L, m.
    pub depth: f64,
    /// Chord length L, m.
    pub chord_length: f64,
    /// The law's normal force, N (≥ 0).
    pub normal_force: f64,
    /// The elastic energy of the normal force, J.
    pub normal_energy: f64,
}

/// One contact of the current step. For a body–body contact `i < j` are body indices; for a
/// wall contact `i` is the body and `j` the wall index (kept in a separate list). The
/// default (bodies 0 and 0, no force) is only what a buffer of contacts holds before the
/// narrow phase writes it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// First body (the lower index; for a wall contact, the body).
    pub i: u32,
    /// Second body (for a wall contact, the wall).
    pub j: u32,
    /// Point of action, m.
    pub point: DVec2,
    /// Unit normal from i to j (for a wall contact, from the wall into the body).
    pub normal: DVec2,
    /// Normal force on j (on the body for a wall), N, ≥ 0.
    pub normal_force: f64,
    /// Tangential force on j along t = (−n_y, n_x), N.
    pub tangential_force: f64,
    /// Equivalent depth δ, m.
    pub depth: f64,
    /// Energy taken by Coulomb slip in the step that made this contact, J ([`slip_work`]; not
    /// saved).
    #[serde(skip)]
    pub dissipated: f64,
    /// Elastic energy of the contact's normal and tangential springs, J
    /// ([`ContactLaw::elastic_energy`], worked out as the contact is made; not saved).
    #[serde(skip)]
    pub elastic_energy: f64,
}

/// What the overlap-potential law reads of a touching pair besides its chord frame.
#[derive(Clone, Copy, Debug)]
pub struct PotentialPair<'a> {
    /// The overlap's vertices, counter-clockwise.
    pub overlap: &'a [DVec2],
    /// Body i's field.
    pub i: Field<'a>,
    /// Body j's field.
    pub j: Field<'a>,
}

impl ContactLaw {
    /// The contact frame of an overlap between body i and body j (centroids `centers`), by
    /// this law. The overlap-potential law also reads `potential`, the overlap's vertices and
    /// the two bodies' fields (the world keeps them for that law; without them it makes no
    /// force).
    pub fn frame_between_bodies(
        &self,
        overlap: &Overlap,
        centers: (DVec2, DVec2),
        potential: Option<PotentialPair<'_>>,
    ) -> Option<ContactFrame> {
        let frame = chord_frame_between_bodies(overlap, centers.0, centers.1, self.point)?;
        match self.law {
            NormalLaw::AreaOverChord => Some(self.linear(frame)),
            NormalLaw::OverlapPotential => {
                let pair = potential?;
                let force = overlap_potential::between_bodies(pair.overlap, pair.i, pair.j)?;
                Some(potential_frame(frame, &force))
            }
        }
    }

    /// The contact frame of an overlap between a body (its vertices, and for the
    /// overlap-potential law its field) and the wall through `wall_point` with unit normal
    /// `wall_normal`, by this law.
    pub fn frame_with_wall(
        &self,
        overlap: &Overlap,
        (vertices, field): (&[DVec2], Option<Field<'_>>),
        wall_point: DVec2,
        wall_normal: DVec2,
    ) -> Option<ContactFrame> {
        let frame = chord_frame_with_wall(overlap, vertices, wall_normal, self.point)?;
        match self.law {
            NormalLaw::AreaOverChord => Some(self.linear(frame)),
            NormalLaw::OverlapPotential => {
                let force = overlap_potential::with_wall(field?, wall_point, wall_normal)?;
                Some(potential_frame(frame, &force))
            }
        }
    }

    /// Whether this law reads the bodies' potential fields ([`overlap_potential::Fields`]).
    pub fn needs_fields(&self) -> bool {
        self.law == NormalLaw::OverlapPotential
    }

    /// The area-over-chord law's force on a chord frame: F_n = k_n·δ, energy ½F_n²/k_n.
    fn linear(&self, frame: ContactFrame) -> ContactFrame {
        let normal_force = linear_normal_force(self.normal_stiffness, frame.depth);
        ContactFrame {
            normal_force,
            normal_energy: 0.5 * normal_force * normal_force / self.normal_stiffness,
            ..frame
        }
    }

    /// The elastic energy stored in a contact of this law at `frame` with the tangential force
    /// `tangential_force`, J: the frame's normal energy (for the area-over-chord law ½F_n²/k_n,
    /// ½k_n·δ² of its linear spring; for the overlap-potential law, the potential's) and
    /// ½F_t²/k_t.
    pub fn elastic_energy(&self, frame: &ContactFrame, tangential_force: f64) -> f64 {
        frame.normal_energy + 0.5 * tangential_force * tangential_force / self.tangential_stiffness
    }

    /// The normal and tangential spring constants of a contact at its current depth, N/m,
    /// for the stability limit (the tangential one is 0 without friction: no force acts).
    pub fn contact_springs(&self, contact: &Contact, friction: f64) -> (f64, f64) {
        let normal = match self.law {
            NormalLaw::AreaOverChord => self.normal_stiffness,
            // The secant F_n/δ with δ = A/L: exact for a face contact (F ∝ δ) and for a
            // vertex wedge (F ∝ δ², δ = A/L half the wedge's depth).
            NormalLaw::OverlapPotential if contact.depth > 0.0 => {
                contact.normal_force / contact.depth
            }
            NormalLaw::OverlapPotential => 0.0,
        };
        let tangential = if friction > 0.0 {
            self.tangential_stiffness
        } else {
            0.0
        };
        (normal, tangential)
    }

    /// Half the normal spring, N/m, of the face contact this law makes between body i and body
    /// j (vertices and centroid each) over their common edge, whose outward normal from i is
    /// `normal` and whose length is `length`: area-over-chord, k_n/2 (F = k_n·δ over any face);
    /// overlap-potential, L·(κ_i + κ_j)/2 with κ the slopes of the two potentials on the fan
    /// triangles of that edge (a face closed by δ stores ½·L·(κ_i + κ_j)·δ²).
    pub fn face_end_spring(
        &self,
        body_i: (&[DVec2], DVec2),
        body_j: (&[DVec2], DVec2),
        normal: DVec2,
        length: f64,
    ) -> f64 {
        match self.law {
            NormalLaw::AreaOverChord => 0.5 * self.normal_stiffness,
            NormalLaw::OverlapPotential => {
                let slope = |(polygon, center): (&[DVec2], DVec2), outward: DVec2| {
                    overlap_potential::edge_slope(polygon, center, self.normal_stiffness, outward)
                };
                0.5 * length * (slope(body_i, normal) + slope(body_j, -normal))
            }
        }
    }

    /// The stiffest spring of the law, N/m: what the critical time step must resolve.
    pub fn stiffest_spring(&self) -> f64 {
        match self.law {
            // A face contact of the potential law over a body's mean edge length has k_n (its
            // longer faces are stiffer; the stability limit of the springs sees that).
            NormalLaw::AreaOverChord | NormalLaw::OverlapPotential => {
                self.normal_stiffness.max(self.tangential_stiffness)
            }
        }
    }
}

impl Contact {
    /// Sort key: contacts are kept ordered by (i, j), packed as i·2³² + j.
    pub fn key(&self) -> u64 {
        pair_key(self.i, self.j)
    }

    /// The contact of pair (i, j) at `frame`: the law's normal force and the incremental
    /// tangential spring with Coulomb slip (friction `friction`), from the relative velocity of
    /// j with respect to i at the contact point and last step's tangential force.
    pub fn from_frame(
        (i, j): (u32, u32),
        frame: &ContactFrame,
        relative_velocity: DVec2,
        previous_tangential: f64,
        law: &ContactLaw,
        friction: f64,
        dt: f64,
    ) -> Self {
        let normal_force = frame.normal_force;
        let k_t = law.tangential_stiffness;
        let trial = previous_tangential - k_t * relative_velocity.dot(frame.normal.perp()) * dt;
        let tangential_force = coulomb_cap(trial, friction, normal_force);
        Self {
            i,
            j,
            point: frame.point,
            normal: frame.normal,
            normal_force,
            tangential_force,
            depth: frame.depth,
            dissipated: slip_work(trial, tangential_force, k_t),
            elastic_energy: law.elastic_energy(frame, tangential_force),
        }
    }

    /// Force on body j (on the body, for a wall contact), N.
    pub fn force(&self) -> DVec2 {
        self.normal * self.normal_force + self.normal.perp() * self.tangential_force
    }
}

/// The pair (i, j) packed into one integer that sorts like the pair: i·2³² + j.
pub fn pair_key(i: u32, j: u32) -> u64 {
    (u64::from(i) << 32) | u64::from(j)
}

/// The contact frame of an overlap between body i (centroid `center_i`) and body j, from its
/// chord: the normal ⟂ the chord, δ = A/L, the force at `point_rule`.
///
/// When one polygon lies wholly inside the other there is no chord; the normal then runs
/// between the centroids and L is the width of the overlap across that normal.
fn chord_frame_between_bodies(
    overlap: &Overlap,
    center_i: DVec2,
    center_j: DVec2,
    point_rule: ContactPoint,
) -> Option<ContactFrame> {
    let towards_j = center_j - center_i;
    match overlap.chord {
        Some((s1, s2)) => {
            let chord = s2 - s1;
            let length = chord.length();
            if length <= 0.0 {
                return None;
            }
            let mut normal = chord.perp() / length;
            if normal.dot(towards_j) < 0.0 {
                normal = -normal;
            }
            let point = match point_rule {
                ContactPoint::ChordMidpoint => 0.5 * (s1 + s2),
                ContactPoint::OverlapCentroid => overlap.centroid,
            };
            Some(ContactFrame {
                point,
                normal,
                depth: overlap.area / length,
                chord_length: length,
                normal_force: 0.0,
                normal_energy: 0.0,
            })
        }
        None => {
            let normal = towards_j.try_normalize().unwrap_or(DVec2::Y);
            // Without crossing points the overlap is a whole polygon: a square-root scale keeps
            // δ = A/L finite and growing with the overlap.
            let length = overlap.area.sqrt();
            Some(ContactFrame {
                point: overlap.centroid,
                normal,
                depth: overlap.area / length,
                chord_length: length,
                normal_force: 0.0,
                normal_energy: 0.0,
            })
        }
    }
}

/// The contact frame of an overlap between a body (vertices `body`) and a wall with unit
/// normal `wall_normal`, from its chord. A body wholly behind the wall (no chord) is pushed out all the same,
/// with L its width along the wall and the force at its centroid.
fn chord_frame_with_wall(
    overlap: &Overlap,
    body: &[DVec2],
    wall_normal: DVec2,
    point_rule: ContactPoint,
) -> Option<ContactFrame> {
    let (length, point) = match overlap.chord {
        Some((s1, s2)) => (
            s1.distance(s2),
            match point_rule {
                ContactPoint::ChordMidpoint => 0.5 * (s1 + s2),
                ContactPoint::OverlapCentroid => overlap.centroid,
            },
        ),
        None => {
            let along = body.iter().map(|v| v.dot(wall_normal.perp()));
            let width = along.clone().fold(f64::NEG_INFINITY, f64::max)
                - along.fold(f64::INFINITY, f64::min);
            (width, overlap.centroid)
        }
    };
    if length <= 0.0 {
        return None;
    }
    Some(ContactFrame {
        point,
        normal: wall_normal,
        depth: overlap.area / length,
        chord_length: length,
        normal_force: 0.0,
        normal_energy: 0.0,
    })
}

/// The potential law's frame: its force's direction, line of action, size and energy, on the
/// chord frame's depth and chord length.
fn potential_frame(chord: ContactFrame, force: &overlap_potential::PotentialForce) -> ContactFrame {
    let normal_force = force.force.length();
    ContactFrame {
        point: force.point,
        normal: force.force / normal_force,
        normal_force,
        normal_energy: force.energy,
        ..chord
    }
}

/// Linear normal spring: F_n = k_n·δ, N.
pub fn linear_normal_force(normal_stiffness: f64, depth: f64) -> f64 {
    normal_stiffness * depth
}

/// The work taken by one step of Coulomb slip, J: the force that acts, F_t, times the slip
/// (F_trial − F_t)/k_t by which the trial of the elastic spring exceeded the cap (≥ 0; zero
/// while the contact sticks, and zero without friction, where no force acts).
pub fn slip_work(trial: f64, tangential_force: f64, tangential_stiffness: f64) -> f64 {
    tangential_force * (trial - tangential_force) / tangential_stiffness
}

/// Coulomb slip: the tangential force `trial` of an elastic spring, capped at |F_t| ≤ μ·F_n.
/// The incremental spring of a contact is F_t ← F_t − k_t·v_t·dt, with v_t = (v_j − v_i)·t at
/// the contact point, then this cap.
pub fn coulomb_cap(trial: f64, friction: f64, normal_force: f64) -> f64 {
    let limit = friction * normal_force;
    trial.clamp(-limit, limit)
}
