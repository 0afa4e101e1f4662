//! The axes of a sweep: which scene parameter, and its values (a list, or a linear or
//! logarithmic range), as written in the `[axes]` table of a sweep file.

use crate::SweepError;

/// A scene parameter a sweep can vary. The order of [`Axis::ALL`] is the order of the axes in
/// the sweep (the first varies slowest) and of their columns, whatever the order in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Axis {
    /// The closure's restitution ε ∈ (0, 1].
    Restitution,
    /// The area density n_A* (grains per d² of base).
    AreaDensity,
    /// The number of layers at rest N_ℓ = (π/(6 φ0)) n_A* (φ0 = 0.60; docs/physics/model.md
    /// §3.2): sets the area density.
    Layers,
    /// The heat input q0* (m (g/d)^(3/2)).
    HeatInput,
    /// The temperature T* of an isothermal atmosphere (m g d; elastic closures).
    Temperature,
    /// The pair correlation at contact of the dense closures (by name).
    PairCorrelation,
    /// The solver's relative tolerance.
    Tolerance,
}

impl Axis {
    /// Every axis, in the sweep's order.
    pub const ALL: [Axis; 7] = [
        Axis::Restitution,
        Axis::AreaDensity,
        Axis::Layers,
        Axis::HeatInput,
        Axis::Temperature,
        Axis::PairCorrelation,
        Axis::Tolerance,
    ];

    /// The name in the sweep file and of the axis's column.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Restitution => "restitution",
            Axis::AreaDensity => "area_density",
            Axis::Layers => "layers",
            Axis::HeatInput => "heat_input",
            Axis::Temperature => "temperature",
            Axis::PairCorrelation => "pair_correlation",
            Axis::Tolerance => "tolerance",
        }
    }

    /// The unit of the axis's values (m = d = g = 1; docs/physics/model.md §2); `None` for a
    /// name.
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Axis::Restitution | Axis::Layers | Axis::Tolerance => Some("1"),
            Axis::AreaDensity => Some("d^-2"),
            Axis::HeatInput => Some("m (g/d)^(3/2)"),
            Axis::Temperature => Some("m g d"),
            Axis::PairCorrelation => None,
        }
    }

    /// A label for plots: symbol and unit.
    pub fn label(self) -> &'static str {
        match self {
            Axis::Restitution => "restitution ε",
            Axis::AreaDensity => "area density n_A* [grains per d²]",
            Axis::Layers => "layers at rest N_ℓ",
            Axis::HeatInput => "heat input q0* [m (g/d)^(3/2)]",
            Axis::Temperature => "temperature T* [m g d]",
            Axis::PairCorrelation => "pair correlation",
            Axis::Tolerance => "tolerance",
        }
    }

    /// Whether the values are numbers (all but the pair correlation, whose values are names).
    pub fn numeric(self) -> bool {
        self != Axis::PairCorrelation
    }

    /// The axis of a name in the sweep file.
    pub fn from_name(name: &str) -> Result<Axis, SweepError> {
        Axis::ALL
            .into_iter()
            .find(|a| a.name() == name)
            .ok_or_else(|| SweepError::UnknownAxis {
                name: name.to_owned(),
                valid: Axis::ALL.map(Axis::name).join(", "),
            })
    }
}

/// How a range is spaced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced logarithms.
    Log,
}

/// One value of an axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A name (a pair correlation).
    Name(String),
}

/// The values of an axis as given.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// A list of numbers.
    Numbers(Vec<f64>),
    /// A list of names.
    Names(Vec<String>),
    /// A range low < high; `points` values on a grid (needed for a full grid; a Latin
    /// hypercube samples the range continuously).
    Range {
        /// Linear or logarithmic.
        scale: Scale,
        /// The lower end.
        low: f64,
        /// The upper end.
        high: f64,
        /// Grid points, at least 2, ends included.
        points: Option<usize>,
    },
}

/// An axis and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSpec {
    /// The parameter.
    pub axis: Axis,
    /// Its values.
    pub values: Values,
}

const FORMS: &str = "give a list (e.g. [0.8, 0.9]) or a range { linear = [low, high], points = N } \
                     or { log = [low, high], points = N }";

impl AxisSpec {
    /// Reads `axes.NAME = VALUE` of a sweep file.
    pub fn parse(name: &str, value: &toml::Value) -> Result<AxisSpec, SweepError> {
        let axis = Axis::from_name(name)?;
        let field = format!("axes.{name}");
        let values = match value {
            toml::Value::Array(items) => parse_list(axis, &field, items)?,
            toml::Value::Table(table) => parse_range(axis, &field, table)?,
            other => {
                return Err(SweepError::field(
                    field,
                    format!("is a {}", other.type_str()),
                    FORMS,
                ));
            }
        };
        Ok(AxisSpec { axis, values })
    }

    /// The scale of the axis: logarithmic for a log range, linear otherwise.
    pub fn scale(&self) -> Scale {
        match self.values {
            Values::Range { scale, .. } => scale,
            _ => Scale::Linear,
        }
    }

    /// The number of grid values, `None` for a range without `points`.
    pub fn grid_len(&self) -> Option<usize> {
        match &self.values {
            Values::Numbers(v) => Some(v.len()),
            Values::Names(v) => Some(v.len()),
            Values::Range { points, .. } => *points,
        }
    }

