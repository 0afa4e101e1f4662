//! The simulation spec: what a user writes (TOML, SI units for the vibrated bed) and its
//! validation into a [`Config`] in the simulation's internal units.
//!
//! Two modes:
//! - **Vibrated bed**: `[container]` (a tube or a periodic square box, optional lid) and
//!   `[floor]`, with gravity. Internal units d = m = g = 1, time (d/g)^{1/2}.
//! - **Gravity-free periodic cube**: `[cube]` (no container, no floor, no gravity). Internal
//!   units d = m = 1; the time unit is whatever makes the temperature scale 1, so
//!   `run.initial_temperature` sets the velocity scale in d per time unit.
//!
//! ```toml
//! particles = 60
//! grain_diameter_mm = 1.84
//! grain_mass_mg = 4.98
//! restitution = 0.87
//! [container]
//! tube_diameter_mm = 9.0
//! wall_restitution = 0.9
//! [floor]
//! waveform = "sine"
//! frequency_hz = 50.0
//! gamma = 15.0
//! restitution = 0.9
//! [run]
//! warmup_s = 5.0
//! duration_s = 60.0
//! bin_width = 0.27
//! seed = 1
//! ```

use crate::walls::Waveform;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Standard gravity used when the spec gives none, m/s² (the CGPM's 9.80665, as everywhere in
/// granhydro).
pub const DEFAULT_GRAVITY_M_S2: f64 = 9.80665;
/// Default TC time for the vibrated bed, s (Luding & McNamara, Granular Matter 1, 113 (1998)):
/// small enough that the profiles of the study's beds do not depend on it within their errors
/// (10 µs made T(z) of the N60 Γ = 15 bed 2–4 % too hot above z ≈ 4 d; 2.5 µs and 0.625 µs agree:
/// `tests/simulation_vs_theory.rs` of the workspace).
pub const DEFAULT_TC_S: f64 = 2.5e-6;
/// Largest packing fraction at which the initial lattice placement is attempted.
pub const MAX_INITIAL_PACKING: f64 = 0.5;
/// Most samples a spec's schedule may take (each adds a point to the time series).
pub const MAX_SAMPLES: f64 = 1e7;
/// Most grains a simulation accepts (indices are 32-bit).
pub const MAX_PARTICLES: usize = 1 << 26;

/// A simulation spec as written (see the module doc). Every table rejects unknown fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Number of grains N.
    pub particles: usize,
    /// Grain diameter d, mm (vibrated bed only).
    pub grain_diameter_mm: Option<f64>,
    /// Grain mass m, mg (vibrated bed only; used only to convert outputs to SI).
    pub grain_mass_mg: Option<f64>,
    /// Grain–grain normal restitution ε, in (0, 1].
    pub restitution: f64,
    /// Gravitational acceleration, m/s² (vibrated bed; default [`DEFAULT_GRAVITY_M_S2`]).
    pub gravity_m_s2: Option<f64>,
    /// Side walls and lid of the vibrated bed.
    pub container: Option<ContainerSpec>,
    /// The vibrating floor of the vibrated bed.
    pub floor: Option<FloorSpec>,
    /// The gravity-free periodic cube (instead of `container` and `floor`).
    pub cube: Option<CubeSpec>,
    /// Run length, sampling and seeds.
    pub run: RunSpec,
    /// Velocity histograms per height slice (vibrated bed).
    pub histograms: Option<HistogramSpec>,
    /// Virtual PFG NMR (vibrated bed).
    pub nmr: Option<NmrSpec>,
}

/// Side-wall kinds other than the tube.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SideBox {
    /// A square cross-section with periodic side walls.
    Periodic,
}

/// `[container]`: a tube (`tube_diameter_mm`, `wall_restitution`) or a periodic square box
/// (`box = "periodic"`, `width` in d), and an optional lid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerSpec {
    /// Inner diameter D of the tube, mm.
    pub tube_diameter_mm: Option<f64>,
    /// Side-wall restitution ε_sw of the tube, in (0, 1].
    pub wall_restitution: Option<f64>,
    /// `"periodic"`: a square box with periodic sides instead of a tube.
    #[serde(rename = "box")]
    pub side_box: Option<SideBox>,
    /// Width of the periodic box, d (at least 3).
    pub width: Option<f64>,
    /// Diameter whose cross-section π D²/4 defines n and q0* (tube only; default the tube's
    /// inner diameter; the study's effective diameter was 8.7 mm), mm.
    pub density_diameter_mm: Option<f64>,
    /// Height of the lid above the floor's mean surface, mm (no lid when absent).
    pub lid_height_mm: Option<f64>,
    /// Lid restitution, in (0, 1] (default: `wall_restitution`, or 1 for the periodic box).
    pub lid_restitution: Option<f64>,
}

/// Floor waveform names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveformKind {
    /// z_f = A sin ωt.
    Sine,
    /// Slow rise over a period, instant drop.
    Sawtooth,
    /// Rise and fall at constant speed.
    Triangle,
    /// A fixed floor.
    Static,
}

