//! The spec hash and the numbers derived from it: case seeds and random draws.
//!
//! Everything is SHA-256 (FIPS 180-4), so the numbers are the same on every machine,
//! compiler and version of this crate that keeps the derivations below:
//!
//! * spec hash `H` = SHA-256 of `"seaband-sweep/1\n"`, the spec's canonical JSON (see
//!   [`crate::Spec::hash`]), then for each world its key, byte length and bytes;
//! * case seed = first 8 bytes (big-endian) of SHA-256(`"seed\0"` ‖ `H` ‖ `"\0"` ‖ case id),
//!   top bit cleared so it fits a TOML integer (`[world] seed`);
//! * random draw `u ∈ [0, 1)` of axis `a`, draw `d` = top 53 bits of
//!   SHA-256(`"draw\0"` ‖ `H` ‖ `"\0"` ‖ `a` ‖ `"\0"` ‖ `d`) / 2⁵³.

use sha2::{Digest, Sha256};

/// A spec hash (SHA-256).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SpecHash(pub [u8; 32]);

impl SpecHash {
    /// Hex, lower case, 64 characters.
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The first 12 hex characters (for messages).
    pub fn short(&self) -> String {
        self.hex()[..12].to_string()
    }
}

/// Hashes a canonical spec text and its worlds' bytes.
pub(crate) fn spec_hash(canonical: &str, worlds: &[(&str, &[u8])]) -> SpecHash {
    let mut h = Sha256::new();
    h.update(b"seaband-sweep/1\n");
    h.update((canonical.len() as u64).to_be_bytes());
    h.update(canonical.as_bytes());
    for (key, bytes) in worlds {
        h.update((key.len() as u64).to_be_bytes());
        h.update(key.as_bytes());
        h.update((bytes.len() as u64).to_be_bytes());
        h.update(bytes);
    }
    SpecHash(h.finalize().into())
}

fn first_u64(parts: &[&[u8]]) -> u64 {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p);
    }
    let d = h.finalize();
    let mut b = [0u8; 8];
    b.copy_from_slice(&d[..8]);
    u64::from_be_bytes(b)
}

/// The seed of case `case_id` (63 bits).
pub fn case_seed(spec: &SpecHash, case_id: &str) -> u64 {
    first_u64(&[b"seed\0", &spec.0, b"\0", case_id.as_bytes()]) & (u64::MAX >> 1)
}

/// The draw `u ∈ [0, 1)` of axis `axis` for draw number `draw`.
pub fn unit_draw(spec: &SpecHash, axis: &str, draw: u32) -> f64 {
    let x = first_u64(&[
        b"draw\0",
        &spec.0,
        b"\0",
        axis.as_bytes(),
        b"\0",
        &draw.to_be_bytes(),
    ]);
    (x >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_is_the_standard_one() {
        // FIPS 180-2 example "abc".
        let d: [u8; 32] = Sha256::digest(b"abc").into();
        assert_eq!(
            SpecHash(d).hex(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn seeds_depend_on_spec_and_case_only() {
        let a = spec_hash("{}", &[("w", b"x")]);
        let b = spec_hash("{}", &[("w", b"y")]);
        assert_ne!(a, b);
        assert_eq!(case_seed(&a, "w/s0"), case_seed(&a, "w/s0"));
        assert_ne!(case_seed(&a, "w/s0"), case_seed(&a, "w/s1"));
        assert_ne!(case_seed(&a, "w/s0"), case_seed(&b, "w/s0"));
        assert!(case_seed(&a, "w/s0") <= i64::MAX as u64);
        // The world's key and bytes are framed: moving a byte between them changes the hash.
        assert_ne!(
            spec_hash("{}", &[("ab", b"c")]),
            spec_hash("{}", &[("a", b"bc")])
        );
    }

    #[test]
    fn draws_are_uniform_in_the_unit_interval() {
        let h = spec_hash("{}", &[]);
        let n = 4000;
        let xs: Vec<f64> = (0..n).map(|d| unit_draw(&h, "a", d)).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        // Standard error of the mean of U(0,1) over 4000 draws: 0.0046; 5 sigma.
        assert!((mean - 0.5).abs() < 0.023, "mean {mean}");
        let below: usize = xs.iter().filter(|x| **x < 0.25).count();
        assert!((850..1150).contains(&below), "{below}");
        assert_ne!(unit_draw(&h, "a", 0), unit_draw(&h, "b", 0));
    }
}