    /// The i-th grid value (i < grid length; ranges include both ends exactly and their
    /// inner values are rounded to 12 significant digits, so that a log range's 10 is 10 and
    /// not 10.000000000000002).
    pub fn grid_value(&self, i: usize) -> Value {
        match &self.values {
            Values::Numbers(v) => Value::Number(v[i.min(v.len() - 1)]),
            Values::Names(v) => Value::Name(v[i.min(v.len() - 1)].clone()),
            Values::Range {
                points, low, high, ..
            } => {
                let n = points.unwrap_or(2).max(2);
                if i + 1 >= n {
                    return Value::Number(*high);
                }
                let u = i as f64 / (n - 1) as f64;
                Value::Number(if i == 0 { *low } else { round12(self.at(u)) })
            }
        }
    }

    /// The value at fraction u ∈ [0, 1) of the axis, for a Latin hypercube: a point of a range
    /// (uniform in the logarithm for a log range), or the ⌊u × len⌋-th value of a list.
    pub fn sample_value(&self, u: f64) -> Value {
        let pick = |len: usize| ((u * len as f64) as usize).min(len - 1);
        match &self.values {
            Values::Numbers(v) => Value::Number(v[pick(v.len())]),
            Values::Names(v) => Value::Name(v[pick(v.len())].clone()),
            Values::Range { .. } => Value::Number(self.at(u)),
        }
    }

    /// A range's value at fraction u of its length (in the logarithm for a log range).
    fn at(&self, u: f64) -> f64 {
        match self.values {
            Values::Range {
                scale: Scale::Linear,
                low,
                high,
                ..
            } => low + u * (high - low),
            Values::Range {
                scale: Scale::Log,
                low,
                high,
                ..
            } => (low.ln() + u * (high / low).ln()).exp(),
            _ => f64::NAN,
        }
    }

    /// The values whose validity covers every value of the axis: a list's values, a range's
    /// two ends (every rule of a scene parameter is an interval).
    pub fn extremes(&self) -> Vec<Value> {
        match &self.values {
            Values::Numbers(v) => v.iter().map(|&x| Value::Number(x)).collect(),
            Values::Names(v) => v.iter().map(|x| Value::Name(x.clone())).collect(),
            Values::Range { low, high, .. } => vec![Value::Number(*low), Value::Number(*high)],
        }
    }
}

fn parse_list(axis: Axis, field: &str, items: &[toml::Value]) -> Result<Values, SweepError> {
    if items.is_empty() {
        return Err(SweepError::field(
            field,
            "is an empty list",
            "give at least one value",
        ));
    }
    if axis.numeric() {
        let numbers = items
            .iter()
            .map(number)
            .collect::<Option<Vec<f64>>>()
            .filter(|v| v.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                SweepError::field(field, "has an entry that is not a finite number", FORMS)
            })?;
        Ok(Values::Numbers(numbers))
    } else {
        let names = items
            .iter()
            .map(|v| v.as_str().map(str::to_owned))
            .collect::<Option<Vec<String>>>()
            .ok_or_else(|| {
                SweepError::field(
                    field,
                    "has an entry that is not a name",
                    "give a list of pair-correlation names, e.g. [\"carnahan-starling\", \"torquato\"]",
                )
            })?;
        Ok(Values::Names(names))
    }
}

fn parse_range(axis: Axis, field: &str, table: &toml::Table) -> Result<Values, SweepError> {
    if !axis.numeric() {
        return Err(SweepError::field(
            field,
            "is a range",
            "the pair correlation takes a list of names",
        ));
    }
    if let Some(key) = table
        .keys()
        .find(|k| !["linear", "log", "points"].contains(&k.as_str()))
    {
        return Err(SweepError::field(
            format!("{field}.{key}"),
            "is not a key of a range",
            "a range has `linear` or `log`, and `points`",
        ));
    }
    let (scale, key) = match (table.get("linear"), table.get("log")) {
        (Some(_), None) => (Scale::Linear, "linear"),
        (None, Some(_)) => (Scale::Log, "log"),
        (l, _) => {
            let problem = if l.is_some() {
                "has both `linear` and `log`"
            } else {
                "has neither `linear` nor `log`"
            };
            return Err(SweepError::field(field, problem, FORMS));
        }
    };
    let ends_field = format!("{field}.{key}");
    let ends = table[key]
        .as_array()
        .filter(|a| a.len() == 2)
        .and_then(|a| Some((number(&a[0])?, number(&a[1])?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .ok_or_else(|| {
            SweepError::field(
                &ends_field,
                "is not two finite numbers",
                "give [low, high], e.g. [0.5, 50.0]",
            )
        })?;
    let (low, high) = ends;
    if low >= high {
        return Err(SweepError::field(
            &ends_field,
            format!("= [{low}, {high}] is an empty range"),
            "give [low, high] with low < high",
        ));
    }
    if scale == Scale::Log && low <= 0.0 {
        return Err(SweepError::field(
            &ends_field,
            format!("= [{low}, {high}] has a non-positive end"),
            "a log range needs 0 < low < high",
        ));
    }
    let points = match table.get("points") {
        None => None,
        Some(p) => Some(
            p.as_integer()
                .filter(|&n| n >= 2)
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| {
                    SweepError::field(
                        format!("{field}.points"),
                        format!("= {p}"),
                        "must be a whole number ≥ 2 (the ends are included; use a list for one value)",
                    )
                })?,
        ),
    };
    Ok(Values::Range {
        scale,
        low,
        high,
        points,
    })
}

/// `x` rounded to 12 significant digits.
fn round12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}