/// `[floor]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloorSpec {
    /// Waveform.
    pub waveform: WaveformKind,
    /// Vibration frequency f, Hz (not for a static floor).
    pub frequency_hz: Option<f64>,
    /// Γ = A ω²/g; the amplitude of every waveform is A = Γ g/ω² (give this or `amplitude_mm`).
    pub gamma: Option<f64>,
    /// Amplitude A, mm (instead of `gamma`).
    pub amplitude_mm: Option<f64>,
    /// Floor restitution ε_w, in (0, 1].
    pub restitution: f64,
}

/// `[cube]`: the gravity-free periodic cube; give `width` (d) or `packing_fraction`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubeSpec {
    /// Edge length L, d (at least 3).
    pub width: Option<f64>,
    /// Packing fraction φ = N π d³/(6 L³), in (0, 0.5].
    pub packing_fraction: Option<f64>,
}

/// `[run]`. Times end in `_s` (seconds) for the vibrated bed and carry no suffix (internal time
/// units) for the cube.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Time before measuring starts, s (bed).
    pub warmup_s: Option<f64>,
    /// Measured time, s (bed).
    pub duration_s: Option<f64>,
    /// Time before measuring starts, time units (cube).
    pub warmup: Option<f64>,
    /// Measured time, time units (cube).
    pub duration: Option<f64>,
    /// Height-bin width of the profiles, d (default 0.25; in [0.01, 100]).
    pub bin_width: Option<f64>,
    /// Seed of the initial conditions (default 1).
    pub seed: Option<u64>,
    /// Interval between samples of the profiles and the time series, s (bed; default 1 ms).
    pub sample_interval_s: Option<f64>,
    /// Interval between samples, time units (cube; default 0.1).
    pub sample_interval: Option<f64>,
    /// TC time t_c, s (bed; default [`DEFAULT_TC_S`]; 0 switches the TC rule off).
    pub tc_s: Option<f64>,
    /// TC time t_c, time units (cube; default 0, off).
    pub tc: Option<f64>,
    /// Number of blocks for the error bars (default 10, at least 2).
    pub blocks: Option<usize>,
    /// Initial granular temperature: m g d for the bed (default 1), the temperature scale for the
    /// cube (default 1).
    pub initial_temperature: Option<f64>,
    /// Check every collision for overlaps with the colliding grains' neighbours (slow).
    pub check_overlaps: Option<bool>,
    /// Phase bins of the floor's period for the phase-resolved profiles (bed on a vibrating
    /// floor; default [`DEFAULT_PHASE_BINS`], at most [`MAX_PHASE_BINS`]).
    pub phase_bins: Option<usize>,
    /// When samples are taken: `spread` (default for a bed) or `regular` (the cube's default).
    pub sampling: Option<Sampling>,
}

/// Phase bins of the phase-resolved profiles unless the spec says otherwise.
pub const DEFAULT_PHASE_BINS: usize = 20;
/// Most phase bins a spec may ask for.
pub const MAX_PHASE_BINS: usize = 1000;

/// The golden ratio's fractional part, (√5 − 1)/2: the step of the Weyl sequence that spreads
/// the sampling instants over the floor's phases.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// When the profiles and the time series are sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// At t_k = k Δ. With Δ a divisor of the floor's period (1 ms at 50 Hz) every sample falls
    /// on the same few phases, so a time average over them is not the average over the cycle.
    Regular,
    /// At t_k = (k + w_k) Δ with w_k = frac(k (√5 − 1)/2), a Weyl sequence: still one sample per
    /// interval Δ and increasing in k, but its phases are equidistributed over any period
    /// (Weyl's theorem), so a time average is the cycle average whatever Δ is.
    Spread,
}

/// `[histograms]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistogramSpec {
    /// Height of a slice, d (default 1).
    pub slice_width: Option<f64>,
    /// Velocities from −max to +max, (g d)^{1/2} (default 10).
    pub velocity_max: Option<f64>,
    /// Number of velocity bins (default 100).
    pub bins: Option<usize>,
}

/// `[nmr]`: virtual PFG NMR over consecutive windows of length Δt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmrSpec {
    /// Observation interval Δt, ms (default 1.38, the study's).
    pub interval_ms: Option<f64>,
    /// Largest wavenumber q, rad per d (default 20).
    pub q_max: Option<f64>,
    /// Number of q values from 0 to `q_max` (default 41, at least 2).
    pub q_points: Option<usize>,
    /// Height of a start slice, d (default 0.5).
    pub slice_width: Option<f64>,
}

/// An invalid spec: which field, what is wrong and what is valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    /// The text is no valid spec (TOML syntax, type or unknown field).
    #[error("cannot read the simulation spec: {0}")]
    Parse(String),
    /// A value out of range.
    #[error("{field} = {value} is invalid: must be {valid}")]
    Invalid {
        /// Field, with its table (`floor.restitution`).
        field: &'static str,
        /// The value given.
        value: String,
        /// What is valid.
        valid: String,
    },
    /// A required field is absent.
    #[error("{field} is missing: {hint}")]
    Missing {
        /// Field.
        field: &'static str,
        /// What to give.
        hint: &'static str,
    },
    /// A field that this mode does not use.
    #[error("{field} is not used {context}: remove it")]
    Unused {
        /// Field.
        field: &'static str,
        /// The mode or setting that does not use it.
        context: &'static str,
    },
    /// Two fields that exclude each other.
    #[error("{first} and {second} exclude each other: give one of them")]
    Conflict {
        /// One field.
        first: &'static str,
        /// The other.
        second: &'static str,
    },
    /// The grains cannot be placed without overlap.
    #[error("{particles} grains do not fit: {reason}")]
    DoNotFit {
        /// N.
        particles: usize,
        /// Why.
        reason: String,
    },
}

