//! The hash of the server's hot-path maps: plant handles (keyed SipHash outputs the
//! server draws itself, so already uniformly spread) and iceoryx2 port ids (at most
//! a few per allowed client). Both are looked up on every step request, and std's
//! SipHash costs some 20 ns per lookup there, a sizeable part of what the server
//! adds to a round trip. Nobody outside chooses which keys are inserted, and there
//! are at most `max_plants` and `4 * max_clients` of them, so a flooding attack on
//! the hash (many colliding inserts) is not open; a lookup of any key a client
//! sends costs one probe sequence like any other.

use std::hash::{BuildHasherDefault, Hasher};

/// A [`std::collections::HashMap`] hasher state for such keys.
pub type KeyHash = BuildHasherDefault<KeyHasher>;

/// Folds the key's words with a multiply and a shift (splitmix64's finaliser).
#[derive(Default, Clone, Copy)]
pub struct KeyHasher(u64);

impl KeyHasher {
    fn mix(&mut self, word: u64) {
        let mut z = (self.0 ^ word).wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        self.0 = z ^ (z >> 31);
    }
}

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // Not used by u64 and u128 keys; correct for any other, eight bytes at a time.
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.mix(u64::from_le_bytes(word));
        }
    }
    fn write_u64(&mut self, n: u64) {
        self.mix(n);
    }
    fn write_u128(&mut self, n: u128) {
        self.mix(n as u64);
        self.mix((n >> 64) as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::BuildHasher;

    #[test]
    fn keys_that_differ_in_one_bit_hash_apart() {
        let h = |k: u128| KeyHash::default().hash_one(k);
        for bit in 0..128 {
            assert_ne!(h(0), h(1u128 << bit), "bit {bit}");
        }
        // Sequential ids (iceoryx2 counters) spread over the low bits a table uses.
        let buckets: std::collections::HashSet<u64> = (0..64u128).map(|k| h(k) & 63).collect();
        assert!(buckets.len() > 32, "{} of 64 buckets", buckets.len());
    }
}
