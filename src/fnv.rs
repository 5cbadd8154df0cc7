//! FNV-1a, 64 bits (Fowler, Noll & Vo; offset basis `0xcbf29ce484222325`, prime
//! `0x100000001b3`): the robot file's fingerprint and the recording's id, stable across
//! platforms and Rust versions, and the hasher of short keys (pose identifiers), for which
//! SipHash's resistance to chosen keys buys nothing and costs several times as much.

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0100_0000_01b3;

/// The FNV-1a hash of `bytes`.
///
/// ```
/// // The reference value of the empty input and of "a".
/// assert_eq!(rotacc::fnv::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
/// assert_eq!(rotacc::fnv::fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
/// ```
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv::default();
    std::hash::Hasher::write(&mut h, bytes);
    h.0
}

/// FNV-1a as a [`std::hash::Hasher`].
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(OFFSET_BASIS)
    }
}

impl std::hash::Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(PRIME);
        }
    }
}
