//! Shards: disjoint parts of a sweep for separate processes (a cluster's job array).

use crate::SweepError;
use std::str::FromStr;

/// The I-th of N parts of a sweep (1 ≤ I ≤ N): the beds whose index k has k mod N = I − 1.
/// Dealt round-robin, neighbouring beds (of similar cost) go to different shards, so the parts
/// take about equally long.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole sweep, 1/1.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count` (1-based), checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, SweepError> {
        if index >= 1 && index <= count {
            Ok(Shard { index, count })
        } else {
            Err(SweepError::Shard {
                given: format!("{index}/{count}"),
            })
        }
    }

    /// I.
    pub fn index(self) -> usize {
        self.index
    }

    /// N.
    pub fn count(self) -> usize {
        self.count
    }

    /// The number of beds of a sweep of `total` beds in this shard.
    pub fn len(self, total: usize) -> usize {
        let first = self.index - 1;
        if first >= total {
            0
        } else {
            (total - first).div_ceil(self.count)
        }
    }

    /// Whether the shard has no bed of a sweep of `total` beds.
    pub fn is_empty(self, total: usize) -> bool {
        self.len(total) == 0
    }

    /// The bed index of the shard's k-th bed.
    pub fn bed(self, k: usize) -> usize {
        self.index - 1 + k * self.count
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(s: &str) -> Result<Shard, SweepError> {
        let error = || SweepError::Shard {
            given: s.to_owned(),
        };
        let (i, n) = s.split_once('/').ok_or_else(error)?;
        let parse = |t: &str| t.trim().parse::<usize>().map_err(|_| error());
        Shard::new(parse(i)?, parse(n)?).map_err(|_| error())
    }
}
