//! [`SubParticle`]: one rigid convex polygon with its mass properties and its state.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::geometry::area_properties;

/// A rigid convex polygon: a whole rigid base particle (breakage off) or one piece of a
/// breakable base particle. Its position is the centroid; its vertices are kept in the body
/// frame (centroid at the origin, counter-clockwise).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SubParticle {
    /// Vertices in the body frame, m.
    pub local_vertices: Vec<DVec2>,
    /// Largest distance from the centroid to a vertex, m.
    pub radius: f64,
    /// Area of the polygon, m².
    pub area: f64,
    /// Mass ρ·A·t, kg.
    pub mass: f64,
    /// Polar moment of inertia about the centroid, ρ·t·∫r²dA, kg·m².
    pub inertia: f64,
    /// Index of the base particle this body belongs to.
    pub base: u32,
    /// Position of the centroid at the current step, m.
    pub position: DVec2,
    /// Orientation at the current step, rad (the body frame is rotated by this angle).
    pub angle: f64,
    /// Velocity at the previous half step (central differences), m/s.
    pub velocity: DVec2,
    /// Angular velocity at the previous half step, rad/s.
    pub angular_velocity: f64,
    /// A constant external force applied at the centroid (besides gravity), N.
    pub applied_force: DVec2,
    /// A constant external moment, N·m.
    pub applied_torque: f64,
}

impl SubParticle {
    /// A body from its vertices in world coordinates (convex, counter-clockwise; checked by
    /// the scene), with density ρ (kg/m³) and out-of-plane thickness t (m). It starts at rest
    /// with angle 0, so the body frame is the world frame shifted to the centroid.
    pub fn from_world_polygon(vertices: &[DVec2], density: f64, thickness: f64, base: u32) -> Self {
        let properties = area_properties(vertices);
        let local_vertices: Vec<DVec2> =
            vertices.iter().map(|v| *v - properties.centroid).collect();
        let radius = local_vertices
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        Self {
            local_vertices,
            radius,
            area: properties.area,
            mass: density * thickness * properties.area,
            inertia: density * thickness * properties.polar_moment,
            base,
            position: properties.centroid,
            angle: 0.0,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
            applied_force: DVec2::ZERO,
            applied_torque: 0.0,
        }
    }

    /// Kinetic energy ½mv² + ½Iω², J (with the half-step velocities).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.length_squared()
            + 0.5 * self.inertia * self.angular_velocity * self.angular_velocity
    }

    /// Velocity of the material point at world position `point`: v + ω × (point − x).
    pub fn point_velocity(&self, point: DVec2) -> DVec2 {
        self.velocity + self.angular_velocity * (point - self.position).perp()
    }

    /// The body frame's rotation at the current angle: (cos θ, sin θ).
    pub fn rotation(&self) -> DVec2 {
        DVec2::from_angle(self.angle)
    }

    /// The vertices in world coordinates, in order.
    pub fn world_vertices(&self) -> impl ExactSizeIterator<Item = DVec2> + '_ {
        self.world_vertices_turned(self.rotation())
    }

    /// The vertices in world coordinates with the body frame turned by `rotation` (this
    /// body's [`Self::rotation`], computed once by a caller that needs it again).
    pub fn world_vertices_turned(
        &self,
        rotation: DVec2,
    ) -> impl ExactSizeIterator<Item = DVec2> + '_ {
        self.local_vertices
            .iter()
            .map(move |v| self.position + rotation.rotate(*v))
    }

    /// Appends the vertices in world coordinates to `out` (cleared first is the caller's job).
    pub fn world_vertices_into(&self, out: &mut Vec<DVec2>) {
        out.extend(self.world_vertices());
    }
}
