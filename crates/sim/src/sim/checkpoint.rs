//! Checkpoints: the spec plus the complete dynamic state (grains, collision stamps, scheduled
//! events, cell memberships, counters, observers) as JSON. Cell lists and the event tree are
//! rebuilt on resume; both are functions of the stored data alone (events tie-break by rank and
//! index, never by visiting order), so the continuation is bit-identical.

use super::{EventKind, Simulation, State, World};
use crate::cells::CellList;
use crate::observe::Observer;
use crate::queue::EventQueue;
use crate::spec::{SimSpec, SpecError};
use serde::{Deserialize, Serialize};

/// Format version of the checkpoint JSON.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// A resumable snapshot of a simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version ([`CHECKPOINT_FORMAT`]).
    pub format: u32,
    /// The spec the simulation was built from.
    pub spec: SimSpec,
    state: State,
    observer: Observer,
}

/// A checkpoint that cannot be resumed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// Not valid checkpoint JSON.
    #[error("cannot read the checkpoint: {0}")]
    Json(#[from] serde_json::Error),
    /// The stored spec no longer validates.
    #[error("the checkpoint's spec is invalid: {0}")]
    Spec(#[from] SpecError),
    /// A different format version.
    #[error("checkpoint format {found} is not supported: expected {CHECKPOINT_FORMAT}")]
    Format {
        /// The version found.
        found: u32,
    },
    /// The state does not match the spec or is damaged.
    #[error("the checkpoint's state is inconsistent: {0}")]
    Inconsistent(String),
    /// A checkpoint made from another simulation file or seed than the run resuming it.
    #[error(
        "it was made from another simulation file or seed: remove it to start afresh, or give \
         the file it was made from"
    )]
    OtherSpec,
}

impl Checkpoint {
    /// The checkpoint as JSON (every f64 written exactly).
    pub fn to_json(&self) -> Result<String, CheckpointError> {
        Ok(serde_json::to_string(self)?)
    }

    /// Reads a checkpoint written by [`Checkpoint::to_json`].
    pub fn from_json(text: &str) -> Result<Checkpoint, CheckpointError> {
        Ok(serde_json::from_str(text)?)
    }
}

/// How far beyond its schedule's end (warm-up plus duration) a checkpoint's time may lie: a run
/// may be continued past its schedule with `run_for`, but not by this factor (a damaged
/// checkpoint; the block sums would need a block per block-duration up to that time).
pub const MAX_TIME_FACTOR: f64 = 1000.0;

/// Checks the stored state against the configuration: lengths, indices and finiteness, the
/// time within [`MAX_TIME_FACTOR`] of the schedule's `end`, the measuring window's start at or
/// before it.
fn check_state(
    state: &State,
    observer: &Observer,
    (n, cells): (usize, usize),
    end: f64,
) -> Result<(), CheckpointError> {
    let bad = |what: &str| Err(CheckpointError::Inconsistent(what.to_string()));
    let lengths = [
        state.particles.len(),
        state.collisions.len(),
        state.last_collision.len(),
        state.images.len(),
        state.cells.len(),
        state.scheduled.len(),
        state.fallback.len(),
    ];
    if lengths.iter().any(|&l| l != n) {
        return bad("per-grain arrays do not match the number of grains");
    }
    if !(state.time.is_finite() && state.time >= 0.0) {
        return bad("time is not a finite non-negative number");
    }
    if state.time > MAX_TIME_FACTOR * end {
        return bad(&format!(
            "time {} lies more than {MAX_TIME_FACTOR} times beyond the run's end {end}",
            state.time
        ));
    }
    if let Some(w) = observer.window {
        if !(w.time.is_finite() && (0.0..=state.time).contains(&w.time)) {
            return bad("the measuring window starts after the checkpoint's time or before 0");
        }
    }
    for p in &state.particles {
        let finite = p.position.iter().chain(&p.velocity).all(|x| x.is_finite());
        if !finite || !p.time.is_finite() || p.time > state.time {
            return bad("a grain's state is not finite or lies in the future");
        }
    }
    if state.cells.iter().any(|&c| c as usize >= cells) {
        return bad("a cell index is out of range");
    }
    for e in state.scheduled.iter().chain(&state.fallback).flatten() {
        if !e.time.is_finite() {
            return bad("a scheduled event is not finite");
        }
        if let EventKind::Pair { partner, .. } = e.kind {
            if partner as usize >= n {
                return bad("an event's partner is out of range");
            }
        }
    }
    Ok(())
}

impl Simulation {
    /// A checkpoint of the current state.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            format: CHECKPOINT_FORMAT,
            spec: self.spec.clone(),
            state: self.state.clone(),
            observer: self.observer.clone(),
        }
    }

    /// The run of `spec` resumed from `saved`, which must have been made from the same spec
    /// (seed included; [`CheckpointError::OtherSpec`] otherwise): the rule of every caller
    /// that keeps a checkpoint beside its run (the CLI's and Python's `checkpoint`).
    pub fn resume(spec: &SimSpec, saved: Checkpoint) -> Result<Simulation, CheckpointError> {
        let sim = Simulation::from_checkpoint(saved)?;
        if sim.spec() != spec {
            return Err(CheckpointError::OtherSpec);
        }
        Ok(sim)
    }

    /// Resumes from a checkpoint; the continuation is identical to the original run's.
    pub fn from_checkpoint(checkpoint: Checkpoint) -> Result<Simulation, CheckpointError> {
        if checkpoint.format != CHECKPOINT_FORMAT {
            return Err(CheckpointError::Format {
                found: checkpoint.format,
            });
        }
        let config = checkpoint.spec.validate()?;
        let world = World::new(&config);
        let n = config.particles;
        let end = config.run.warmup + config.run.duration;
        check_state(
            &checkpoint.state,
            &checkpoint.observer,
            (n, world.grid.cell_count()),
            end,
        )?;
        let state = checkpoint.state;
        let cells = CellList::new(&world.grid, &state.cells);
        let queue = EventQueue::from_times(state.scheduled.iter().map(|e| e.map(|e| e.time)));
        let mut sim = Simulation {
            spec: checkpoint.spec,
            config,
            world,
            state,
            cells,
            queue,
            observer: checkpoint.observer,
            global: None,
        };
        sim.global = sim.next_global();
        Ok(sim)
    }
}
