//! One simulated bed as `granhydro report` reads it: the simulation file (the truth: N, ε, the
//! floor's waveform), the cached outputs of `granhydro simulate` (`summary.json`,
//! `profile.csv`, `velocities.csv`, `nmr_z.csv`), and the rule that picks the heights a
//! hydrodynamic fit may take.
//!
//! # Which heights a fit takes
//!
//! The hydrodynamic model is a continuum above a boundary that supplies heat; the simulated
//! bed is neither of those everywhere. A bin enters the fit when
//!
//! 1. its lower edge lies above the floor's reach: z − w/2 ≥ A* + 1/2 (heights are grain
//!    centres above the floor's mean surface, the floor rises to A* = Γ/ω*², and a grain touching
//!    it has its centre half a diameter higher). Below, the time average mixes grains in
//!    contact with the moving floor with the fluid above it, which the model's boundary
//!    condition at z0 does not describe;
//! 2. the local Knudsen number Kn = λ*/H_p (`granhydro_experiment::mfp::knudsen_number`: the
//!    mean free path of Huan et al. 2004 eq. (B1) over the pressure scale height, the pressure
//!    p* being the simulated column mass above the bin centre) stays at or below the bound
//!    `knudsen_max` in this bin and every bin below it down to the floor's reach: the bins
//!    from the bottom up to the first that is too rarefied. Above it grains fly ballistically
//!    over many scale heights, the hydrodynamic closure's gradient expansion fails, and the top
//!    is hot (the temperature rises with height instead of settling), which no closure of the
//!    registry models;
//! 3. its error bars are positive (every block saw grains there).
//!
//! The contact packing fraction of eq. (B1) is the study's φ0 = 0.60.

use crate::CompareError;
use granhydro_experiment::mfp::knudsen_number;
use granhydro_experiment::table::{Table, read_text};
use granhydro_integrator::{FloorCondition, SideWall, SineFloor, Sinks, SmallAmplitudeFloor};
use granhydro_sim::spec::{Config, Geometry, Side, SimSpec};
use granhydro_sim::walls::Waveform;
use std::path::Path;

/// The contact packing fraction φ0 of the mean free path (Huan et al. 2004, Appendix B).
pub const PACKING_FRACTION: f64 = 0.60;

/// One height bin of a simulated profile (hydrodynamic units: d, per d³, m g d).
#[derive(Clone, Debug, PartialEq)]
pub struct Bin {
    /// Bin centre, d.
    pub z: f64,
    /// Number density, per d³.
    pub n: f64,
    /// T_z = m⟨v_z²⟩.
    pub t_z: f64,
    /// T_x = m⟨v_x² + v_y²⟩/2.
    pub t_x: f64,
    /// Block standard error of n.
    pub n_err: f64,
    /// Block standard error of T = T_z/3 + 2T_x/3.
    pub t_err: f64,
    /// Block standard error of T_z.
    pub t_z_err: f64,
    /// Block standard error of T_x.
    pub t_x_err: f64,
    /// Column mass above the bin centre, grains per d² (the pressure p* of eq. (5)).
    pub column_mass: f64,
    /// Local Knudsen number (`None` where eq. (B1) is undefined: n* at or above n0*).
    pub knudsen: Option<f64>,
    /// The thermal T_z,th (the variance of v_z about its phase-locked mean over the floor's
    /// cycle, `granhydro_sim::PhaseProfiles`) with its block error, and the block error of
    /// T_th = T_z,th/3 + 2T_x/3; `None` in outputs made before the phase-resolved profiles.
    pub thermal: Option<Thermal>,
}

/// The thermal temperatures of a bin (m g d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thermal {
    /// T_z,th and its block error.
    pub t_z: f64,
    pub t_z_err: f64,
    /// The block error of T_th.
    pub t_err: f64,
}

/// Which temperature the comparison takes from the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Observable {
    /// T = T_z/3 + 2T_x/3 with the all-phase T_z = m⟨v_z²⟩ at a fixed height: the phase-locked
    /// motion of the bed (its compression wave, its rigid oscillation) included.
    AllPhase,
    /// T_th = T_z,th/3 + 2T_x/3: the phase-locked motion removed, the temperature the steady
    /// theory describes.
    Thermal,
}

