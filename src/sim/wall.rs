//! Rigid straight walls: half-planes moved by a prescribed velocity or by a stress servo.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How a wall moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallControl {
    /// The wall stays where it is.
    Fixed,
    /// The wall moves at a constant velocity, m/s.
    Velocity(DVec2),
    /// The wall moves along its normal to hold a normal stress (a servo):
    /// v_n = clamp(gain·(σ_target − σ), ±max_speed), with σ compression-positive.
    Servo {
        /// Target normal stress, Pa (compression positive).
        target_stress: f64,
        /// Servo gain, m/(s·Pa).
        gain: f64,
        /// Largest speed the servo may command, m/s.
        max_speed: f64,
    },
}

/// The length of wall that carries the load, for converting force to stress.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallSpan {
    /// A fixed length, m.
    Fixed(f64),
    /// The distance between two other (parallel) walls, given by their indices — e.g. a
    /// lateral wall of a biaxial box spans the gap between the top and bottom platens.
    BetweenWalls(usize, usize),
}

/// A rigid, straight, infinitely long wall: the half-plane (x − point)·normal ≤ 0 is solid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Name, for messages and output columns.
    pub name: String,
    /// A point on the wall's face, m.
    pub point: DVec2,
    /// Unit normal pointing out of the wall into the free side.
    pub normal: DVec2,
    /// Coulomb friction coefficient between the wall and bodies (0: frictionless).
    pub friction: f64,
    /// How the wall moves.
    pub control: WallControl,
    /// Loaded length, for the stress.
    pub span: WallSpan,
    /// Velocity during the last step, m/s.
    pub velocity: DVec2,
    /// Force the bodies exert on the wall during the last step, N.
    pub force: DVec2,
    /// Distance travelled along the normal since the start, m (positive into the free side).
    pub displacement: f64,
}

impl Wall {
    /// A wall through `point` with unit normal `normal` (normalised here), at rest.
    pub fn new(
        name: impl Into<String>,
        point: DVec2,
        normal: DVec2,
        control: WallControl,
        span: WallSpan,
    ) -> Self {
        Self {
            name: name.into(),
            point,
            normal: normal.normalize(),
            friction: 0.0,
            control,
            span,
            velocity: DVec2::ZERO,
            force: DVec2::ZERO,
            displacement: 0.0,
        }
    }

    /// Signed distance of `x` from the wall face, positive on the free side, m.
    pub fn distance(&self, x: DVec2) -> f64 {
        (x - self.point).dot(self.normal)
    }

    /// Normal stress the bodies put on the wall, σ = −(F·n)/(L·t), Pa (compression positive),
    /// given the loaded length L and the thickness t.
    pub fn normal_stress(&self, loaded_length: f64, thickness: f64) -> f64 {
        if loaded_length <= 0.0 {
            return 0.0;
        }
        -self.force.dot(self.normal) / (loaded_length * thickness)
    }

    /// The velocity this wall's control asks for, given its measured normal stress.
    pub fn commanded_velocity(&self, measured_stress: f64) -> DVec2 {
        match self.control {
            WallControl::Fixed => DVec2::ZERO,
            WallControl::Velocity(v) => v,
            WallControl::Servo {
                target_stress,
                gain,
                max_speed,
            } => {
                let speed = (gain * (target_stress - measured_stress)).clamp(-max_speed, max_speed);
                self.normal * speed
            }
        }
    }
}
