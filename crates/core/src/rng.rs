//! Named random streams from one seed.
//!
//! Every consumer of randomness asks for a stream by name (`"psd"`, `"seed/jitter"`,
//! `"inlet/2"`, ...). The stream is a PCG-64 (XSL RR 128/64, `rand_pcg::Pcg64`, whose output
//! for a given state is fixed by its specification) seeded from a SplitMix64 hash of the user
//! seed and the name. Adding a new stream never changes the numbers another stream produces,
//! and the same `--seed` gives the same numbers on every platform and release.

use rand_core::SeedableRng as _;

/// The generator every stream uses.
pub type StreamRng = rand_pcg::Pcg64;

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 32-byte PCG seed of stream `name` under user seed `seed`.
pub fn stream_seed(seed: u64, name: &str) -> [u8; 32] {
    // FNV-1a of the name, mixed with the seed through SplitMix64.
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    let mut state = seed ^ h.rotate_left(17);
    let mut out = [0u8; 32];
    for chunk in out.chunks_exact_mut(8) {
        chunk.copy_from_slice(&splitmix64(&mut state).to_le_bytes());
    }
    out
}

/// The random stream `name` of user seed `seed`.
pub fn stream(seed: u64, name: &str) -> StreamRng {
    StreamRng::from_seed(stream_seed(seed, name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng as _;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let take = |seed: u64, name: &str| {
            let mut r = stream(seed, name);
            (0..4).map(|_| r.next_u64()).collect::<Vec<u64>>()
        };
        let (a, b, c, d) = (
            take(7, "psd"),
            take(7, "psd"),
            take(7, "seed"),
            take(8, "psd"),
        );
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }

    #[test]
    fn stream_output_is_pinned() {
        // Pinned so that a dependency update that changed the generator would fail here
        // instead of silently changing every user's results.
        let mut r = stream(0, "psd");
        assert_eq!(r.next_u64(), 17_324_673_075_457_805_903);
    }
}