impl Bin {
    /// T = T_z/3 + 2T_x/3 (Huan et al. 2004 §IV.B).
    pub fn temperature(&self) -> f64 {
        self.t_z / 3.0 + 2.0 * self.t_x / 3.0
    }
}

/// What `summary.json` says about the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorState {
    /// q0* = (P − floor loss)/area, the heat input into the grains, in m (g/d)^{3/2}.
    pub heat_input: f64,
    /// P, the floor's power input, m g^{3/2} d^{1/2}.
    pub power_input: f64,
    /// Impulse-weighted mean floor velocity at impact ⟨V⟩_Δp, (g d)^{1/2}.
    pub impact_velocity: f64,
    /// Relative error of the impulse balance (impulse rate against N m g).
    pub impulse_balance_error: f64,
    /// Relative error of the power balance (input against dissipation).
    pub energy_balance_error: f64,
    /// Averaged time, (d/g)^{1/2}.
    pub measured_time: f64,
}

/// A simulated bed: its truth and its measured profile.
#[derive(Clone, Debug)]
pub struct SimBed {
    /// The bed's name (its file stem).
    pub name: String,
    /// N.
    pub particles: usize,
    /// Grain–grain restitution ε.
    pub restitution: f64,
    /// Floor amplitude A*, d.
    pub amplitude: f64,
    /// ω* = ω (d/g)^{1/2}.
    pub omega: f64,
    /// Cross-section of n(z) and q0*, d².
    pub area: f64,
    /// d in mm.
    pub grain_diameter_mm: f64,
    /// The floor's restitution ε_w.
    pub floor_restitution: f64,
    /// The tube's side wall (`None` for a periodic box): D in d and ε_sw.
    pub tube: Option<SideWall>,
    /// Bin width, d.
    pub bin_width: f64,
    /// NMR observation interval Δt, ms (when the file has an `[nmr]` table).
    pub nmr_interval_ms: Option<f64>,
    /// Height of an NMR start slice, d.
    pub nmr_slice: Option<f64>,
    /// The floor's state.
    pub floor: FloorState,
    /// The profile, bottom to top.
    pub bins: Vec<Bin>,
}

fn input(what: &Path, e: impl std::fmt::Display) -> CompareError {
    CompareError::Input(format!("{}: {e}", what.display()))
}

/// The simulation file's validated configuration.
pub fn read_config(path: &Path) -> Result<Config, CompareError> {
    let text = granhydro_experiment::table::read_settings(path).map_err(|e| input(path, e))?;
    let spec = SimSpec::from_toml_str(&text).map_err(|e| input(path, e))?;
    spec.validate().map_err(|e| input(path, e))
}

impl SimBed {
    /// Reads the bed `name`: simulation file `spec`, outputs in `dir`.
    pub fn read(name: &str, spec: &Path, dir: &Path) -> Result<SimBed, CompareError> {
        let config = read_config(spec)?;
        let Geometry::Bed {
            waveform:
                Waveform::Sine {
                    amplitude,
                    angular_frequency,
                },
            density_area,
            floor_restitution,
            side,
            ..
        } = config.geometry
        else {
            return Err(input(
                spec,
                "the report compares vibrated beds on a sine floor: give [container] and a \
                 [floor] with waveform = \"sine\"",
            ));
        };
        let units = config
            .units
            .ok_or_else(|| input(spec, "a bed has SI units"))?;
        let bins = read_profile(&dir.join("profile.csv"))?;
        let tube = match side {
            Side::Tube {
                diameter,
                restitution,
            } => Some(SideWall::new(diameter, restitution).map_err(|e| input(spec, e))?),
            Side::Periodic { .. } => None,
        };
        Ok(SimBed {
            name: name.to_owned(),
            particles: config.particles,
            restitution: config.restitution,
            amplitude,
            omega: angular_frequency,
            area: density_area,
            grain_diameter_mm: units.length_mm,
            floor_restitution,
            tube,
            bin_width: config.run.bin_width,
            nmr_interval_ms: config.nmr.map(|n| n.interval * units.time_s * 1e3),
            nmr_slice: config.nmr.map(|n| n.slice_width),
            floor: read_floor(&dir.join("summary.json"))?,
            bins,
        })
    }

