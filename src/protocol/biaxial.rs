//! The biaxial test (`docs/ARCHITECTURE.md`, "The biaxial test"): four rigid frictionless
//! walls around the sample, driven through [`Stage::Compaction`] → [`Stage::Confinement`] →
//! [`Stage::Shear`] → [`Stage::Done`], each transition taken on measured criteria.
//!
//! - Compaction: all four walls servo to σ₃ with the grains' friction switched off (or to
//!   `compaction_friction`), so the sample packs densely.
//! - Confinement: the grains' friction is restored and the walls servo to σ₃ until every wall
//!   stress is within tolerance and the sample is in equilibrium.
//! - Shear: top and bottom move towards each other at the constant axial strain rate (of the
//!   height at the start of shear); the lateral walls keep servoing to σ₃.
//! - Done at `max_axial_strain`; the walls stop.
//!
//! The servo gain is set every step from the wall's contact count so that one step corrects
//! a fraction `servo_factor` of the stress error: v = α·(σ_target − σ)·L·t / (k_n·N_c·dt).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::stall::{HotBody, StageStall};
use crate::sim::{WallControl, World};

/// A stage of the biaxial test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Walls close in to a dense state.
    Compaction,
    /// Walls hold the confining stress until equilibrium.
    Confinement,
    /// Constant axial strain rate under constant lateral stress.
    Shear,
    /// The test is over.
    Done,
}

impl Stage {
    /// The stage's name in files: `compaction`, `confinement`, `shear`, `done`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Compaction => "compaction",
            Self::Confinement => "confinement",
            Self::Shear => "shear",
            Self::Done => "done",
        }
    }

    fn next(self) -> Self {
        match self {
            Self::Compaction => Self::Confinement,
            Self::Confinement => Self::Shear,
            Self::Shear | Self::Done => Self::Done,
        }
    }
}

/// Parameters of the biaxial test: the scene's `[biaxial]` table. Every key but the box's
/// `width` and `height` is optional; the defaults are the paper's §4 where it gives one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiaxialSpec {
    /// Width of the box [0, width] × [0, height], m.
    pub width: f64,
    /// Height of the box, m.
    pub height: f64,
    /// Confining stress σ₃, Pa (compression positive).
    #[serde(default = "default_confining_stress")]
    pub confining_stress: f64,
    /// Axial strain rate during shear, 1/s.
    #[serde(default = "default_axial_strain_rate")]
    pub axial_strain_rate: f64,
    /// The test ends at this axial strain.
    #[serde(default = "default_max_axial_strain")]
    pub max_axial_strain: f64,
    /// A wall stress counts as on target within this relative tolerance.
    #[serde(default = "default_stress_tolerance")]
    pub stress_tolerance: f64,
    /// Equilibrium: the unbalanced-force ratio below this.
    #[serde(default = "default_unbalanced_force_limit")]
    pub unbalanced_force_limit: f64,
    /// Grain friction during compaction (default 0: frictionless, for a dense packing).
    #[serde(default)]
    pub compaction_friction: f64,
    /// Share of the stress error a servo corrects in one step (0 < α ≤ 1).
    #[serde(default = "default_servo_factor")]
    pub servo_factor: f64,
    /// Largest servo speed, m/s.
    #[serde(default = "default_servo_max_speed")]
    pub servo_max_speed: f64,
    /// A stage lasts at least this many steps before its end criteria are tested.
    #[serde(default = "default_min_stage_steps")]
    pub min_stage_steps: u64,
    /// Compaction or confinement stops the run with a [`StageStall`] once it has lasted this
    /// long without ending, s of simulated time (its steps times dt).
    #[serde(default = "default_max_stage_time")]
    pub max_stage_time: f64,
}

/// σ₃ = 2 MPa, the paper's confining stress.
fn default_confining_stress() -> f64 {
    2.0e6
}

/// 0.5 % per second.
fn default_axial_strain_rate() -> f64 {
    0.005
}

/// The paper's tests end at 15 % axial strain.
fn default_max_axial_strain() -> f64 {
    0.15
}

/// Within 1 % of σ₃.
fn default_stress_tolerance() -> f64 {
    0.01
}

/// An unbalanced-force ratio below 1 %.
fn default_unbalanced_force_limit() -> f64 {
    0.01
}

/// A fifth of the stress error a step.
fn default_servo_factor() -> f64 {
    0.2
}

/// 0.5 m/s.
fn default_servo_max_speed() -> f64 {
    0.5
}

/// 200 steps.
fn default_min_stage_steps() -> u64 {
    200
}

/// 30 s: about twenty times what compaction and confinement together take in the paper's
/// samples (`paper-a`, `paper-b`: 1.4 s in docs/benchmark-paper-*.md).
fn default_max_stage_time() -> f64 {
    30.0
}

