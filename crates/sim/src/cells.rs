//! Spatial bookkeeping (DynamO's `globals/` role): a cell grid with cells at least one diameter
//! wide, so a grain can only touch grains in its own and the 26 adjacent cells, and a cell
//! crossing is an event like any other.
//!
//! An axis is either periodic (positions kept in [0, L), neighbours wrap, at least three cells)
//! or closed (the first and last cells extend to ∓∞, so a grain above the top of the grid, say,
//! simply stays in the top cell). Membership is kept in a fixed block per cell ([`CellList`]),
//! so moving a grain costs O(1) and allocates nothing (except while a cell holds more than three
//! grains, which is rare).

use crate::dynamics::{Dynamics, Particle};
use std::collections::BTreeMap;

/// How an axis of the grid ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// Periodic with the grid's length along the axis.
    Periodic,
    /// Closed: the end cells extend to infinity; walls keep grains inside.
    Closed,
}

/// One axis of the grid: `cells` cells of width `cell_width` starting at `origin`.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Lower edge of the first cell, d.
    pub origin: f64,
    /// Width of a cell (≥ 1 d).
    pub cell_width: f64,
    /// Number of cells.
    pub cells: usize,
    /// Periodic or closed.
    pub boundary: Boundary,
    /// Neighbours of each cell along this axis.
    near: Vec<Near>,
    /// The period, if periodic.
    period: Option<f64>,
}

impl Axis {
    /// An axis over [origin, origin + length] with as many cells of width ≥ `min_width` as fit,
    /// at most `max_cells` and at least one (three for a periodic axis, whose length must then be
    /// at least three widths; the caller checks that).
    pub fn new(
        origin: f64,
        length: f64,
        min_width: f64,
        max_cells: usize,
        boundary: Boundary,
    ) -> Axis {
        let fit = (length / min_width).floor().max(1.0) as usize;
        let cells = fit.min(max_cells.max(1)).max(1);
        let cell_width = length / cells as f64;
        let n = cells as i64;
        let near = (0..n)
            .map(|k| {
                let mut near = Near::default();
                for offset in [-1i64, 0, 1] {
                    let j = k + offset;
                    let (j, image) = match boundary {
                        Boundary::Periodic if j < 0 => (j + n, -length),
                        Boundary::Periodic if j >= n => (j - n, length),
                        _ if (0..n).contains(&j) => (j, 0.0),
                        _ => continue,
                    };
                    if !near.cells[..near.count].contains(&(j as u32)) {
                        near.cells[near.count] = j as u32;
                        near.images[near.count] = image;
                        near.offsets[near.count] = offset as i8;
                        near.count += 1;
                    }
                }
                near
            })
            .collect();
        Axis {
            origin,
            cell_width,
            cells,
            boundary,
            near,
            period: (boundary == Boundary::Periodic).then_some(length),
        }
    }

    /// Length covered by the cells (the period of a periodic axis).
    pub fn length(&self) -> f64 {
        self.period.unwrap_or(self.cell_width * self.cells as f64)
    }

    /// The period of a periodic axis.
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// Cell index of coordinate x (clamped into range; a periodic coordinate is in [0, L)).
    #[inline]
    pub fn index_of(&self, x: f64) -> usize {
        let k = ((x - self.origin) / self.cell_width).floor();
        if k <= 0.0 {
            0
        } else {
            (k as usize).min(self.cells - 1)
        }
    }

    /// Lower edge of cell k.
    #[inline]
    pub fn lower(&self, k: usize) -> f64 {
        self.origin + k as f64 * self.cell_width
    }
}

/// The neighbours of a cell along one axis (itself included): up to three cell coordinates, the
/// displacement of each one's periodic image (∓L across a periodic boundary, else 0) and its
/// offset (−1, 0, +1). A closed end has fewer; a wrapped repeat is left out.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Near {
    /// Cell coordinates along the axis.
    pub cells: [u32; 3],
    /// Image displacements, d.
    pub images: [f64; 3],
    /// Offsets −1, 0 or +1.
    pub offsets: [i8; 3],
    /// How many entries are used.
    pub count: usize,
}