/// The side walls of the vibrated bed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Side {
    /// A tube of inner diameter `diameter` (d); centres within (diameter − 1)/2.
    Tube {
        /// Inner diameter D, d.
        diameter: f64,
        /// Side-wall restitution ε_sw.
        restitution: f64,
    },
    /// A square box of side `width` (d) with periodic sides.
    Periodic {
        /// Box width W, d.
        width: f64,
    },
}

/// A lid in internal units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LidConfig {
    /// Lid height above the floor's mean surface, d.
    pub height: f64,
    /// Restitution.
    pub restitution: f64,
}

/// The geometry in internal units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Geometry {
    /// Vibrated bed under gravity.
    Bed {
        /// Side walls.
        side: Side,
        /// Floor waveform (A in d, ω in rad per (d/g)^{1/2}).
        waveform: Waveform,
        /// Floor restitution ε_w.
        floor_restitution: f64,
        /// Optional lid.
        lid: Option<LidConfig>,
        /// Cross-section used for n(z) and q0*, d².
        density_area: f64,
        /// The diameter behind `density_area` (tube only), d.
        density_diameter: Option<f64>,
    },
    /// Gravity-free periodic cube.
    Cube {
        /// Edge length L, d.
        width: f64,
    },
}

/// Conversions of the internal units to SI (vibrated bed only).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SiUnits {
    /// Grain diameter d, mm.
    pub length_mm: f64,
    /// Grain mass m, mg (if given).
    pub mass_mg: Option<f64>,
    /// Time unit (d/g)^{1/2}, s.
    pub time_s: f64,
    /// Velocity unit (g d)^{1/2}, m/s.
    pub velocity_m_s: f64,
    /// g, m/s².
    pub gravity_m_s2: f64,
}

/// Sampling, run length and options, in internal units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunConfig {
    /// Time before measuring.
    pub warmup: f64,
    /// Measured time.
    pub duration: f64,
    /// Sampling interval.
    pub sample_interval: f64,
    /// Profile bin width, d.
    pub bin_width: f64,
    /// Seed.
    pub seed: u64,
    /// TC time (`None`: rule off).
    pub collapse_time: Option<f64>,
    /// Blocks for error bars.
    pub blocks: usize,
    /// Initial temperature (m g d, or the cube's scale).
    pub initial_temperature: f64,
    /// Overlap checks on.
    pub check_overlaps: bool,
    /// Phase bins of the phase-resolved profiles.
    pub phase_bins: usize,
    /// When samples are taken.
    pub sampling: Sampling,
}

impl RunConfig {
    /// The time of sample k (k = 0, 1, …), by [`RunConfig::sampling`].
    pub fn sample_time(&self, k: u64) -> f64 {
        let offset = match self.sampling {
            Sampling::Regular => 0.0,
            Sampling::Spread => (k as f64 * GOLDEN).fract(),
        };
        (k as f64 + offset) * self.sample_interval
    }
}

/// Velocity-histogram settings, internal units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HistogramConfig {
    /// Slice height, d.
    pub slice_width: f64,
    /// Velocity range ±max.
    pub velocity_max: f64,
    /// Bins.
    pub bins: usize,
}

/// Virtual-NMR settings, internal units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NmrConfig {
    /// Window Δt.
    pub interval: f64,
    /// Largest q, rad per d.
    pub q_max: f64,
    /// Number of q values.
    pub q_points: usize,
    /// Start-slice height, d.
    pub slice_width: f64,
}

/// A validated spec in internal units (see the module doc for the units).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Config {
    /// N.
    pub particles: usize,
    /// ε.
    pub restitution: f64,
    /// g in internal units: 1 (bed) or 0 (cube).
    pub gravity: f64,
    /// Geometry.
    pub geometry: Geometry,
    /// Run settings.
    pub run: RunConfig,
    /// Histogram settings (bed).
    pub histograms: HistogramConfig,
    /// NMR settings (bed, if asked for).
    pub nmr: Option<NmrConfig>,
    /// SI conversions (bed).
    pub units: Option<SiUnits>,
}

fn invalid(field: &'static str, value: impl std::fmt::Display, valid: &str) -> SpecError {
    SpecError::Invalid {
        field,
        value: value.to_string(),
        valid: valid.to_string(),
    }
}

/// A finite value > 0.
fn positive(field: &'static str, x: f64) -> Result<f64, SpecError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(invalid(field, x, "finite and > 0"))
    }
}

/// The narrowest height bin (or NMR and histogram slice), d: a finer bin holds no statistics
/// (a hundredth of a grain diameter), and at most [`crate::observe::MAX_HEIGHT_BINS`] of them
/// are kept (82 d of the narrowest).
pub const MIN_BIN_WIDTH: f64 = 0.01;

