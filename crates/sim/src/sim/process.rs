//! Event handling: collisions (with the TC rule and the energy and momentum tallies), cell
//! crossings, stale events, and the global events (start of measuring, samples, NMR snapshots).

use super::{EventKind, SimError, Simulation};
use crate::cells::{Crossing, NeighbourCell};
use crate::observe::{
    WindowStart, histograms::HistogramSums, nmr::NmrSums, phases::PhaseSums, profiles::ProfileSums,
    wall::WallSums,
};
use crate::pair;
use crate::spec::Geometry;
use crate::walls::{Cylinder, bounce};

/// Global events, in the order they run at equal times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum GlobalKind {
    /// Measuring starts (end of warm-up).
    MeasureStart,
    /// Regular sample.
    Sample,
    /// NMR snapshot.
    Snapshot,
}

impl Simulation {
    /// Handles grain i's scheduled event (the earliest in the queue).
    pub(super) fn process(&mut self, i: usize) -> Result<(), SimError> {
        let Some(event) = self.state.scheduled[i].take() else {
            self.queue.set(i, None);
            return Ok(());
        };
        self.state.time = event.time;
        self.state.counters.events += 1;
        let t = event.time;
        self.world.dynamics.advance(&mut self.state.particles[i], t);
        match event.kind {
            EventKind::Pair {
                partner,
                partner_collisions,
            } => {
                let j = partner as usize;
                if self.state.collisions[j] != partner_collisions {
                    self.state.counters.invalidated += 1;
                    return self.predict(i);
                }
                self.pair_collision(i, j)
            }
            EventKind::Cell { axis, upward } => {
                self.state.counters.cell_crossings += 1;
                let crossing = Crossing { axis, upward };
                self.cross(i, crossing);
                self.predict_after_crossing(i, crossing)
            }
            EventKind::Floor => {
                self.floor_collision(i);
                self.predict(i)
            }
            EventKind::SideWall => {
                self.side_wall_collision(i);
                self.predict(i)
            }
            EventKind::Lid => {
                self.lid_collision(i);
                self.predict(i)
            }
        }
    }

    /// Marks grain i as having collided now (invalidating predictions that involve it).
    fn collided(&mut self, i: usize) {
        self.state.collisions[i] += 1;
        self.state.last_collision[i] = Some(self.state.time);
    }

    fn pair_collision(&mut self, i: usize, j: usize) -> Result<(), SimError> {
        let t = self.state.time;
        self.world.dynamics.advance(&mut self.state.particles[j], t);
        let (pi, pj) = (self.state.particles[i], self.state.particles[j]);
        let mut dr = [
            pi.position[0] - pj.position[0],
            pi.position[1] - pj.position[1],
            pi.position[2] - pj.position[2],
        ];
        self.world.grid.minimum_image(&mut dr);
        let elastic = self.tc_elastic(t, &[i, j]);
        let eps = if elastic { 1.0 } else { self.world.restitution };
        let (mut vi, mut vj) = (pi.velocity, pj.velocity);
        let Some(out) = pair::collide(&mut vi, &mut vj, dr, eps) else {
            self.state.counters.not_approaching += 1;
            return self.predict(i);
        };
        self.state.particles[i].velocity = vi;
        self.state.particles[j].velocity = vj;
        self.collided(i);
        self.collided(j);
        let c = &mut self.state.counters;
        c.grain_collisions += 1;
        let tally = &mut self.observer.tally;
        tally.grain_collisions += 1;
        tally.grain_dissipation += out.dissipated;
        tally.virial += out.approach_speed * pair::dot(dr, dr).sqrt();
        if elastic && self.world.restitution < 1.0 {
            c.tc_grain += 1;
            tally.tc_grain += 1;
        }
        if self.state.max_overlap.is_some() {
            self.check_overlaps(i);
            self.check_overlaps(j);
        }
        self.predict(i)?;
        self.predict(j)
    }

