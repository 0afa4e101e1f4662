//! Pair-correlation function at contact χ(φ) of hard spheres, with its derivative χ'(φ) = dχ/dφ.
//!
//! φ = (π/6) n* is the solid volume fraction (dimensionless). Every dense closure needs χ and
//! χ' (Garzó–Dufty through L = φ χ'/χ), so each model supplies both, plus the packing pole φ_pole
//! where χ diverges. One model per file, named after its paper; the enum below is the registry
//! and (de)serializes as the kebab-case name, e.g. `"carnahan-starling"`.

mod carnahan_starling;
mod lun_savage;
mod ma_ahmadi;
mod torquato;

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

pub use carnahan_starling::CarnahanStarling;
pub use lun_savage::LunSavage;
pub use ma_ahmadi::MaAhmadi;
pub use torquato::Torquato;

/// A pair-correlation model: χ(φ), χ'(φ) and the pole.
pub trait ContactValue {
    /// χ(φ), the radial distribution function at contact (dimensionless).
    fn chi(phi: f64) -> f64;
    /// χ'(φ) = dχ/dφ.
    fn dchi(phi: f64) -> f64;
    /// Solid fraction at which χ diverges.
    const POLE: f64;
}

/// The available pair-correlation models (default: Carnahan–Starling).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PairCorrelation {
    /// Carnahan & Starling, J. Chem. Phys. 51, 635 (1969). Used by Garzó–Dufty 1999.
    #[default]
    CarnahanStarling,
    /// Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986).
    MaAhmadi,
    /// Torquato, Phys. Rev. E 51, 3170 (1995).
    Torquato,
    /// Lun & Savage, Acta Mech. 63, 15 (1986), with φ_max = 0.64.
    LunSavage,
}

impl PairCorrelation {
    /// All models, in registry order.
    pub const ALL: [PairCorrelation; 4] = [
        PairCorrelation::CarnahanStarling,
        PairCorrelation::MaAhmadi,
        PairCorrelation::Torquato,
        PairCorrelation::LunSavage,
    ];

    /// Registry name (kebab-case), as used in TOML/JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PairCorrelation::CarnahanStarling => "carnahan-starling",
            PairCorrelation::MaAhmadi => "ma-ahmadi",
            PairCorrelation::Torquato => "torquato",
            PairCorrelation::LunSavage => "lun-savage",
        }
    }

    /// The paper the model comes from.
    pub fn citation(self) -> &'static str {
        match self {
            PairCorrelation::CarnahanStarling => {
                "Carnahan & Starling, J. Chem. Phys. 51, 635 (1969)"
            }
            PairCorrelation::MaAhmadi => "Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986)",
            PairCorrelation::Torquato => "Torquato, Phys. Rev. E 51, 3170 (1995)",
            PairCorrelation::LunSavage => "Lun & Savage, Acta Mech. 63, 15 (1986)",
        }
    }

    /// χ(φ).
    #[inline]
    pub fn chi(self, phi: f64) -> f64 {
        match self {
            PairCorrelation::CarnahanStarling => CarnahanStarling::chi(phi),
            PairCorrelation::MaAhmadi => MaAhmadi::chi(phi),
            PairCorrelation::Torquato => Torquato::chi(phi),
            PairCorrelation::LunSavage => LunSavage::chi(phi),
        }
    }

    /// χ'(φ) = dχ/dφ.
    #[inline]
    pub fn dchi(self, phi: f64) -> f64 {
        match self {
            PairCorrelation::CarnahanStarling => CarnahanStarling::dchi(phi),
            PairCorrelation::MaAhmadi => MaAhmadi::dchi(phi),
            PairCorrelation::Torquato => Torquato::dchi(phi),
            PairCorrelation::LunSavage => LunSavage::dchi(phi),
        }
    }

    /// Solid fraction φ_pole at which χ diverges.
    pub fn pole(self) -> f64 {
        match self {
            PairCorrelation::CarnahanStarling => CarnahanStarling::POLE,
            PairCorrelation::MaAhmadi => MaAhmadi::POLE,
            PairCorrelation::Torquato => Torquato::POLE,
            PairCorrelation::LunSavage => LunSavage::POLE,
        }
    }

    /// The pole as a reduced number density, n*_pole = 6 φ_pole / π.
    pub fn pole_density(self) -> f64 {
        6.0 * self.pole() / std::f64::consts::PI
    }
}

impl fmt::Display for PairCorrelation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error for an unknown pair-correlation name; lists the valid ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown pair correlation `{given}`; valid: carnahan-starling, ma-ahmadi, torquato, lun-savage"
)]
pub struct UnknownPairCorrelation {
    /// The name that was given.
    pub given: String,
}

impl FromStr for PairCorrelation {
    type Err = UnknownPairCorrelation;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PairCorrelation::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownPairCorrelation {
                given: s.to_owned(),
            })
    }
}
