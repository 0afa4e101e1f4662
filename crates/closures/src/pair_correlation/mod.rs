//! Pair-correlation function at contact χ(φ) of hard spheres, with its derivative χ'(φ) = dχ/dφ.
//!
//! φ = (π/6) n* is the solid volume fraction (dimensionless). Every dense closure needs χ and
//! χ' (Garzó–Dufty through L = φ χ'/χ), so each model supplies both, plus the packing pole φ_pole
//! where χ diverges. One model per file, named after its paper, registered by name where it is
//! defined ([`register_pair_correlation!`](crate::register_pair_correlation)); a model written in
//! another crate registers the same way. [`PairCorrelation`] is a handle to a registered model
//! and (de)serializes as its kebab-case name, e.g. `"carnahan-starling"`.

mod carnahan_starling;
mod lun_savage;
mod ma_ahmadi;
mod torquato;

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::hash::{Hash, Hasher};
use std::str::FromStr;

pub use carnahan_starling::CarnahanStarling;
pub use lun_savage::LunSavage;
pub use ma_ahmadi::MaAhmadi;
pub use torquato::Torquato;

/// A pair-correlation model: χ(φ), χ'(φ) and the pole, identified by a registry name.
pub trait ContactValue: fmt::Debug + Send + Sync + 'static {
    /// Registry name (kebab-case), as used in files and on the command line.
    fn name(&self) -> &'static str;
    /// The paper the model comes from.
    fn citation(&self) -> &'static str;
    /// χ(φ), the radial distribution function at contact (dimensionless).
    fn chi(&self, phi: f64) -> f64;
    /// χ'(φ) = dχ/dφ.
    fn dchi(&self, phi: f64) -> f64;
    /// (χ(φ), χ'(φ)) from one call: what every dense closure needs. Models whose χ and χ'
    /// share work (a power, a denominator) override it.
    #[inline]
    fn contact(&self, phi: f64) -> (f64, f64) {
        (self.chi(phi), self.dchi(phi))
    }
    /// Solid fraction at which χ diverges.
    fn pole(&self) -> f64;
    /// The largest solid fraction a fluid state can have with this model: the pole where it
    /// lies at random close packing or below, else random close packing itself. Default: the
    /// pole.
    fn max_solid_fraction(&self) -> f64 {
        self.pole()
    }
}

/// Random close packing of monodisperse hard spheres, φ_rcp ≈ 0.64 (Scott & Kilgour, J. Phys.
/// D 2, 863 (1969); the maximally random jammed state of Torquato, Truskett & Debenedetti,
/// Phys. Rev. Lett. 84, 2064 (2000), φ ≈ 0.637): no disordered fluid is denser. The densest
/// packing of all, φ = π/√18 ≈ 0.7405, is crystalline.
pub const RANDOM_CLOSE_PACKING: f64 = 0.64;

/// One registered model (see [`register_pair_correlation!`](crate::register_pair_correlation)).
#[doc(hidden)]
pub struct Registration(pub PairCorrelation);

inventory::collect!(Registration);

/// Registers a pair-correlation model (a unit struct implementing [`ContactValue`]) by its name,
/// so that files and flags can name it: `register_pair_correlation!(MyModel);` next to its impl.
#[macro_export]
macro_rules! register_pair_correlation {
    ($model:expr) => {
        $crate::inventory::submit! {
            $crate::pair_correlation::Registration(
                $crate::pair_correlation::PairCorrelation::new(&$model)
            )
        }
    };
}

