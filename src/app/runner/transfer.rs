//! The bytes that carry a value between the browser viewer and its simulation worker, which
//! share no memory: postcard, a compact binary serde format that writes every `f64` as its
//! eight bytes, so that a simulation arrives bit for bit as it was sent.

use serde::Serialize;
use serde::de::DeserializeOwned;

/// `value` as bytes.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    // Writing into a growing vector fails only for a type serde cannot write in a
    // non-self-describing format (none of the messages is one; the tests send each kind).
    postcard::to_stdvec(value).expect("the messages serialize")
}

/// The value `bytes` encode, or why they do not.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    postcard::from_bytes(bytes).map_err(|error| format!("a malformed message ({error})"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use crate::sim::snapshot::state_hash;
    use crate::simulation::Simulation;

    /// A bonded sample part-way through compaction, sent as bytes and stepped on, takes the
    /// same steps as the one that stayed: the same state hash and the same history rows, bit
    /// for bit (a lost contact force, an f64 written as text, or a cache not rebuilt would
    /// change them within a few steps).
    #[test]
    fn a_simulation_sent_as_bytes_steps_on_bit_for_bit() {
        let scene = scene::load("paper-b-small").unwrap();
        let mut stayed = Simulation::new(&scene);
        for _ in 0..3_000 {
            stayed.advance().unwrap();
        }
        assert!(!stayed.world.contacts().is_empty(), "contacts carried over");
        let mut sent: Simulation = decode(&encode(&stayed)).unwrap();
        assert_eq!(state_hash(&sent.world), state_hash(&stayed.world));
        assert_eq!(sent.history, stayed.history);
        for _ in 0..300 {
            stayed.advance().unwrap();
            sent.advance().unwrap();
        }
        assert_eq!(state_hash(&sent.world), state_hash(&stayed.world));
        assert_eq!(sent.history, stayed.history);
    }

    /// A simulation at step 0, what the worker's restart is sent (nothing estimated yet, no
    /// contacts, an empty history), comes back whole: postcard writes no field names, so a
    /// field its serde leaves out when empty (`skip_serializing_if`) would misread the rest.
    #[test]
    fn a_simulation_at_step_0_is_sent_whole() {
        let scene = scene::load("paper-b-small").unwrap();
        let fresh = Simulation::new(&scene);
        let sent: Simulation = decode(&encode(&fresh)).unwrap();
        assert_eq!(state_hash(&sent.world), state_hash(&fresh.world));
        assert_eq!(encode(&sent), encode(&fresh));
    }

    #[test]
    fn malformed_bytes_are_an_error_not_a_panic() {
        let error = decode::<Simulation>(&[1, 2, 3]).unwrap_err();
        assert!(error.starts_with("a malformed message"), "{error}");
    }
}
