//! The built-in closures by name, and construction of any registered closure (built-in or from
//! another crate) from a name or a TOML/JSON specification.

use crate::{Closure, ClosureError, PairCorrelation};

/// One line of the closure catalogue.
#[derive(Clone, Copy, Debug)]
pub struct ClosureInfo {
    /// Registry name.
    pub name: &'static str,
    /// The paper, with journal reference.
    pub paper: &'static str,
    /// Whether the closure takes a `pair_correlation` (dense theories).
    pub dense: bool,
    /// Whether `restitution` may be omitted (it defaults to 1).
    pub restitution_optional: bool,
}

/// The built-in closures, in the order `granhydro closure list` prints them.
pub const BUILTIN: [ClosureInfo; 5] = [
    ClosureInfo {
        name: "garzo-dufty",
        paper: "Garzó & Dufty, Phys. Rev. E 59, 5895 (1999): revised Enskog, first Sonine",
        dense: true,
        restitution_optional: false,
    },
    ClosureInfo {
        name: "lun",
        paper: "Lun, Savage, Jeffrey & Chepurniy, J. Fluid Mech. 140, 223 (1984)",
        dense: true,
        restitution_optional: false,
    },
    ClosureInfo {
        name: "sela-goldhirsch",
        paper: "Sela & Goldhirsch, J. Fluid Mech. 361, 41 (1998): dilute, first order in 1-ε²",
        dense: false,
        restitution_optional: false,
    },
    ClosureInfo {
        name: "elastic-enskog",
        paper: "Chapman & Cowling (1970) §16.5, revised Enskog at ε = 1, + Haff loss",
        dense: true,
        restitution_optional: true,
    },
    ClosureInfo {
        name: "brey-dufty-kim-santos",
        paper: "Brey, Dufty, Kim & Santos, Phys. Rev. E 58, 4638 (1998): dilute Garzó–Dufty",
        dense: false,
        restitution_optional: false,
    },
];

fn spec_error(e: impl std::fmt::Display) -> ClosureError {
    ClosureError::Spec(e.to_string().trim_end().to_owned())
}

/// Any registered closure from a JSON specification, e.g.
/// `{"type": "lun", "restitution": 0.9}`.
pub fn closure_from_json(spec: &str) -> Result<Box<dyn Closure>, ClosureError> {
    serde_json::from_str(spec).map_err(spec_error)
}

/// Any registered closure from a TOML specification, e.g.
/// `type = "garzo-dufty"` / `restitution = 0.87`.
pub fn closure_from_toml(spec: &str) -> Result<Box<dyn Closure>, ClosureError> {
    toml::from_str(spec).map_err(spec_error)
}

/// Any registered closure (built-in or from a linked crate) by name and parameters.
///
/// An unknown name gives an error listing the registered names; a parameter the closure does not
/// take (e.g. a pair correlation for a dilute theory) or an out-of-range value is an error too.
pub fn closure_by_name(
    name: &str,
    restitution: Option<f64>,
    pair_correlation: Option<PairCorrelation>,
) -> Result<Box<dyn Closure>, ClosureError> {
    if let Some(e) = restitution {
        crate::Restitution::new(e)?;
    }
    let mut spec = serde_json::Map::new();
    spec.insert("type".into(), name.into());
    if let Some(e) = restitution {
        spec.insert("restitution".into(), e.into());
    }
    if let Some(m) = pair_correlation {
        spec.insert("pair_correlation".into(), m.name().into());
    }
    serde_json::from_value(serde_json::Value::Object(spec)).map_err(|e| {
        let msg = e.to_string();
        let unknown = format!("unknown variant `{name}`");
        if msg.starts_with(&unknown) {
            ClosureError::Spec(msg.replacen(&unknown, &format!("unknown closure `{name}`"), 1))
        } else {
            spec_error(msg)
        }
    })
}

/// The closure `name` with restitution ε and the pair correlation of another closure: the pair
/// correlation is passed on only to dense built-in theories (and to closures from other crates,
/// which decide themselves), so "the same bed with another theory" works for every name.
pub fn closure_like(
    name: &str,
    restitution: f64,
    pair_correlation: Option<PairCorrelation>,
) -> Result<Box<dyn Closure>, ClosureError> {
    let dense = BUILTIN
        .iter()
        .find(|i| i.name == name)
        .is_none_or(|i| i.dense);
    closure_by_name(name, Some(restitution), pair_correlation.filter(|_| dense))
}
