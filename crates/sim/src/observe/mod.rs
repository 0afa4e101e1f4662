//! Observables: regular-time samples (profiles, velocity histograms, the time series), the
//! collision tallies behind the floor's energy and momentum balance, and virtual NMR.
//!
//! Profiles and histograms are *time* averages — snapshots at fixed intervals — not averages
//! over collisions. Error bars come from block averages ([`blocks`]).

pub mod blocks;
pub mod histograms;
pub mod nmr;
pub mod phases;
pub mod profiles;
pub mod wall;

use crate::dynamics::{Dynamics, Particle};
use serde::{Deserialize, Serialize};

pub use histograms::{HistogramSlice, VelocityHistograms};
pub use nmr::{NmrSignal, NmrSlice};
pub use phases::{PhaseCell, PhaseProfiles, ThermalBin};
pub use profiles::Profiles;
pub use wall::WallProfile;

/// The most height bins (or slices) a height-resolved observable keeps: a grain centred above
/// the last is left out of those sums (the profiles count it, [`Profiles::fraction_above`]), so
/// that their memory (blocks × bins × the entries of a bin) stays bounded however far a hard
/// drive throws a grain (at Γ = 1e4 the bins followed the highest grain: 598 MB after 1.2 s
/// simulated). 8192 bins of the default 0.27 d reach 2212 d above the floor, of the finest
/// 0.01 d 82 d.
pub const MAX_HEIGHT_BINS: usize = 8192;

/// The bin of a grain centred at height z among bins of `width` from `base` (the lowest bin
/// also holds whatever lies below it), or None above the last of [`MAX_HEIGHT_BINS`].
pub fn height_bin(z: f64, base: f64, width: f64) -> Option<usize> {
    let k = ((z - base) / width).floor().max(0.0);
    (k < MAX_HEIGHT_BINS as f64).then_some(k as usize)
}

/// Collision sums over the measuring window (per unit grain mass; internal units).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Grain–grain collisions.
    pub grain_collisions: u64,
    /// Floor collisions.
    pub floor_collisions: u64,
    /// Side-wall collisions.
    pub side_wall_collisions: u64,
    /// Lid collisions.
    pub lid_collisions: u64,
    /// Energy dissipated in grain–grain collisions.
    pub grain_dissipation: f64,
    /// Energy dissipated at the side wall.
    pub side_wall_dissipation: f64,
    /// Energy dissipated at the lid.
    pub lid_dissipation: f64,
    /// Energy dissipated at the floor, Σ ½(1 − ε_w²)(V − v)².
    pub floor_dissipation: f64,
    /// Impulse given by the floor, Σ Δp.
    pub floor_impulse: f64,
    /// Work done by the floor, Σ Δp V.
    pub floor_work: f64,
    /// Σ V over floor collisions (for the per-collision mean floor velocity).
    pub floor_velocity_sum: f64,
    /// Impulse given by the lid (downward), Σ Δp.
    pub lid_impulse: f64,
    /// Collision virial Σ |v_ij·k̂| d over grain–grain collisions.
    pub virial: f64,
    /// Grain–grain collisions made elastic by the TC rule.
    pub tc_grain: u64,
    /// Wall collisions made elastic by the TC rule.
    pub tc_wall: u64,
}

/// One point of the time series, taken at every sampling instant from t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeriesPoint {
    /// Time.
    pub time: f64,
    /// Kinetic temperature: Σ m|v − v̄|²/(3(N − 1)) in the periodic cube (momentum is zero and
    /// conserved there), Σ m|v|²/(3N) in the bed.
    pub temperature: f64,
    /// Total kinetic energy.
    pub kinetic_energy: f64,
    /// Total gravitational potential energy, g Σ m z.
    pub potential_energy: f64,
    /// Total momentum.
    pub momentum: [f64; 3],
}

/// Kinetic energy, potential energy and momentum of all grains at time t.
pub fn totals(particles: &[Particle], dynamics: &Dynamics, t: f64) -> (f64, f64, [f64; 3]) {
    let (mut ke, mut pe, mut p) = (0.0, 0.0, [0.0; 3]);
    for q in particles {
        let v = dynamics.velocity_at(q, t);
        ke += 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        pe += dynamics.gravity * dynamics.position_at(q, t)[2];
        for a in 0..3 {
            p[a] += v[a];
        }
    }
    (ke, pe, p)
}

/// The series point at time t; `zero_momentum` selects the cube's temperature definition.
pub fn series_point(
    particles: &[Particle],
    dynamics: &Dynamics,
    t: f64,
    zero_momentum: bool,
) -> SeriesPoint {
    let (ke, pe, p) = totals(particles, dynamics, t);
    let n = particles.len() as f64;
    let temperature = if zero_momentum && particles.len() > 1 {
        let drift = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / n;
        2.0 * (ke - drift) / (3.0 * (n - 1.0))
    } else {
        2.0 * ke / (3.0 * n)
    };
    SeriesPoint {
        time: t,
        temperature,
        kinetic_energy: ke,
        potential_energy: pe,
        momentum: p,
    }
}

/// Energy and momentum at the start of the measuring window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowStart {
    /// Start time.
    pub time: f64,
    /// Total mechanical energy then.
    pub energy: f64,
    /// Total vertical momentum then.
    pub momentum_z: f64,
}

/// Everything the observers accumulate (serialized with checkpoints).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observer {
    /// Set when measuring has started.
    pub window: Option<WindowStart>,
    /// Collision sums since the window started.
    pub tally: Tally,
    /// Samples in the window.
    pub samples: u64,
    /// Σ of the sampled temperatures in the window.
    pub temperature_sum: f64,
    /// Profile sums (bed).
    pub profiles: Option<profiles::ProfileSums>,
    /// Phase-resolved sums (bed on a periodic floor; absent in checkpoints made before them).
    #[serde(default)]
    pub phases: Option<phases::PhaseSums>,
    /// Side-wall collisions by height (bed in a tube; absent in checkpoints made before them).
    #[serde(default)]
    pub wall: Option<wall::WallSums>,
    /// Histogram counts (bed).
    pub histograms: Option<histograms::HistogramSums>,
    /// NMR sums (bed, if asked for).
    pub nmr: Option<nmr::NmrSums>,
    /// Time series from t = 0.
    pub series: Vec<SeriesPoint>,
}

impl Observer {
    /// Samples all grains at time t: the series always, profiles and histograms in the window.
    pub fn sample(&mut self, particles: &[Particle], dynamics: &Dynamics, t: f64, cube: bool) {
        let point = series_point(particles, dynamics, t, cube);
        self.series.push(point);
        if self.window.is_none() {
            return;
        }
        self.samples += 1;
        self.temperature_sum += point.temperature;
        if let Some(p) = self.profiles.as_mut() {
            p.begin_sample(t);
        }
        let mut z_sum = 0.0;
        for q in particles {
            let r = dynamics.position_at(q, t);
            let v = dynamics.velocity_at(q, t);
            z_sum += r[2];
            if let Some(p) = self.profiles.as_mut() {
                p.add(t, r[2], v);
            }
            if let Some(p) = self.phases.as_mut() {
                p.add(t, r[2], v);
            }
            if let Some(h) = self.histograms.as_mut() {
                h.add(r[2], v);
            }
        }
        if let Some(p) = self.phases.as_mut() {
            p.begin_sample(t, z_sum / particles.len().max(1) as f64);
        }
    }
}
