//! The phases of a step, and the observer a benchmark passes to [`super::World::step_observed`]
//! to learn what each phase costs. A plain [`super::World::step`] passes `()`, which observes
//! nothing and compiles away.

/// One part of a step (or of a simulation's advance), in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The protocol sets the walls' controls (the stress servo, the stage changes).
    Protocol,
    /// The estimate of the springs' stability limit (power iteration, every few steps).
    StabilityLimit,
    /// World vertices, bounding boxes and the broad phase's candidate pairs.
    BroadPhase,
    /// The candidate pairs' overlaps and contact forces.
    NarrowPhase,
    /// The contacts of bodies with walls.
    Walls,
    /// Bond loads, stresses and failure.
    Bonds,
    /// The sums of contact and bond forces on each body.
    Forces,
    /// Velocities, poses and the walls' motion.
    Integration,
    /// The stability checks: overlaps, bond deformation, runaway motion.
    Checks,
    /// The energy ledger.
    Energy,
    /// A history row: the sample (stress, fabric, coordination, breakage) and its columns.
    Analysis,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 11] = [
        Phase::Protocol,
        Phase::StabilityLimit,
        Phase::BroadPhase,
        Phase::NarrowPhase,
        Phase::Walls,
        Phase::Bonds,
        Phase::Forces,
        Phase::Integration,
        Phase::Checks,
        Phase::Energy,
        Phase::Analysis,
    ];

    /// The phase's place in [`Phase::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the phase runs on one thread whatever the pool, wholly or in its sums: the
    /// protocol and the history rows (outside the step), the energy ledger, and the force sums
    /// (each contact's force and moments are computed on all threads, their additions on one),
    /// whose order of summation must not depend on the thread count.
    pub fn is_serial(self) -> bool {
        matches!(
            self,
            Phase::Protocol | Phase::Forces | Phase::Energy | Phase::Analysis
        )
    }

    /// What the phase does, for a report.
    pub fn description(self) -> &'static str {
        match self {
            Phase::Protocol => "protocol (wall controls)",
            Phase::StabilityLimit => "stability limit (power iteration)",
            Phase::BroadPhase => "vertices and broad phase",
            Phase::NarrowPhase => "narrow phase (body–body contacts)",
            Phase::Walls => "wall contacts",
            Phase::Bonds => "bonds (load, stresses, failure)",
            Phase::Forces => "force and moment sums",
            Phase::Integration => "integration and wall motion",
            Phase::Checks => "stability checks",
            Phase::Energy => "energy ledger",
            Phase::Analysis => "analysis (history rows)",
        }
    }
}

/// Told when each phase of a step ends; the time since the previous call is that phase's.
/// `Send`, as the step may run on another thread of the pool.
pub trait PhaseObserver: Send {
    /// `phase` has just ended.
    fn phase_done(&mut self, phase: Phase);
}

/// Observes nothing.
impl PhaseObserver for () {
    #[inline(always)]
    fn phase_done(&mut self, _phase: Phase) {}
}
