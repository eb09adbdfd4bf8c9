//! [`StageStall`]: why a stage of the biaxial test that ends on measured criteria (compaction,
//! confinement) has not ended — which criterion fails and by how much, the body that holds the
//! kinetic energy that keeps the sample from equilibrium, and whether the energy ledger shows
//! energy made inside the sample (a non-conservative contact law feeding a vibration that the
//! damping does not stop: docs/contact-law.md, "A vibration the law feeds").

use std::fmt;

use super::Stage;
use crate::shown;
use crate::sim::World;

/// A share of the kinetic energy at or above this in one body makes it the cause named.
const HOT_SHARE: f64 = 0.25;

/// An energy imbalance above this share of the balance counts as energy made in the sample
/// (the ledger of a run whose law conserves energy closes far tighter).
const MADE_SHARE: f64 = 0.01;

/// The body that holds the largest share of the kinetic energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HotBody {
    /// Its index.
    pub body: usize,
    /// The base particle it was cut from.
    pub base: u32,
    /// Its share of the bodies' kinetic energy, 0–1.
    pub share: f64,
    /// Its speed, m/s.
    pub speed: f64,
    /// Its contacts (with bodies and walls).
    pub contacts: usize,
}

/// The state of a stage that has not ended, measured when it was asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct StageStall {
    /// The stage.
    pub stage: Stage,
    /// Steps since the stage began.
    pub steps: u64,
    /// Those steps times dt, s of simulated time.
    pub seconds: f64,
    /// The stage's time limit (`biaxial.max_stage_time`, s) when it is what stopped the run.
    pub limit: Option<f64>,
    /// The largest |σ_wall − σ₃|/σ₃ of the four walls.
    pub stress_error: f64,
    /// The stress tolerance it must be within.
    pub stress_tolerance: f64,
    /// The unbalanced-force ratio of the last step.
    pub unbalanced_force: f64,
    /// The limit it must be below.
    pub unbalanced_force_limit: f64,
    /// The body with the most kinetic energy, if any body moves.
    pub hot_body: Option<HotBody>,
    /// The energy ledger's imbalance, J (positive: more energy than went in).
    pub imbalance: f64,
    /// Its share of the balance ([`crate::sim::EnergyLedger::relative_error`]).
    pub imbalance_share: f64,
}

impl HotBody {
    /// The body of `world` with the largest kinetic energy, or `None` if nothing moves.
    pub fn of(world: &World) -> Option<Self> {
        let bodies = world.bodies();
        let energies: Vec<f64> = bodies.iter().map(|b| b.kinetic_energy()).collect();
        let total: f64 = energies.iter().sum();
        let (body, &energy) = energies
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let index = body as u32;
        let contacts = world
            .contacts()
            .iter()
            .filter(|c| c.i == index || c.j == index)
            .count()
            + world
                .wall_contacts()
                .iter()
                .filter(|c| c.i == index)
                .count();
        Some(Self {
            body,
            base: bodies[body].base,
            share: energy / total,
            speed: bodies[body].velocity.length(),
            contacts,
        })
    }
}

impl fmt::Display for StageStall {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} has lasted {} s of simulated time ({})",
            self.stage.name(),
            shown::decimals(self.seconds, 3),
            shown::count(self.steps, "step")
        )?;
        if let Some(limit) = self.limit {
            write!(
                f,
                ", the most biaxial.max_stage_time = {} s allows,",
                shown::number(limit)
            )?;
        }
        write!(f, " without ending: ")?;
        let on_target = self.stress_error <= self.stress_tolerance;
        let settled = self.unbalanced_force < self.unbalanced_force_limit;
        write!(
            f,
            "the wall stresses are {} {:.2} % of σ₃ (tolerance {} %) and the unbalanced-force \
             ratio is {:.4} (limit {})",
            if on_target { "within" } else { "off by" },
            100.0 * self.stress_error,
            100.0 * self.stress_tolerance,
            self.unbalanced_force,
            self.unbalanced_force_limit
        )?;
        let hot = self.hot_body.filter(|h| h.share >= HOT_SHARE);
        if let Some(h) = hot {
            write!(
                f,
                ". Body {} (of base particle {}) holds {:.0} % of the kinetic energy, at {:.3} \
                 m/s with {} contacts",
                h.body,
                h.base,
                100.0 * h.share,
                h.speed,
                h.contacts
            )?;
        }
        let made = self.imbalance > 0.0 && self.imbalance_share > MADE_SHARE;
        if made {
            write!(
                f,
                "; the energy ledger holds {:.3e} J more than went in ({:.1} % of the balance)",
                self.imbalance,
                100.0 * self.imbalance_share
            )?;
        }
        if !settled && made {
            write!(
                f,
                ": a contact law that is not conservative feeds a vibration the damping does \
                 not stop; more damping, or contact.law = \"overlap-potential\" \
                 (docs/contact-law.md), lets it settle"
            )
        } else {
            write!(
                f,
                "; a larger biaxial.stress_tolerance or unbalanced_force_limit, or more damping, \
                 lets the stage end"
            )
        }
    }
}

