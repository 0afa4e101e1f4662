//! The event loop: state, prediction, event handling, sampling, checkpoints and results.
//!
//! Each grain holds its single earliest event (a pair contact, a cell crossing or a wall
//! contact) in a tournament tree ([`crate::queue`]). A pair event remembers the partner's
//! collision count at prediction; if the partner has collided since, the event is stale, is
//! dropped when it comes up, and the grain is predicted afresh (lazy invalidation). Cell
//! crossings do not change trajectories and so invalidate nothing. Global events (the start of
//! measuring, samples, NMR snapshots) are interleaved by time and never touch the dynamics, so a
//! run split into pieces, or stopped, checkpointed and resumed, follows the same trajectory.

mod checkpoint;
mod init;
mod predict;
mod process;
mod results;

pub use checkpoint::{CHECKPOINT_FORMAT, Checkpoint, CheckpointError};
pub(crate) use init::placement_capacity;
pub use results::{
    BedBalance, CollisionCounts, Dissipation, EventCounts, GasState, Results, ResultsError,
    Summary, TcCounts,
};

use crate::cells::{CellList, Crossing, Grid};
use crate::dynamics::{Dynamics, Particle};
use crate::observe::Observer;
use crate::queue::EventQueue;
use crate::rng::Rng;
use crate::spec::{Config, Geometry, Side, SimSpec, SpecError};
use crate::walls::{Cylinder, Floor, FloorSearchStalled, Lid};
use serde::{Deserialize, Serialize};

/// What a grain's scheduled event is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) enum EventKind {
    /// Contact with `partner`, valid while the partner's collision count is unchanged.
    Pair {
        partner: u32,
        partner_collisions: u64,
    },
    /// Leaving the current cell.
    Cell { axis: u8, upward: bool },
    /// Contact with the floor.
    Floor,
    /// Contact with the cylinder.
    SideWall,
    /// Contact with the lid.
    Lid,
}

impl EventKind {
    /// Tie-break order of events at the same time (makes predictions independent of the order
    /// in which neighbours are visited).
    fn rank(&self) -> (u8, u32) {
        match *self {
            EventKind::Pair { partner, .. } => (0, partner),
            EventKind::Floor => (1, 0),
            EventKind::SideWall => (2, 0),
            EventKind::Lid => (3, 0),
            EventKind::Cell { axis, upward } => (4, 2 * axis as u32 + upward as u32),
        }
    }
}

/// A grain's scheduled event.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Scheduled {
    time: f64,
    kind: EventKind,
}

/// Counts of everything the loop did since t = 0.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Counters {
    events: u64,
    grain_collisions: u64,
    floor_collisions: u64,
    side_wall_collisions: u64,
    lid_collisions: u64,
    cell_crossings: u64,
    invalidated: u64,
    not_approaching: u64,
    tc_grain: u64,
    tc_wall: u64,
}

/// The dynamic state (serialized in checkpoints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct State {
    time: f64,
    particles: Vec<Particle>,
    /// Collisions of each grain so far (its predictions' validity stamp).
    collisions: Vec<u64>,
    /// Time of each grain's last collision (for the TC rule).
    last_collision: Vec<Option<f64>>,
    /// Periodic images crossed, per axis (for unwrapped displacements).
    images: Vec<[i32; 3]>,
    cells: Vec<u32>,
    scheduled: Vec<Option<Scheduled>>,
    /// Each grain's earliest pair event at its last prediction (see `predict_after_crossing`).
    fallback: Vec<Option<Scheduled>>,
    counters: Counters,
    /// Start time and event count of the current run of events without progress in time.
    stall_time: f64,
    stall_events: u64,
    next_sample: u64,
    next_snapshot: u64,
    /// Largest overlap seen by the overlap checks.
    max_overlap: Option<f64>,
    rng: Rng,
}

/// The fixed parts of the system in internal units, built from a [`Config`].
#[derive(Clone, Debug)]
pub(crate) struct World {
    dynamics: Dynamics,
    grid: Grid,
    floor: Option<Floor>,
    cylinder: Option<Cylinder>,
    lid: Option<Lid>,
    restitution: f64,
    collapse_time: Option<f64>,
}

/// Progress of a run, reported to the callback of [`Simulation::run_for`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Progress {
    /// Current simulated time.
    pub time: f64,
    /// Time the run stops at.
    pub target: f64,
    /// Collisions of all kinds so far.
    pub collisions: u64,
    /// Events so far.
    pub events: u64,
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The run length is negative or not finite.
    #[error("run length {value} is invalid: must be finite and ≥ 0")]
    InvalidDuration {
        /// The length given.
        value: f64,
    },
    /// Events pile up without time advancing: inelastic collapse (switch on or lengthen the TC
    /// rule, `run.tc_s`/`run.tc`).
    #[error(
        "inelastic collapse at t = {time}: {events} events without time advancing (switch on or lengthen the TC rule, run.tc_s / run.tc)"
    )]
    Collapse {
        /// Time.
        time: f64,
        /// Events in the stalled stretch.
        events: u64,
    },
    /// A grain rests on the floor in tangent contact with zero relative velocity.
    #[error("grain {particle}: {source}")]
    FloorStalled {
        /// The grain.
        particle: usize,
        /// Where the root search stopped.
        source: FloorSearchStalled,
    },
    /// The caller asked the run to stop ([`Simulation::run_for_until`]) at simulated time
    /// `time`; the state lies between two events and is for discarding.
    #[error("the run was interrupted at t = {time}")]
    Interrupted {
        /// Simulated time of the last event processed.
        time: f64,
    },
}