impl Near {
    /// Only the entry at `offset` (none if the axis ends there).
    pub fn layer(&self, offset: i8) -> Near {
        let mut out = Near::default();
        for e in 0..self.count {
            if self.offsets[e] == offset {
                out.cells[0] = self.cells[e];
                out.images[0] = self.images[e];
                out.offsets[0] = offset;
                out.count = 1;
            }
        }
        out
    }
}

/// A cell adjacent to another and the displacement of its periodic image: a grain of this cell
/// at r is seen by the other cell's grains at r + image.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct NeighbourCell {
    /// Cell index.
    pub cell: u32,
    /// Image displacement, d.
    pub image: [f64; 3],
}

/// Which face of its cell a grain leaves through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crossing {
    /// Axis 0, 1 or 2 (x, y, z).
    pub axis: u8,
    /// Through the upper face (true) or the lower face.
    pub upward: bool,
}

/// The cell grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The x, y and z axes.
    pub axes: [Axis; 3],
}

impl Grid {
    /// Total number of cells.
    pub fn cell_count(&self) -> usize {
        self.axes.iter().map(|a| a.cells).product()
    }

    /// Linear index of the cell with coordinates c.
    #[inline]
    pub fn index(&self, c: [u32; 3]) -> u32 {
        let (sy, sz) = self.strides();
        c[0] + sy * c[1] + sz * c[2]
    }

    /// Coordinates of cell `cell`.
    #[inline]
    pub fn coords(&self, cell: u32) -> [u32; 3] {
        let nx = self.axes[0].cells as u32;
        let ny = self.axes[1].cells as u32;
        [cell % nx, (cell / nx) % ny, cell / (nx * ny)]
    }

    /// Cell containing position r.
    pub fn cell_of(&self, r: [f64; 3]) -> u32 {
        self.index([
            self.axes[0].index_of(r[0]) as u32,
            self.axes[1].index_of(r[1]) as u32,
            self.axes[2].index_of(r[2]) as u32,
        ])
    }

    /// Applies the minimum-image convention to a separation along the periodic axes.
    #[inline]
    pub fn minimum_image(&self, dr: &mut [f64; 3]) {
        for (a, d) in self.axes.iter().zip(dr.iter_mut()) {
            if let Some(length) = a.period {
                if *d > 0.5 * length {
                    *d -= length;
                } else if *d < -0.5 * length {
                    *d += length;
                }
            }
        }
    }

    /// The neighbours along each axis of the cell with coordinates c. With
    /// `only = Some((axis, offset))` just the layer at that offset (−1 or +1) along that axis:
    /// the cells that become adjacent when a grain enters the cell moving that way.
    #[inline]
    pub fn neighbourhood(&self, c: [u32; 3], only: Option<(usize, i8)>) -> [Near; 3] {
        let mut lists = [
            self.axes[0].near[c[0] as usize],
            self.axes[1].near[c[1] as usize],
            self.axes[2].near[c[2] as usize],
        ];
        if let Some((axis, offset)) = only {
            lists[axis] = lists[axis].layer(offset);
        }
        lists
    }

    /// Strides of the linear cell index along y and z.
    #[inline]
    pub fn strides(&self) -> (u32, u32) {
        let sx = self.axes[0].cells as u32;
        (sx, sx * self.axes[1].cells as u32)
    }

    /// Writes the cells adjacent to `cell` (itself included) into `out` and returns how many
    /// (see [`Grid::neighbourhood`]).
    pub fn neighbour_cells(
        &self,
        cell: u32,
        only: Option<(usize, i8)>,
        out: &mut [NeighbourCell; 27],
    ) -> usize {
        let lists = self.neighbourhood(self.coords(cell), only);
        let (sy, sz) = self.strides();
        let mut count = 0;
        for z in 0..lists[2].count {
            for y in 0..lists[1].count {
                for x in 0..lists[0].count {
                    out[count] = NeighbourCell {
                        cell: lists[0].cells[x] + sy * lists[1].cells[y] + sz * lists[2].cells[z],
                        image: [lists[0].images[x], lists[1].images[y], lists[2].images[z]],
                    };
                    count += 1;
                }
            }
        }
        count
    }