    /// The energy sinks of the bed in the model `sink` ([`crate::fit::SinkChoice`]): none, or
    /// its tube's side wall (an error for a bed in a periodic box, which has no wall).
    pub fn sinks(&self, sink: crate::fit::SinkChoice) -> Result<Sinks, String> {
        match (sink, self.tube) {
            (crate::fit::SinkChoice::None, _) => Ok(Sinks::none()),
            (crate::fit::SinkChoice::SideWall, Some(wall)) => Ok(Sinks::new(vec![Box::new(wall)])),
            (crate::fit::SinkChoice::SideWall, None) => Err(format!(
                "bed `{}` has periodic sides: there is no side wall to take energy",
                self.name
            )),
        }
    }

    /// n_A* = N/area, grains per d².
    pub fn area_density(&self) -> f64 {
        self.particles as f64 / self.area
    }

    /// Γ = A* ω*².
    pub fn gamma(&self) -> f64 {
        self.amplitude * self.omega * self.omega
    }

    /// The peak floor velocity v0 = A ω = Γ g/ω, (g d)^{1/2}.
    pub fn peak_floor_velocity(&self) -> f64 {
        self.amplitude * self.omega
    }

    /// The bed's floor as the model layer's floor condition `kind` (its V = Aω and ε_w);
    /// `None` for the simulated heat input, which no condition predicts.
    pub fn floor_model(
        &self,
        kind: crate::fit::FloorCondition,
    ) -> Result<Option<Box<dyn FloorCondition>>, String> {
        let (v, e) = (self.peak_floor_velocity(), self.floor_restitution);
        let floor: Box<dyn FloorCondition> = match kind {
            crate::fit::FloorCondition::Simulated => return Ok(None),
            crate::fit::FloorCondition::Kinetic => {
                Box::new(SineFloor::new(v, e).map_err(|e| e.to_string())?)
            }
            crate::fit::FloorCondition::SmallAmplitude => {
                Box::new(SmallAmplitudeFloor::new(v, e).map_err(|e| e.to_string())?)
            }
        };
        Ok(Some(floor))
    }

    /// The heat input of floor condition `kind` (`Kinetic` or `SmallAmplitude`,
    /// [`Self::floor_model`]) from the bed's vertical state in the bin at the floor's mean
    /// surface (grain centres at z = 1/2): contact density n_c = p/T_z by the contact theorem
    /// (p the column mass above the bin centre) and T_z, with the all-phase or the thermal T_z
    /// (`observable`); (the bin, q0*), or why there is none: no such bin, no thermal data, or
    /// the simulated input (which no condition predicts).
    pub fn floor_condition(
        &self,
        observable: Observable,
        kind: crate::fit::FloorCondition,
    ) -> Result<(&Bin, f64), String> {
        let b = self
            .bin_near(0.5)
            .ok_or("no bin at the floor's mean surface")?;
        let t_z = match observable {
            Observable::AllPhase => b.t_z,
            Observable::Thermal => b.thermal.ok_or("no thermal temperature")?.t_z,
        };
        let floor = self
            .floor_model(kind)?
            .ok_or("the simulated heat input is no floor condition")?;
        Ok((b, floor.heat_input(b.column_mass / t_z, t_z)))
    }

    /// The bin whose centre is nearest z, if it lies within a bin width of it.
    pub fn bin_near(&self, z: f64) -> Option<&Bin> {
        self.bins
            .iter()
            .min_by(|x, y| (x.z - z).abs().total_cmp(&(y.z - z).abs()))
            .filter(|b| (b.z - z).abs() <= self.bin_width)
    }

