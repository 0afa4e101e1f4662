//! A small seedable random number generator: xoshiro256** seeded through SplitMix64.
//!
//! Used only to draw initial conditions (placement order and velocities), so a seed fixes the
//! whole trajectory. The generator state is plain data and serializes with the checkpoint.

use serde::{Deserialize, Serialize};

/// SplitMix64 step (Steele, Lea & Flood, OOPSLA 2014, "Fast splittable pseudorandom number
/// generators", the `mix64` finalizer with the golden-ratio increment): maps a state to the next
/// state and a well-mixed 64-bit output.
fn split_mix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The xoshiro256** generator (Blackman & Vigna, ACM Trans. Math. Softw. 47, 36 (2021)):
/// 256 bits of state, period 2²⁵⁶ − 1, output `rotl(s1 · 5, 7) · 9`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rng {
    state: [u64; 4],
}

impl Rng {
    /// A generator whose state is four SplitMix64 outputs of `seed` (the seeding recommended by
    /// Blackman & Vigna; never all zero).
    pub fn new(seed: u64) -> Self {
        let mut s = seed;
        let state = [
            split_mix64(&mut s),
            split_mix64(&mut s),
            split_mix64(&mut s),
            split_mix64(&mut s),
        ];
        Rng { state }
    }

    /// Next 64 random bits (xoshiro256**, Blackman & Vigna 2021, Fig. 1).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.state;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1): the top 53 bits scaled by 2⁻⁵³.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1]: never zero, safe under a logarithm.
    pub fn uniform_open_zero(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate by the Box–Muller transform (Box & Muller, Ann. Math. Stat. 29,
    /// 610 (1958)): √(−2 ln u₁) cos(2π u₂) with u₁ ∈ (0, 1].
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform_open_zero();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A uniform index in 0..n (n > 0) by Lemire's multiply-shift (bias below 2⁻⁶⁴ n, immaterial
    /// for shuffling initial lattice sites).
    pub fn index(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Fisher–Yates shuffle (Knuth, TAOCP vol. 2, Algorithm 3.4.2 P).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.index(i + 1);
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_different_seed_different_stream() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xa: Vec<u64> = (0..5).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..5).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..5).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn normal_moments() {
        // 2·10⁵ draws: the standard error of the mean is 2.2e-3 and of the variance 3.2e-3, so
        // the bounds below are more than 4 standard errors (a false failure below 1e-4).
        let mut r = Rng::new(42);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
    }

    #[test]
    fn uniform_range_and_shuffle_is_permutation() {
        let mut r = Rng::new(1);
        for _ in 0..10_000 {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            let v = r.uniform_open_zero();
            assert!(v > 0.0 && v <= 1.0);
        }
        let mut items: Vec<usize> = (0..100).collect();
        r.shuffle(&mut items);
        let mut sorted = items.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<_>>());
        assert_ne!(items, sorted);
    }
}