    /// The restitution for a wall collision of grain i (TC rule) and whether the rule acted.
    fn wall_restitution(&mut self, i: usize, restitution: f64) -> f64 {
        let t = self.state.time;
        if restitution < 1.0 && self.tc_elastic(t, &[i]) {
            self.state.counters.tc_wall += 1;
            self.observer.tally.tc_wall += 1;
            1.0
        } else {
            restitution
        }
    }

    fn floor_collision(&mut self, i: usize) {
        let Some(floor) = self.world.floor else {
            return;
        };
        let t = self.state.time;
        let (_, wall_velocity) = floor.waveform.motion(t);
        let eps = self.wall_restitution(i, floor.restitution);
        let vz = self.state.particles[i].velocity[2];
        let Some(out) = bounce(vz, wall_velocity, eps) else {
            self.state.counters.not_approaching += 1;
            return;
        };
        self.state.particles[i].velocity[2] = out.normal_velocity;
        self.collided(i);
        self.state.counters.floor_collisions += 1;
        let tally = &mut self.observer.tally;
        tally.floor_collisions += 1;
        tally.floor_impulse += out.impulse;
        tally.floor_work += out.work;
        tally.floor_dissipation += out.dissipated;
        tally.floor_velocity_sum += wall_velocity;
        if self.state.max_overlap.is_some() {
            self.check_overlaps(i);
        }
    }

    fn side_wall_collision(&mut self, i: usize) {
        let Some(cyl) = self.world.cylinder else {
            return;
        };
        let p = self.state.particles[i];
        let Some(n) = Cylinder::inward_normal(p.position[0], p.position[1]) else {
            return;
        };
        let eps = self.wall_restitution(i, cyl.restitution);
        let vn = p.velocity[0] * n[0] + p.velocity[1] * n[1];
        let Some(out) = bounce(vn, 0.0, eps) else {
            self.state.counters.not_approaching += 1;
            return;
        };
        let dv = out.normal_velocity - vn;
        let v = &mut self.state.particles[i].velocity;
        v[0] += dv * n[0];
        v[1] += dv * n[1];
        self.collided(i);
        self.state.counters.side_wall_collisions += 1;
        self.observer.tally.side_wall_collisions += 1;
        self.observer.tally.side_wall_dissipation += out.dissipated;
        if let Some(w) = self.observer.wall.as_mut() {
            let t = self.state.time;
            w.add(t, self.world.dynamics.position_at(&p, t)[2], out.dissipated);
        }
        if self.state.max_overlap.is_some() {
            self.check_overlaps(i);
        }
    }

    fn lid_collision(&mut self, i: usize) {
        let Some(lid) = self.world.lid else {
            return;
        };
        let eps = self.wall_restitution(i, lid.restitution);
        // the lid's normal points down: v_n = −v_z
        let vn = -self.state.particles[i].velocity[2];
        let Some(out) = bounce(vn, 0.0, eps) else {
            self.state.counters.not_approaching += 1;
            return;
        };
        self.state.particles[i].velocity[2] = -out.normal_velocity;
        self.collided(i);
        self.state.counters.lid_collisions += 1;
        let tally = &mut self.observer.tally;
        tally.lid_collisions += 1;
        tally.lid_impulse += out.impulse;
        tally.lid_dissipation += out.dissipated;
        if self.state.max_overlap.is_some() {
            self.check_overlaps(i);
        }
    }

    /// Records the largest overlap of grain i with its neighbours and the walls (validation).
    fn check_overlaps(&mut self, i: usize) {
        let t = self.state.time;
        let w = &self.world;
        let p = w.dynamics.position_at(&self.state.particles[i], t);
        let mut worst: f64 = 0.0;
        let mut neighbours = [NeighbourCell::default(); 27];
        let count = w
            .grid
            .neighbour_cells(self.cells.cell(i), None, &mut neighbours);
        for c in &neighbours[..count] {
            let (inline, overflow) = self.cells.members(c.cell);
            for &k in inline.iter().chain(overflow) {
                if k as usize == i {
                    continue;
                }
                let q = w.dynamics.position_at(&self.state.particles[k as usize], t);
                let mut dr = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                w.grid.minimum_image(&mut dr);
                worst = worst.max(1.0 - pair::dot(dr, dr).sqrt());
            }
        }
        if let Some(floor) = &w.floor {
            let (zf, _) = floor.waveform.motion(t);
            worst = worst.max(zf + floor.contact_offset - p[2]);
        }
        if let Some(cyl) = &w.cylinder {
            worst = worst.max((p[0] * p[0] + p[1] * p[1]).sqrt() - cyl.radius);
        }
        if let Some(lid) = &w.lid {
            worst = worst.max(p[2] - lid.level);
        }
        if let Some(m) = self.state.max_overlap.as_mut() {
            *m = m.max(worst);
        }
    }

