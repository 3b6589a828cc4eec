//! The inputs' fingerprint: FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime
//! 0x100000001b3). Not cryptographic: it tells whether a report belongs to the URDF and
//! spec at hand, not whether someone tampered with them.

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 of a byte string.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_extend(OFFSET, bytes)
}

fn fnv1a64_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// The fingerprints of a URDF text and a spec text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputsHash {
    /// FNV-1a 64 of the URDF text.
    pub urdf: u64,
    /// FNV-1a 64 of the spec text.
    pub spec: u64,
    /// FNV-1a 64 of `len(urdf) ‖ urdf ‖ len(spec) ‖ spec` (lengths as 8 little-endian
    /// bytes), so that moving text from one file to the other changes it.
    pub combined: u64,
}

impl InputsHash {
    /// Hashes the two texts.
    pub fn of(urdf: &str, spec: &str) -> InputsHash {
        let mut h = OFFSET;
        for text in [urdf, spec] {
            h = fnv1a64_extend(h, &(text.len() as u64).to_le_bytes());
            h = fnv1a64_extend(h, text.as_bytes());
        }
        InputsHash {
            urdf: fnv1a64(urdf.as_bytes()),
            spec: fnv1a64(spec.as_bytes()),
            combined: h,
        }
    }
}

/// A hash as 16 lowercase hex digits.
pub fn hex(h: u64) -> String {
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn combined_hash_separates_the_files() {
        let a = InputsHash::of("ab", "c");
        let b = InputsHash::of("a", "bc");
        assert_ne!(a.combined, b.combined);
        assert_eq!(a, InputsHash::of("ab", "c"));
        assert_eq!(hex(0xab), "00000000000000ab");
    }
}
