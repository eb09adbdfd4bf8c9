//! [`World`]: the bodies, walls and contacts of one simulation, advanced by [`World::step`].

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::body::SubParticle;
use super::bond::{Bond, BondLoad, BondStresses, BreakEvent, BreakMode};
use super::broadphase::{Aabb, CandidatePairs};
use super::cluster::Clusters;
use super::contact::{Contact, ContactLaw, PotentialPair, pair_key};
use super::energy::EnergyLedger;
use super::geometry::{OverlapScratch, half_plane_overlap, vertex_mean};
use super::integrate::{Damping, damped_velocity, damped_velocity_vec};
use super::overlap_potential::{Field, Fields};
use super::phase::{Phase, PhaseObserver};
use super::separation::SeparatingEdge;
use super::stability::{StabilityWatch, StepError, StepSize};
use super::stiffness::{LimitEstimate, POWER_ITERATIONS, SpringSet, StabilityLimit};
use super::threads::{
    BODY_CHUNK, ChunkSpans, GEOMETRY_CHUNK, PAIR_CHUNK, first_in_order, first_index_in_order,
    flat_map_indices_in_order, for_each_indexed, for_each_zipped, map_zipped_in_order_into,
    on_pool, worth_splitting,
};
use super::wall::{Wall, WallSpan};

/// Global parameters of a World.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldParams {
    /// Out-of-plane thickness t, m (mass = ρ·A·t).
    pub thickness: f64,
    /// Gravitational acceleration, m/s² (zero for none).
    pub gravity: DVec2,
    /// The contact force law.
    pub contact: ContactLaw,
    /// Global mass-proportional damping.
    pub damping: Damping,
    /// Time step, s.
    pub dt: f64,
}

/// Everything that is recomputed from the state and never saved.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// World-frame vertices of all bodies, body k at `vertex_start[k]..vertex_start[k + 1]`.
    vertices: Vec<DVec2>,
    vertex_start: Vec<usize>,
    boxes: Vec<Aabb>,
    radii: Vec<f64>,
    /// The bodies' centroids this step, packed (the force sums' moment arms read them).
    positions: Vec<DVec2>,
    /// The mean of each body's world vertices this step, where the narrow phase's clipping
    /// starts from ([`vertex_mean`]).
    vertex_means: Vec<DVec2>,
    /// The bodies' rotations (cos θ, sin θ) this step, for their vertices and their bonds.
    rotations: Vec<DVec2>,
    candidates: Option<CandidatePairs>,
    /// Each candidate pair's separating edge, in the candidate list's order (reset whenever
    /// the list is built anew).
    separations: Vec<SeparatingEdge>,
    /// The narrow phase's spans, one per chunk of candidate pairs, kept from step to step.
    contact_spans: ChunkSpans<Contact>,
    /// The body–body contacts of the step before last: the memory the narrow phase writes the
    /// next step's contacts into (last step's are read meanwhile, for their tangential forces).
    spare_contacts: Vec<Contact>,
    /// The memory the bonds' responses of a step are written into, and its spans on more
    /// than one thread, kept from step to step.
    bond_responses: Vec<BondResponse>,
    bond_spans: ChunkSpans<BondResponse>,
    /// How many times the candidate list has been built since this World was made or loaded.
    candidate_builds: u64,
    forces: Vec<DVec2>,
    torques: Vec<f64>,
    /// What the step works out for each body before it commits.
    body_steps: Vec<BodyStep>,
    /// Keys of the intact bonds, sorted (bonded pairs make no contacts); `None` when stale.
    bonded_keys: Option<Vec<u64>>,
    /// The critical time step; `None` when stale (bodies or bonds changed).
    critical_time_step: Option<f64>,
    /// The stability limit's last estimate and its mode (kept by a checkpoint).
    estimate: LimitEstimate,
    /// Each contact's load this step, in the contacts' order, when the force sums split
    /// working them out among threads (otherwise, on one thread say, nothing is kept).
    contact_loads: Vec<ContactLoad>,
    /// The bodies' potential fields this step, kept only for a law that reads them
    /// ([`ContactLaw::needs_fields`]).
    fields: Fields,
}

impl Scratch {
    /// Where each body's world vertices go (`vertex_start`), the bodies' radii, and room for
    /// their vertices, boxes, rotations and centroids: set up again whenever the bodies
    /// change ([`World::invalidate`] clears `vertex_start`).
    fn lay_out(&mut self, bodies: &[SubParticle]) {
        self.vertex_start.clear();
        let mut total = 0;
        for body in bodies {
            self.vertex_start.push(total);
            total += body.local_vertices.len();
        }
        self.vertex_start.push(total);
        self.radii.clear();
        self.radii.extend(bodies.iter().map(|b| b.radius));
        self.vertices.resize(total, DVec2::ZERO);
        let zero_box = Aabb {
            min: DVec2::ZERO,
            max: DVec2::ZERO,
        };
        self.boxes.resize(bodies.len(), zero_box);
        self.rotations.resize(bodies.len(), DVec2::X);
        self.positions.resize(bodies.len(), DVec2::ZERO);
        self.vertex_means.resize(bodies.len(), DVec2::ZERO);
    }
}

/// One chunk of the bodies' geometry of a step, which one thread fills: bodies
/// `first..first + boxes.len()`, their world vertices (packed, as in the scratch) and their
/// means, boxes, rotations and centroids.
struct GeometryChunk<'a> {
    first: usize,
    vertices: &'a mut [DVec2],
    vertex_means: &'a mut [DVec2],
    boxes: &'a mut [Aabb],
    rotations: &'a mut [DVec2],
    positions: &'a mut [DVec2],
}

/// Steps between two estimates of the stability limit (contacts change little in that time).
pub const LIMIT_REFRESH_STEPS: u64 = 50;
/// Power iterations of an estimate that starts from the last one's mode.
const WARM_POWER_ITERATIONS: usize = 5;

/// What one contact adds to its two bodies' sums: the force on j (−force on i) and the
/// moments of that force about j's and i's centroids. It names its bodies, so that the sums
/// read these and not the larger contacts.
#[derive(Clone, Copy, Debug, Default)]
struct ContactLoad {
    i: u32,
    j: u32,
    force: DVec2,
    moment_on_j: f64,
    moment_on_i: f64,
}

impl ContactLoad {
    /// The load of `contact`, its moments about the centroids `positions` of its bodies.
    #[inline(always)]
    fn of(contact: &Contact, positions: &[DVec2]) -> Self {
        let force = contact.force();
        Self {
            i: contact.i,
            j: contact.j,
            force,
            moment_on_j: (contact.point - positions[contact.j as usize]).perp_dot(force),
            moment_on_i: (contact.point - positions[contact.i as usize]).perp_dot(force),
        }
    }
}

/// What a step works out for one body before it commits: its velocities of the next half
/// step, v⁺ and ω⁺, and its terms of the energy sums (J), summed in the bodies' order.
#[derive(Clone, Copy, Debug, Default)]
struct BodyStep {
    velocity: DVec2,
    angular_velocity: f64,
    /// ½m·|v⁺|² + ½I·ω⁺²: the kinetic energy of the new velocities (the stability watch's).
    kinetic_after: f64,
    /// ½m·v⁻·v⁺ + ½I·ω⁻·ω⁺: the ledger's kinetic energy at this step.
    kinetic: f64,
    /// Taken by the damping this step, (c_t·m·|v̄|² + c_r·I·ω̄²)·dt.
    damping: f64,
    /// Done by gravity and the applied loads this step, ((m·g + F)·v̄ + M·ω̄)·dt.
    load_work: f64,
}

