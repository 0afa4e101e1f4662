//! Derived quantities of a vibrated-bed experiment (docs/physics/model.md §3.2–§3.4; Huan et al. 2004 §IV.B, Appendix A).

use crate::{InvalidInput, STANDARD_GRAVITY, positive};
use serde::Serialize;
use std::f64::consts::PI;

/// The packing fraction of a bed at rest the study assumes, φ0 = 0.60 (loose random packing;
/// Huan et al. 2004, Appendix A; docs/physics/model.md §3.1).
pub const STUDY_PACKING_FRACTION: f64 = 0.60;

/// The number of layers at rest N_ℓ = (π/(6 φ0)) n_A* (the resting height over d; Huan et al.
/// 2004, Appendix A and Table II; docs/physics/model.md §3.2): n_A* grains per d² of base,
/// packing fraction φ0 of the bed at rest. Dimensionless.
pub fn layers(area_density: f64, packing_fraction: f64) -> f64 {
    PI / (6.0 * packing_fraction) * area_density
}

/// The area density n_A* [grains per d²] of N_ℓ layers at rest: the inverse of [`layers`].
pub fn area_density_of_layers(layers: f64, packing_fraction: f64) -> f64 {
    6.0 * packing_fraction / PI * layers
}

/// The fluidization number X = N_ℓ (1 − ε) (Huan et al. 2004, §I and Table II;
/// docs/physics/model.md §3.2): full fluidization needs X ≲ 1. Dimensionless.
pub fn fluidization_number(layers: f64, restitution: f64) -> f64 {
    layers * (1.0 - restitution)
}

/// The experiment, in laboratory units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Number of grains N.
    pub particles: f64,
    /// Grain diameter d, mm.
    pub grain_diameter_mm: f64,
    /// Grain mass m, mg.
    pub grain_mass_mg: f64,
    /// Effective tube diameter D, mm.
    pub tube_diameter_mm: f64,
    /// Vibration frequency ω/2π, Hz.
    pub frequency_hz: f64,
    /// Dimensionless peak acceleration Γ = ω² z_amp/g.
    pub gamma: f64,
    /// Restitution ε.
    pub restitution: f64,
    /// Packing fraction of the bed at rest φ0 (0.60, loose random packing, in the study).
    pub packing_fraction: f64,
}

/// What follows from an [`Experiment`] (and optionally a dimensionless heat input q0*).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Derived {
    /// n_A* = N d²/(π D²/4) (Huan et al. 2004, Appendix A).
    pub area_density: f64,
    /// N_ℓ = (π/(6 φ0)) n_A* (Huan et al. 2004, Appendix A).
    pub layers: f64,
    /// X = N_ℓ (1 - ε) (Huan et al. 2004, Table II).
    pub fluidization_number: f64,
    /// ω* = ω (d/g)^{1/2}.
    pub omega_star: f64,
    /// v0 = Γ g/ω, cm/s (peak base velocity).
    pub peak_base_velocity_cm_s: f64,
    /// P = (π D²/4) q_z with q_z = q0* m (g/d)^{3/2}, W (Huan et al. 2004 §IV.B).
    pub power_w: Option<f64>,
    /// ⟨v_i⟩ = P/(2 N m g), cm/s (momentum balance, Huan et al. 2004 §IV.B; docs/physics/model.md §3.4).
    pub impact_velocity_cm_s: Option<f64>,
    /// ⟨v_i⟩/v0.
    pub impact_velocity_ratio: Option<f64>,
}

impl Experiment {
    /// The derived quantities; `heat_input` is q0* (dimensionless).
    pub fn derive(&self, heat_input: Option<f64>) -> Result<Derived, InvalidInput> {
        let n = positive("particles N", self.particles)?;
        let d = positive("grain diameter d [mm]", self.grain_diameter_mm)? * 1e-3;
        let m = positive("grain mass m [mg]", self.grain_mass_mg)? * 1e-6;
        let tube = positive("tube diameter D [mm]", self.tube_diameter_mm)? * 1e-3;
        let f = positive("frequency [Hz]", self.frequency_hz)?;
        let gamma = positive("Γ", self.gamma)?;
        let e = self.restitution;
        if !(e > 0.0 && e <= 1.0) {
            return Err(InvalidInput {
                name: "restitution ε",
                value: e,
                expected: "in (0, 1]".into(),
            });
        }
        let phi0 = self.packing_fraction;
        if !(phi0 > 0.0 && phi0 < PI / (3.0 * 2f64.sqrt())) {
            return Err(InvalidInput {
                name: "packing fraction φ0",
                value: phi0,
                expected: "in (0, 0.7405) (below close packing)".into(),
            });
        }
        let g = STANDARD_GRAVITY;
        let area = PI * tube * tube / 4.0;
        let area_density = n * d * d / area;
        let n_layers = layers(area_density, phi0);
        let omega = 2.0 * PI * f;
        let v0 = gamma * g / omega;
        let (power, vi) = match heat_input {
            Some(q0) => {
                let q0 = positive("heat input q0*", q0)?;
                let q = q0 * m * (g / d).powf(1.5);
                let p = area * q;
                (Some(p), Some(p / (2.0 * n * m * g)))
            }
            None => (None, None),
        };
        Ok(Derived {
            area_density,
            layers: n_layers,
            fluidization_number: fluidization_number(n_layers, e),
            omega_star: omega * (d / g).sqrt(),
            peak_base_velocity_cm_s: v0 * 100.0,
            power_w: power,
            impact_velocity_cm_s: vi.map(|v| v * 100.0),
            impact_velocity_ratio: vi.map(|v| v / v0),
        })
    }
}
