//! Counter-based random numbers: Philox4x32-10 (Salmon et al., "Parallel random
//! numbers: as easy as 1, 2, 3", SC 2011), keyed by the campaign seed.
//!
//! A block of four 32-bit words is a pure function of a 128-bit counter and a 64-bit
//! key, so the numbers of run k need no state carried from run k - 1: any run
//! reproduces alone, and a campaign gives the same numbers whatever the number of
//! threads, workers or chunks. The counter of a draw is (draw, stream, run): each
//! dispersion draws from its own stream, named by a hash of its name, so adding or
//! reordering dispersions leaves the others' numbers as they were.
//!
//! The elementary functions are the `libm` crate's (musl's, in Rust), not the
//! platform's, so the dispersed values are the same bits on every machine.

const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;

/// Philox4x32 with 10 rounds: four words from a counter and a key.
pub fn philox4x32_10(counter: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let (mut c, mut k) = (counter, key);
    for round in 0..10 {
        if round > 0 {
            k = [k[0].wrapping_add(W0), k[1].wrapping_add(W1)];
        }
        let p0 = u64::from(M0) * u64::from(c[0]);
        let p1 = u64::from(M1) * u64::from(c[2]);
        let (hi0, lo0) = ((p0 >> 32) as u32, p0 as u32);
        let (hi1, lo1) = ((p1 >> 32) as u32, p1 as u32);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// A 32-bit stream id from a name (FNV-1a), stable across platforms and versions.
pub fn stream_id(name: &str) -> u32 {
    let mut hash: u32 = 0x811C_9DC5;
    for b in name.bytes() {
        hash ^= u32::from(b);
        hash = hash.wrapping_mul(0x0100_0193);
    }
    hash
}

/// The numbers of one stream of one run: uniform and normal variates in draw order.
#[derive(Debug, Clone)]
pub struct Stream {
    key: [u32; 2],
    run: u64,
    stream: u32,
    /// The next block's draw counter.
    block: u32,
    /// The block's two 53-bit uniforms, and how many of them are left.
    buffer: [f64; 2],
    left: usize,
}

impl Stream {
    /// Stream `stream` of run `run` of the campaign seeded `seed`.
    pub fn new(seed: u64, run: u64, stream: u32) -> Stream {
        Stream {
            key: [seed as u32, (seed >> 32) as u32],
            run,
            stream,
            block: 0,
            buffer: [0.0; 2],
            left: 0,
        }
    }

    /// A uniform variate in the open interval (0, 1): 53 random bits, offset by half
    /// a unit so that neither end occurs (the logarithm of a normal variate needs it).
    pub fn uniform(&mut self) -> f64 {
        if self.left == 0 {
            let counter = [self.block, self.stream, self.run as u32, (self.run >> 32) as u32];
            let w = philox4x32_10(counter, self.key);
            self.block = self.block.wrapping_add(1);
            let scale = 1.0 / (1u64 << 53) as f64;
            for (slot, pair) in self.buffer.iter_mut().zip([[w[0], w[1]], [w[2], w[3]]]) {
                let bits = ((u64::from(pair[0]) << 32) | u64::from(pair[1])) >> 11;
                *slot = (bits as f64 + 0.5) * scale;
            }
            self.left = 2;
        }
        self.left -= 1;
        self.buffer[1 - self.left]
    }

    /// A standard normal variate (Box-Muller, one of the pair: every normal costs
    /// two uniforms, so a draw's position in the stream never depends on the last).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
    }

    /// A direction uniform over the unit sphere (a normal vector, normalised).
    pub fn direction(&mut self) -> [f64; 3] {
        loop {
            let v = [self.normal(), self.normal(), self.normal()];
            let norm = libm::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            if norm > 1e-12 {
                return v.map(|c| c / norm);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random123's known-answer vectors for philox4x32 with 10 rounds (counter, key,
    /// output), from its tests/kat_vectors.
    #[test]
    fn philox_reproduces_the_published_known_answers() {
        let cases = [
            (
                [0, 0, 0, 0],
                [0, 0],
                [0x6627_e8d5, 0xe169_c58d, 0xbc57_ac4c, 0x9b00_dbd8],
            ),
            (
                [u32::MAX; 4],
                [u32::MAX; 2],
                [0x408f_276d, 0x41c8_3b0e, 0xa20b_c7c6, 0x6d54_51fd],
            ),
            (
                [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
                [0xa409_3822, 0x299f_31d0],
                [0xd16c_fe09, 0x94fd_cceb, 0x5001_e420, 0x2412_6ea1],
            ),
        ];
        for (counter, key, expected) in cases {
            assert_eq!(philox4x32_10(counter, key), expected);
        }
    }

    #[test]
    fn a_run_reproduces_alone_and_runs_and_streams_differ() {
        let draws = |seed, run, stream| {
            let mut s = Stream::new(seed, run, stream);
            (0..5).map(|_| s.uniform()).collect::<Vec<_>>()
        };
        assert_eq!(draws(7, 12345, 3), draws(7, 12345, 3));
        assert_ne!(draws(7, 12345, 3), draws(7, 12346, 3));
        assert_ne!(draws(7, 12345, 3), draws(7, 12345, 4));
        assert_ne!(draws(7, 12345, 3), draws(8, 12345, 3));
        assert_ne!(draws(7, 1 << 40, 3), draws(7, 0, 3), "the run's high word counts");
    }

    #[test]
    fn uniforms_and_normals_have_their_moments() {
        let mut s = Stream::new(1, 0, stream_id("omega_x"));
        let n = 200_000;
        let u: Vec<f64> = (0..n).map(|_| s.uniform()).collect();
        assert!(u.iter().all(|&x| x > 0.0 && x < 1.0));
        let mean = u.iter().sum::<f64>() / n as f64;
        assert!(
            (mean - 0.5).abs() < 3.0 * (1.0 / 12.0f64 / n as f64).sqrt() * 2.0,
            "{mean}"
        );
        let z: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
        assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(), "{var}");
        let d = s.direction();
        assert!((d.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