    /// The lowest height a fit takes: the floor's reach for grain centres, A* + 1/2.
    pub fn floor_reach(&self) -> f64 {
        self.amplitude + 0.5
    }

    /// Indices of the bins a fit takes (the module's rule), bottom to top.
    pub fn fitted_bins(&self, knudsen_max: f64) -> Vec<usize> {
        self.bins_between(0.0, knudsen_max)
    }

    /// The module's rule with the lower cut raised by `margin` d above the floor's reach (the
    /// report's test of how the fit depends on the rule).
    pub fn bins_between(&self, margin: f64, knudsen_max: f64) -> Vec<usize> {
        let reach = self.floor_reach() + margin;
        let mut out = Vec::new();
        for (i, b) in self.bins.iter().enumerate() {
            if b.z - 0.5 * self.bin_width < reach {
                continue;
            }
            if b.knudsen.is_some_and(|k| k > knudsen_max) {
                break;
            }
            if b.n_err > 0.0 && b.t_err > 0.0 {
                out.push(i);
            }
        }
        out
    }

    /// The bed as the comparison sees it with `observable`: for [`Observable::Thermal`] every
    /// bin's T_z and its errors replaced by the thermal ones (T_x is unchanged: the bed has no
    /// horizontal mean flow), or `None` where a bin has no thermal temperature.
    pub fn observed(&self, observable: Observable) -> Option<SimBed> {
        let mut bed = self.clone();
        if observable == Observable::Thermal {
            for b in &mut bed.bins {
                let th = b.thermal?;
                b.t_z = th.t_z;
                b.t_z_err = th.t_z_err;
                b.t_err = th.t_err;
            }
        }
        Some(bed)
    }

    /// The fitted bins as a data file in the format `granhydro fit` reads.
    pub fn fit_csv(&self, bins: &[usize]) -> String {
        let mut out = String::from("z,n,T_z,T_x,n_err,T_err,T_z_err,T_x_err\n");
        for &i in bins {
            let b = &self.bins[i];
            out.push_str(&format!(
                "{:.6},{:.8e},{:.8e},{:.8e},{:.3e},{:.3e},{:.3e},{:.3e}\n",
                b.z, b.n, b.t_z, b.t_x, b.n_err, b.t_err, b.t_z_err, b.t_x_err
            ));
        }
        out
    }
}

/// The profile of `profile.csv`, with the column mass above each bin centre (the sum of n w
/// over the bins above plus half the bin's own) and the local Knudsen number.
fn read_profile(path: &Path) -> Result<Vec<Bin>, CompareError> {
    let (text, file) = read_text(path).map_err(|e| CompareError::Input(e.to_string()))?;
    let names = [
        "z", "n", "T_z", "T_x", "n_err", "T_err", "T_z_err", "T_x_err",
    ];
    let t = Table::parse(&text, &file, &names, &THERMAL_COLUMNS)
        .map_err(|e| CompareError::Input(e.to_string()))?;
    let mut bins: Vec<Bin> = (0..t.rows())
        .map(|r| Bin {
            z: t.get(r, "z"),
            n: t.get(r, "n"),
            t_z: t.get(r, "T_z"),
            t_x: t.get(r, "T_x"),
            n_err: t.get(r, "n_err"),
            t_err: t.get(r, "T_err"),
            t_z_err: t.get(r, "T_z_err"),
            t_x_err: t.get(r, "T_x_err"),
            column_mass: 0.0,
            knudsen: None,
            thermal: thermal_of(&t, r),
        })
        .collect();
    let increasing = |w: &[Bin]| w[1].z.partial_cmp(&w[0].z) == Some(std::cmp::Ordering::Greater);
    if bins.len() < 2 || !bins.windows(2).all(increasing) {
        return Err(input(path, "needs at least two bins in increasing height"));
    }
    // bins without grains are not written, so the width is the smallest spacing
    let width = bins
        .windows(2)
        .map(|w| w[1].z - w[0].z)
        .fold(f64::INFINITY, f64::min);
    let mut above = 0.0;
    for b in bins.iter_mut().rev() {
        b.column_mass = above + 0.5 * b.n * width;
        above += b.n * width;
        b.knudsen = knudsen_number(b.n, b.column_mass, PACKING_FRACTION).ok();
    }
    Ok(bins)
}