/// The widest height bin or slice, d.
pub const MAX_BIN_WIDTH: f64 = 100.0;

/// A height bin's or slice's width (`run.bin_width`, `histograms.slice_width`,
/// `nmr.slice_width`) in [[`MIN_BIN_WIDTH`], [`MAX_BIN_WIDTH`]].
fn bin_width(name: &'static str, x: f64) -> Result<f64, SpecError> {
    if (MIN_BIN_WIDTH..=MAX_BIN_WIDTH).contains(&x) {
        Ok(x)
    } else {
        Err(invalid(
            name,
            x,
            "in [0.01, 100] grain diameters (at most 8192 bins are kept, each in memory)",
        ))
    }
}

/// The grain diameters a bed spec takes, mm: from 1 µm to 1 m.
pub const GRAIN_DIAMETER_MM_RANGE: (f64, f64) = (1e-3, 1e3);

/// The floor frequencies a bed spec takes, Hz.
pub const FREQUENCY_HZ_RANGE: (f64, f64) = (1e-3, 1e5);

/// The floor accelerations Γ = Aω²/g a bed spec takes: vibrated-bed experiments reach a few tens;
/// far beyond, a grain thrown off the floor climbs ~Γ² d per cycle and a run's time and memory
/// grow without bound.
pub const GAMMA_RANGE: (f64, f64) = (1e-6, 100.0);

/// A value in [lo, hi] (`{x:e}` quotes the ends short and exact).
fn within(field: &'static str, x: f64, (lo, hi): (f64, f64)) -> Result<f64, SpecError> {
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(invalid(
            field,
            x,
            &format!("finite and in [{lo:e}, {hi:e}]"),
        ))
    }
}

/// A finite value ≥ 0.
fn non_negative(field: &'static str, x: f64) -> Result<f64, SpecError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(invalid(field, x, "finite and ≥ 0"))
    }
}

/// A restitution coefficient in (0, 1].
fn restitution(field: &'static str, x: f64) -> Result<f64, SpecError> {
    if x.is_finite() && x > 0.0 && x <= 1.0 {
        Ok(x)
    } else {
        Err(invalid(field, x, "in (0, 1]"))
    }
}

fn required<T>(field: &'static str, x: Option<T>, hint: &'static str) -> Result<T, SpecError> {
    x.ok_or(SpecError::Missing { field, hint })
}

fn unused<T>(field: &'static str, x: &Option<T>, context: &'static str) -> Result<(), SpecError> {
    match x {
        Some(_) => Err(SpecError::Unused { field, context }),
        None => Ok(()),
    }
}

impl SimSpec {
    /// Parses a TOML spec (no validation beyond types and field names).
    pub fn from_toml_str(text: &str) -> Result<SimSpec, SpecError> {
        toml::from_str(text).map_err(|e| SpecError::Parse(e.to_string()))
    }

    /// Checks every field and converts to internal units.
    pub fn validate(&self) -> Result<Config, SpecError> {
        if self.particles == 0 || self.particles > MAX_PARTICLES {
            return Err(invalid(
                "particles",
                self.particles,
                &format!("between 1 and {MAX_PARTICLES}"),
            ));
        }
        let eps = restitution("restitution", self.restitution)?;
        let config = match (&self.cube, &self.container, &self.floor) {
            (Some(cube), None, None) => self.validate_cube(cube, eps)?,
            (None, Some(container), Some(floor)) => self.validate_bed(container, floor, eps)?,
            (Some(_), Some(_), _) => {
                return Err(SpecError::Conflict {
                    first: "[cube]",
                    second: "[container]",
                });
            }
            (Some(_), None, Some(_)) => {
                return Err(SpecError::Unused {
                    field: "[floor]",
                    context: "in the gravity-free periodic cube",
                });
            }
            (None, None, _) => {
                return Err(SpecError::Missing {
                    field: "[container]",
                    hint: "give [container] and [floor] for a vibrated bed, or [cube]",
                });
            }
            (None, Some(_), None) => {
                return Err(SpecError::Missing {
                    field: "[floor]",
                    hint: "a vibrated bed needs a [floor] table",
                });
            }
        };
        crate::sim::placement_capacity(&config)?;
        Ok(config)
    }