    /// The next global event, if any.
    pub(super) fn next_global(&self) -> Option<(f64, GlobalKind)> {
        let run = &self.config.run;
        let mut events = vec_of_three();
        if self.observer.window.is_none() {
            events[0] = Some((run.warmup, GlobalKind::MeasureStart));
        }
        events[1] = Some((run.sample_time(self.state.next_sample), GlobalKind::Sample));
        if let (Some(_), Some(nmr)) = (self.observer.window, self.config.nmr) {
            events[2] = Some((
                run.warmup + self.state.next_snapshot as f64 * nmr.interval,
                GlobalKind::Snapshot,
            ));
        }
        events
            .into_iter()
            .flatten()
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    }

    /// Runs a global event at time t (the dynamics are untouched).
    pub(super) fn process_global(&mut self, t: f64, kind: GlobalKind) {
        let cube = matches!(self.config.geometry, Geometry::Cube { .. });
        match kind {
            GlobalKind::MeasureStart => self.start_measuring(t),
            GlobalKind::Sample => {
                self.observer
                    .sample(&self.state.particles, &self.world.dynamics, t, cube);
                self.state.next_sample += 1;
            }
            GlobalKind::Snapshot => {
                let positions = self.unwrapped_positions(t);
                if let Some(nmr) = self.observer.nmr.as_mut() {
                    nmr.snapshot(t, positions);
                }
                self.state.next_snapshot += 1;
            }
        }
        self.global = self.next_global();
    }

    /// Unwrapped positions of all grains at time t (periodic images added back).
    fn unwrapped_positions(&self, t: f64) -> Vec<[f64; 3]> {
        let periods = [
            self.world.period(0),
            self.world.period(1),
            self.world.period(2),
        ];
        self.state
            .particles
            .iter()
            .zip(&self.state.images)
            .map(|(p, image)| {
                let mut r = self.world.dynamics.position_at(p, t);
                for a in 0..3 {
                    if let Some(length) = periods[a] {
                        r[a] += image[a] as f64 * length;
                    }
                }
                r
            })
            .collect()
    }

    fn start_measuring(&mut self, t: f64) {
        let (ke, pe, p) = crate::observe::totals(&self.state.particles, &self.world.dynamics, t);
        let o = &mut self.observer;
        o.window = Some(WindowStart {
            time: t,
            energy: ke + pe,
            momentum_z: p[2],
        });
        o.tally = Default::default();
        o.samples = 0;
        o.temperature_sum = 0.0;
        let run = &self.config.run;
        let block = run.duration / run.blocks as f64;
        if let Geometry::Bed { waveform, .. } = self.config.geometry {
            let z_min = 0.5 - waveform.amplitude();
            let h = &self.config.histograms;
            o.profiles = Some(ProfileSums::new(run.bin_width, z_min, t, block));
            o.wall = self
                .world
                .cylinder
                .map(|_| WallSums::new(run.bin_width, z_min, t, block));
            o.phases = waveform.period().map(|period| {
                PhaseSums::new(run.bin_width, z_min, period, run.phase_bins, t, block)
            });
            o.histograms = Some(HistogramSums::new(
                h.slice_width,
                z_min,
                h.velocity_max,
                h.bins,
            ));
            o.nmr = self.config.nmr.map(|n| NmrSums::new(&n, z_min, t, block));
        }
    }
}

fn vec_of_three() -> [Option<(f64, GlobalKind)>; 3] {
    [None, None, None]
}