/// Events allowed within 1e-9 time units before the loop declares a collapse (legitimate runs
/// have far below one event in such a span).
const STALL_EVENTS: u64 = 1_000_000;
/// The time span that counts as "no progress".
const STALL_SPAN: f64 = 1e-9;
/// Events between progress reports.
const PROGRESS_EVERY: u64 = 1 << 18;

/// An event-driven simulation (see the crate docs).
#[derive(Clone, Debug)]
pub struct Simulation {
    spec: SimSpec,
    config: Config,
    world: World,
    state: State,
    cells: CellList,
    queue: EventQueue,
    observer: Observer,
    /// The next global event (derived from the state, cached).
    global: Option<(f64, process::GlobalKind)>,
}

impl World {
    fn new(config: &Config) -> World {
        let dynamics = Dynamics {
            gravity: config.gravity,
        };
        let (floor, cylinder, lid) = match config.geometry {
            Geometry::Cube { .. } => (None, None, None),
            Geometry::Bed {
                side,
                waveform,
                floor_restitution,
                lid,
                ..
            } => (
                Some(Floor {
                    waveform,
                    restitution: floor_restitution,
                    dynamics,
                    contact_offset: 0.5,
                }),
                match side {
                    Side::Tube {
                        diameter,
                        restitution,
                    } => Some(Cylinder {
                        radius: 0.5 * (diameter - 1.0),
                        restitution,
                    }),
                    Side::Periodic { .. } => None,
                },
                lid.map(|l| Lid {
                    level: l.height - 0.5,
                    restitution: l.restitution,
                }),
            ),
        };
        World {
            dynamics,
            grid: init::grid(config),
            floor,
            cylinder,
            lid,
            restitution: config.restitution,
            collapse_time: config.run.collapse_time,
        }
    }

    /// Period of axis a, if it is periodic.
    fn period(&self, a: usize) -> Option<f64> {
        self.grid.axes[a].period()
    }
}

impl Simulation {
    /// Validates `spec` and places the grains (seeded lattice placement, Maxwell velocities).
    pub fn new(spec: &SimSpec) -> Result<Simulation, SpecError> {
        let config = spec.validate()?;
        let world = World::new(&config);
        let mut rng = Rng::new(config.run.seed);
        let particles = init::place(&config, &world.grid, &mut rng)?;
        let n = particles.len();
        let cells: Vec<u32> = particles
            .iter()
            .map(|p| world.grid.cell_of(p.position))
            .collect();
        let state = State {
            time: 0.0,
            particles,
            collisions: vec![0; n],
            last_collision: vec![None; n],
            images: vec![[0; 3]; n],
            cells: cells.clone(),
            scheduled: vec![None; n],
            fallback: vec![None; n],
            counters: Counters::default(),
            stall_time: 0.0,
            stall_events: 0,
            next_sample: 0,
            next_snapshot: 0,
            max_overlap: config.run.check_overlaps.then_some(0.0),
            rng,
        };
        let mut sim = Simulation {
            spec: spec.clone(),
            cells: CellList::new(&world.grid, &cells),
            queue: EventQueue::new(n),
            config,
            world,
            state,
            observer: Observer::default(),
            global: None,
        };
        sim.global = sim.next_global();
        for i in 0..n {
            sim.predict(i).map_err(|e| SpecError::DoNotFit {
                particles: n,
                reason: e.to_string(),
            })?;
        }
        Ok(sim)
    }

    /// The validated configuration in internal units.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The spec the simulation was built from.
    pub fn spec(&self) -> &SimSpec {
        &self.spec
    }

    /// Current simulated time (internal units).
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Every grain's position and velocity at the current time.
    pub fn grains(&self) -> Vec<Particle> {
        let t = self.state.time;
        self.state
            .particles
            .iter()
            .map(|p| Particle {
                position: self.world.dynamics.position_at(p, t),
                velocity: self.world.dynamics.velocity_at(p, t),
                time: t,
            })
            .collect()
    }

    /// Total mechanical energy (kinetic + gravitational, potential from the floor's mean
    /// surface) at the current time.
    pub fn energy(&self) -> f64 {
        let (ke, pe, _) =
            crate::observe::totals(&self.state.particles, &self.world.dynamics, self.state.time);
        ke + pe
    }