impl std::error::Error for StageStall {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use glam::DVec2;

    /// A stall quotes its time readably at every size (a time step far out of scale gives a
    /// stage of one step that lasted 1.9e148 s) and counts one step as one.
    #[test]
    fn a_stall_quotes_its_time_and_steps_at_every_size() {
        let stall = |steps: u64, seconds: f64| {
            StageStall {
                stage: Stage::Compaction,
                steps,
                seconds,
                limit: Some(30.0),
                stress_error: 1.0,
                stress_tolerance: 0.01,
                unbalanced_force: 1.0,
                unbalanced_force_limit: 0.01,
                hot_body: None,
                imbalance: 0.0,
                imbalance_share: 0.0,
            }
            .to_string()
        };
        let everyday = stall(300_000, 30.0001);
        assert!(
            everyday.starts_with("compaction has lasted 30.000 s of simulated time (300000 steps), the most biaxial.max_stage_time = 30 s allows"),
            "{everyday}"
        );
        let runaway = stall(1, 1.887e148);
        assert!(
            runaway.starts_with("compaction has lasted 1.89e148 s of simulated time (1 step),"),
            "{runaway}"
        );
    }

    /// The body named is the one with the largest ½mv² + ½Iω², and its share is its energy
    /// over the bodies' total: body 3 at 1 m/s and body 5 at 0.5 m/s, the rest at rest.
    #[test]
    fn the_hot_body_holds_the_largest_share() {
        let mut scene = scene::load("paper-a-small").expect("preset");
        let world = &mut scene.world;
        for body in world.bodies_mut() {
            body.velocity = DVec2::ZERO;
            body.angular_velocity = 0.0;
        }
        world.bodies_mut()[3].velocity = DVec2::new(0.6, 0.8);
        world.bodies_mut()[5].velocity = DVec2::new(0.0, 0.5);
        let (m3, m5) = (world.bodies()[3].mass, world.bodies()[5].mass);
        let hot = HotBody::of(world).expect("bodies move");
        assert_eq!(hot.body, 3);
        assert_eq!(hot.base, world.bodies()[3].base);
        let share = 0.5 * m3 / (0.5 * m3 + 0.5 * m5 * 0.25);
        assert!(
            (hot.share - share).abs() < 1e-12,
            "{} vs {share}",
            hot.share
        );
        assert!((hot.speed - 1.0).abs() < 1e-12);
        for body in world.bodies_mut() {
            body.velocity = DVec2::ZERO;
        }
        assert_eq!(HotBody::of(world), None);
    }

    /// The message blames a non-conservative law only when both signs are there: the sample is
    /// not in equilibrium and the ledger holds more energy than went in; otherwise it names the
    /// criteria to relax. A body holding a large share of the kinetic energy is named whether
    /// or not the law is blamed.
    #[test]
    fn the_message_blames_the_law_only_on_both_signs() {
        let vibrating = StageStall {
            stage: Stage::Compaction,
            steps: 1000,
            seconds: 2.0,
            limit: Some(2.0),
            stress_error: 0.001,
            stress_tolerance: 0.01,
            unbalanced_force: 0.03,
            unbalanced_force_limit: 0.01,
            hot_body: Some(HotBody {
                body: 7,
                base: 2,
                share: 0.6,
                speed: 4.0,
                contacts: 3,
            }),
            imbalance: 1.0e4,
            imbalance_share: 0.09,
        };
        let blames = |stall: &StageStall| stall.to_string().contains("not conservative");
        assert!(blames(&vibrating), "{vibrating}");
        assert!(
            vibrating
                .to_string()
                .contains("Body 7 (of base particle 2)")
        );
        let balanced = StageStall {
            imbalance: -1.0e4,
            ..vibrating.clone()
        };
        let spread = StageStall {
            hot_body: vibrating.hot_body.map(|h| HotBody { share: 0.1, ..h }),
            ..vibrating.clone()
        };
        let settled = StageStall {
            unbalanced_force: 0.001,
            stress_error: 0.05,
            ..vibrating.clone()
        };
        assert!(blames(&spread), "{spread}");
        assert!(!spread.to_string().contains("Body 7"), "{spread}");
        for stall in [&balanced, &settled] {
            assert!(!blames(stall), "{stall}");
            assert!(
                stall.to_string().contains("unbalanced_force_limit"),
                "{stall}"
            );
        }
        assert!(balanced.to_string().contains("Body 7"), "{balanced}");
        assert!(settled.to_string().contains("off by 5.00 %"), "{settled}");
    }
}