/// A bond's load this step and whether it breaks under it.
#[derive(Clone, Copy, Debug, Default)]
struct BondResponse {
    bond: usize,
    load: BondLoad,
    stresses: BondStresses,
    failure: Option<BreakMode>,
}

/// A 2D DEM world of rigid convex polygons and straight walls.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    params: WorldParams,
    bodies: Vec<SubParticle>,
    walls: Vec<Wall>,
    /// Body–body contacts of the last step, sorted by (i, j).
    contacts: Vec<Contact>,
    /// Body–wall contacts of the last step, sorted by (body, wall).
    wall_contacts: Vec<Contact>,
    /// Bonds between sub-particles (empty, and never allocated, without breakage).
    bonds: Vec<Bond>,
    /// Every bond failure so far, in order.
    breaks: Vec<BreakEvent>,
    /// Where the energy came from and went, since step 0.
    energy: EnergyLedger,
    step: u64,
    time: f64,
    stability: StabilityWatch,
    /// Whether `step` refuses a dt above the critical step (see [`World::set_dt_unchecked`]).
    refuse_above_critical: bool,
    #[serde(skip)]
    scratch: Scratch,
}

impl World {
    /// An empty world.
    pub fn new(params: WorldParams) -> Self {
        Self {
            params,
            bodies: Vec::new(),
            walls: Vec::new(),
            contacts: Vec::new(),
            wall_contacts: Vec::new(),
            bonds: Vec::new(),
            breaks: Vec::new(),
            energy: EnergyLedger::default(),
            step: 0,
            time: 0.0,
            stability: StabilityWatch::default(),
            refuse_above_critical: true,
            scratch: Scratch::default(),
        }
    }

    /// Adds a body and returns its index.
    pub fn add_body(&mut self, body: SubParticle) -> usize {
        self.bodies.push(body);
        self.invalidate();
        self.bodies.len() - 1
    }

    /// Adds a bond (between bodies already added) and returns its index.
    pub fn add_bond(&mut self, bond: Bond) -> usize {
        self.bonds.push(bond);
        self.invalidate();
        self.bonds.len() - 1
    }