    /// Largest grain–grain or grain–wall overlap seen so far (d), if `run.check_overlaps` is on.
    pub fn max_overlap(&self) -> Option<f64> {
        self.state.max_overlap
    }

    /// Runs the spec's schedule to its end (warm-up plus measured duration) from the current
    /// time; then [`Simulation::results`] covers the whole measured window.
    pub fn run_to_end(
        &mut self,
        progress: Option<&mut dyn FnMut(&Progress)>,
    ) -> Result<(), SimError> {
        let end = self.config.run.warmup + self.config.run.duration;
        self.run_for((end - self.state.time).max(0.0), progress)
    }

    /// Advances the simulation by `duration` (internal time units), calling `progress` every
    /// 2¹⁸ events and at the end.
    pub fn run_for(
        &mut self,
        duration: f64,
        progress: Option<&mut dyn FnMut(&Progress)>,
    ) -> Result<(), SimError> {
        self.run_for_until(duration, progress, &|| false)
    }

    /// [`Simulation::run_for`] that asks `stop` every 2¹⁸ events (about a tenth of a second)
    /// whether to go on: when it says so the run ends with [`SimError::Interrupted`] (a Ctrl-C
    /// from Python). A run that is not stopped is the same, event for event, as `run_for`'s.
    pub fn run_for_until(
        &mut self,
        duration: f64,
        mut progress: Option<&mut dyn FnMut(&Progress)>,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), SimError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SimError::InvalidDuration { value: duration });
        }
        let target = self.state.time + duration;
        loop {
            match (self.queue.min(), self.global) {
                (Some((tp, i)), global) if global.is_none_or(|(tg, _)| tp < tg) => {
                    if tp > target {
                        break;
                    }
                    self.guard_stall(tp)?;
                    self.process(i)?;
                    if self.state.counters.events % PROGRESS_EVERY == 0 {
                        if let Some(f) = progress.as_mut() {
                            f(&self.progress(target));
                        }
                        if stop() {
                            return Err(SimError::Interrupted {
                                time: self.state.time,
                            });
                        }
                    }
                }
                (_, Some((tg, kind))) if tg <= target => self.process_global(tg, kind),
                _ => break,
            }
        }
        self.state.time = target;
        if let Some(f) = progress.as_mut() {
            f(&self.progress(target));
        }
        Ok(())
    }

    fn progress(&self, target: f64) -> Progress {
        let c = &self.state.counters;
        Progress {
            time: self.state.time,
            target,
            collisions: c.grain_collisions
                + c.floor_collisions
                + c.side_wall_collisions
                + c.lid_collisions,
            events: c.events,
        }
    }

    /// Declares a collapse when too many events happen without time advancing.
    fn guard_stall(&mut self, t: f64) -> Result<(), SimError> {
        let s = &mut self.state;
        if t - s.stall_time > STALL_SPAN {
            s.stall_time = t;
            s.stall_events = 0;
            return Ok(());
        }
        s.stall_events += 1;
        if s.stall_events > STALL_EVENTS + 100 * s.particles.len() as u64 {
            return Err(SimError::Collapse {
                time: t,
                events: s.stall_events,
            });
        }
        Ok(())
    }

    /// Applies the TC rule: the restitution to use for a collision of grains that last collided
    /// at `last` (Luding & McNamara, Granular Matter 1, 113 (1998): a collision is elastic if
    /// either grain collided less than t_c before it). Returns whether the rule acted.
    fn tc_elastic(&self, t: f64, grains: &[usize]) -> bool {
        self.world.collapse_time.is_some_and(|tc| {
            grains
                .iter()
                .any(|&i| self.state.last_collision[i].is_some_and(|last| t - last < tc))
        })
    }

    /// Bytes of memory per grain (state, cell list, queue and cells amortized over grains).
    pub fn memory_per_grain(&self) -> f64 {
        let n = self.state.particles.len();
        let per_grain = std::mem::size_of::<Particle>()
            + std::mem::size_of::<u64>()
            + std::mem::size_of::<Option<f64>>()
            + std::mem::size_of::<[i32; 3]>()
            + std::mem::size_of::<u32>()
            + 2 * std::mem::size_of::<Option<Scheduled>>();
        per_grain as f64 + self.queue.bytes_per_grain() + self.cells.bytes() as f64 / n as f64
    }

    /// Crossing of grain i's cell face: the new cell and periodic shift.
    fn cross(&mut self, i: usize, crossing: Crossing) {
        let (next, shift) = self.world.grid.step(self.cells.coords(i), crossing);
        let a = crossing.axis as usize;
        if shift != 0 {
            if let Some(length) = self.world.period(a) {
                self.state.particles[i].position[a] -= shift as f64 * length;
                self.state.images[i][a] += shift;
            }
        }
        self.cells.move_to(&self.world.grid, i, next);
        self.state.cells[i] = self.cells.cell(i);
    }
}