/// The thermal columns of `profile.csv` (written by `simulate` on a vibrating floor).
const THERMAL_COLUMNS: [&str; 3] = ["T_z_th", "T_z_th_err", "T_th_err"];

/// Row `r`'s thermal temperatures, where the file has them.
fn thermal_of(t: &Table, r: usize) -> Option<Thermal> {
    THERMAL_COLUMNS.iter().all(|c| t.has(c)).then(|| Thermal {
        t_z: t.get(r, THERMAL_COLUMNS[0]),
        t_z_err: t.get(r, THERMAL_COLUMNS[1]),
        t_err: t.get(r, THERMAL_COLUMNS[2]),
    })
}

/// The floor's state from `summary.json`.
fn read_floor(path: &Path) -> Result<FloorState, CompareError> {
    read_summary(path).map(|s| s.1)
}

/// The area density n_A* = N/area (the weight N m g over the density area, in the model's
/// units) and the floor's state from the `summary.json` of a vibrated bed.
pub fn read_summary(path: &Path) -> Result<(f64, FloorState), CompareError> {
    let text = granhydro_experiment::table::read_input(path).map_err(|e| input(path, e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        input(
            path,
            format!("not the summary.json of `granhydro simulate` ({e})"),
        )
    })?;
    let get = |key: &str| {
        v["bed"][key]
            .as_f64()
            .or_else(|| v[key].as_f64())
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                input(
                    path,
                    format!("no finite `{key}` (a vibrated bed's summary)"),
                )
            })
    };
    let (weight, area) = (get("weight")?, get("area")?);
    if !(weight > 0.0 && area > 0.0) {
        return Err(input(
            path,
            "needs a positive weight and area (a vibrated bed)",
        ));
    }
    let floor = FloorState {
        heat_input: get("heat_input")?,
        power_input: get("power_input")?,
        impact_velocity: get("impact_velocity")?,
        impulse_balance_error: get("impulse_balance_error")?,
        energy_balance_error: get("energy_balance_error")?,
        measured_time: get("measured_time")?,
    };
    Ok((weight / area, floor))
}

/// One velocity distribution of `velocities.csv`: a height slice and its pdfs of v_z and v_x.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocitySlice {
    /// Slice centre, d.
    pub z: f64,
    /// Lower edge of the slice, d.
    pub z_low: f64,
    /// Velocity bin centres, (g d)^{1/2}.
    pub v: Vec<f64>,
    /// pdf of v_z and of v_x.
    pub pdf_z: Vec<f64>,
    pub pdf_x: Vec<f64>,
    /// Grain-samples in the slice.
    pub samples: f64,
}

/// The velocity distributions of `velocities.csv`, by slice.
pub fn read_velocities(path: &Path) -> Result<Vec<VelocitySlice>, CompareError> {
    let (text, file) = read_text(path).map_err(|e| CompareError::Input(e.to_string()))?;
    let names = ["z_low", "z_high", "v", "pdf_v_z", "pdf_v_x", "samples"];
    let t =
        Table::parse(&text, &file, &names, &[]).map_err(|e| CompareError::Input(e.to_string()))?;
    let mut out: Vec<VelocitySlice> = Vec::new();
    for r in 0..t.rows() {
        let z_low = t.get(r, names[0]);
        let z = 0.5 * (z_low + t.get(r, names[1]));
        if out.last().is_none_or(|s| s.z != z) {
            out.push(VelocitySlice {
                z,
                z_low,
                v: Vec::new(),
                pdf_z: Vec::new(),
                pdf_x: Vec::new(),
                samples: t.get(r, "samples"),
            });
        }
        if let Some(s) = out.last_mut() {
            s.v.push(t.get(r, names[2]));
            s.pdf_z.push(t.get(r, names[3]));
            s.pdf_x.push(t.get(r, names[4]));
        }
    }
    Ok(out)
}