/// The model behind a handle: the built-ins by value (χ and χ' inline into the closures' hot
/// loops), any other registered model by reference.
#[derive(Clone, Copy)]
enum Model {
    CarnahanStarling,
    MaAhmadi,
    Torquato,
    LunSavage,
    Other(&'static dyn ContactValue),
}

/// Calls `$f` on the model behind a handle, statically for the built-ins.
macro_rules! dispatch {
    ($self:expr, $m:ident => $f:expr) => {
        match $self.0 {
            Model::CarnahanStarling => {
                let $m = &CarnahanStarling;
                $f
            }
            Model::MaAhmadi => {
                let $m = &MaAhmadi;
                $f
            }
            Model::Torquato => {
                let $m = &Torquato;
                $f
            }
            Model::LunSavage => {
                let $m = &LunSavage;
                $f
            }
            Model::Other($m) => $f,
        }
    };
}

/// A registered pair-correlation model (default: Carnahan–Starling). Copy, compared by name.
#[derive(Clone, Copy)]
pub struct PairCorrelation(Model);

impl PairCorrelation {
    /// Carnahan & Starling, J. Chem. Phys. 51, 635 (1969). Used by Garzó–Dufty 1999.
    pub const CARNAHAN_STARLING: PairCorrelation = PairCorrelation(Model::CarnahanStarling);
    /// Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986).
    pub const MA_AHMADI: PairCorrelation = PairCorrelation(Model::MaAhmadi);
    /// Torquato, Phys. Rev. E 51, 3170 (1995).
    pub const TORQUATO: PairCorrelation = PairCorrelation(Model::Torquato);
    /// Lun & Savage, Acta Mech. 63, 15 (1986), with φ_max = 0.64.
    pub const LUN_SAVAGE: PairCorrelation = PairCorrelation(Model::LunSavage);

    /// A handle to a model of another crate (register it with
    /// [`register_pair_correlation!`](crate::register_pair_correlation) to make it known by
    /// name).
    pub const fn new(model: &'static dyn ContactValue) -> Self {
        PairCorrelation(Model::Other(model))
    }

    /// Every registered model (from any linked crate), sorted by name.
    pub fn registered() -> Vec<PairCorrelation> {
        let mut all: Vec<PairCorrelation> = inventory::iter::<Registration>
            .into_iter()
            .map(|r| r.0)
            .collect();
        all.sort_by_key(|m| m.name());
        all.dedup_by_key(|m| m.name());
        all
    }

    /// Registry name (kebab-case).
    pub fn name(self) -> &'static str {
        dispatch!(self, m => m.name())
    }

    /// The paper the model comes from.
    pub fn citation(self) -> &'static str {
        dispatch!(self, m => m.citation())
    }

    /// χ(φ).
    #[inline]
    pub fn chi(self, phi: f64) -> f64 {
        dispatch!(self, m => m.chi(phi))
    }

    /// χ'(φ) = dχ/dφ.
    #[inline]
    pub fn dchi(self, phi: f64) -> f64 {
        dispatch!(self, m => m.dchi(phi))
    }

    /// (χ(φ), χ'(φ)).
    #[inline(always)]
    pub fn contact(self, phi: f64) -> (f64, f64) {
        dispatch!(self, m => m.contact(phi))
    }

    /// Solid fraction φ_pole at which χ diverges.
    pub fn pole(self) -> f64 {
        dispatch!(self, m => m.pole())
    }

    /// The largest solid fraction of a fluid state with this model
    /// ([`ContactValue::max_solid_fraction`]).
    pub fn max_solid_fraction(self) -> f64 {
        dispatch!(self, m => m.max_solid_fraction())
    }

    /// The pole as a reduced number density, n*_pole = 6 φ_pole / π.
    pub fn pole_density(self) -> f64 {
        6.0 * self.pole() / std::f64::consts::PI
    }
}

impl Default for PairCorrelation {
    fn default() -> Self {
        PairCorrelation::CARNAHAN_STARLING
    }
}

impl PartialEq for PairCorrelation {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Eq for PairCorrelation {}

impl Hash for PairCorrelation {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.name().hash(state)
    }
}

impl fmt::Debug for PairCorrelation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PairCorrelation({})", self.name())
    }
}

impl fmt::Display for PairCorrelation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error for an unknown pair-correlation name; lists the registered ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown pair correlation `{given}`; valid: {valid}")]
#[non_exhaustive]
pub struct UnknownPairCorrelation {
    /// The name that was given.
    pub given: String,
    /// The registered names, comma-separated.
    pub valid: String,
}

impl FromStr for PairCorrelation {
    type Err = UnknownPairCorrelation;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let all = PairCorrelation::registered();
        all.iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownPairCorrelation {
                given: s.to_owned(),
                valid: all.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
            })
    }
}

impl Serialize for PairCorrelation {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for PairCorrelation {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}