/// Indices of the four walls of the box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoxWalls {
    /// Bottom platen (normal +y).
    pub bottom: usize,
    /// Top platen (normal −y).
    pub top: usize,
    /// Left wall (normal +x).
    pub left: usize,
    /// Right wall (normal −x).
    pub right: usize,
}

/// When a stage began and ended (steps).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageSpan {
    /// The stage.
    pub stage: Stage,
    /// First step of the stage.
    pub start: u64,
    /// First step of the next stage, once there is one.
    pub end: Option<u64>,
}

/// The state of a running biaxial test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Biaxial {
    spec: BiaxialSpec,
    walls: BoxWalls,
    stage: Stage,
    spans: Vec<StageSpan>,
    /// The grains' friction, restored after compaction.
    friction: f64,
    /// Height and width at the start of shear, m.
    reference: Option<(f64, f64)>,
}

impl Biaxial {
    /// The stages in which the test steps the world (in [`Stage::Done`] it takes no step).
    pub const STEPPED_STAGES: [Stage; 3] = [Stage::Compaction, Stage::Confinement, Stage::Shear];

    /// Starts a test on `world`, whose walls `walls` form the box: switches the grains'
    /// friction to the compaction value and the walls to servo control.
    pub fn new(world: &mut World, spec: BiaxialSpec, walls: BoxWalls) -> Self {
        let friction = world.params().contact.friction;
        world.set_friction(spec.compaction_friction);
        let test = Self {
            spec,
            walls,
            stage: Stage::Compaction,
            spans: vec![StageSpan {
                stage: Stage::Compaction,
                start: world.step_count(),
                end: None,
            }],
            friction,
            reference: None,
        };
        test.drive_walls(world);
        test
    }

    /// The current stage.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// The test's parameters.
    pub fn spec(&self) -> &BiaxialSpec {
        &self.spec
    }

    /// The walls of the box.
    pub fn walls(&self) -> BoxWalls {
        self.walls
    }

    /// When each stage so far began and ended.
    pub fn spans(&self) -> &[StageSpan] {
        &self.spans
    }

    /// The stage that step `step` belonged to.
    pub fn stage_at(&self, step: u64) -> Stage {
        self.spans
            .iter()
            .rev()
            .find(|span| span.start <= step)
            .map_or(Stage::Compaction, |span| span.stage)
    }

    /// The box's width and height, m: each the gap between two opposite walls measured along
    /// their normal, which is the loaded length of the two walls across it
    /// ([`World::wall_loaded_length`]: the platens span the lateral walls, and these the
    /// platens).
    pub fn size(&self, world: &World) -> DVec2 {
        DVec2::new(
            world.wall_loaded_length(self.walls.bottom),
            world.wall_loaded_length(self.walls.left),
        )
    }

    /// Sample height (bottom to top), m.
    pub fn height(&self, world: &World) -> f64 {
        self.size(world).y
    }

    /// Sample width (left to right), m.
    pub fn width(&self, world: &World) -> f64 {
        self.size(world).x
    }

    /// The sample's volume V = W·H·t, m³: the box times the world's thickness (the `volume` of
    /// `analysis::stress::love_stress`).
    pub fn volume(&self, world: &World) -> f64 {
        let size = self.size(world);
        size.x * size.y * world.params().thickness
    }

    /// Axial strain ε_a = −Δh/h₀ since the start of shear (0 before), compression positive.
    pub fn axial_strain(&self, world: &World) -> f64 {
        self.reference
            .map_or(0.0, |(h0, _)| (h0 - self.height(world)) / h0)
    }

    /// Volumetric strain ε_v = −ΔA/A₀ since the start of shear (0 before), contraction
    /// positive.
    pub fn volumetric_strain(&self, world: &World) -> f64 {
        self.reference.map_or(0.0, |(h0, w0)| {
            let a0 = h0 * w0;
            (a0 - self.height(world) * self.width(world)) / a0
        })
    }

    /// Wall stresses (σ_yy from the platens, σ_xx from the lateral walls), Pa, compression
    /// positive: the means of the two opposite walls' [`World::wall_stress`].
    pub fn wall_stresses(&self, world: &World) -> (f64, f64) {
        let w = self.walls;
        let axial = 0.5 * (world.wall_stress(w.bottom) + world.wall_stress(w.top));
        let lateral = 0.5 * (world.wall_stress(w.left) + world.wall_stress(w.right));
        (axial, lateral)
    }

    /// Checks the current stage's end criteria, moves on if they hold, and sets the walls'
    /// controls for the next step. Call before every step. An error if a stage that ends on
    /// its criteria has lasted `max_stage_time` without them holding.
    pub fn update(&mut self, world: &mut World) -> Result<(), Box<StageStall>> {
        if self.stage_complete(world) {
            self.advance(world);
        } else if let Some(steps) = self.criteria_stage_steps(world)
            && steps as f64 * world.params().dt >= self.spec.max_stage_time
            && let Some(stall) = self.stall(world)
        {
            return Err(Box::new(StageStall {
                limit: Some(self.spec.max_stage_time),
                ..stall
            }));
        }
        self.drive_walls(world);
        Ok(())
    }