    /// The bonds, intact and broken, in the order they were added.
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }

    /// Every bond failure so far, in order.
    pub fn breaks(&self) -> &[BreakEvent] {
        &self.breaks
    }

    /// The load on bond `index` at the current poses.
    pub fn bond_load(&self, index: usize) -> BondLoad {
        let bond = &self.bonds[index];
        bond.load(
            &self.bodies[bond.i as usize],
            &self.bodies[bond.j as usize],
            &self.params.contact,
        )
    }

    /// The middle `fraction` of bond `index`'s common edge (1: the whole edge, from one cut end
    /// to the other), centred at the bond point, along the edge as body i now holds it.
    pub fn bond_edge(&self, index: usize, fraction: f64) -> (DVec2, DVec2) {
        let bond = &self.bonds[index];
        let body_i = &self.bodies[bond.i as usize];
        let centre = self.bond_load(index).point;
        let along = body_i.rotation().rotate(bond.normal_i).perp();
        let half = along * (0.5 * fraction * bond.length);
        (centre - half, centre + half)
    }

    /// The section stresses of bond `index` at the current poses, Pa.
    pub fn bond_stresses(&self, index: usize) -> BondStresses {
        self.bonds[index].stresses(&self.bond_load(index), self.params.thickness)
    }

    /// The energy ledger: work of walls and loads, damping, friction and fracture since step 0,
    /// and the elastic energy of the last step.
    pub fn energy(&self) -> &EnergyLedger {
        &self.energy
    }

    /// How far the energy balance is from closing, as a share of the energy involved
    /// ([`EnergyLedger::relative_error`]).
    pub fn energy_balance_error(&self) -> f64 {
        self.energy.relative_error()
    }

    /// Elastic energy stored in the intact bonds, J.
    pub fn bond_energy(&self) -> f64 {
        (0..self.bonds.len())
            .filter(|&k| self.bonds[k].is_intact())
            .map(|k| self.bond_load(k).energy)
            .sum()
    }

    /// The unbalanced-force ratio of the last step: the mean magnitude of the net force on a
    /// body (contacts, bonds, loads and gravity) over the mean contact normal force. Near 0 in
    /// static equilibrium; 1 when there are no contacts at all.
    pub fn unbalanced_force_ratio(&self) -> f64 {
        let forces = &self.scratch.forces;
        let contact_forces: Vec<f64> = self
            .contacts
            .iter()
            .chain(&self.wall_contacts)
            .map(|c| c.normal_force)
            .collect();
        if forces.len() != self.bodies.len() || contact_forces.is_empty() {
            return 1.0;
        }
        let gravity = self.params.gravity;
        let net: f64 = self
            .bodies
            .iter()
            .zip(forces)
            .map(|(b, f)| (*f + b.mass * gravity).length())
            .sum::<f64>()
            / self.bodies.len() as f64;
        let mean_contact = contact_forces.iter().sum::<f64>() / contact_forces.len() as f64;
        if mean_contact > 0.0 {
            net / mean_contact
        } else {
            1.0
        }
    }

    /// Which bodies are still joined by intact bonds: the particles of the assembly.
    pub fn clusters(&self) -> Clusters {
        Clusters::new(self.bodies.len(), &self.bonds)
    }

    /// Adds a wall and returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.walls.len() - 1
    }

    /// The global parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// Sets the time step, s. [`World::step`] refuses to advance while it is above the
    /// stability limit of its springs ([`World::stability_limit`]).
    pub fn set_dt(&mut self, dt: f64) {
        self.params.dt = dt;
        self.refuse_above_critical = true;
    }

    /// Sets the grains' Coulomb friction coefficient μ (e.g. off while a sample is compacted).
    pub fn set_friction(&mut self, friction: f64) {
        self.params.contact.friction = friction;
    }

    /// Replaces the damping (a study of the undamped system from a settled state).
    pub fn set_damping(&mut self, damping: Damping) {
        self.params.damping = damping;
    }

    /// Sets the time step without the refusal above the critical step, to study the stability
    /// limit itself. The other guards (non-finite state, runaway motion, energy growth, deep
    /// overlaps) still stop an unstable run.
    pub fn set_dt_unchecked(&mut self, dt: f64) {
        self.params.dt = dt;
        self.refuse_above_critical = false;
    }

    /// The bodies.
    pub fn bodies(&self) -> &[SubParticle] {
        &self.bodies
    }

    /// The bodies, to set initial velocities or loads.
    pub fn bodies_mut(&mut self) -> &mut [SubParticle] {
        self.invalidate();
        &mut self.bodies
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The walls, to change their control.
    pub fn walls_mut(&mut self) -> &mut [Wall] {
        &mut self.walls
    }

    /// Body–body contacts of the last step, sorted by (i, j).
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Body–wall contacts of the last step (`i` the body, `j` the wall).
    pub fn wall_contacts(&self) -> &[Contact] {
        &self.wall_contacts
    }

    /// Steps taken so far.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Total kinetic energy of the bodies, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies.iter().map(SubParticle::kinetic_energy).sum()
    }

    /// The loaded length of wall `index`, m.
    pub fn wall_loaded_length(&self, index: usize) -> f64 {
        let wall = &self.walls[index];
        match wall.span {
            WallSpan::Fixed(length) => length,
            WallSpan::BetweenWalls(a, b) => {
                let (a, b) = (&self.walls[a], &self.walls[b]);
                (b.point - a.point).dot(a.normal).abs()
            }
        }
    }

    /// The normal stress on wall `index`, Pa (compression positive).
    pub fn wall_stress(&self, index: usize) -> f64 {
        self.walls[index].normal_stress(self.wall_loaded_length(index), self.params.thickness)
    }

    /// The critical time step of central differences, dt_crit = 2/ω_max, s.
    ///
    /// ω_max is the highest natural frequency of one spring of the stiffest kind (contact or
    /// bond, normal or tangential: k) between two copies of a body: translation ω² = 2k/m,
    /// rotation about the centroid with the spring at the farthest vertex and the stiffest
    /// rotational bond spring K_θ: ω² = 2(k·r² + K_θ)/I. A body pressed by several contacts at once can have a higher frequency,
    /// so runs use a fraction of this value.
    pub fn critical_time_step(&self) -> f64 {
        if let Some(dt_crit) = self.scratch.critical_time_step {
            return dt_crit;
        }
        self.compute_critical_time_step()
    }

    fn compute_critical_time_step(&self) -> f64 {
        let contact = &self.params.contact;
        let (bond_stiffness, bond_rotational) =
            self.bonds
                .iter()
                .filter(|b| b.is_intact())
                .fold((0.0_f64, 0.0_f64), |(k, r), b| {
                    let (translational, rotational) = b.springs(contact);
                    (k.max(translational), r.max(rotational))
                });
        let stiffness = contact.stiffest_spring().max(bond_stiffness);
        let omega_squared = self
            .bodies
            .iter()
            .map(|b| {
                let translation = 2.0 * stiffness / b.mass;
                let rotation =
                    2.0 * (stiffness * b.radius * b.radius + bond_rotational) / b.inertia;
                translation.max(rotation)
            })
            .fold(0.0, f64::max);
        if omega_squared > 0.0 {
            2.0 / omega_squared.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The springs the bodies have now (the last step's contacts, wall contacts and intact
    /// bonds), for the stability limit.
    pub fn springs(&self) -> SpringSet<'_> {
        let law = &self.params.contact;
        let mut springs = SpringSet::new(&self.bodies);
        for c in &self.contacts {
            let (normal, tangential) = law.contact_springs(c, law.friction);
            let (i, j) = (c.i as usize, Some(c.j as usize));
            springs.add_spring(i, j, c.point, c.normal, normal);
            springs.add_spring(i, j, c.point, c.normal.perp(), tangential);
        }
        for c in &self.wall_contacts {
            let friction = self.walls[c.j as usize].friction;
            let (normal, tangential) = law.contact_springs(c, friction);
            springs.add_spring(c.i as usize, None, c.point, c.normal, normal);
            springs.add_spring(c.i as usize, None, c.point, c.normal.perp(), tangential);
        }
        for bond in self.bonds.iter().filter(|b| b.is_intact()) {
            bond.add_springs(&self.bodies, law, &mut springs);
        }
        springs
    }

    /// The stability limit of the springs the bodies have now: the highest natural frequency
    /// of the contacts, wall contacts and intact bonds of the last step, estimated by power
    /// iteration ([`SpringSet::largest_frequency`]), as dt_crit = 2/ω_max and the body that
    /// moves most in that mode. The step guard refuses a dt above it. It is re-estimated every
    /// [`LIMIT_REFRESH_STEPS`] steps from the last mode; between, this is the last estimate.
    pub fn stability_limit(&self) -> StabilityLimit {
        match &self.scratch.estimate.taken {
            Some((_, limit)) => *limit,
            None => self
                .springs()
                .largest_frequency(&mut Vec::new(), POWER_ITERATIONS),
        }
    }

    /// Re-estimates the stability limit if it is missing, [`LIMIT_REFRESH_STEPS`] old, or was
    /// taken before the bodies had any springs and now they have contacts.
    fn refresh_limit(&mut self) -> StabilityLimit {
        let step = self.step;
        // A limit taken without springs (no contacts yet) is re-estimated at once when they
        // appear, not only after the refresh interval.
        if let Some((at, limit)) = self.scratch.estimate.taken
            && step < at.saturating_add(LIMIT_REFRESH_STEPS)
            && (limit.time_step.is_finite()
                || (self.contacts.is_empty() && self.wall_contacts.is_empty()))
        {
            return limit;
        }
        let iterations = if self.scratch.estimate.mode.is_empty() {
            POWER_ITERATIONS
        } else {
            WARM_POWER_ITERATIONS
        };
        let mut mode = std::mem::take(&mut self.scratch.estimate.mode);
        let limit = self.springs().largest_frequency(&mut mode, iterations);
        self.scratch.estimate = LimitEstimate {
            taken: Some((step, limit)),
            mode,
        };
        limit
    }

    /// The stability limit's last estimate, for a checkpoint to keep.
    pub fn limit_estimate(&self) -> &LimitEstimate {
        &self.scratch.estimate
    }

    /// Takes up `estimate`, the last estimate of the run this world was saved from, so that
    /// the run goes on estimating at the same steps from the same start as if it had never
    /// stopped; an error, and the estimate left unset, if it cannot be this world's (taken
    /// after the world's step, a time step not above 0, a body that is not there). A mode of
    /// another length is taken as it is: the next estimate sets it aside and starts from the
    /// fixed start, as the run that saved it would have.
    pub fn resume_limit_estimate(&mut self, estimate: LimitEstimate) -> Result<(), String> {
        if let Some((step, limit)) = estimate.taken {
            if step > self.step {
                return Err(format!(
                    "the stability limit was estimated at step {step}, after the world's step {}",
                    self.step
                ));
            }
            if limit.time_step <= 0.0 {
                return Err(format!(
                    "the stability limit's time step is {}, not above 0",
                    limit.time_step
                ));
            }
            if let Some(body) = limit.body.filter(|&b| b >= self.bodies.len()) {
                return Err(format!(
                    "the stability limit names body {body}, of {} bodies",
                    self.bodies.len()
                ));
            }
        }
        self.scratch.estimate = estimate;
        Ok(())
    }

    /// dt over the a-priori critical step [`World::critical_time_step`]: what a scene's
    /// `dt_fraction` sets.
    pub fn dt_fraction(&self) -> f64 {
        self.params.dt / self.critical_time_step()
    }

    /// dt over the stability limit of the springs the bodies have now
    /// ([`World::stability_limit`]; 0 without springs).
    pub fn dt_ratio(&self) -> f64 {
        self.params.dt / self.stability_limit().time_step
    }

    /// dt and [`World::dt_ratio`], as a failed step quotes them.
    fn step_size(&self) -> StepSize {
        StepSize {
            dt: self.params.dt,
            ratio: self.dt_ratio(),
        }
    }

    /// World-frame vertices of body `index` as of the last step (computed if needed).
    pub fn body_vertices(&self, index: usize) -> Vec<DVec2> {
        let mut out = Vec::with_capacity(self.bodies[index].local_vertices.len());
        self.bodies[index].world_vertices_into(&mut out);
        out
    }

    /// Forgets everything derived from the bodies and bonds.
    fn invalidate(&mut self) {
        self.scratch.vertex_start.clear();
        self.scratch.candidates = None;
        self.scratch.bonded_keys = None;
        self.scratch.critical_time_step = None;
        self.scratch.estimate.taken = None;
    }

    /// The broad-phase candidate list: pairs (i < j) whose boxes, grown by the skin margin,
    /// overlapped when the list was last built.
    pub fn candidate_pairs(&self) -> &[(u32, u32)] {
        self.scratch
            .candidates
            .as_ref()
            .map_or(&[][..], |c| c.pairs())
    }

    /// How many times the broad phase has built its candidate list since this World was made
    /// or loaded (a benchmark's window says how many of its steps paid for one).
    pub fn candidate_list_builds(&self) -> u64 {
        self.scratch.candidate_builds
    }

    /// Advances the world by one time step.
    ///
    /// Refuses a time step above the critical one (unless set with
    /// [`World::set_dt_unchecked`]), and stops when the step would leave a non-finite state,
    /// move a body more than a quarter of its radius, overlap bodies (or a body and a wall) by
    /// half a radius, or continue an exponential growth of the kinetic energy. On an error
    /// nothing is changed: the world keeps its last good state.
    pub fn step(&mut self) -> Result<(), StepError> {
        self.step_observed(&mut ())
    }

    /// [`World::step`], telling `observer` as each [`Phase`] of it ends (for a benchmark's
    /// breakdown of the step's cost). A world large enough for its loops to be split runs the
    /// step on a thread of the rayon pool ([`on_pool`]), whose other threads look for the
    /// loops' chunks throughout the step; a smaller one steps here, with no thread woken.
    pub fn step_observed(&mut self, observer: &mut impl PhaseObserver) -> Result<(), StepError> {
        if worth_splitting(self.candidate_pairs().len(), PAIR_CHUNK)
            || worth_splitting(self.bodies.len(), BODY_CHUNK)
        {
            on_pool(|| self.step_here(observer))
        } else {
            self.step_here(observer)
        }
    }

    /// [`World::step_observed`] on this thread.
    fn step_here(&mut self, observer: &mut impl PhaseObserver) -> Result<(), StepError> {
        let dt = self.params.dt;
        let dt_crit = self.critical_time_step();
        let limit = self.refresh_limit();
        if !(dt > 0.0 && (dt <= limit.time_step || !self.refuse_above_critical)) {
            return Err(StepError::TimeStepAboveCritical {
                step: self.step,
                dt,
                dt_crit: limit.time_step,
                body: limit.body,
            });
        }
        observer.phase_done(Phase::StabilityLimit);
        self.refresh_geometry(dt_crit);
        observer.phase_done(Phase::BroadPhase);
        let mut contacts = std::mem::take(&mut self.scratch.spare_contacts);
        let too_deep = self.detect_body_contacts(dt, &mut contacts);
        observer.phase_done(Phase::NarrowPhase);
        let wall_contacts = self.detect_wall_contacts(dt);
        observer.phase_done(Phase::Walls);
        self.check_overlaps(&contacts, too_deep, &wall_contacts)?;
        observer.phase_done(Phase::Checks);
        let mut bond_responses = std::mem::take(&mut self.scratch.bond_responses);
        let mut bond_spans = std::mem::take(&mut self.scratch.bond_spans);
        self.bond_responses_into(&mut bond_spans, &mut bond_responses);
        self.scratch.bond_spans = bond_spans;
        observer.phase_done(Phase::Bonds);
        self.check_bond_deformation(&bond_responses)?;
        observer.phase_done(Phase::Checks);
        let wall_forces = self.accumulate_forces(&contacts, &wall_contacts, &bond_responses);
        observer.phase_done(Phase::Forces);
        let (kinetic_energy, runaway) = self.integrate_velocities(dt);
        observer.phase_done(Phase::Integration);
        let stability = self.check_motion(dt, kinetic_energy, runaway)?;
        observer.phase_done(Phase::Checks);
        let energy = self.energy_after(&contacts, &wall_contacts, &bond_responses);
        observer.phase_done(Phase::Energy);

        // Commit.
        self.energy = energy;
        self.record_breaks(&bond_responses);
        self.scratch.bond_responses = bond_responses;
        self.stability = stability;
        self.scratch.spare_contacts = std::mem::replace(&mut self.contacts, contacts);
        self.wall_contacts = wall_contacts;
        observer.phase_done(Phase::Bonds);
        for_each_zipped(
            &mut self.bodies,
            &mut self.scratch.body_steps,
            BODY_CHUNK,
            |_, body, next| {
                body.velocity = next.velocity;
                body.angular_velocity = next.angular_velocity;
                body.position += next.velocity * dt;
                body.angle += next.angular_velocity * dt;
            },
        );
        for (index, force) in wall_forces.into_iter().enumerate() {
            self.walls[index].force = force;
        }
        self.move_walls(dt);
        self.step += 1;
        self.time += dt;
        observer.phase_done(Phase::Integration);
        Ok(())
    }

    /// Recomputes world vertices, bounding boxes and the candidate pair list: each body's
    /// rotation, vertices, box and centroid on all threads, in chunks of [`GEOMETRY_CHUNK`]
    /// bodies when [`worth_splitting`], each body also asking whether it has moved too far for
    /// the candidate list.
    fn refresh_geometry(&mut self, dt_crit: f64) {
        let bodies = &self.bodies;
        let scratch = &mut self.scratch;
        if scratch.vertex_start.len() != bodies.len() + 1 {
            scratch.lay_out(bodies);
        }
        let mut candidates = scratch.candidates.take().unwrap_or_else(|| {
            let mean_radius =
                bodies.iter().map(|b| b.radius).sum::<f64>() / bodies.len().max(1) as f64;
            CandidatePairs::new(0.2 * mean_radius)
        });
        let moved_too_far = AtomicBool::new(false);
        let (vertex_start, radii) = (&scratch.vertex_start, &scratch.radii);
        // One chunk of all the bodies when they are not worth splitting (or on one thread).
        let per_chunk = if worth_splitting(bodies.len(), GEOMETRY_CHUNK) {
            GEOMETRY_CHUNK
        } else {
            bodies.len().max(1)
        };
        let mut vertices = &mut scratch.vertices[..];
        let mut chunks: Vec<GeometryChunk> = scratch
            .boxes
            .chunks_mut(per_chunk)
            .zip(scratch.rotations.chunks_mut(per_chunk))
            .zip(scratch.positions.chunks_mut(per_chunk))
            .zip(scratch.vertex_means.chunks_mut(per_chunk))
            .enumerate()
            .map(|(c, (((boxes, rotations), positions), vertex_means))| {
                let first = c * per_chunk;
                let count = vertex_start[first + boxes.len()] - vertex_start[first];
                let (chunk_vertices, rest) = std::mem::take(&mut vertices).split_at_mut(count);
                vertices = rest;
                GeometryChunk {
                    first,
                    vertices: chunk_vertices,
                    vertex_means,
                    boxes,
                    rotations,
                    positions,
                }
            })
            .collect();
        for_each_indexed(&mut chunks, 1, |_, chunk| {
            let start = vertex_start[chunk.first];
            for offset in 0..chunk.boxes.len() {
                let k = chunk.first + offset;
                let body = &bodies[k];
                let rotation = body.rotation();
                let piece =
                    &mut chunk.vertices[vertex_start[k] - start..vertex_start[k + 1] - start];
                for (slot, vertex) in piece.iter_mut().zip(body.world_vertices_turned(rotation)) {
                    *slot = vertex;
                }
                chunk.boxes[offset] = Aabb::around(piece);
                chunk.vertex_means[offset] = vertex_mean(piece);
                chunk.rotations[offset] = rotation;
                chunk.positions[offset] = body.position;
                if candidates.moved_too_far(k, (body.position, body.angle), radii[k]) {
                    moved_too_far.store(true, Ordering::Relaxed);
                }
            }
        });
        if self.params.contact.needs_fields() {
            let polygons = bodies.iter().enumerate().map(|(k, body)| {
                (
                    &scratch.vertices[vertex_start[k]..vertex_start[k + 1]],
                    body.position,
                )
            });
            scratch
                .fields
                .refill(polygons, self.params.contact.normal_stiffness);
        }
        if candidates.update(
            moved_too_far.into_inner(),
            bodies.iter().map(|b| (b.position, b.angle)),
            &scratch.boxes,
        ) {
            scratch.candidate_builds += 1;
            scratch.separations.clear();
        }
        scratch
            .separations
            .resize(candidates.pairs().len(), SeparatingEdge::NONE);
        scratch.candidates = Some(candidates);
        if scratch.critical_time_step.is_none() {
            scratch.critical_time_step = Some(dt_crit);
        }
        if scratch.bonded_keys.is_none() {
            let mut keys: Vec<u64> = self
                .bonds
                .iter()
                .filter(|b| b.is_intact())
                .map(Bond::key)
                .collect();
            keys.sort_unstable();
            scratch.bonded_keys = Some(keys);
        }
    }

    /// The load on every intact bond and whether it fails under it, written into `responses`
    /// (its memory reused; on more than one thread through `spans`).
    fn bond_responses_into(
        &self,
        spans: &mut ChunkSpans<BondResponse>,
        responses: &mut Vec<BondResponse>,
    ) {
        let thickness = self.params.thickness;
        let law = &self.params.contact;
        // A bond keeps nothing in the loop from one step to the next (and a vector of `()`
        // takes no memory).
        let mut no_states = vec![(); self.bonds.len()];
        // A bond's response costs about what a candidate pair's clipping does.
        map_zipped_in_order_into(
            &self.bonds,
            &mut no_states,
            PAIR_CHUNK,
            || (),
            |_, index, bond, ()| {
                if !bond.is_intact() {
                    return None;
                }
                let (i, j) = (bond.i as usize, bond.j as usize);
                let rotations = &self.scratch.rotations;
                let load = bond.load_turned(
                    (&self.bodies[i], rotations[i]),
                    (&self.bodies[j], rotations[j]),
                    law,
                );
                let stresses = bond.stresses(&load, thickness);
                Some(BondResponse {
                    bond: index,
                    load,
                    stresses,
                    failure: bond.failure(&stresses),
                })
            },
            spans,
            responses,
        );
    }

    /// Keeps the state of the bonds that held this step (a parallel bond's slip), marks the
    /// bonds that failed as broken and logs their events.
    fn record_breaks(&mut self, responses: &[BondResponse]) {
        for response in responses {
            if response.failure.is_none() {
                self.bonds[response.bond].commit(&response.load);
            }
            if let Some(mode) = response.failure {
                let bond = &mut self.bonds[response.bond];
                bond.broken = Some(mode);
                self.breaks.push(BreakEvent {
                    step: self.step,
                    time: self.time,
                    bond: response.bond,
                    base: bond.base,
                    mode,
                    stresses: response.stresses,
                });
                self.scratch.bonded_keys = None;
                self.scratch.critical_time_step = None;
            }
        }
    }

    fn vertices_of(&self, index: usize) -> &[DVec2] {
        let s = &self.scratch;
        &s.vertices[s.vertex_start[index]..s.vertex_start[index + 1]]
    }

    /// Body `index`'s potential field this step, if the law reads fields.
    #[inline]
    fn field_of(&self, index: usize) -> Option<Field<'_>> {
        self.params.contact.needs_fields().then(|| {
            self.scratch
                .fields
                .field(index, self.vertices_of(index), self.bodies[index].position)
        })
    }

    /// What the law reads of the pair (i, j) whose overlap has the vertices `overlap`.
    #[inline]
    fn potential_pair<'a>(
        &'a self,
        (i, j): (usize, usize),
        overlap: &'a [DVec2],
    ) -> Option<PotentialPair<'a>> {
        Some(PotentialPair {
            overlap,
            i: self.field_of(i)?,
            j: self.field_of(j)?,
        })
    }

    /// Narrow phase over the candidate pairs: the new body–body contacts, written into
    /// `contacts`, each carrying its tangential force over from the previous step (matched by
    /// pair). Each candidate pair's [`SeparatingEdge`] is kept in the scratch: a pair still
    /// beyond its edge is not clipped (it would not overlap), and a pair clipped apart looks
    /// for an edge for the next steps. Returns whether some contact overlaps further than
    /// [`Self::check_overlaps`] allows (each contact is checked as it is made, on its thread).
    fn detect_body_contacts(&mut self, dt: f64, contacts: &mut Vec<Contact>) -> bool {
        let mut separations = std::mem::take(&mut self.scratch.separations);
        let mut spans = std::mem::take(&mut self.scratch.contact_spans);
        let too_deep = self.body_contacts_into(dt, &mut separations, &mut spans, contacts);
        self.scratch.separations = separations;
        self.scratch.contact_spans = spans;
        too_deep
    }

    /// [`Self::detect_body_contacts`] with the scratch it writes taken out of the World.
    fn body_contacts_into(
        &self,
        dt: f64,
        separations: &mut [SeparatingEdge],
        spans: &mut ChunkSpans<Contact>,
        contacts: &mut Vec<Contact>,
    ) -> bool {
        let too_deep = AtomicBool::new(false);
        let radii = &self.scratch.radii;
        let pairs = self.candidate_pairs();
        let bonded = self.scratch.bonded_keys.as_deref().unwrap_or(&[]);
        let law = self.params.contact;
        map_zipped_in_order_into(
            pairs,
            separations,
            PAIR_CHUNK,
            || {
                (
                    OverlapScratch::default(),
                    CarriedForces::new(&self.contacts, bonded),
                )
            },
            |(clipper, carried), _, &(i, j), separation| {
                let (i_index, j_index) = (i as usize, j as usize);
                if !self.scratch.boxes[i_index].overlaps(&self.scratch.boxes[j_index]) {
                    return None;
                }
                let previous_tangential = carried.of(pair_key(i, j))?;
                let (vertices_i, vertices_j) =
                    (self.vertices_of(i_index), self.vertices_of(j_index));
                if separation.holds(vertices_i, vertices_j) {
                    return None;
                }
                let means = &self.scratch.vertex_means;
                let Some((overlap, polygon)) = clipper
                    .overlap_of_means((vertices_i, means[i_index]), (vertices_j, means[j_index]))
                else {
                    *separation = separation.after_clipped_apart(vertices_i, vertices_j);
                    return None;
                };
                *separation = SeparatingEdge::NONE;
                let (bi, bj) = (&self.bodies[i_index], &self.bodies[j_index]);
                let frame = law.frame_between_bodies(
                    &overlap,
                    (bi.position, bj.position),
                    self.potential_pair((i_index, j_index), polygon),
                )?;
                let relative = bj.point_velocity(frame.point) - bi.point_velocity(frame.point);
                let contact = Contact::from_frame(
                    (i, j),
                    &frame,
                    relative,
                    previous_tangential,
                    &law,
                    law.friction,
                    dt,
                );
                if overlaps_too_far(contact.depth, radii[i_index].min(radii[j_index])) {
                    too_deep.store(true, Ordering::Relaxed);
                }
                Some(contact)
            },
            spans,
            contacts,
        );
        too_deep.into_inner()
    }

    /// Contacts between bodies and walls, sorted by (body, wall), each carrying its tangential
    /// force over from the previous step (matched by pair). Bodies are taken on all threads,
    /// in order.
    fn detect_wall_contacts(&self, dt: f64) -> Vec<Contact> {
        let law = self.params.contact;
        let previous = &self.wall_contacts;
        flat_map_indices_in_order(self.bodies.len(), BODY_CHUNK, |b, touching| {
            // The packed centroids and radii: most bodies are far from every wall, and nothing
            // more is read of them.
            let (position, radius) = (self.scratch.positions[b], self.scratch.radii[b]);
            let near = |wall: &Wall| wall.distance(position) <= radius;
            if !self.walls.iter().any(near) {
                return;
            }
            let body = &self.bodies[b];
            let vertices = self.vertices_of(b);
            for (w, wall) in self.walls.iter().enumerate() {
                if !near(wall) {
                    continue;
                }
                let Some(overlap) = half_plane_overlap(vertices, wall.point, wall.normal) else {
                    continue;
                };
                let Some(frame) = law.frame_with_wall(
                    &overlap,
                    (vertices, self.field_of(b)),
                    wall.point,
                    wall.normal,
                ) else {
                    continue;
                };
                let key = pair_key(b as u32, w as u32);
                let previous_tangential = previous
                    .binary_search_by_key(&key, Contact::key)
                    .map_or(0.0, |k| previous[k].tangential_force);
                let relative = body.point_velocity(frame.point) - wall.velocity;
                touching.push(Contact::from_frame(
                    (b as u32, w as u32),
                    &frame,
                    relative,
                    previous_tangential,
                    &law,
                    wall.friction,
                    dt,
                ));
            }
        })
    }

    /// Stops a step whose contacts overlap by more than half the smaller body's radius (half
    /// the body's radius, for a wall; [`overlaps_too_far`]): the contacts are far too soft for
    /// the load, or the run is unstable. The body–body contacts are only searched when
    /// `too_deep` (the narrow phase found one), for the first in their order.
    fn check_overlaps(
        &self,
        contacts: &[Contact],
        too_deep: bool,
        wall_contacts: &[Contact],
    ) -> Result<(), StepError> {
        let radii = &self.scratch.radii;
        let into_wall = first_in_order(wall_contacts, |c| {
            let radius = radii[c.i as usize];
            overlaps_too_far(c.depth, radius).then(|| StepError::WallOverlap {
                step: self.step,
                body: c.i as usize,
                wall: self.walls[c.j as usize].name.clone(),
                wall_index: c.j as usize,
                depth: c.depth,
                radius,
                time_step: self.step_size(),
            })
        });
        let between_bodies = || {
            if !too_deep {
                return None;
            }
            first_in_order(contacts, |c| {
                let smaller = radii[c.i as usize].min(radii[c.j as usize]);
                overlaps_too_far(c.depth, smaller).then(|| StepError::ExcessiveOverlap {
                    step: self.step,
                    body_i: c.i as usize,
                    body_j: c.j as usize,
                    depth: c.depth,
                    radius: smaller,
                    time_step: self.step_size(),
                })
            })
        };
        match into_wall.or_else(between_bodies) {
            Some(error) => Err(error),
            None => Ok(()),
        }
    }

    /// Stops a step in which an intact bond's two points have moved apart (across or along the
    /// edge) by more than half the smaller body's radius: the bond is far too soft for the load,
    /// or the run is unstable. A bonded pair then never interpenetrates further than a contact
    /// could.
    fn check_bond_deformation(&self, responses: &[BondResponse]) -> Result<(), StepError> {
        for response in responses {
            let bond = &self.bonds[response.bond];
            let smaller = self.bodies[bond.i as usize]
                .radius
                .min(self.bodies[bond.j as usize].radius);
            let load = &response.load;
            let deformation = load.opening.abs().max(load.sliding.abs());
            if deformation > 0.5 * smaller {
                return Err(StepError::BondOverstretched {
                    step: self.step,
                    bond: response.bond,
                    body_i: bond.i as usize,
                    body_j: bond.j as usize,
                    opening: load.opening,
                    sliding: load.sliding,
                    radius: smaller,
                    time_step: self.step_size(),
                });
            }
        }
        Ok(())
    }

    /// Sums contact forces and moments on the bodies (in contact order, so the result does not
    /// depend on threads) and returns the force on each wall.
    fn accumulate_forces(
        &mut self,
        contacts: &[Contact],
        wall_contacts: &[Contact],
        bonds: &[BondResponse],
    ) -> Vec<DVec2> {
        let scratch = &mut self.scratch;
        let bodies = &self.bodies;
        scratch.forces.resize(bodies.len(), DVec2::ZERO);
        scratch.torques.resize(bodies.len(), 0.0);
        // Every sum starts from the body's applied load.
        for_each_zipped(
            &mut scratch.forces,
            &mut scratch.torques,
            BODY_CHUNK,
            |k, force, torque| {
                *force = bodies[k].applied_force;
                *torque = bodies[k].applied_torque;
            },
        );
        // Each contact's force on j and its moments about the two centroids, summed in the
        // contacts' order, so that no sum depends on the thread count. When they are worth
        // splitting among threads, the loads are worked out first, on all threads, into
        // scratch; otherwise (on one thread, say) each is added as it is worked out (the same
        // numbers, without 40 bytes a contact written and read back).
        let positions = &scratch.positions;
        let (forces, torques) = (&mut scratch.forces, &mut scratch.torques);
        let mut add = |load: ContactLoad| {
            let (i, j) = (load.i as usize, load.j as usize);
            forces[j] += load.force;
            forces[i] -= load.force;
            torques[j] += load.moment_on_j;
            torques[i] -= load.moment_on_i;
        };
        if worth_splitting(contacts.len(), PAIR_CHUNK) {
            scratch
                .contact_loads
                .resize(contacts.len(), ContactLoad::default());
            for_each_indexed(&mut scratch.contact_loads, PAIR_CHUNK, |k, load| {
                *load = ContactLoad::of(&contacts[k], positions);
            });
            scratch.contact_loads.iter().copied().for_each(add);
        } else {
            contacts
                .iter()
                .for_each(|c| add(ContactLoad::of(c, positions)));
        }
        // A bond whose glue fails this step carries no glue force in it (a parallel bond's
        // contact part still acts; a bond-only bond carries nothing).
        for response in bonds {
            let load = &response.load;
            let (force, moment) = match response.failure {
                None => (load.force_on_j, load.moment_on_j),
                Some(_) if load.contact.is_some() => load.after_glue_failure(),
                Some(_) => continue,
            };
            let bond = &self.bonds[response.bond];
            let (i, j) = (bond.i as usize, bond.j as usize);
            scratch.forces[j] += force;
            scratch.forces[i] -= force;
            scratch.torques[j] += (load.point - self.bodies[j].position).perp_dot(force) + moment;
            scratch.torques[i] -= (load.point - self.bodies[i].position).perp_dot(force) + moment;
        }
        let mut wall_forces = vec![DVec2::ZERO; self.walls.len()];
        for c in wall_contacts {
            let b = c.i as usize;
            let force = c.force();
            scratch.forces[b] += force;
            scratch.torques[b] += (c.point - self.bodies[b].position).perp_dot(force);
            wall_forces[c.j as usize] -= force;
        }
        wall_forces
    }

    /// The damped central-difference velocities of the next half step and each body's energy
    /// terms (into scratch, on all threads); returns the kinetic energy of the new velocities
    /// and whether some body moves too far or not finitely ([`runs_away`]; the first such body
    /// is named by [`Self::check_motion`]).
    fn integrate_velocities(&mut self, dt: f64) -> (f64, bool) {
        let Damping {
            translational,
            rotational,
        } = self.params.damping;
        let gravity = self.params.gravity;
        let bodies = &self.bodies;
        let scratch = &mut self.scratch;
        scratch.body_steps.resize(bodies.len(), BodyStep::default());
        let (forces, torques, radii) = (&scratch.forces, &scratch.torques, &scratch.radii);
        let runaway = AtomicBool::new(false);
        // Written in place (no vector collected per step), each body its own item.
        for_each_indexed(&mut scratch.body_steps, BODY_CHUNK, |k, next| {
            let body = &bodies[k];
            let acceleration = forces[k] / body.mass + gravity;
            let angular_acceleration = torques[k] / body.inertia;
            let v = damped_velocity_vec(body.velocity, acceleration, translational, dt);
            let w = damped_velocity(body.angular_velocity, angular_acceleration, rotational, dt);
            if runs_away((v, w), radii[k], dt) {
                runaway.store(true, Ordering::Relaxed);
            }
            let v_mid = 0.5 * (body.velocity + v);
            let w_mid = 0.5 * (body.angular_velocity + w);
            *next = BodyStep {
                velocity: v,
                angular_velocity: w,
                kinetic_after: 0.5 * body.mass * v.length_squared() + 0.5 * body.inertia * w * w,
                kinetic: 0.5
                    * (body.mass * body.velocity.dot(v) + body.inertia * body.angular_velocity * w),
                damping: (translational * body.mass * v_mid.length_squared()
                    + rotational * body.inertia * w_mid * w_mid)
                    * dt,
                load_work: ((body.mass * gravity + body.applied_force).dot(v_mid)
                    + body.applied_torque * w_mid)
                    * dt,
            };
        });
        let kinetic_after = scratch.body_steps.iter().map(|b| b.kinetic_after).sum();
        (kinetic_after, runaway.into_inner())
    }

    /// The energy ledger after this step: the kinetic energy ½m·v⁻·v⁺, damping and load work
    /// from the mid-step velocities v̄ = (v⁻ + v⁺)/2 (each body's terms are in scratch, from
    /// [`Self::integrate_velocities`]), friction from every slip, fracture from the bonds that
    /// fail, and the elastic energy of the springs that act; each sum taken in the bodies',
    /// the contacts' and the bonds' order.
    fn energy_after(
        &self,
        contacts: &[Contact],
        wall_contacts: &[Contact],
        bonds: &[BondResponse],
    ) -> EnergyLedger {
        let mut energy = self.energy;
        let mut kinetic = 0.0;
        for body in &self.scratch.body_steps {
            kinetic += body.kinetic;
            energy.damping += body.damping;
            energy.load_work += body.load_work;
        }
        let mut elastic = 0.0;
        for c in contacts.iter().chain(wall_contacts) {
            energy.friction += c.dissipated;
            elastic += c.elastic_energy;
        }
        for response in bonds {
            let load = &response.load;
            if let Some(part) = &load.contact {
                energy.friction += part.dissipated;
            }
            if response.failure.is_some() {
                // What stays elastic is what the ordinary contact that takes over stores now,
                // up to what the contact part held; the rest of the bond's energy is fracture.
                // Should the ordinary contact store more, the excess stays in the imbalance.
                let handed_on = load.contact.map_or(0.0, |c| {
                    c.normal_energy
                        .min(self.ordinary_contact_energy(&self.bonds[response.bond]))
                });
                elastic += handed_on;
                energy.fracture += load.energy - handed_on;
            } else {
                elastic += load.energy;
            }
        }
        energy.kinetic = kinetic;
        energy.elastic = elastic;
        if self.step == 0 {
            energy.initial = kinetic + elastic;
        }
        energy
    }

    /// The normal energy of the ordinary contact the two pieces of `bond` would make at their
    /// current poses, J (0 if they do not overlap).
    fn ordinary_contact_energy(&self, bond: &Bond) -> f64 {
        let (i, j) = (bond.i as usize, bond.j as usize);
        let mut clipper = OverlapScratch::default();
        clipper
            .convex_overlap_and_points(self.vertices_of(i), self.vertices_of(j))
            .and_then(|(overlap, polygon)| {
                self.params.contact.frame_between_bodies(
                    &overlap,
                    (self.bodies[i].position, self.bodies[j].position),
                    self.potential_pair((i, j), polygon),
                )
            })
            .map_or(0.0, |frame| frame.normal_energy)
    }

    /// Checks the new velocities: finite, no body moving more than a quarter of its radius in
    /// one step ([`runs_away`]; the bodies are searched, for the first in their order, only
    /// when `runaway`: the integration found one), and no runaway growth of the kinetic energy.
    fn check_motion(
        &self,
        dt: f64,
        kinetic_energy: f64,
        runaway: bool,
    ) -> Result<StabilityWatch, StepError> {
        let (steps, radii) = (&self.scratch.body_steps, &self.scratch.radii);
        let motion = |k: usize| (steps[k].velocity, steps[k].angular_velocity);
        // The first body that fails, found on all threads; its error is made afterwards.
        let failed = runaway
            .then(|| {
                first_index_in_order(steps.len(), |k| {
                    runs_away(motion(k), radii[k], dt).then_some(k)
                })
            })
            .flatten();
        if let Some(k) = failed {
            let (v, w) = motion(k);
            return Err(if v.is_finite() && w.is_finite() {
                StepError::RunawayMotion {
                    step: self.step,
                    body: k,
                    travel: travel((v, w), radii[k], dt),
                    radius: radii[k],
                    time_step: self.step_size(),
                }
            } else {
                StepError::NonFinite {
                    step: self.step,
                    body: k,
                    time_step: self.step_size(),
                }
            });
        }
        self.stability
            .observe(kinetic_energy)
            .map_err(|growth| StepError::EnergyBlowUp {
                step: self.step,
                growth,
                steps: StabilityWatch::STREAK,
                time_step: self.step_size(),
            })
    }

    /// Moves each wall by its commanded velocity for this step.
    fn move_walls(&mut self, dt: f64) {
        for index in 0..self.walls.len() {
            let stress = self.wall_stress(index);
            let wall = &mut self.walls[index];
            wall.velocity = wall.commanded_velocity(stress);
            // The grains push on the wall with `force`; the wall does −force·v·dt on them.
            self.energy.wall_work -= wall.force.dot(wall.velocity) * dt;
            wall.point += wall.velocity * dt;
            wall.displacement += wall.velocity.dot(wall.normal) * dt;
        }
    }
}

