//! Stress of an assembly from its contacts, the Love average σ_ij = (1/V) Σ_c f_i l_j
//! (`docs/ARCHITECTURE.md`, "Measurements"; the stress on each wall is
//! [`World::wall_stress`]). Also the per-contact records that this module, [`super::fabric`]
//! and [`super::coordination`] read, oriented between *particles* (clusters of bonded
//! bodies).
//!
//! Compression is positive throughout.

use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul};

use glam::DVec2;

use crate::sim::{Clusters, Contact, World};

/// A symmetric 2×2 tensor (stress in Pa, or a dimensionless fabric tensor).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tensor2 {
    /// Component xx.
    pub xx: f64,
    /// Component yy.
    pub yy: f64,
    /// Component xy (= yx).
    pub xy: f64,
}

impl Tensor2 {
    /// The tensor with components xx, yy, xy.
    pub fn new(xx: f64, yy: f64, xy: f64) -> Self {
        Self { xx, yy, xy }
    }

    /// The symmetric part of the outer product a ⊗ b: T_ij = ½(a_i b_j + a_j b_i).
    pub fn symmetric_outer(a: DVec2, b: DVec2) -> Self {
        Self {
            xx: a.x * b.x,
            yy: a.y * b.y,
            xy: 0.5 * (a.x * b.y + a.y * b.x),
        }
    }

    /// The mean of the two principal values, p = (T_xx + T_yy)/2.
    pub fn mean(&self) -> f64 {
        0.5 * (self.xx + self.yy)
    }

    /// The radius of Mohr's circle, q = √(((T_xx − T_yy)/2)² + T_xy²) = (T₁ − T₃)/2.
    pub fn deviator_radius(&self) -> f64 {
        (0.5 * (self.xx - self.yy)).hypot(self.xy)
    }

    /// The principal values (T₁, T₃) = p ± q with T₁ ≥ T₃ (for a stress, σ₁ the major
    /// compression).
    pub fn principal(&self) -> (f64, f64) {
        let (p, q) = (self.mean(), self.deviator_radius());
        (p + q, p - q)
    }

    /// The direction of the major principal axis, θ₁ = ½·atan2(2T_xy, T_xx − T_yy), rad, in
    /// [0, π) (0 along x, π/2 along y). Undefined (returned as 0) for an isotropic tensor.
    pub fn major_direction(&self) -> f64 {
        axis_angle(0.5 * (2.0 * self.xy).atan2(self.xx - self.yy))
    }

    /// The mobilised friction of a stress, eq. 2 of the paper:
    /// sin φ = (σ₁ − σ₃)/(σ₁ + σ₃) = q/p (0 when p ≤ 0).
    pub fn sin_phi(&self) -> f64 {
        let p = self.mean();
        if p > 0.0 {
            self.deviator_radius() / p
        } else {
            0.0
        }
    }
}

impl Add for Tensor2 {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self::new(self.xx + rhs.xx, self.yy + rhs.yy, self.xy + rhs.xy)
    }
}

impl AddAssign for Tensor2 {
    fn add_assign(&mut self, rhs: Self) {
        *self = *self + rhs;
    }
}

impl Mul<f64> for Tensor2 {
    type Output = Self;
    fn mul(self, rhs: f64) -> Self {
        Self::new(self.xx * rhs, self.yy * rhs, self.xy * rhs)
    }
}

impl Div<f64> for Tensor2 {
    type Output = Self;
    fn div(self, rhs: f64) -> Self {
        Self::new(self.xx / rhs, self.yy / rhs, self.xy / rhs)
    }
}

impl Sum for Tensor2 {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), Add::add)
    }
}

/// An angle folded onto [0, π): an axis direction (θ and θ + π are the same axis).
pub fn axis_angle(theta: f64) -> f64 {
    let folded = theta.rem_euclid(std::f64::consts::PI);
    // rem_euclid may round up to π itself for tiny negative inputs.
    if folded >= std::f64::consts::PI {
        0.0
    } else {
        folded
    }
}

/// One row of the contacts dump: a contact between two particles, or between a particle and a
/// wall, with its force in the contact frame and its branch vector.
///
/// Conventions: the force on j (particle j, or the wall) is `f_n·normal + f_t·t` with
/// t = normal.perp() = (−n_y, n_x). Reversing the roles of i and j (n → −n, t → −t, force on
/// the other side) leaves `f_n` and `f_t` unchanged, so they are properties of the contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// Body on the side of particle i.
    pub body_i: i64,
    /// Body on the side of particle j (−1 for a wall contact).
    pub body_j: i64,
    /// Particle (cluster label) i; the lower label of an interparticle contact.
    pub particle_i: i64,
    /// Particle (cluster label) j (−1 for a wall contact).
    pub particle_j: i64,
    /// Wall index of a wall contact (−1 for an interparticle contact).
    pub wall: i64,
    /// Point of action of the force, m.
    pub point: DVec2,
    /// Unit normal from particle i to particle j (for a wall contact, from the particle into
    /// the wall: minus the wall normal).
    pub normal: DVec2,
    /// Normal force, N, ≥ 0.
    pub f_n: f64,
    /// Tangential force on j along t = (−n_y, n_x), N.
    pub f_t: f64,
    /// Branch vector, m: from particle i's centroid to particle j's (to the contact point, for a
    /// wall contact).
    pub branch: DVec2,
}