    /// Time from now until a grain in the cell with coordinates c, with state `p` (current),
    /// leaves it, and through which face; `None` if it never does. Faces of the grid's closed ends are never crossed.
    /// Horizontal motion is linear; vertical motion follows [`Dynamics::rise_to`] and
    /// [`Dynamics::fall_to`].
    #[inline]
    pub fn crossing(
        &self,
        c: [u32; 3],
        p: &Particle,
        dynamics: &Dynamics,
    ) -> Option<(f64, Crossing)> {
        let mut best = f64::INFINITY;
        let mut through = Crossing {
            axis: 0,
            upward: true,
        };
        for (axis, (a, &k)) in self.axes.iter().zip(&c).enumerate() {
            let k = k as usize;
            let x = p.position[axis];
            let v = p.velocity[axis];
            let has_upper = a.boundary == Boundary::Periodic || k + 1 < a.cells;
            let has_lower = a.boundary == Boundary::Periodic || k > 0;
            let (s, upward) = if axis == 2 && dynamics.gravity != 0.0 {
                let up = has_upper
                    .then(|| dynamics.rise_to(x, v, a.lower(k + 1)))
                    .flatten();
                let down = has_lower
                    .then(|| dynamics.fall_to(x, v, a.lower(k)))
                    .flatten();
                match (up, down) {
                    (Some(u), Some(d)) if d < u => (d, false),
                    (Some(u), _) => (u, true),
                    (None, Some(d)) => (d, false),
                    (None, None) => (f64::INFINITY, true),
                }
            } else {
                // linear motion, written with selects: the sign of v is a coin toss
                let upward = v > 0.0;
                let face = if upward { a.lower(k + 1) } else { a.lower(k) };
                let open = if upward { has_upper } else { has_lower };
                let s = ((face - x) / v).max(0.0);
                (select(open & (v != 0.0), s, f64::INFINITY), upward)
            };
            let earlier = s < best;
            best = select(earlier, s, best);
            let candidate = Crossing {
                axis: axis as u8,
                upward,
            };
            through = if earlier { candidate } else { through };
        }
        best.is_finite().then_some((best, through))
    }
}

/// `if c { a } else { b }` by bit mask, without a branch.
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    let mask = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

impl Grid {
    /// The cell (coordinates) a grain enters when it leaves the cell with coordinates c through
    /// `crossing`, and the periodic image shift (−1, 0 or +1) to apply along that axis (the
    /// coordinate changes by −shift · L).
    pub fn step(&self, mut c: [u32; 3], crossing: Crossing) -> ([u32; 3], i32) {
        let axis = crossing.axis as usize;
        let n = self.axes[axis].cells as u32;
        let periodic = self.axes[axis].boundary == Boundary::Periodic;
        let mut shift = 0;
        if crossing.upward {
            if c[axis] + 1 < n {
                c[axis] += 1;
            } else if periodic {
                c[axis] = 0;
                shift = 1;
            }
        } else if c[axis] > 0 {
            c[axis] -= 1;
        } else if periodic {
            c[axis] = n - 1;
            shift = -1;
        }
        (c, shift)
    }
}

/// Grains stored inline per cell; more spill into an overflow map (rare below φ ≈ 0.4: cells are
/// about one diameter wide; the open top cell of a bed can collect many).
const INLINE: usize = 3;

/// Which grains are in which cell. Each cell owns a 16-byte block — its member count and up to
/// three members (cells about one diameter wide rarely hold more) — so the members of neighbouring cells sit side by side in memory and can be
/// loaded in parallel (a linked list would chain one cache miss after another).
#[derive(Clone, Debug, PartialEq)]
pub struct CellList {
    /// Per cell: [count, member₀, member₁, member₂].
    blocks: Vec<[u32; INLINE + 1]>,
    /// Members beyond the third, for the few cells that have them.
    overflow: BTreeMap<u32, Vec<u32>>,
    /// Cell of each grain.
    cell: Vec<u32>,
    /// Position of each grain among its cell's members.
    slot: Vec<u32>,
    /// Cell coordinates of each grain.
    coords: Vec<[u32; 3]>,
}

