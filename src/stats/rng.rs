//! Counter-based random streams: ChaCha8 (`rand_chacha`), keyed by the seed and a purpose,
//! with one stream per row, trajectory or resample. A value depends only on (seed,
//! purpose, stream, position): never on which thread or shard asks, or in what order.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// What a stream is for; streams of different purposes never share numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Purpose {
    /// Coordinates of a random design's row.
    Random = 1,
    /// The jitter of a Latin-hypercube row inside its strata.
    Jitter = 2,
    /// The permutations of a Latin hypercube, one per dimension.
    Strata = 3,
    /// The start, order and directions of a Morris trajectory.
    Trajectory = 4,
    /// The rows drawn by bootstrap resamples.
    Bootstrap = 5,
}

/// One random stream.
#[derive(Debug, Clone)]
pub struct Stream(ChaCha8Rng);

impl Stream {
    /// Stream `index` of `purpose` under `seed`.
    pub fn new(seed: u64, purpose: Purpose, index: u64) -> Self {
        let key = seed.rotate_left(8) ^ purpose as u64;
        let mut rng = ChaCha8Rng::seed_from_u64(key);
        rng.set_stream(index);
        Stream(rng)
    }

    /// A uniform number in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform integer in 0..m (m ≥ 1), by the multiply-shift map (bias below 2⁻³²
    /// for the m used here).
    pub fn below(&mut self, m: u64) -> u64 {
        ((self.0.next_u64() as u128 * m as u128) >> 64) as u64
    }

    /// 32 random bits.
    pub fn bits32(&mut self) -> u32 {
        self.0.next_u32()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_pure_functions_of_their_key() {
        let a: Vec<f64> = (0..4).map(|_| Stream::new(7, Purpose::Random, 3).uniform()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut s = Stream::new(7, Purpose::Random, 3);
        let first = s.uniform();
        assert_ne!(first, s.uniform());
        assert_ne!(first, Stream::new(7, Purpose::Random, 4).uniform());
        assert_ne!(first, Stream::new(8, Purpose::Random, 3).uniform());
        assert_ne!(first, Stream::new(7, Purpose::Jitter, 3).uniform());
    }

    #[test]
    fn below_stays_below_and_covers() {
        let mut s = Stream::new(1, Purpose::Bootstrap, 0);
        let mut seen = [0u32; 5];
        for _ in 0..5000 {
            seen[s.below(5) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| (850..1150).contains(&c)), "{seen:?}");
    }
}
