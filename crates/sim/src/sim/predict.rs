//! Prediction of a grain's earliest event: cell crossing, walls, pairs with the grains of the 27
//! adjacent cells, and last the floor, searched only up to the earliest event found so far.
//! A grain also keeps its earliest pair event as a fallback, which lets a cell crossing in a
//! wall-free system scan only the newly adjacent cells.

use super::{EventKind, Scheduled, SimError, Simulation};
use crate::cells::Crossing;
use crate::dynamics::Particle;
use crate::pair;
use std::mem::MaybeUninit;

/// Whether event a comes before event b (ties by [`EventKind::rank`]).
#[inline]
fn earlier(a: &Scheduled, b: &Scheduled) -> bool {
    a.time < b.time || (a.time == b.time && a.kind.rank() < b.kind.rank())
}

/// Keeps the earlier of two candidate events.
#[inline]
fn consider(best: &mut Option<Scheduled>, time: f64, kind: EventKind) {
    let candidate = Scheduled { time, kind };
    if best.is_none_or(|b| earlier(&candidate, &b)) {
        *best = Some(candidate);
    }
}

/// Time from now until grains p (up to date, position seen from q's cell image `rp`) and q
/// (lazily advanced here, not stored) touch, +∞ if never ([`pair::contact_time_or_never`]).
/// `GRAVITY = false` drops the gravity terms (g = 0), which gives bit-identical results.
#[inline(always)]
fn contact<const GRAVITY: bool>(rp: [f64; 3], p: &Particle, q: &Particle, now: f64, g: f64) -> f64 {
    let (dr, dv) = relative::<GRAVITY>(rp, p, q, now, g);
    pair::contact_time_or_never(dr, dv)
}

/// Relative position and velocity of p (seen from `rp`) and q (lazily advanced to `now`).
#[inline(always)]
fn relative<const GRAVITY: bool>(
    rp: [f64; 3],
    p: &Particle,
    q: &Particle,
    now: f64,
    g: f64,
) -> ([f64; 3], [f64; 3]) {
    let s = now - q.time;
    let (z, vz) = if GRAVITY {
        (
            q.position[2] + (q.velocity[2] - 0.5 * g * s) * s,
            q.velocity[2] - g * s,
        )
    } else {
        (q.position[2] + q.velocity[2] * s, q.velocity[2])
    };
    let dr = [
        rp[0] - (q.position[0] + q.velocity[0] * s),
        rp[1] - (q.position[1] + q.velocity[1] * s),
        rp[2] - z,
    ];
    let dv = [
        p.velocity[0] - q.velocity[0],
        p.velocity[1] - q.velocity[1],
        p.velocity[2] - vz,
    ];
    (dr, dv)
}

/// Room for the gathered inline members of 27 cells (3 each).
const GATHER: usize = 27 * 3;

/// The earliest contact found so far among the pairs: time from now and partner.
#[derive(Clone, Copy, Debug)]
struct PairBest {
    time: f64,
    partner: Option<usize>,
}

impl PairBest {
    /// Keeps (t, k) if earlier, or as early with a lower partner index.
    #[inline(always)]
    fn offer(&mut self, t: f64, k: usize) {
        if t < self.time || (t == self.time && t.is_finite() && self.partner.is_none_or(|b| k < b))
        {
            self.time = t;
            self.partner = Some(k);
        }
    }
}

impl Simulation {
    /// Predicts grain i's earliest event from the current time and schedules it. Grain i must be
    /// up to date (its state taken at the current time).
    pub(super) fn predict(&mut self, i: usize) -> Result<(), SimError> {
        let (best, fallback) = self.earliest_event(i, None)?;
        self.schedule(i, best, fallback);
        Ok(())
    }

    /// Predicts grain i's earliest event after it entered its cell through `crossing`. Without
    /// walls only the newly adjacent layer of cells is scanned: the earliest pair event of the
    /// last prediction (kept as the grain's fallback) still bounds the others from below, since
    /// the trajectories have not changed. With walls the full prediction is made.
    pub(super) fn predict_after_crossing(
        &mut self,
        i: usize,
        crossing: Crossing,
    ) -> Result<(), SimError> {
        let w = &self.world;
        if w.floor.is_some() || w.cylinder.is_some() || w.lid.is_some() {
            return self.predict(i);
        }
        let offset = if crossing.upward { 1 } else { -1 };
        let (best, fresh) = self.earliest_event(i, Some((crossing.axis as usize, offset)))?;
        let fallback = match (fresh, self.state.fallback[i]) {
            (Some(a), Some(b)) => Some(if earlier(&a, &b) { a } else { b }),
            (a, b) => a.or(b),
        };
        let best = match (best, fallback) {
            (Some(a), Some(b)) => Some(if earlier(&a, &b) { a } else { b }),
            (a, b) => a.or(b),
        };
        self.schedule(i, best, fallback);
        Ok(())
    }

    fn schedule(&mut self, i: usize, best: Option<Scheduled>, fallback: Option<Scheduled>) {
        self.state.scheduled[i] = best;
        self.state.fallback[i] = fallback;
        self.queue.set(i, best.map(|b| b.time));
    }