impl CellList {
    /// A list over the cells of `grid` with grains 0..n placed in `cell_of[i]`.
    pub fn new(grid: &Grid, cell_of: &[u32]) -> CellList {
        let n = cell_of.len();
        let cells = grid.cell_count();
        let mut list = CellList {
            blocks: vec![[0; INLINE + 1]; cells],
            overflow: BTreeMap::new(),
            cell: cell_of.to_vec(),
            slot: vec![0; n],
            coords: cell_of.iter().map(|&c| grid.coords(c)).collect(),
        };
        for (i, &c) in cell_of.iter().enumerate() {
            list.insert(i as u32, c);
        }
        list
    }

    /// The cell of grain i.
    #[inline]
    pub fn cell(&self, i: usize) -> u32 {
        self.cell[i]
    }

    /// All cell memberships, indexed by grain.
    pub fn cells(&self) -> &[u32] {
        &self.cell
    }

    /// Cell coordinates of grain i.
    #[inline]
    pub fn coords(&self, i: usize) -> [u32; 3] {
        self.coords[i]
    }

    fn set_member(&mut self, c: u32, position: usize, i: u32) {
        if position < INLINE {
            self.blocks[c as usize][1 + position] = i;
        } else if let Some(extra) = self.overflow.get_mut(&c) {
            extra[position - INLINE] = i;
        }
        self.slot[i as usize] = position as u32;
    }

    fn insert(&mut self, i: u32, c: u32) {
        let count = self.blocks[c as usize][0] as usize;
        if count >= INLINE {
            self.overflow.entry(c).or_default().push(i);
        }
        self.blocks[c as usize][0] += 1;
        self.set_member(c, count, i);
        self.cell[i as usize] = c;
    }

    fn remove(&mut self, i: u32) {
        let c = self.cell[i as usize];
        let last = self.blocks[c as usize][0] as usize - 1;
        let (inline, overflow) = self.members(c);
        let moved = if last < INLINE {
            inline[last]
        } else {
            overflow[last - INLINE]
        };
        let position = self.slot[i as usize] as usize;
        self.set_member(c, position, moved);
        if last >= INLINE {
            if let Some(extra) = self.overflow.get_mut(&c) {
                extra.pop();
                if extra.is_empty() {
                    self.overflow.remove(&c);
                }
            }
        }
        self.blocks[c as usize][0] -= 1;
    }

    /// Moves grain i to the cell with coordinates `coords` of `grid`.
    pub fn move_to(&mut self, grid: &Grid, i: usize, coords: [u32; 3]) {
        self.remove(i as u32);
        self.insert(i as u32, grid.index(coords));
        self.coords[i] = coords;
    }

    /// The grains of cell c: the inline members and the overflow.
    #[inline]
    pub fn members(&self, c: u32) -> (&[u32], &[u32]) {
        let block = &self.blocks[c as usize];
        let count = block[0] as usize;
        if count <= INLINE {
            (&block[1..1 + count], &[])
        } else {
            (&block[1..], self.overflow(c))
        }
    }

    /// The raw block of cell c: [count, up to three members]; entries past the count are stale.
    #[inline]
    pub fn block(&self, c: u32) -> &[u32; INLINE + 1] {
        &self.blocks[c as usize]
    }

    /// Members of cell c beyond the inline ones (almost always empty).
    #[inline]
    pub fn overflow(&self, c: u32) -> &[u32] {
        self.overflow.get(&c).map_or(&[], Vec::as_slice)
    }