    fn validate_cube(&self, cube: &CubeSpec, eps: f64) -> Result<Config, SpecError> {
        let context = "in the gravity-free periodic cube (units d = m = 1)";
        unused("grain_diameter_mm", &self.grain_diameter_mm, context)?;
        unused("grain_mass_mg", &self.grain_mass_mg, context)?;
        unused("gravity_m_s2", &self.gravity_m_s2, context)?;
        unused("[histograms]", &self.histograms, context)?;
        unused("[nmr]", &self.nmr, context)?;
        let n = self.particles as f64;
        let width = match (cube.width, cube.packing_fraction) {
            (Some(_), Some(_)) => {
                return Err(SpecError::Conflict {
                    first: "cube.width",
                    second: "cube.packing_fraction",
                });
            }
            (Some(w), None) => positive("cube.width", w)?,
            (None, Some(phi)) => {
                if !(phi.is_finite() && phi > 0.0 && phi <= MAX_INITIAL_PACKING) {
                    return Err(invalid(
                        "cube.packing_fraction",
                        phi,
                        &format!("in (0, {MAX_INITIAL_PACKING}]"),
                    ));
                }
                (n * PI / (6.0 * phi)).cbrt()
            }
            (None, None) => {
                return Err(SpecError::Missing {
                    field: "cube.width",
                    hint: "give cube.width (in d) or cube.packing_fraction",
                });
            }
        };
        if width < 3.0 {
            return Err(invalid("cube.width", width, "at least 3 d (minimum image)"));
        }
        let run = self.run_cube()?;
        Ok(Config {
            particles: self.particles,
            restitution: eps,
            gravity: 0.0,
            geometry: Geometry::Cube { width },
            run,
            histograms: HistogramConfig {
                slice_width: 1.0,
                velocity_max: 10.0,
                bins: 100,
            },
            nmr: None,
            units: None,
        })
    }

    fn run_cube(&self) -> Result<RunConfig, SpecError> {
        let r = &self.run;
        let context = "in the cube (its times carry no _s suffix)";
        unused("run.warmup_s", &r.warmup_s, context)?;
        unused("run.duration_s", &r.duration_s, context)?;
        unused("run.sample_interval_s", &r.sample_interval_s, context)?;
        unused("run.tc_s", &r.tc_s, context)?;
        let warmup = non_negative("run.warmup", r.warmup.unwrap_or(0.0))?;
        let duration = positive(
            "run.duration",
            required(
                "run.duration",
                r.duration,
                "the measured time in time units",
            )?,
        )?;
        let sample_interval = positive("run.sample_interval", r.sample_interval.unwrap_or(0.1))?;
        let tc = non_negative("run.tc", r.tc.unwrap_or(0.0))?;
        self.run_common(
            warmup,
            duration,
            (sample_interval, "run.sample_interval"),
            tc,
            Sampling::Regular,
        )
    }