impl ContactRecord {
    /// Whether this is a particle–wall contact.
    pub fn is_wall(&self) -> bool {
        self.wall >= 0
    }

    /// The force on j (particle j, or the wall): f = f_n·n + f_t·t, N.
    pub fn force(&self) -> DVec2 {
        self.normal * self.f_n + self.normal.perp() * self.f_t
    }
}

/// The centroid of each particle (cluster), mass-weighted over its bodies:
/// x_p = Σ_k m_k x_k / Σ_k m_k, m.
pub fn particle_centroids(world: &World, clusters: &Clusters) -> Vec<DVec2> {
    let mut moment = vec![DVec2::ZERO; clusters.count()];
    let mut mass = vec![0.0; clusters.count()];
    for (body, &label) in world.bodies().iter().zip(clusters.labels()) {
        moment[label as usize] += body.mass * body.position;
        mass[label as usize] += body.mass;
    }
    moment.iter().zip(&mass).map(|(&s, &m)| s / m).collect()
}

/// The contact records of `world`: first the interparticle contacts (in the World's contact
/// order, each oriented so that `particle_i < particle_j`), then the wall contacts. Contacts
/// between two bodies of the same particle are internal and left out.
pub fn contact_records(world: &World) -> Vec<ContactRecord> {
    let clusters = world.clusters();
    let centroids = particle_centroids(world, &clusters);
    let label = |body: u32| i64::from(clusters.label(body as usize));
    let between_particles = world
        .contacts()
        .iter()
        .filter(|c| label(c.i) != label(c.j))
        .map(|c| {
            // Flipping i and j flips n and t together, so f_n and f_t stay as they are.
            let (i, j, normal) = if label(c.i) < label(c.j) {
                (c.i, c.j, c.normal)
            } else {
                (c.j, c.i, -c.normal)
            };
            let (pi, pj) = (label(i), label(j));
            record(
                c,
                (i, pi),
                (i64::from(j), pj),
                -1,
                normal,
                centroids[pj as usize] - centroids[pi as usize],
            )
        });
    let with_walls = world.wall_contacts().iter().map(|c| {
        let p = label(c.i);
        record(
            c,
            (c.i, p),
            (-1, -1),
            i64::from(c.j),
            -c.normal,
            c.point - centroids[p as usize],
        )
    });
    between_particles.chain(with_walls).collect()
}

/// A record of contact `c` seen from body/particle `i` towards `j` along `normal`.
fn record(
    c: &Contact,
    (body_i, particle_i): (u32, i64),
    (body_j, particle_j): (i64, i64),
    wall: i64,
    normal: DVec2,
    branch: DVec2,
) -> ContactRecord {
    ContactRecord {
        body_i: i64::from(body_i),
        body_j,
        particle_i,
        particle_j,
        wall,
        point: c.point,
        normal,
        f_n: c.normal_force,
        f_t: c.tangential_force,
        branch,
    }
}

/// The average stress of the contacts (Love's formula), compression positive, Pa:
///
/// σ_ij = (1/V) Σ_c ½(f_i^c l_j^c + f_j^c l_i^c),
///
/// with f^c the force on j, l^c the branch vector, and V = A·t the sample's plane area times
/// its thickness, m³ (pass the plain area for a stress per unit thickness, N/m). A particle's
/// moment balance makes the sum symmetric already; the symmetrisation removes what is left of
/// its unbalanced moments.
///
/// Why it is the boundary stress: the mean stress in the sample is
/// −(1/V) Σ_p Σ_{c∈p} (x_c − x_p) ⊗ f_c^{on p}, with any reference point x_p of each particle,
/// since a particle at rest has Σ_c f_c^{on p} = 0. An interparticle contact adds, from its two
/// particles, (x_c − x_i) ⊗ (−f) + (x_c − x_j) ⊗ f = −(x_j − x_i) ⊗ f = −l ⊗ f: the contact
/// point drops out, and the term in σ is l ⊗ f. A wall contact adds
/// −(x_c − x_p) ⊗ f^{on p} = l ⊗ f^{on wall}. Summing the same expression the other way,
/// −Σ_p Σ_c x_c ⊗ f_c^{on p}, the interparticle terms cancel pairwise (same point, opposite
/// forces) and what is left is Σ_{wall c} x_c ⊗ f_c^{on wall}, the boundary stress. So,
/// with the wall contacts included, the two agree exactly for an equilibrated sample
/// (tests/analysis.rs computes the boundary stress independently to check it); the walls'
/// normal stresses ([`World::wall_stress`]) match the diagonal to within the offset of the
/// wall contact points from the wall faces (about half the overlap depth).
pub fn love_stress(records: &[ContactRecord], volume: f64) -> Tensor2 {
    records
        .iter()
        .map(|r| Tensor2::symmetric_outer(r.force(), r.branch))
        .sum::<Tensor2>()
        / volume
}