    /// Bytes used by the list (for the memory report).
    pub fn bytes(&self) -> usize {
        self.blocks.len() * std::mem::size_of::<[u32; INLINE + 1]>()
            + self.cell.len() * 20
            + self
                .overflow
                .values()
                .map(|v| v.capacity() * 4 + 48)
                .sum::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(l: f64) -> Grid {
        let a = Axis::new(0.0, l, 1.0, usize::MAX, Boundary::Periodic);
        Grid {
            axes: [a.clone(), a.clone(), a],
        }
    }

    #[test]
    fn neighbours_wrap_and_are_distinct() {
        let g = cube(3.5);
        assert_eq!(g.axes[0].cells, 3);
        let mut out = [NeighbourCell::default(); 27];
        let n = g.neighbour_cells(0, None, &mut out);
        assert_eq!(n, 27);
        let mut v: Vec<u32> = out.iter().map(|c| c.cell).collect();
        v.sort_unstable();
        v.dedup();
        assert_eq!(v.len(), 27);
        // cell (0, 0, 0): its −x neighbour is (2, 0, 0) seen one period to the left
        let left = out.iter().find(|c| c.cell == g.index([2, 0, 0])).unwrap();
        assert_eq!(left.image, [-3.5, 0.0, 0.0]);
        assert_eq!(g.neighbour_cells(0, Some((1, 1)), &mut out), 9);
        assert!(out[..9].iter().all(|c| g.coords(c.cell)[1] == 1));
        let closed = Axis::new(0.0, 2.5, 1.0, 100, Boundary::Closed);
        let g2 = Grid {
            axes: [closed.clone(), closed.clone(), closed],
        };
        assert_eq!(g2.neighbour_cells(0, None, &mut out), 8);
    }

    #[test]
    fn crossing_and_step_wrap() {
        let g = cube(4.0);
        let d = Dynamics { gravity: 0.0 };
        let p = Particle {
            position: [3.5, 0.5, 0.5],
            velocity: [1.0, 0.1, -0.2],
            time: 0.0,
        };
        let cell = g.coords(g.cell_of(p.position));
        let (s, c) = g.crossing(cell, &p, &d).unwrap();
        assert!((s - 0.5).abs() < 1e-15);
        assert_eq!(
            c,
            Crossing {
                axis: 0,
                upward: true
            }
        );
        let (next, shift) = g.step(cell, c);
        assert_eq!(next, [0, 0, 0]);
        assert_eq!(shift, 1);
        let mut dr = [3.9, -3.9, 1.0];
        g.minimum_image(&mut dr);
        assert!((dr[0] + 0.1).abs() < 1e-15 && (dr[1] - 0.1).abs() < 1e-15);
    }

    #[test]
    fn cell_members_move_and_overflow() {
        let axis = Axis::new(0.0, 3.0, 1.0, 3, Boundary::Closed);
        let one = Axis::new(0.0, 1.0, 1.0, 1, Boundary::Closed);
        let g = Grid {
            axes: [axis, one.clone(), one],
        };
        let mut list = CellList::new(&g, &[0, 0, 1, 2]);
        list.move_to(&g, 0, [2, 0, 0]);
        let collect = |l: &CellList, c: u32| {
            let (a, b) = l.members(c);
            let mut v: Vec<u32> = a.iter().chain(b).copied().collect();
            v.sort_unstable();
            v
        };
        assert_eq!(collect(&list, 0), vec![1]);
        assert_eq!(collect(&list, 2), vec![0, 3]);
        list.move_to(&g, 1, [1, 0, 0]);
        assert_eq!(collect(&list, 0), Vec::<u32>::new());
        assert_eq!(collect(&list, 1), vec![1, 2]);
        // twenty grains into one cell and out again
        let mut big = CellList::new(&g, &[0; 20]);
        assert_eq!(collect(&big, 0), (0..20).collect::<Vec<u32>>());
        for i in (0..20).step_by(3) {
            big.move_to(&g, i, [1, 0, 0]);
        }
        let moved: Vec<u32> = (0..20).step_by(3).map(|i| i as u32).collect();
        assert_eq!(collect(&big, 1), moved);
        let kept: Vec<u32> = (0..20u32).filter(|i| i % 3 != 0).collect();
        assert_eq!(collect(&big, 0), kept);
        for i in 0..20 {
            big.move_to(&g, i, [1, 0, 0]);
        }
        assert_eq!(collect(&big, 0), Vec::<u32>::new());
        assert_eq!(collect(&big, 1).len(), 20);
    }
}
