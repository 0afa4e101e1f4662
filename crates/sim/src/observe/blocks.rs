//! Block averages: sums kept per time block, so an error bar is the spread of the block means
//! (the blocking method of Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989), at one blocking
//! level: σ² ≈ Σ_b (x_b − x̄)²/(B (B − 1)) over B blocks, valid when a block is long compared
//! with the correlation time, so the block means are nearly independent).

use serde::{Deserialize, Serialize};

/// Sums of a vector of quantities per time block of fixed duration from `origin`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlockSums {
    origin: f64,
    block_duration: f64,
    blocks: Vec<Vec<f64>>,
}

impl BlockSums {
    /// Empty sums with blocks [origin + b T_b, origin + (b + 1) T_b).
    pub fn new(origin: f64, block_duration: f64) -> BlockSums {
        BlockSums {
            origin,
            block_duration,
            blocks: Vec::new(),
        }
    }

    /// The sums of the block containing time t, at least `len` long (grown with zeros).
    pub fn slot(&mut self, t: f64, len: usize) -> &mut Vec<f64> {
        let b = (((t - self.origin) / self.block_duration).floor().max(0.0)) as usize;
        if self.blocks.len() <= b {
            self.blocks.resize_with(b + 1, Vec::new);
        }
        let slot = &mut self.blocks[b];
        if slot.len() < len {
            slot.resize(len, 0.0);
        }
        slot
    }

    /// Number of blocks complete at time `now`.
    pub fn complete(&self, now: f64) -> usize {
        (((now - self.origin) / self.block_duration).floor().max(0.0)) as usize
    }

    /// Length of the longest block.
    pub fn width(&self) -> usize {
        self.blocks.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Sums over all blocks, complete or not.
    pub fn totals(&self) -> Vec<f64> {
        let mut total = vec![0.0; self.width()];
        for b in &self.blocks {
            for (t, x) in total.iter_mut().zip(b) {
                *t += x;
            }
        }
        total
    }

    /// The blocks complete at `now` (an absent entry reads as zero via [`entry`]).
    pub fn complete_blocks(&self, now: f64) -> impl Iterator<Item = &[f64]> {
        let n = self.complete(now);
        (0..n).map(move |b| self.blocks.get(b).map_or(&[][..], Vec::as_slice))
    }
}

/// Entry i of a block's sums (zero if the block never grew that far).
pub fn entry(block: &[f64], i: usize) -> f64 {
    block.get(i).copied().unwrap_or(0.0)
}

/// Standard error of the mean of per-block values (the ones that are defined), or `None` with
/// fewer than two.
pub fn standard_error(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let xs: Vec<f64> = values.flatten().collect();
    let n = xs.len();
    if n < 2 {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    Some((ss / (n as f64 * (n as f64 - 1.0))).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_sum_and_spread() {
        let mut b = BlockSums::new(10.0, 2.0);
        for (t, x) in [
            (10.5, 1.0),
            (11.5, 3.0),
            (12.5, 2.0),
            (14.1, 6.0),
            (17.0, 100.0),
        ] {
            b.slot(t, 1)[0] += x;
        }
        assert_eq!(b.totals(), vec![112.0]);
        assert_eq!(b.complete(16.0), 3);
        let per: Vec<f64> = b.complete_blocks(16.0).map(|s| entry(s, 0)).collect();
        assert_eq!(per, vec![4.0, 2.0, 6.0]);
        // values 4, 2, 6: mean 4, Σ(x − x̄)² = 8, error √(8/6)
        let e = standard_error(per.iter().map(|&x| Some(x))).unwrap();
        assert!((e - (8.0f64 / 6.0).sqrt()).abs() < 1e-15);
        assert_eq!(standard_error([Some(1.0), None].into_iter()), None);
    }
}
