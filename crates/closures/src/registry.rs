//! The registry of closures: every closure type registered by name (built-in or from any linked
//! crate), its catalogue entry, construction from a name or a TOML/JSON specification, and
//! rebuilding a closure with changed parameters without losing its other fields.
//!
//! A closure type is registered twice by the same one name: `#[typetag::serde(name = "...")]`
//! on its `Closure` impl makes it (de)serializable by name (and is where
//! [`Closure::name`] comes from), and [`register_closure!`](crate::register_closure) next to it
//! puts it in the catalogue that `granhydro closure list` prints.

use crate::{Closure, ClosureError, PairCorrelation};
use serde_json::{Map, Value};

/// One registered closure type: how to make its example instance (the defaults of its
/// parameters), from which the catalogue reads its name, paper and parameters.
#[doc(hidden)]
pub struct Registration {
    /// The example instance.
    pub example: fn() -> Box<dyn Closure>,
}

inventory::collect!(Registration);

/// Registers a closure type (which implements `Closure` and `Default`) in the catalogue:
/// `register_closure!(MyClosure);` next to its `#[typetag::serde(name = "...")]` impl.
#[macro_export]
macro_rules! register_closure {
    ($ty:ty) => {
        $crate::inventory::submit! {
            $crate::Registration {
                example: || ::std::boxed::Box::new(<$ty as ::core::default::Default>::default()),
            }
        }
    };
}

/// One line of the closure catalogue.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ClosureInfo {
    /// Registry name.
    pub name: &'static str,
    /// The paper, with journal reference.
    pub paper: &'static str,
    /// Whether the closure takes a `pair_correlation` (dense theories).
    pub dense: bool,
    /// The parameters with the values of the closure's example instance.
    pub parameters: Map<String, Value>,
    /// The parameters a specification must give (the others have defaults).
    pub required: Vec<String>,
}

/// Every registered closure type from every linked crate, sorted by name.
pub fn registered() -> Vec<ClosureInfo> {
    let mut all: Vec<ClosureInfo> = inventory::iter::<Registration>
        .into_iter()
        .map(|r| {
            let c = (r.example)();
            let parameters = c.parameters();
            // required: those without which the specification is refused
            let required = parameters
                .keys()
                .filter(|key| {
                    let mut spec = parameters.clone();
                    spec.remove(*key);
                    spec.insert("type".into(), c.name().into());
                    from_value(c.name(), spec).is_err()
                })
                .cloned()
                .collect();
            ClosureInfo {
                name: c.name(),
                paper: c.paper(),
                dense: c.pair_correlation().is_some(),
                parameters,
                required,
            }
        })
        .collect();
    all.sort_by_key(|i| i.name);
    all.dedup_by_key(|i| i.name);
    all
}

fn spec_error(e: impl std::fmt::Display) -> ClosureError {
    ClosureError::Spec(e.to_string().trim_end().to_owned())
}

/// A specification in the form of a scene file: the closure as its `closure` table.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct InScene {
    closure: Box<dyn Closure>,
}

/// Whether a specification is written as in a scene file (`closure = { type = ... }`) rather
/// than bare (`type = ...` at the top): it has no top-level `type` and a `closure` table. The
/// one rule for both formats.
fn in_scene_form(has_type: bool, closure_is_table: bool) -> bool {
    !has_type && closure_is_table
}

/// Any registered closure from a JSON specification, bare (`{"type": "lun", "restitution":
/// 0.9}`) or as in a scene file (`{"closure": {"type": "lun", "restitution": 0.9}}`).
pub fn closure_from_json(spec: &str) -> Result<Box<dyn Closure>, ClosureError> {
    let value: Value = serde_json::from_str(spec).map_err(spec_error)?;
    if in_scene_form(
        value.get("type").is_some(),
        value.get("closure").is_some_and(Value::is_object),
    ) {
        // parsed again from the text, so that errors keep their line and column
        serde_json::from_str::<InScene>(spec).map(|s| s.closure)
    } else {
        serde_json::from_str(spec)
    }
    .map_err(spec_error)
}

/// Any registered closure from a TOML specification, bare (`type = "garzo-dufty"` /
/// `restitution = 0.87`) or as in a scene file (`closure = { type = "garzo-dufty",
/// restitution = 0.87 }`).
pub fn closure_from_toml(spec: &str) -> Result<Box<dyn Closure>, ClosureError> {
    let table: toml::Table = toml::from_str(spec).map_err(spec_error)?;
    if in_scene_form(
        table.contains_key("type"),
        table.get("closure").is_some_and(toml::Value::is_table),
    ) {
        // parsed again from the text, so that errors keep their line and column
        toml::from_str::<InScene>(spec)
            .map(|s| s.closure)
            .map_err(spec_error)
    } else {
        toml::from_str(spec).map_err(|e| spec_error(locate_unknown_key(spec, e)))
    }
}

/// A bare specification's error with the line and column of the key it names: serde reports
/// an unknown key of the top-level table at the table's start (line 1, column 1), so the key
/// is looked up in the parsed document.
fn locate_unknown_key(spec: &str, e: toml::de::Error) -> String {
    let message = e.message().trim_end();
    let Some(key) = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split('`').next())
    else {
        return e.to_string();
    };
    let Ok(doc) = toml::de::DeTable::parse(spec) else {
        return e.to_string();
    };
    let Some((k, _)) = doc
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
    else {
        return e.to_string();
    };
    let start = k.span().start;
    let line = spec[..start].matches('\n').count() + 1;
    let column = start - spec[..start].rfind('\n').map_or(0, |i| i + 1) + 1;
    format!("line {line}, column {column}: {message}")
}

