//! Results over the measuring window: counts, dissipation, the floor's energy and momentum
//! balance, the gas state of the periodic cube, profiles, histograms, NMR and the time series.
//! Internal units throughout (d, m, g for the bed; d, m and the temperature scale for the
//! cube); [`crate::spec::SiUnits`] converts.

use super::Simulation;
use crate::observe::{
    NmrSignal, PhaseProfiles, Profiles, SeriesPoint, Tally, VelocityHistograms, WallProfile,
    WindowStart, totals,
};
use crate::spec::{Config, Geometry, SiUnits};
use serde::Serialize;
use std::f64::consts::PI;

/// Collisions in the measuring window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CollisionCounts {
    /// Grain–grain.
    pub grain: u64,
    /// Grain–floor.
    pub floor: u64,
    /// Grain–side wall.
    pub side_wall: u64,
    /// Grain–lid.
    pub lid: u64,
    /// All of them.
    pub total: u64,
}

/// Events since t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EventCounts {
    /// Every event taken from the queue.
    pub total: u64,
    /// Collisions of all kinds.
    pub collisions: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Stale pair events dropped (the partner had collided since the prediction).
    pub invalidated: u64,
    /// Contacts found not approaching when handled (round-off at grazing contacts).
    pub not_approaching: u64,
    /// Events per collision.
    pub per_collision: Option<f64>,
}

/// Activations of the TC rule in the measuring window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TcCounts {
    /// t_c (`None`: rule off), internal time units.
    pub collapse_time: Option<f64>,
    /// Grain–grain collisions made elastic.
    pub grain: u64,
    /// Wall collisions made elastic.
    pub wall: u64,
    /// Fraction of inelastic-eligible collisions the rule made elastic.
    pub fraction: Option<f64>,
}

/// Dissipation rates, energy per unit time (m g^{3/2} d^{1/2} for the bed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Dissipation {
    /// Grain–grain collisions.
    pub grain: f64,
    /// Side wall.
    pub side_wall: f64,
    /// Lid.
    pub lid: f64,
    /// Floor: ½(1 − ε_w²)(V − v)² per impact.
    pub floor: f64,
    /// Sum.
    pub total: f64,
}

/// The floor's energy and momentum balance (vibrated bed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BedBalance {
    /// Power input: work done by the floor per unit time, Σ Δp V / t.
    pub power_input: f64,
    /// Net energy given to the grains per unit time, Σ ½Δp[(1+ε_w)V + (1−ε_w)v] / t
    /// = power input − floor dissipation.
    pub power_to_grains: f64,
    /// Heat input q0* = power_to_grains / area, dimensionless (m g^{3/2} d^{1/2} per d²).
    pub heat_input: f64,
    /// Cross-section behind `heat_input` and the densities, d².
    pub area: f64,
    /// Its diameter (tube), d.
    pub area_diameter: Option<f64>,
    /// Impulse-weighted mean floor velocity at impact, ⟨v_i⟩ = Σ Δp V / Σ Δp, (g d)^{1/2}.
    pub impact_velocity: Option<f64>,
    /// Mean floor velocity over impacts (unweighted).
    pub impact_velocity_per_collision: Option<f64>,
    /// N m g ⟨v_i⟩: equal to `power_input` in a steady state (momentum balance); the study's
    /// estimate 2 N m g ⟨v_i⟩ is twice this.
    pub power_from_weight: Option<f64>,
    /// Impulse given by the floor per unit time; N m g in a steady state without lid.
    pub impulse_rate: f64,
    /// Impulse given by the lid per unit time (downward).
    pub lid_impulse_rate: f64,
    /// Weight N m g.
    pub weight: f64,
    /// (impulse rate − lid impulse rate − N m g)/(N m g): zero in a steady state up to noise.
    pub impulse_balance_error: f64,
    /// (power input − total dissipation)/power input: zero in a steady state up to noise.
    pub energy_balance_error: Option<f64>,
    /// Change of the total mechanical energy over the window.
    pub stored_energy_change: f64,
    /// Change of the total vertical momentum over the window.
    pub stored_momentum_change: f64,
    /// (floor work − dissipation − stored energy change)/floor work: zero up to round-off.
    pub energy_residual: Option<f64>,
    /// (floor impulse − lid impulse − N m g t − stored momentum change)/(N m g t): zero up to
    /// round-off.
    pub momentum_residual: f64,
}

/// The state of the gas in the periodic cube.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GasState {
    /// Packing fraction φ = N π d³/(6 L³).
    pub packing_fraction: f64,
    /// Time-averaged kinetic temperature (3(N − 1) degrees of freedom).
    pub temperature: f64,
    /// Compressibility factor Z = p/(nT) = 1 + (m d/(3 N T t)) Σ |v_ij·k̂| (the collision
    /// virial theorem summed over collisions, as in Alder & Wainwright, J. Chem. Phys. 33, 1439
    /// (1960); m = d = 1).
    pub compressibility_factor: f64,
    /// Collisions per grain per unit time, 2 N_coll/(N t).
    pub collision_frequency: f64,
}