/// How far a body of `radius` moving at (v, ω) may travel in a step of `dt` at most, m:
/// (|v| + |ω|·radius)·dt.
fn travel((v, w): (DVec2, f64), radius: f64, dt: f64) -> f64 {
    (v.length() + w.abs() * radius) * dt
}

/// Whether a body of `radius` moving at (v, ω) stops the step ([`World::check_motion`]): its
/// velocities are not finite, or it would travel more than a quarter of its radius.
fn runs_away((v, w): (DVec2, f64), radius: f64, dt: f64) -> bool {
    let finite = v.is_finite() && w.is_finite();
    !finite || travel((v, w), radius, dt) > 0.25 * radius
}

/// Whether a contact of `depth` overlaps too far for a body of `radius` (the smaller of its
/// two bodies): more than half of it, which stops the step ([`World::check_overlaps`]).
fn overlaps_too_far(depth: f64, radius: f64) -> bool {
    depth > 0.5 * radius
}

/// Whether a candidate pair is bonded, and the tangential force its contact had last step,
/// looked up pair by pair: the bonded keys and last step's contacts are sorted by pair, so
/// a run of pairs in increasing order costs one merge pass, and any other pair a binary search.
/// The answer is the same whichever pairs were asked before (and so whatever the chunks of a
/// loop split among threads).
struct CarriedForces<'a> {
    previous: &'a [Contact],
    bonded: &'a [u64],
    /// Where the merge stands in each list, and the pair it stands at (`None`: not started).
    cursor: Option<(u64, usize, usize)>,
}

