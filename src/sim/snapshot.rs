//! A hash of a [`World`]'s dynamic state, for determinism checks (`summary.json`'s
//! `state_hash`). Checkpoints are written by `export::checkpoint`.

use super::world::World;

/// FNV-1a hash of the exact bits of the dynamic state: step, time, every body's position,
/// angle and velocities, every wall's position and velocity, every bond's state (and a parallel
/// bond's slip), every
/// contact's forces.
pub fn state_hash(world: &World) -> u64 {
    let mut hash = Fnv::default();
    hash.u64(world.step_count());
    hash.f64(world.time());
    for b in world.bodies() {
        hash.f64(b.position.x);
        hash.f64(b.position.y);
        hash.f64(b.angle);
        hash.f64(b.velocity.x);
        hash.f64(b.velocity.y);
        hash.f64(b.angular_velocity);
    }
    for w in world.walls() {
        hash.f64(w.point.x);
        hash.f64(w.point.y);
        hash.f64(w.velocity.x);
        hash.f64(w.velocity.y);
    }
    for b in world.bonds() {
        hash.u64(b.broken.map_or(0, |mode| mode as u64 + 1));
        if let crate::sim::BondModel::Parallel(parallel) = b.model {
            hash.f64(parallel.slip);
        }
    }
    for c in world.contacts().iter().chain(world.wall_contacts()) {
        hash.u64(c.key());
        hash.f64(c.normal_force);
        hash.f64(c.tangential_force);
    }
    hash.0
}

/// FNV-1a hash of `bytes`: the same on every machine and build (e.g. a fingerprint of what a
/// saved state was made from).
pub fn bytes_hash(bytes: &[u8]) -> u64 {
    let mut hash = Fnv::default();
    hash.bytes(bytes);
    hash.0
}

struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn u64(&mut self, value: u64) {
        self.bytes(&value.to_le_bytes());
    }

    fn f64(&mut self, value: f64) {
        self.u64(value.to_bits());
    }
}