/// Totals of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Current time.
    pub simulated_time: f64,
    /// Length of the measuring window.
    pub measured_time: f64,
    /// Regular samples in the window.
    pub samples: u64,
    /// Collisions in the window.
    pub collisions: CollisionCounts,
    /// Events since t = 0.
    pub events: EventCounts,
    /// TC rule activations.
    pub tc: TcCounts,
    /// Dissipation rates.
    pub dissipation: Dissipation,
    /// Floor balance (bed).
    pub bed: Option<BedBalance>,
    /// Gas state (cube).
    pub gas: Option<GasState>,
    /// Largest overlap seen (with `run.check_overlaps`), d.
    pub max_overlap: Option<f64>,
}

/// Everything a run measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Results {
    /// Totals and balances.
    pub summary: Summary,
    /// Height profiles (bed).
    pub profiles: Option<Profiles>,
    /// Phase-resolved profiles and the thermal temperatures (bed on a vibrating floor).
    pub phases: Option<PhaseProfiles>,
    /// The side wall's collisions and dissipation by height (bed in a tube).
    pub wall: Option<WallProfile>,
    /// Velocity histograms (bed).
    pub histograms: Option<VelocityHistograms>,
    /// Virtual NMR (bed, if asked for).
    pub nmr: Option<NmrSignal>,
    /// Time series from t = 0 at every sample.
    pub series: Vec<SeriesPoint>,
    /// The configuration in internal units.
    pub config: Config,
    /// SI conversions (bed).
    pub units: Option<SiUnits>,
}

impl Results {
    /// The run's summary as one JSON object: the keys of `granhydro simulate --format json`
    /// and of its summary.json (times, collisions, events, the TC rule's counts, dissipation,
    /// `wall_seconds` = `seconds`, units; for a bed the floor's balance: `power_input`,
    /// `heat_input`, `impact_velocity`, `impulse_rate`, `weight`, the balance errors and
    /// `bed`; for the cube `gas`; `profile_fraction_above`; on a vibrating floor `phases` with
    /// the centre of mass's first harmonic `com_amplitude` and `com_phase_lag`). The one place
    /// the CLI and Python take it from.
    pub fn summary_json(&self, seconds: f64) -> Result<serde_json::Value, serde_json::Error> {
        let s = &self.summary;
        let mut v = serde_json::json!({
            "simulated_time": s.simulated_time,
            "measured_time": s.measured_time,
            "collisions": s.collisions,
            "events": s.events,
            "collapse_rule": s.tc,
            "dissipation": s.dissipation,
            "wall_seconds": seconds,
            "units": self.units,
        });
        if let Some(b) = &s.bed {
            v["power_input"] = b.power_input.into();
            v["heat_input"] = b.heat_input.into();
            v["impact_velocity"] = serde_json::to_value(b.impact_velocity)?;
            v["impulse_rate"] = b.impulse_rate.into();
            v["weight"] = b.weight.into();
            v["impulse_balance_error"] = b.impulse_balance_error.into();
            v["energy_balance_error"] = serde_json::to_value(b.energy_balance_error)?;
            v["bed"] = serde_json::to_value(b)?;
        }
        if let Some(g) = &s.gas {
            v["gas"] = serde_json::to_value(g)?;
        }
        if let Some(p) = &self.profiles {
            // 0 unless grains flew above the highest height bin (observe::MAX_HEIGHT_BINS)
            v["profile_fraction_above"] = p.fraction_above.into();
        }
        if let Some(ph) = &self.phases {
            let harmonic = ph.com_harmonic();
            v["phases"] = serde_json::json!({
                "bins": ph.phases,
                "period": ph.period,
                "center_of_mass": ph.center_of_mass,
                "center_of_mass_err": ph.center_of_mass_err,
                "com_amplitude": harmonic.map(|h| h.0),
                "com_phase_lag": harmonic.map(|h| h.1),
            });
        }
        Ok(v)
    }
}

/// Results asked for before anything was measured.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResultsError {
    /// The measuring window has not started or has zero length.
    #[error("nothing measured yet at t = {time}: measuring starts at t = {warmup}")]
    NotMeasured {
        /// Current time.
        time: f64,
        /// Start of measuring.
        warmup: f64,
    },
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b != 0.0).then(|| a / b)
}

fn dissipation(t: &Tally, dt: f64) -> Dissipation {
    let d = [
        t.grain_dissipation,
        t.side_wall_dissipation,
        t.lid_dissipation,
        t.floor_dissipation,
    ]
    .map(|x| x / dt);
    Dissipation {
        grain: d[0],
        side_wall: d[1],
        lid: d[2],
        floor: d[3],
        total: d.iter().sum(),
    }
}