impl<'a> CarriedForces<'a> {
    fn new(previous: &'a [Contact], bonded: &'a [u64]) -> Self {
        Self {
            previous,
            bonded,
            cursor: None,
        }
    }

    /// `None` for a bonded pair; otherwise the tangential force last step's contact of the
    /// pair had (0 if there was none).
    fn of(&mut self, pair: u64) -> Option<f64> {
        let (mut k, mut b) = match self.cursor {
            Some((at, k, b)) if at <= pair => (k, b),
            _ => (
                self.previous.partition_point(|c| c.key() < pair),
                self.bonded.partition_point(|&key| key < pair),
            ),
        };
        while b < self.bonded.len() && self.bonded[b] < pair {
            b += 1;
        }
        while k < self.previous.len() && self.previous[k].key() < pair {
            k += 1;
        }
        self.cursor = Some((pair, k, b));
        if b < self.bonded.len() && self.bonded[b] == pair {
            return None;
        }
        Some(
            if k < self.previous.len() && self.previous[k].key() == pair {
                self.previous[k].tangential_force
            } else {
                0.0
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::snapshot::state_hash;
    use crate::sim::wall::WallControl;

    /// Forty squares of 1 cm, turned by up to ±0.4 rad, dropped in rows 1.5 cm apart into a
    /// box: they fall, touch, bounce and settle, so that many pairs come close and part.
    fn falling_squares() -> World {
        let mut world = World::new(WorldParams {
            thickness: 1.0,
            gravity: DVec2::new(0.0, -9.81),
            contact: ContactLaw {
                law: Default::default(),
                normal_stiffness: 1.0e6,
                tangential_stiffness: 1.0e6,
                friction: 0.5,
                point: Default::default(),
            },
            damping: Damping {
                translational: 0.5,
                rotational: 0.5,
            },
            dt: 1.0,
        });
        for k in 0..40 {
            let centre = DVec2::new(0.01 + 0.015 * (k % 8) as f64, 0.01 + 0.015 * (k / 8) as f64);
            let turn = DVec2::from_angle(0.4 * ((k * 7919 % 13) as f64 / 6.0 - 1.0));
            let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(x, y)| centre + turn.rotate(DVec2::new(x, y) * 0.005));
            world.add_body(SubParticle::from_world_polygon(&corners, 2500.0, 1.0, k));
        }
        for (name, point, normal) in [
            ("floor", DVec2::ZERO, DVec2::Y),
            ("left", DVec2::ZERO, DVec2::X),
            ("right", DVec2::new(0.12, 0.0), -DVec2::X),
        ] {
            let span = WallSpan::Fixed(1.0);
            world.add_wall(Wall::new(name, point, normal, WallControl::Fixed, span));
        }
        world.set_dt(0.2 * world.critical_time_step());
        world
    }

    /// Skipping the clipping of pairs still beyond their separating edge changes nothing:
    /// 1500 steps of falling squares give the same state bit for bit with the edges kept from
    /// step to step and with them forgotten after every step (every pair clipped). And the
    /// edges were used: some pairs held one at the start of a step.
    #[test]
    fn kept_separating_edges_change_no_bit_of_the_state() {
        let (mut kept, mut forgotten) = (falling_squares(), falling_squares());
        let mut pairs_with_an_edge = 0;
        for _ in 0..1500 {
            pairs_with_an_edge += kept
                .scratch
                .separations
                .iter()
                .filter(|&&edge| edge != SeparatingEdge::NONE)
                .count();
            kept.step().expect("kept: a stable step");
            forgotten.step().expect("forgotten: a stable step");
            forgotten.scratch.separations.fill(SeparatingEdge::NONE);
        }
        assert!(
            pairs_with_an_edge > 1000,
            "{pairs_with_an_edge} pair-steps had an edge"
        );
        assert!(!kept.contacts().is_empty(), "the squares touch");
        assert_eq!(state_hash(&kept), state_hash(&forgotten));
    }

    fn contact(i: u32, j: u32, tangential_force: f64) -> Contact {
        Contact {
            i,
            j,
            point: DVec2::ZERO,
            normal: DVec2::X,
            normal_force: 1.0,
            tangential_force,
            depth: 0.0,
            dissipated: 0.0,
            elastic_energy: 0.0,
        }
    }

    /// The lookup of a pair's carried force and bond does not depend on which pairs were asked
    /// before, nor in what order: asked in increasing order (one merge pass), in reverse, or
    /// from a fresh cursor per pair (a binary search), every answer is the same, and right.
    #[test]
    fn carried_forces_are_the_same_in_any_order_of_asking() {
        let previous = [contact(0, 1, 0.5), contact(0, 3, -0.25), contact(2, 5, 2.0)];
        let bonded = [pair_key(0, 2), pair_key(2, 5)];
        let pairs: Vec<u64> = [(0, 1), (0, 2), (0, 3), (1, 2), (2, 5), (3, 4)]
            .map(|(i, j)| pair_key(i, j))
            .to_vec();
        let expected = [Some(0.5), None, Some(-0.25), Some(0.0), None, Some(0.0)];
        let mut forward = CarriedForces::new(&previous, &bonded);
        let in_order: Vec<_> = pairs.iter().map(|&p| forward.of(p)).collect();
        assert_eq!(in_order, expected);
        let mut backward = CarriedForces::new(&previous, &bonded);
        let mut reversed: Vec<_> = pairs.iter().rev().map(|&p| backward.of(p)).collect();
        reversed.reverse();
        assert_eq!(reversed, expected);
        let fresh: Vec<_> = pairs
            .iter()
            .map(|&p| CarriedForces::new(&previous, &bonded).of(p))
            .collect();
        assert_eq!(fresh, expected);
    }
}
