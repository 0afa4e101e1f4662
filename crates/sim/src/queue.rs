//! The event queue (DynamO's `schedulers/` role): every grain holds exactly one scheduled event,
//! its earliest, and a tournament tree over the grains finds the earliest of all.
//!
//! The tree is 4-ary and stored level by level; the four children of a node share one 64-byte
//! cache line, so changing a grain's event replays the matches on its path to the root touching
//! one line per level (seven levels for 10⁴ grains), without allocation. Ties are broken by the
//! lower grain index, so the tree depends only on the leaf keys and a rebuilt tree (after a
//! checkpoint) is identical to an updated one. (The one-event-per-grain scheme with a tree of
//! event times follows Marín, Risso & Cordero, J. Comput. Phys. 109, 306 (1993).)

/// An entry packed into one integer: the bits of the event time (a non-negative f64, whose bit
/// patterns order like the numbers, +∞ above all finite times) above the grain index, so the
/// earliest entry, ties to the lower index, is the smallest integer — a comparison without a
/// data-dependent branch. The padding of the last quads is the largest integer (private).
type Entry = u128;

const NONE: Entry = u128::MAX;

#[inline]
fn entry(time: f64, grain: usize) -> Entry {
    // + 0.0 turns a −0.0 into +0.0, whose bits sort first
    (((time + 0.0).to_bits() as u128) << 32) | grain as u128
}

/// Four sibling entries in one cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
struct Quad([Entry; 4]);

impl Quad {
    #[inline]
    fn winner(&self) -> Entry {
        self.0[0].min(self.0[1]).min(self.0[2].min(self.0[3]))
    }
}

/// A tournament tree of event times, one leaf per grain.
#[derive(Clone, Debug, PartialEq)]
pub struct EventQueue {
    /// `levels[0]` holds the leaves, in quads; `levels[l + 1][j / 4].0[j % 4]` is the winner of
    /// quad j of level l. The last level is a single quad.
    levels: Vec<Vec<Quad>>,
    grains: usize,
}

impl EventQueue {
    /// A queue for `n ≥ 1` grains, all without events.
    pub fn new(n: usize) -> EventQueue {
        EventQueue::from_times((0..n.max(1)).map(|_| None))
    }

    /// A queue built from each grain's event time (times must be ≥ 0).
    pub fn from_times(times: impl Iterator<Item = Option<f64>>) -> EventQueue {
        let leaves: Vec<Entry> = times
            .enumerate()
            .map(|(i, t)| entry(t.unwrap_or(f64::INFINITY), i))
            .collect();
        let grains = leaves.len();
        let mut level: Vec<Entry> = leaves;
        let mut levels = Vec::new();
        loop {
            let quads: Vec<Quad> = level
                .chunks(4)
                .map(|c| {
                    let mut q = Quad([NONE; 4]);
                    q.0[..c.len()].copy_from_slice(c);
                    q
                })
                .collect();
            let next: Vec<Entry> = quads.iter().map(Quad::winner).collect();
            let done = quads.len() <= 1;
            levels.push(quads);
            if done {
                break;
            }
            level = next;
        }
        EventQueue { levels, grains }
    }

    /// Sets grain i's event time (`None`: no event; a time must be ≥ 0).
    #[inline]
    pub fn set(&mut self, i: usize, time: Option<f64>) {
        let mut e = entry(time.unwrap_or(f64::INFINITY), i);
        let mut j = i;
        for level in self.levels.iter_mut() {
            let quad = &mut level[j / 4];
            if quad.0[j % 4] == e {
                return;
            }
            quad.0[j % 4] = e;
            e = quad.winner();
            j /= 4;
        }
    }

    /// The earliest event: its time and grain, or `None` if no grain has one.
    #[inline]
    pub fn min(&self) -> Option<(f64, usize)> {
        let top = self.levels.last()?.first()?.winner();
        let time = f64::from_bits((top >> 32) as u64);
        let grain = (top & 0xFFFF_FFFF) as usize;
        (time.is_finite() && grain < self.grains).then_some((time, grain))
    }

    /// Bytes used per grain.
    pub fn bytes_per_grain(&self) -> f64 {
        let quads: usize = self.levels.iter().map(Vec::len).sum();
        (quads * std::mem::size_of::<Quad>()) as f64 / self.grains.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn tracks_the_minimum_under_random_updates() {
        for n in [1usize, 2, 3, 7, 64, 100] {
            let mut q = EventQueue::new(n);
            let mut keys = vec![None; n];
            assert_eq!(q.min(), None);
            let mut rng = Rng::new(n as u64);
            for step in 0..2000 {
                let i = rng.index(n);
                let t = (step % 13 != 0).then(|| (rng.uniform() * 50.0).floor());
                // include −0.0, which must sort with +0.0
                let t = if step % 17 == 0 { Some(-0.0) } else { t };
                keys[i] = t;
                q.set(i, t);
                let expect = keys
                    .iter()
                    .enumerate()
                    .filter_map(|(i, k)| k.map(|t| (t + 0.0, i)))
                    .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                assert_eq!(
                    q.min().map(|(t, i)| (t.to_bits(), i)),
                    expect.map(|(t, i)| (t.to_bits(), i))
                );
            }
            let rebuilt = EventQueue::from_times(keys.iter().copied());
            assert_eq!(rebuilt, q);
        }
    }
}