impl Simulation {
    /// Results over the measuring window up to now.
    pub fn results(&self) -> Result<Results, ResultsError> {
        let now = self.state.time;
        let not_measured = ResultsError::NotMeasured {
            time: now,
            warmup: self.config.run.warmup,
        };
        let Some(window) = self.observer.window else {
            return Err(not_measured);
        };
        let dt = now - window.time;
        if dt <= 0.0 {
            return Err(not_measured);
        }
        let o = &self.observer;
        let (bed, gas, profiles, phases) = match self.config.geometry {
            Geometry::Bed {
                density_area,
                density_diameter,
                ..
            } => (
                Some(self.bed_balance(&window, density_area, density_diameter)),
                None,
                o.profiles.as_ref().map(|p| p.finish(now, density_area)),
                o.phases.as_ref().map(|p| p.finish(now, density_area)),
            ),
            Geometry::Cube { width } => (None, Some(self.gas_state(dt, width)), None, None),
        };
        Ok(Results {
            summary: Summary {
                simulated_time: now,
                measured_time: dt,
                samples: o.samples,
                collisions: self.collision_counts(),
                events: self.event_counts(),
                tc: self.tc_counts(),
                dissipation: dissipation(&o.tally, dt),
                bed,
                gas,
                max_overlap: self.state.max_overlap,
            },
            profiles,
            phases,
            wall: match self.config.geometry {
                Geometry::Bed { density_area, .. } => {
                    o.wall.as_ref().map(|w| w.finish(now, density_area))
                }
                Geometry::Cube { .. } => None,
            },
            histograms: o.histograms.as_ref().map(|h| h.finish()),
            nmr: o.nmr.as_ref().map(|n| n.finish(now)),
            series: o.series.clone(),
            config: self.config.clone(),
            units: self.config.units,
        })
    }

    fn collision_counts(&self) -> CollisionCounts {
        let t = &self.observer.tally;
        CollisionCounts {
            grain: t.grain_collisions,
            floor: t.floor_collisions,
            side_wall: t.side_wall_collisions,
            lid: t.lid_collisions,
            total: t.grain_collisions
                + t.floor_collisions
                + t.side_wall_collisions
                + t.lid_collisions,
        }
    }

    /// Event counts since t = 0 (available before measuring starts).
    pub fn event_counts(&self) -> EventCounts {
        let c = &self.state.counters;
        let collisions =
            c.grain_collisions + c.floor_collisions + c.side_wall_collisions + c.lid_collisions;
        EventCounts {
            total: c.events,
            collisions,
            cell_crossings: c.cell_crossings,
            invalidated: c.invalidated,
            not_approaching: c.not_approaching,
            per_collision: ratio(c.events as f64, collisions as f64),
        }
    }

    fn tc_counts(&self) -> TcCounts {
        let t = &self.observer.tally;
        let all =
            t.grain_collisions + t.floor_collisions + t.side_wall_collisions + t.lid_collisions;
        TcCounts {
            collapse_time: self.config.run.collapse_time,
            grain: t.tc_grain,
            wall: t.tc_wall,
            fraction: ratio((t.tc_grain + t.tc_wall) as f64, all as f64),
        }
    }

    fn bed_balance(
        &self,
        window: &WindowStart,
        area: f64,
        area_diameter: Option<f64>,
    ) -> BedBalance {
        let t = &self.observer.tally;
        let dt = self.state.time - window.time;
        let (ke, pe, p) = totals(&self.state.particles, &self.world.dynamics, self.state.time);
        let weight = self.config.particles as f64 * self.world.dynamics.gravity;
        let diss = dissipation(t, dt);
        let power_input = t.floor_work / dt;
        let impact_velocity = ratio(t.floor_work, t.floor_impulse);
        let stored_energy_change = ke + pe - window.energy;
        let stored_momentum_change = p[2] - window.momentum_z;
        let lost = diss.total * dt;
        BedBalance {
            power_input,
            power_to_grains: (t.floor_work - t.floor_dissipation) / dt,
            heat_input: (t.floor_work - t.floor_dissipation) / dt / area,
            area,
            area_diameter,
            impact_velocity,
            impact_velocity_per_collision: ratio(t.floor_velocity_sum, t.floor_collisions as f64),
            power_from_weight: impact_velocity.map(|v| weight * v),
            impulse_rate: t.floor_impulse / dt,
            lid_impulse_rate: t.lid_impulse / dt,
            weight,
            impulse_balance_error: (t.floor_impulse - t.lid_impulse) / dt / weight - 1.0,
            energy_balance_error: ratio(power_input - diss.total, power_input),
            stored_energy_change,
            stored_momentum_change,
            energy_residual: ratio(t.floor_work - lost - stored_energy_change, t.floor_work),
            momentum_residual: (t.floor_impulse
                - t.lid_impulse
                - weight * dt
                - stored_momentum_change)
                / (weight * dt),
        }
    }

    fn gas_state(&self, dt: f64, width: f64) -> GasState {
        let o = &self.observer;
        let n = self.config.particles as f64;
        let temperature = if o.samples > 0 {
            o.temperature_sum / o.samples as f64
        } else {
            crate::observe::series_point(
                &self.state.particles,
                &self.world.dynamics,
                self.state.time,
                true,
            )
            .temperature
        };
        let z = match ratio(o.tally.virial, 3.0 * n * temperature * dt) {
            Some(x) => 1.0 + x,
            None => 1.0,
        };
        GasState {
            packing_fraction: n * PI / (6.0 * width.powi(3)),
            temperature,
            compressibility_factor: z,
            collision_frequency: 2.0 * o.tally.grain_collisions as f64 / (n * dt),
        }
    }
}