    /// The earliest event of grain i and, separately, its earliest pair event; pairs only with
    /// the layer `only` of adjacent cells if given ([`crate::cells::Grid::neighbourhood`]).
    fn earliest_event(
        &self,
        i: usize,
        only: Option<(usize, i8)>,
    ) -> Result<(Option<Scheduled>, Option<Scheduled>), SimError> {
        let now = self.state.time;
        let w = &self.world;
        let p = self.state.particles[i];
        let mut best = None;
        if let Some((s, c)) = w.grid.crossing(self.cells.coords(i), &p, &w.dynamics) {
            consider(
                &mut best,
                now + s,
                EventKind::Cell {
                    axis: c.axis,
                    upward: c.upward,
                },
            );
        }
        if let Some(cyl) = &w.cylinder {
            let (r, v) = (p.position, p.velocity);
            if let Some(s) = cyl.contact_time(r[0], r[1], v[0], v[1]) {
                consider(&mut best, now + s, EventKind::SideWall);
            }
        }
        if let Some(lid) = &w.lid {
            if let Some(s) = lid.contact_time(&w.dynamics, p.position[2], p.velocity[2]) {
                consider(&mut best, now + s, EventKind::Lid);
            }
        }
        let pair = self.pair_events(i, only);
        if let Some(e) = pair {
            consider(&mut best, e.time, e.kind);
        }
        if let Some(floor) = &w.floor {
            let horizon = best.map(|b| b.time);
            let found = floor
                .next_contact(p.position[2], p.velocity[2], now, horizon)
                .map_err(|source| SimError::FloorStalled {
                    particle: i,
                    source,
                })?;
            if let Some(t) = found {
                consider(&mut best, t, EventKind::Floor);
            }
        }
        Ok((best, pair))
    }

    /// The earliest contact of grain i with the grains in the adjacent cells (positions of the
    /// others are computed at the current time without being stored: the lazy update). Grain i
    /// is seen from each neighbour cell at its periodic image, so no per-pair minimum image is
    /// needed.
    fn pair_events(&self, i: usize, only: Option<(usize, i8)>) -> Option<Scheduled> {
        if self.world.dynamics.gravity == 0.0 {
            self.pair_events_with::<false>(i, only)
        } else {
            self.pair_events_with::<true>(i, only)
        }
    }

    #[inline(always)]
    fn pair_events_with<const GRAVITY: bool>(
        &self,
        i: usize,
        only: Option<(usize, i8)>,
    ) -> Option<Scheduled> {
        let now = self.state.time;
        let w = &self.world;
        let g = w.dynamics.gravity;
        let p = &self.state.particles[i];
        let particles = &self.state.particles;
        let lists = w.grid.neighbourhood(self.cells.coords(i), only);
        let (sy, sz) = w.grid.strides();
        let mut best = PairBest {
            time: f64::INFINITY,
            partner: None,
        };
        let (zs, ys, xs) = (&lists[2], &lists[1], &lists[0]);
        // Gather the inline members of all adjacent cells into one list (copying three slots
        // per cell and advancing by the count, so no loop depends on a cell's occupancy), each
        // with the image offset of its cell; overflow members are tested at once.
        let mut seen = [[0.0; 3]; 27];
        let mut ids = [0u32; GATHER];
        let mut from = [0u8; GATHER];
        let mut n = 0;
        let mut e = 0;
        for z in 0..zs.count {
            for y in 0..ys.count {
                let row = sy * ys.cells[y] + sz * zs.cells[z];
                for x in 0..xs.count {
                    seen[e] = [
                        p.position[0] - xs.images[x],
                        p.position[1] - ys.images[y],
                        p.position[2] - zs.images[z],
                    ];
                    let cell = row + xs.cells[x];
                    let block = self.cells.block(cell);
                    let count = block[0] as usize;
                    ids[n..n + 3].copy_from_slice(&block[1..4]);
                    from[n..n + 3].fill(e as u8);
                    n += count.min(3);
                    if count > 3 {
                        for &k in self.cells.overflow(cell) {
                            let k = k as usize;
                            best.offer(contact::<GRAVITY>(seen[e], p, &particles[k], now, g), k);
                        }
                    }
                    e += 1;
                }
            }
        }
        // grain i meets itself at its own image with Δr = Δv = 0, which never approaches (+∞),
        // so it needs no test of its own
        // In three passes, so that the middle one, with the square root and the division,
        // runs over plain arrays and vectorizes: the quadratic's coefficients per member
        // (gathers), the contact times, the earliest.
        // The three arrays are left uninitialized (zeroing their 1.9 KB on every prediction
        // cost several per cent of a run); only the first n entries are ever read, each after
        // the first pass wrote it.
        let mut b = [MaybeUninit::<f64>::uninit(); GATHER];
        let mut c = [MaybeUninit::<f64>::uninit(); GATHER];
        let mut v2 = [MaybeUninit::<f64>::uninit(); GATHER];
        for m in 0..n {
            let q = &particles[ids[m] as usize];
            let (dr, dv) = relative::<GRAVITY>(seen[from[m] as usize], p, q, now, g);
            let (bm, cm, vm) = pair::contact_terms(dr, dv);
            b[m].write(bm);
            c[m].write(cm);
            v2[m].write(vm);
        }
        // the contact times overwrite b (each b[m] is read once, by its own time)
        for m in 0..n {
            // SAFETY: the loop above wrote b[m], c[m] and v2[m] for every m < n.
            let t = unsafe {
                pair::time_from_terms(b[m].assume_init(), c[m].assume_init(), v2[m].assume_init())
            };
            b[m].write(t);
        }
        for m in 0..n {
            // SAFETY: written by the loop above for every m < n.
            let t = unsafe { b[m].assume_init() };
            if t <= best.time {
                best.offer(t, ids[m] as usize);
            }
        }
        best.partner.map(|k| Scheduled {
            time: now + best.time,
            kind: EventKind::Pair {
                partner: k as u32,
                partner_collisions: self.state.collisions[k],
            },
        })
    }
}