/// A closure from its JSON value (`{"type": name, ...parameters}`); an unknown name gives an
/// error listing the registered names.
fn from_value(name: &str, spec: Map<String, Value>) -> Result<Box<dyn Closure>, ClosureError> {
    // the one range every theory shares, refused as itself rather than as a parse error
    if let Some(e) = spec.get("restitution").and_then(Value::as_f64) {
        crate::Restitution::new(e)?;
    }
    serde_json::from_value(Value::Object(spec)).map_err(|e| {
        let msg = e.to_string();
        let unknown = format!("unknown variant `{name}`");
        let missing = msg
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split_once('`'))
            .map(|(parameter, _)| parameter.to_owned());
        if let Some(parameter) = missing {
            ClosureError::MissingParameter {
                closure: name.to_owned(),
                parameter,
            }
        } else if msg.starts_with(&unknown) {
            ClosureError::Spec(msg.replacen(&unknown, &format!("unknown closure `{name}`"), 1))
        } else {
            spec_error(msg)
        }
    })
}

/// Any registered closure by name and any of its parameters by name (the keys of its
/// specification, e.g. from Python keyword arguments); an unknown name gives an error listing
/// the registered names, an unknown parameter one listing the closure's.
pub fn closure_from_parameters(
    name: &str,
    parameters: Map<String, Value>,
) -> Result<Box<dyn Closure>, ClosureError> {
    let mut spec = parameters;
    spec.insert("type".into(), name.into());
    from_value(name, spec)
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
    let mut spec = Map::new();
    spec.insert("type".into(), name.into());
    if let Some(e) = restitution {
        spec.insert("restitution".into(), e.into());
    }
    if let Some(m) = pair_correlation {
        spec.insert("pair_correlation".into(), m.name().into());
    }
    from_value(name, spec)
}

/// The closure `name` for the same bed as `base`: a copy of `base` with every field kept when
/// the names agree; otherwise the theory `name` with the restitution of `base` and, if `name`
/// takes one, its pair correlation (other parameters at their defaults).
pub fn closure_like(name: &str, base: &dyn Closure) -> Result<Box<dyn Closure>, ClosureError> {
    if name == base.name() {
        return base.try_clone();
    }
    let dense = registered()
        .iter()
        .find(|i| i.name == name)
        .is_none_or(|i| i.dense);
    let pair_correlation = base.pair_correlation().filter(|_| dense);
    closure_by_name(name, Some(base.restitution()), pair_correlation)
}

impl dyn Closure + '_ {
    /// The closure's parameters (its fields as serialized, without `type`).
    pub fn parameters(&self) -> Map<String, Value> {
        match serde_json::to_value(self) {
            Ok(Value::Object(mut map)) => {
                map.remove("type");
                map
            }
            _ => Map::new(),
        }
    }

    /// A copy of the closure, through its serialized form (every field kept).
    pub fn try_clone(&self) -> Result<Box<dyn Closure>, ClosureError> {
        serde_json::to_value(self)
            .and_then(serde_json::from_value)
            .map_err(spec_error)
    }

    /// The same closure with parameter `parameter` set to `value` and every other field kept;
    /// the value is checked as when the closure is read from a file.
    pub fn with_parameter(
        &self,
        parameter: &str,
        value: impl Into<Value>,
    ) -> Result<Box<dyn Closure>, ClosureError> {
        let mut spec = self.parameters();
        let example = registered().into_iter().find(|i| i.name == self.name());
        let known = spec.contains_key(parameter)
            || example
                .as_ref()
                .is_some_and(|i| i.parameters.contains_key(parameter));
        if !known {
            let mut valid: Vec<String> = spec.keys().cloned().collect();
            valid.sort();
            return Err(ClosureError::UnknownParameter {
                closure: self.name(),
                parameter: parameter.to_owned(),
                valid: valid.join(", "),
            });
        }
        spec.insert(parameter.to_owned(), value.into());
        spec.insert("type".into(), self.name().into());
        from_value(self.name(), spec)
    }

    /// The same closure at restitution ε, every other field kept.
    pub fn with_restitution(&self, restitution: f64) -> Result<Box<dyn Closure>, ClosureError> {
        crate::Restitution::new(restitution)?;
        self.with_parameter("restitution", restitution)
    }
}

/// Deserializes a closure field of a file (`closure = { type = "garzo-dufty", restitution =
/// 0.87 }`, with `#[serde(deserialize_with = "granhydro_closures::closure_field")]`): a table
/// goes to the registry; a bare name such as `closure = "garzo-dufty"` gets an error that shows
/// the table to write instead of serde's "expected dyn Closure".
pub fn closure_field<'de, D>(deserializer: D) -> Result<Box<dyn Closure>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct Field;
    impl<'de> serde::de::Visitor<'de> for Field {
        type Value = Box<dyn Closure>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a closure table such as { type = \"garzo-dufty\", restitution = 0.87 }")
        }
        fn visit_str<E: serde::de::Error>(self, name: &str) -> Result<Self::Value, E> {
            Err(E::custom(format!(
                "the closure is a table with its name as `type` and its parameters, e.g. \
                 closure = {{ type = {name:?}, restitution = 0.87 }}, not the name alone"
            )))
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            serde::Deserialize::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    deserializer.deserialize_any(Field)
}