    /// Settings shared by both modes; `sample` is the interval and its field name.
    fn run_common(
        &self,
        warmup: f64,
        duration: f64,
        sample: (f64, &'static str),
        tc: f64,
        default_sampling: Sampling,
    ) -> Result<RunConfig, SpecError> {
        let (sample_interval, sample_field) = sample;
        let r = &self.run;
        let phase_bins = r.phase_bins.unwrap_or(DEFAULT_PHASE_BINS);
        if !(1..=MAX_PHASE_BINS).contains(&phase_bins) {
            return Err(invalid(
                "run.phase_bins",
                phase_bins,
                "between 1 and 1000 (bins of the floor's period)",
            ));
        }
        let blocks = r.blocks.unwrap_or(10);
        if !(2..=100_000).contains(&blocks) {
            return Err(invalid("run.blocks", blocks, "between 2 and 100000"));
        }
        if duration / (blocks as f64) < sample_interval {
            return Err(invalid(
                "run.blocks",
                blocks,
                "at most duration / sample interval (every block needs a sample)",
            ));
        }
        if (warmup + duration) / sample_interval > MAX_SAMPLES {
            return Err(invalid(
                sample_field,
                sample_interval,
                "at least 1e-7 of warm-up plus duration (the time series keeps every sample)",
            ));
        }
        Ok(RunConfig {
            warmup,
            duration,
            sample_interval,
            bin_width: bin_width("run.bin_width", r.bin_width.unwrap_or(0.25))?,
            seed: r.seed.unwrap_or(1),
            collapse_time: (tc > 0.0).then_some(tc),
            blocks,
            initial_temperature: positive(
                "run.initial_temperature",
                r.initial_temperature.unwrap_or(1.0),
            )?,
            check_overlaps: r.check_overlaps.unwrap_or(false),
            phase_bins,
            sampling: r.sampling.unwrap_or(default_sampling),
        })
    }

    fn validate_bed(
        &self,
        container: &ContainerSpec,
        floor: &FloorSpec,
        eps: f64,
    ) -> Result<Config, SpecError> {
        let d_mm = within(
            "grain_diameter_mm",
            required(
                "grain_diameter_mm",
                self.grain_diameter_mm,
                "the grain diameter in mm",
            )?,
            GRAIN_DIAMETER_MM_RANGE,
        )?;
        let mass_mg = self
            .grain_mass_mg
            .map(|m| positive("grain_mass_mg", m))
            .transpose()?;
        let g_si = positive(
            "gravity_m_s2",
            self.gravity_m_s2.unwrap_or(DEFAULT_GRAVITY_M_S2),
        )?;
        let time_s = (d_mm * 1e-3 / g_si).sqrt();
        let units = SiUnits {
            length_mm: d_mm,
            mass_mg,
            time_s,
            velocity_m_s: (g_si * d_mm * 1e-3).sqrt(),
            gravity_m_s2: g_si,
        };
        let waveform = floor_waveform(floor, &units)?;
        let floor_restitution = restitution("floor.restitution", floor.restitution)?;
        let (side, density_area, density_diameter, lid_default) = side_walls(container, d_mm)?;
        let lid = lid(container, d_mm, lid_default, waveform.amplitude())?;
        let run = self.run_bed(&units)?;
        let (histograms, nmr) = self.observers(&units)?;
        Ok(Config {
            particles: self.particles,
            restitution: eps,
            gravity: 1.0,
            geometry: Geometry::Bed {
                side,
                waveform,
                floor_restitution,
                lid,
                density_area,
                density_diameter,
            },
            run,
            histograms,
            nmr,
            units: Some(units),
        })
    }

    fn run_bed(&self, units: &SiUnits) -> Result<RunConfig, SpecError> {
        let r = &self.run;
        let context = "in the vibrated bed (its times are in seconds: add _s)";
        unused("run.warmup", &r.warmup, context)?;
        unused("run.duration", &r.duration, context)?;
        unused("run.sample_interval", &r.sample_interval, context)?;
        unused("run.tc", &r.tc, context)?;
        let warmup = non_negative("run.warmup_s", r.warmup_s.unwrap_or(0.0))?;
        let duration = positive(
            "run.duration_s",
            required("run.duration_s", r.duration_s, "the measured time in s")?,
        )?;
        let sample = positive("run.sample_interval_s", r.sample_interval_s.unwrap_or(1e-3))?;
        let tc = non_negative("run.tc_s", r.tc_s.unwrap_or(DEFAULT_TC_S))?;
        let t = units.time_s;
        self.run_common(
            warmup / t,
            duration / t,
            (sample / t, "run.sample_interval_s"),
            tc / t,
            Sampling::Spread,
        )
    }

    fn observers(
        &self,
        units: &SiUnits,
    ) -> Result<(HistogramConfig, Option<NmrConfig>), SpecError> {
        let h = self.histograms.clone().unwrap_or(HistogramSpec {
            slice_width: None,
            velocity_max: None,
            bins: None,
        });
        let bins = h.bins.unwrap_or(100);
        if !(1..=100_000).contains(&bins) {
            return Err(invalid("histograms.bins", bins, "between 1 and 100000"));
        }
        let histograms = HistogramConfig {
            slice_width: bin_width("histograms.slice_width", h.slice_width.unwrap_or(1.0))?,
            velocity_max: positive("histograms.velocity_max", h.velocity_max.unwrap_or(10.0))?,
            bins,
        };
        let nmr = match &self.nmr {
            None => None,
            Some(n) => {
                let q_points = n.q_points.unwrap_or(41);
                if !(2..=10_000).contains(&q_points) {
                    return Err(invalid("nmr.q_points", q_points, "between 2 and 10000"));
                }
                Some(NmrConfig {
                    interval: positive("nmr.interval_ms", n.interval_ms.unwrap_or(1.38))? * 1e-3
                        / units.time_s,
                    q_max: positive("nmr.q_max", n.q_max.unwrap_or(20.0))?,
                    q_points,
                    slice_width: bin_width("nmr.slice_width", n.slice_width.unwrap_or(0.5))?,
                })
            }
        };
        Ok((histograms, nmr))
    }
}

/// The floor waveform in internal units: ω* = 2π f (d/g)^{1/2} and A* = Γ/ω*² (from
/// Γ = A ω²/g, Huan et al., Phys. Rev. E 69, 041302 (2004), §I) or A* = A/d.
fn floor_waveform(floor: &FloorSpec, units: &SiUnits) -> Result<Waveform, SpecError> {
    if floor.waveform == WaveformKind::Static {
        let context = "with waveform \"static\"";
        unused("floor.frequency_hz", &floor.frequency_hz, context)?;
        unused("floor.gamma", &floor.gamma, context)?;
        unused("floor.amplitude_mm", &floor.amplitude_mm, context)?;
        return Ok(Waveform::Static);
    }
    let f = within(
        "floor.frequency_hz",
        required(
            "floor.frequency_hz",
            floor.frequency_hz,
            "the frequency in Hz",
        )?,
        FREQUENCY_HZ_RANGE,
    )?;
    let w = TAU * f * units.time_s;
    let amplitude = match (floor.gamma, floor.amplitude_mm) {
        (Some(_), Some(_)) => {
            return Err(SpecError::Conflict {
                first: "floor.gamma",
                second: "floor.amplitude_mm",
            });
        }
        (Some(gamma), None) => within("floor.gamma", gamma, GAMMA_RANGE)? / (w * w),
        (None, Some(a)) => positive("floor.amplitude_mm", a)? / units.length_mm,
        (None, None) => {
            return Err(SpecError::Missing {
                field: "floor.gamma",
                hint: "give floor.gamma (Γ = Aω²/g) or floor.amplitude_mm",
            });
        }
    };
    Ok(match floor.waveform {
        WaveformKind::Sine => Waveform::Sine {
            amplitude,
            angular_frequency: w,
        },
        WaveformKind::Sawtooth => Waveform::Sawtooth {
            amplitude,
            angular_frequency: w,
        },
        WaveformKind::Triangle | WaveformKind::Static => Waveform::Triangle {
            amplitude,
            angular_frequency: w,
        },
    })
}

/// Side walls, density cross-section π D²/4 (or W²), its diameter, and the default lid
/// restitution.
fn side_walls(c: &ContainerSpec, d_mm: f64) -> Result<(Side, f64, Option<f64>, f64), SpecError> {
    match (c.tube_diameter_mm, c.side_box) {
        (Some(_), Some(_)) => Err(SpecError::Conflict {
            first: "container.tube_diameter_mm",
            second: "container.box",
        }),
        (Some(dt), None) => {
            let context = "by a tube (it is for box = \"periodic\")";
            unused("container.width", &c.width, context)?;
            let diameter = positive("container.tube_diameter_mm", dt)? / d_mm;
            if diameter <= 1.0 {
                return Err(invalid(
                    "container.tube_diameter_mm",
                    dt,
                    "larger than the grain diameter",
                ));
            }
            let eps = restitution(
                "container.wall_restitution",
                required(
                    "container.wall_restitution",
                    c.wall_restitution,
                    "the tube wall's restitution in (0, 1]",
                )?,
            )?;
            let dd = c
                .density_diameter_mm
                .map(|x| positive("container.density_diameter_mm", x))
                .transpose()?
                .map_or(diameter, |x| x / d_mm);
            let side = Side::Tube {
                diameter,
                restitution: eps,
            };
            Ok((side, PI * dd * dd / 4.0, Some(dd), eps))
        }
        (None, Some(SideBox::Periodic)) => {
            let context = "by a periodic box";
            unused("container.wall_restitution", &c.wall_restitution, context)?;
            unused(
                "container.density_diameter_mm",
                &c.density_diameter_mm,
                context,
            )?;
            let width = positive(
                "container.width",
                required("container.width", c.width, "the box width in d")?,
            )?;
            if width < 3.0 {
                return Err(invalid("container.width", width, "at least 3 d"));
            }
            Ok((Side::Periodic { width }, width * width, None, 1.0))
        }
        (None, None) => Err(SpecError::Missing {
            field: "container.tube_diameter_mm",
            hint: "give container.tube_diameter_mm or container.box = \"periodic\" with width",
        }),
    }
}

/// The lid in internal units; it must clear the floor's highest position by more than a grain.
fn lid(
    c: &ContainerSpec,
    d_mm: f64,
    default_restitution: f64,
    amplitude: f64,
) -> Result<Option<LidConfig>, SpecError> {
    match c.lid_height_mm {
        None => {
            unused(
                "container.lid_restitution",
                &c.lid_restitution,
                "without a lid",
            )?;
            Ok(None)
        }
        Some(h) => {
            let height = positive("container.lid_height_mm", h)? / d_mm;
            if height <= amplitude + 1.0 {
                return Err(invalid(
                    "container.lid_height_mm",
                    h,
                    "above the floor's highest position by more than one grain diameter",
                ));
            }
            let restitution = restitution(
                "container.lid_restitution",
                c.lid_restitution.unwrap_or(default_restitution),
            )?;
            Ok(Some(LidConfig {
                height,
                restitution,
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = r#"
particles = 60
grain_diameter_mm = 1.84
grain_mass_mg = 4.98
restitution = 0.87
[container]
tube_diameter_mm = 9.0
wall_restitution = 0.9
[floor]
waveform = "sine"
frequency_hz = 50.0
gamma = 15.0
restitution = 0.9
[run]
warmup_s = 5.0
duration_s = 60.0
bin_width = 0.27
seed = 1
"#;

    #[test]
    fn study_spec_converts_to_internal_units() {
        let c = SimSpec::from_toml_str(STUDY).unwrap().validate().unwrap();
        let Geometry::Bed { waveform, side, .. } = c.geometry else {
            panic!("not a bed")
        };
        // ω* = 2π 50 (1.84e-3/9.80665)^{1/2} = 4.30327, A* = 15/ω*² = 0.81002
        let Waveform::Sine {
            amplitude,
            angular_frequency,
        } = waveform
        else {
            panic!("not a sine")
        };
        assert!((angular_frequency - 4.30327).abs() < 1e-4);
        assert!((amplitude - 0.81002).abs() < 1e-4);
        assert_eq!(
            side,
            Side::Tube {
                diameter: 9.0 / 1.84,
                restitution: 0.9
            }
        );
        assert!((c.run.duration - 60.0 / (1.84e-3f64 / 9.80665).sqrt()).abs() < 1e-9);
        assert_eq!(
            c.run.collapse_time,
            Some(2.5e-6 / (1.84e-3f64 / 9.80665).sqrt())
        );
    }

    fn error_of(text: &str) -> SpecError {
        match SimSpec::from_toml_str(text).and_then(|s| s.validate()) {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e,
        }
    }

    #[test]
    fn errors_name_the_field_and_the_valid_range() {
        let e = error_of(&STUDY.replace("restitution = 0.87", "restitution = 1.5"));
        assert_eq!(
            e.to_string(),
            "restitution = 1.5 is invalid: must be in (0, 1]"
        );
        let e = error_of(&STUDY.replace("wall_restitution = 0.9", "wall_restitution = 0"));
        assert!(
            e.to_string()
                .starts_with("container.wall_restitution = 0 is invalid")
        );
        let e = error_of(&STUDY.replace("gamma = 15.0", "gamma = 15.0\namplitude_mm = 1.0"));
        assert!(matches!(e, SpecError::Conflict { .. }), "{e}");
        let e = error_of(&STUDY.replace("seed = 1", "seed = 1\ncolour = 3"));
        assert!(matches!(e, SpecError::Parse(_)) && e.to_string().contains("colour"));
        let e = error_of(&STUDY.replace("\"sine\"", "\"square\""));
        assert!(e.to_string().contains("sine"), "{e}");
        let e = error_of(&STUDY.replace("duration_s = 60.0", "duration = 60.0"));
        assert!(
            matches!(
                e,
                SpecError::Unused {
                    field: "run.duration",
                    ..
                }
            ),
            "{e}"
        );
        let e = error_of(&STUDY.replace("tube_diameter_mm = 9.0", "tube_diameter_mm = 1.0"));
        assert!(
            e.to_string().contains("larger than the grain diameter"),
            "{e}"
        );
        let e = error_of(&STUDY.replace("particles = 60", "particles = 0"));
        assert!(e.to_string().starts_with("particles = 0"), "{e}");
        let e = error_of(&STUDY.replace("frequency_hz = 50.0", "frequency_hz = nan"));
        assert!(e.to_string().contains("finite"), "{e}");
    }

    #[test]
    fn cube_spec_and_its_errors() {
        let text = "particles = 1000\nrestitution = 1.0\n[cube]\npacking_fraction = 0.3\n[run]\nduration = 10.0\n";
        let c = SimSpec::from_toml_str(text).unwrap().validate().unwrap();
        let Geometry::Cube { width } = c.geometry else {
            panic!("not a cube")
        };
        assert!((1000.0 * PI / 6.0 / width.powi(3) - 0.3).abs() < 1e-12);
        assert_eq!(c.gravity, 0.0);
        let e = error_of(&text.replace("0.3", "0.6"));
        assert!(e.to_string().contains("(0, 0.5]"), "{e}");
        let e = error_of(&format!("grain_diameter_mm = 1.0\n{text}"));
        assert!(matches!(e, SpecError::Unused { .. }), "{e}");
        let e = error_of(&text.replace("particles = 1000", "particles = 5"));
        assert!(e.to_string().contains("at least 3 d"), "{e}");
    }

    fn schedule(interval: f64, sampling: Sampling) -> RunConfig {
        RunConfig {
            warmup: 0.0,
            duration: 1.0,
            sample_interval: interval,
            bin_width: 0.25,
            seed: 1,
            collapse_time: None,
            blocks: 10,
            initial_temperature: 1.0,
            check_overlaps: false,
            phase_bins: DEFAULT_PHASE_BINS,
            sampling,
        }
    }

    /// The time average over the samples of a phase-locked quantity f(φ) (a narrow peak inside
    /// the first twentieth of the period, where a sampling interval of T/20 lands every time).
    fn sampled_average(run: &RunConfig, period: f64, samples: u64) -> f64 {
        let f = |phase: f64| (-((phase - 0.01) / 0.01).powi(2)).exp();
        let sum: f64 = (0..samples)
            .map(|k| f((run.sample_time(k) / period).rem_euclid(1.0)))
            .sum();
        sum / samples as f64
    }

    /// Issue 29: samples taken every T/20 (1 ms at 50 Hz) see 20 phases only, so a time
    /// average of a phase-locked quantity depends on where they land; spread samples see the
    /// cycle average whatever the interval.
    #[test]
    fn spread_sampling_averages_over_the_cycle_whatever_the_interval() {
        let period = 20.0;
        // the cycle average of f: ∫ exp(-((φ - 0.01)/0.01)²) dφ over [0, 1)
        let exact = 0.01 * std::f64::consts::PI.sqrt() * 0.5 * (1.0 + libm_erf(1.0));
        let locked = sampled_average(&schedule(1.0, Sampling::Regular), period, 200_000);
        // every locked sample lands at phase 0 (f = e^-1) or where f vanishes: 12.6 % high
        assert!((locked / exact - 1.0).abs() > 0.1, "{locked} vs {exact}");
        for interval in [1.0, 0.7, 2.5, period / 3.0] {
            let spread = sampled_average(&schedule(interval, Sampling::Spread), period, 200_000);
            assert!(
                (spread / exact - 1.0).abs() < 5e-3,
                "interval {interval}: {spread} vs {exact}"
            );
        }
        // one sample per interval, in order
        let run = schedule(1.0, Sampling::Spread);
        for k in 0..10_000 {
            let (a, b) = (run.sample_time(k), run.sample_time(k + 1));
            assert!(a >= k as f64 && a < (k + 1) as f64 && b > a, "{k}: {a} {b}");
        }
    }

    /// erf by its continued-fraction-free series (enough for x = 1 to 1e-15).
    fn libm_erf(x: f64) -> f64 {
        let mut term = x;
        let mut sum = x;
        for n in 1..60 {
            term *= -x * x / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        2.0 / std::f64::consts::PI.sqrt() * sum
    }
}
