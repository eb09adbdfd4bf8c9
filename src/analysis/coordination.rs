//! Coordination number (`docs/ARCHITECTURE.md`, "Measurements"): Z = 2·N_c/N_p over particles (clusters of bodies still
//! joined by intact bonds), and Z without rattlers.
//!
//! Decisions:
//! - N_c counts interparticle contacts: body–body contacts between bodies of different
//!   particles, each contact point once (so two fragments touching at two places count twice,
//!   as they do in the stress and the fabric). Internal contacts (two bodies of one particle)
//!   and wall contacts are not counted in Z.
//! - A rattler is a particle with fewer than two contacts *of any kind*, wall contacts
//!   included: a grain pressed between a wall and one neighbour carries load and is not a
//!   rattler. Rattlers are removed with their contacts, which may make neighbours rattlers;
//!   this repeats until none is left. Z without rattlers is 2·N_c′/N_p′ over what remains
//!   (again interparticle contacts only).

use super::stress::ContactRecord;

/// The coordination numbers of an assembly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coordination {
    /// Number of particles N_p.
    pub particles: usize,
    /// Number of interparticle contacts N_c (walls excluded).
    pub contacts: usize,
    /// Z = 2·N_c/N_p.
    pub z: f64,
    /// Number of rattlers (particles left with fewer than two contacts of any kind).
    pub rattlers: usize,
    /// Particles that are not rattlers, N_p′.
    pub particles_without_rattlers: usize,
    /// Interparticle contacts between two non-rattlers, N_c′.
    pub contacts_without_rattlers: usize,
    /// Z without rattlers, 2·N_c′/N_p′.
    pub z_without_rattlers: f64,
}

/// The coordination number Z = 2·N_c/N_p (0 without particles).
pub fn coordination_number(contacts: usize, particles: usize) -> f64 {
    if particles == 0 {
        0.0
    } else {
        2.0 * contacts as f64 / particles as f64
    }
}

/// Which of `particles` particles are rattlers given their contacts `records`: repeatedly
/// remove every particle with fewer than two remaining contacts (interparticle and wall),
/// together with its contacts, until none is left.
pub fn rattlers(particles: usize, records: &[ContactRecord]) -> Vec<bool> {
    let mut count = vec![0usize; particles];
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); particles];
    for r in records {
        count[r.particle_i as usize] += 1;
        if !r.is_wall() {
            let (i, j) = (r.particle_i as usize, r.particle_j as usize);
            count[j] += 1;
            neighbours[i].push(j);
            neighbours[j].push(i);
        }
    }
    let mut rattler = vec![false; particles];
    let mut queue: Vec<usize> = (0..particles).filter(|&p| count[p] < 2).collect();
    for &p in &queue {
        rattler[p] = true;
    }
    while let Some(p) = queue.pop() {
        for &q in &neighbours[p] {
            if !rattler[q] {
                count[q] -= 1;
                if count[q] < 2 {
                    rattler[q] = true;
                    queue.push(q);
                }
            }
        }
    }
    rattler
}

impl Coordination {
    /// The coordination numbers of `particles` particles with contacts `records` (as from
    /// [`super::stress::contact_records`]: interparticle contacts between different particles,
    /// and wall contacts).
    pub fn of(records: &[ContactRecord], particles: usize) -> Self {
        let between = || records.iter().filter(|r| !r.is_wall());
        let rattler = rattlers(particles, records);
        let rattlers = rattler.iter().filter(|&&r| r).count();
        let contacts = between().count();
        let contacts_without_rattlers = between()
            .filter(|r| !rattler[r.particle_i as usize] && !rattler[r.particle_j as usize])
            .count();
        let particles_without_rattlers = particles - rattlers;
        Self {
            particles,
            contacts,
            z: coordination_number(contacts, particles),
            rattlers,
            particles_without_rattlers,
            contacts_without_rattlers,
            z_without_rattlers: coordination_number(
                contacts_without_rattlers,
                particles_without_rattlers,
            ),
        }
    }
}