    /// Why the current stage has not ended, if it is one that ends on measured criteria
    /// (compaction, confinement).
    pub fn stall(&self, world: &World) -> Option<StageStall> {
        let steps = self.criteria_stage_steps(world)?;
        let target = self.spec.confining_stress;
        let stress_error = self
            .stress_misses(world)
            .map(|miss| miss / target)
            .fold(0.0, f64::max);
        let ledger = world.energy();
        Some(StageStall {
            stage: self.stage,
            steps,
            seconds: steps as f64 * world.params().dt,
            limit: None,
            stress_error,
            stress_tolerance: self.spec.stress_tolerance,
            unbalanced_force: world.unbalanced_force_ratio(),
            unbalanced_force_limit: self.spec.unbalanced_force_limit,
            hot_body: HotBody::of(world),
            imbalance: ledger.imbalance(),
            imbalance_share: ledger.relative_error(),
        })
    }

    /// The steps the current stage has lasted, if it is one that ends on measured criteria.
    fn criteria_stage_steps(&self, world: &World) -> Option<u64> {
        if !matches!(self.stage, Stage::Compaction | Stage::Confinement) {
            return None;
        }
        let started = self.spans.last().map_or(0, |s| s.start);
        Some(world.step_count().saturating_sub(started))
    }

    fn stage_complete(&self, world: &World) -> bool {
        let started = self.spans.last().map_or(0, |s| s.start);
        let long_enough = world.step_count() >= started + self.spec.min_stage_steps;
        match self.stage {
            Stage::Compaction | Stage::Confinement => {
                long_enough && self.stresses_on_target(world) && self.in_equilibrium(world)
            }
            Stage::Shear => self.axial_strain(world) >= self.spec.max_axial_strain,
            Stage::Done => false,
        }
    }

    /// Every wall's stress within `stress_tolerance` of σ₃.
    pub fn stresses_on_target(&self, world: &World) -> bool {
        let target = self.spec.confining_stress;
        self.stress_misses(world)
            .all(|miss| miss <= self.spec.stress_tolerance * target)
    }

    /// |σ_wall − σ₃| of each of the four walls, Pa.
    fn stress_misses<'a>(&self, world: &'a World) -> impl Iterator<Item = f64> + 'a {
        let target = self.spec.confining_stress;
        let w = self.walls;
        [w.bottom, w.top, w.left, w.right]
            .into_iter()
            .map(move |k| (world.wall_stress(k) - target).abs())
    }

    /// The unbalanced-force ratio below its limit.
    pub fn in_equilibrium(&self, world: &World) -> bool {
        world.unbalanced_force_ratio() < self.spec.unbalanced_force_limit
    }

    fn advance(&mut self, world: &mut World) {
        let step = world.step_count();
        if let Some(span) = self.spans.last_mut() {
            span.end = Some(step);
        }
        self.stage = self.stage.next();
        self.spans.push(StageSpan {
            stage: self.stage,
            start: step,
            end: None,
        });
        match self.stage {
            Stage::Confinement => world.set_friction(self.friction),
            Stage::Shear => self.reference = Some((self.height(world), self.width(world))),
            Stage::Compaction | Stage::Done => {}
        }
    }

    /// Sets each wall's control for the coming step.
    fn drive_walls(&self, world: &mut World) {
        let w = self.walls;
        let servo_all = matches!(self.stage, Stage::Compaction | Stage::Confinement);
        for index in [w.bottom, w.top, w.left, w.right] {
            let platen = index == w.bottom || index == w.top;
            let control = match self.stage {
                Stage::Done => WallControl::Fixed,
                Stage::Shear if platen => {
                    let h0 = self.reference.map_or(0.0, |(h0, _)| h0);
                    let speed = 0.5 * self.spec.axial_strain_rate * h0;
                    WallControl::Velocity(world.walls()[index].normal * speed)
                }
                _ => {
                    debug_assert!(servo_all || !platen);
                    self.servo(world, index)
                }
            };
            world.walls_mut()[index].control = control;
        }
    }

    /// A servo to σ₃ whose gain corrects `servo_factor` of the stress error in one step:
    /// gain = α·L·t / (k_n·max(N_c, 1)·dt), N_c the wall's contacts.
    fn servo(&self, world: &World, index: usize) -> WallControl {
        let contacts = world
            .wall_contacts()
            .iter()
            .filter(|c| c.j as usize == index)
            .count()
            .max(1);
        let params = world.params();
        let gain = self.spec.servo_factor * world.wall_loaded_length(index) * params.thickness
            / (params.contact.normal_stiffness * contacts as f64 * params.dt);
        WallControl::Servo {
            target_stress: self.spec.confining_stress,
            gain,
            max_speed: self.spec.servo_max_speed,
        }
    }
}
