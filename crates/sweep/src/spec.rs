//! A sweep file, read and checked: the base scene, the closures, the axes and how the
//! parameter space is sampled.
//!
//! ```toml
//! name = "N60: layers and heat input"        # optional: the title of plots
//! base = "../n60g15.toml"                    # the base scene, relative to this file
//! closures = ["garzo-dufty", "lun"]          # optional; default: the base scene's closure
//! sample = { latin_hypercube = 200, seed = 7 }   # optional; default: the full grid
//! [axes]
//! heat_input = { log = [0.5, 50.0], points = 20 }
//! layers = { linear = [0.5, 6.0], points = 12 }
//! restitution = [0.8, 0.87, 0.95]
//! ```

use crate::SweepError;
use crate::axis::{Axis, AxisSpec, Value};
use granhydro_closures::pair_correlation::PairCorrelation;
use granhydro_closures::{Closure, closure_like};
use granhydro_experiment::derived::{STUDY_PACKING_FRACTION, area_density_of_layers};
use granhydro_experiment::rng::SplitMix64;
use granhydro_integrator::{Bed, Drive, Scene, SceneSpec};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The most beds one sweep may have.
pub const MAX_BEDS: usize = 1_000_000_000;

/// The largest Latin-hypercube sample: its points are drawn and held in memory (about 100 bytes
/// each for a few axes), so its size is checked before any is drawn; a grid's points are
/// computed from the bed index instead, bounded by [`MAX_BEDS`] alone.
pub const MAX_SAMPLE: usize = 1_000_000;

/// How the axes are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Every combination of the axes' grid values.
    Grid,
    /// A Latin-hypercube sample (McKay, Beckman & Conover, Technometrics 21, 239 (1979)) of
    /// `size` points: each axis cut into `size` equal strata (in the logarithm for a log range),
    /// each stratum used once, in an order and at a place within it drawn from `seed`.
    LatinHypercube {
        /// Points.
        size: usize,
        /// Seed of the SplitMix64 generator.
        seed: u64,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: Option<String>,
    closures: Option<Vec<String>>,
    sample: Option<SampleKeys>,
    #[serde(default)]
    axes: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SampleKeys {
    latin_hypercube: i64,
    seed: i64,
}

/// A checked sweep: the base scene, the closures (each for the base scene's bed, as
/// `closure_like` builds it), the axes in the order of [`Axis::ALL`], and the sampling.
#[derive(Debug)]
pub struct Sweep {
    /// Title of plots.
    pub name: Option<String>,
    /// The sweep file.
    pub path: PathBuf,
    /// The base scene's file.
    pub base_path: PathBuf,
    /// The base scene.
    pub base: Scene,
    /// The closures, each run at every point.
    pub closures: Vec<Box<dyn Closure>>,
    /// The axes.
    pub axes: Vec<AxisSpec>,
    /// Grid or Latin hypercube.
    pub sampling: Sampling,
    /// The points of a Latin hypercube (empty for a grid).
    samples: Vec<Vec<Value>>,
    /// Points in parameter space.
    points: usize,
}

fn read(what: &'static str, path: &Path) -> Result<String, SweepError> {
    granhydro_experiment::table::read_settings(path).map_err(|e| SweepError::Read {
        what,
        path: path.to_owned(),
        message: e.to_string(),
    })
}

impl Sweep {
    /// Reads and checks a sweep file and its base scene.
    pub fn from_file(path: &Path) -> Result<Sweep, SweepError> {
        let text = read("sweep file", path)?;
        Sweep::from_toml(&text, path)
    }

    /// Checks a sweep file's text; `path` is where it lives (the base scene is relative to it).
    pub fn from_toml(text: &str, path: &Path) -> Result<Sweep, SweepError> {
        let file = parse(text, path)?;
        let Some(base) = &file.base else {
            return Err(SweepError::field(
                "base",
                "is missing",
                "name the base scene file, e.g. base = \"../n60g15.toml\"",
            ));
        };
        let base_path = path.parent().unwrap_or(Path::new("")).join(base);
        let base = base_scene(&base_path)?;
        Sweep::checked(file, path, base_path, base)
    }

    /// Checks the text of a sweep over a scene held in memory (e.g. from Python): the keys of
    /// a sweep file without `base`; `source` names the sweep in errors and stands for the
    /// base scene's file.
    pub fn from_toml_with_base(
        text: &str,
        source: &Path,
        base: Scene,
    ) -> Result<Sweep, SweepError> {
        let file = parse(text, source)?;
        if file.base.is_some() {
            return Err(SweepError::field(
                "base",
                "is given beside a base scene",
                "leave `base` out: the scene is given",
            ));
        }
        Sweep::checked(file, source, source.to_owned(), base)
    }

    /// The checks of every sweep, on its keys and its base scene.
    fn checked(
        file: SweepFile,
        path: &Path,
        base_path: PathBuf,
        base: Scene,
    ) -> Result<Sweep, SweepError> {
        let closures = build_closures(file.closures.as_deref(), &base)?;
        let mut axes = file
            .axes
            .iter()
            .map(|(name, value)| AxisSpec::parse(name, value))
            .collect::<Result<Vec<_>, _>>()?;
        axes.sort_by_key(|a| a.axis);
        check_conflicts(&axes)?;
        for spec in &axes {
            for value in spec.extremes() {
                check_value(&base, &closures, spec.axis, &value)?;
            }
        }
        let sampling = sampling(file.sample.as_ref())?;
        let (samples, points) = match sampling {
            Sampling::Grid => (Vec::new(), grid_points(&axes)?),
            Sampling::LatinHypercube { size, seed } => (latin_hypercube(&axes, size, seed), size),
        };
        if points
            .checked_mul(closures.len())
            .is_none_or(|n| n > MAX_BEDS)
        {
            return Err(SweepError::field(
                "axes",
                "give too many beds",
                format!("a sweep has at most {MAX_BEDS} beds (points × closures)"),
            ));
        }
        Ok(Sweep {
            name: file.name,
            path: path.to_owned(),
            base_path,
            base,
            closures,
            axes,
            sampling,
            samples,
            points,
        })
    }

    /// The number of beds: points × closures.
    pub fn len(&self) -> usize {
        self.points * self.closures.len()
    }

    /// Whether the sweep has no bed (never: every axis has a value and there is a closure).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of points in parameter space.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Bed `index` (< [`Sweep::len`]): its point (the closures vary fastest) and closure.
    pub fn bed(&self, index: usize) -> (Vec<Value>, usize) {
        let c = self.closures.len();
        (self.point(index / c), index % c)
    }

    /// The values of the axes at point `p`: for a grid the last axis varies fastest.
    pub fn point(&self, p: usize) -> Vec<Value> {
        if let Some(sample) = self.samples.get(p) {
            return sample.clone();
        }
        let mut rest = p;
        let mut values: Vec<Value> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let n = a.grid_len().unwrap_or(1).max(1);
                let v = a.grid_value(rest % n);
                rest /= n;
                v
            })
            .collect();
        values.reverse();
        values
    }

    /// The index of an axis in [`Sweep::axes`].
    pub fn axis_index(&self, axis: Axis) -> Option<usize> {
        self.axes.iter().position(|a| a.axis == axis)
    }
}

/// The keys of a sweep file's text.
fn parse(text: &str, path: &Path) -> Result<SweepFile, SweepError> {
    toml::from_str(text).map_err(|e| SweepError::Parse {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

fn base_scene(path: &Path) -> Result<Scene, SweepError> {
    let text = read("base scene", path)?;
    let base_error = |message: String| SweepError::Base {
        path: path.to_owned(),
        message,
    };
    let mut spec = SceneSpec::from_toml(&text).map_err(|e| base_error(e.to_string()))?;
    spec.name.get_or_insert_with(|| path.display().to_string());
    Scene::try_from(spec).map_err(|e| base_error(e.to_string()))
}

fn build_closures(
    names: Option<&[String]>,
    base: &Scene,
) -> Result<Vec<Box<dyn Closure>>, SweepError> {
    let Some(names) = names else {
        return Ok(vec![
            closure_like(base.closure.name(), base.closure.as_ref()).map_err(|e| {
                SweepError::field(
                    "base",
                    "has a closure that cannot be rebuilt",
                    e.to_string(),
                )
            })?,
        ]);
    };
    if names.is_empty() {
        return Err(SweepError::field(
            "closures",
            "is empty",
            "give at least one closure name, or leave `closures` out for the base scene's",
        ));
    }
    let mut closures: Vec<Box<dyn Closure>> = Vec::new();
    for name in names {
        let c = closure_like(name, base.closure.as_ref())
            .map_err(|e| SweepError::field("closures", format!("has `{name}`"), e.to_string()))?;
        if closures.iter().any(|o| o.name() == c.name()) {
            return Err(SweepError::field(
                "closures",
                format!("has `{name}` twice"),
                "name each closure once",
            ));
        }
        closures.push(c);
    }
    Ok(closures)
}

fn check_conflicts(axes: &[AxisSpec]) -> Result<(), SweepError> {
    let has = |a: Axis| axes.iter().any(|s| s.axis == a);
    for (first, second, what) in [
        (Axis::AreaDensity, Axis::Layers, "the area density"),
        (Axis::HeatInput, Axis::Temperature, "the drive"),
    ] {
        if has(first) && has(second) {
            return Err(SweepError::Conflict {
                first: first.name(),
                second: second.name(),
                what,
            });
        }
    }
    Ok(())
}

/// Checks one value of an axis by the rule of the parameter it sets, in the one place that
/// rule lives (`with_restitution`, `Bed::new`, `ProfileOptions::validate`, the pair-correlation
/// registry).
fn check_value(
    base: &Scene,
    closures: &[Box<dyn Closure>],
    axis: Axis,
    value: &Value,
) -> Result<(), SweepError> {
    let bed = |a: f64, d: Drive| Bed::new(a, d).map(|_| ()).map_err(|e| e.to_string());
    let (a, drive) = (base.bed.area_density(), base.bed.drive());
    let checked = match (axis, value) {
        (Axis::Restitution, Value::Number(e)) => closures
            .iter()
            .try_for_each(|c| c.with_restitution(*e).map(|_| ()))
            .map_err(|e| e.to_string()),
        (Axis::AreaDensity, Value::Number(x)) => bed(*x, drive),
        (Axis::Layers, Value::Number(l)) => {
            bed(area_density_of_layers(*l, STUDY_PACKING_FRACTION), drive)
        }
        (Axis::HeatInput, Value::Number(q)) => bed(a, Drive::HeatInput(*q)),
        (Axis::Temperature, Value::Number(t)) => bed(a, Drive::Temperature(*t)),
        (Axis::PairCorrelation, Value::Name(m)) => {
            m.parse::<PairCorrelation>().map(|_| ()).map_err(|e| {
                format!(
                    "unknown pair correlation `{}`: valid are {}",
                    e.given, e.valid
                )
            })
        }
        (Axis::Tolerance, Value::Number(t)) => {
            let mut options = base.options.clone();
            options.tolerance = *t;
            options.validate().map_err(|e| e.to_string())
        }
        _ => Err("a value of the wrong type".to_owned()),
    };
    checked.map_err(|reason| {
        let shown = match value {
            Value::Number(x) => x.to_string(),
            Value::Name(n) => format!("\"{n}\""),
        };
        SweepError::field(
            format!("axes.{}", axis.name()),
            format!("has {shown}"),
            reason,
        )
    })
}

fn sampling(keys: Option<&SampleKeys>) -> Result<Sampling, SweepError> {
    let Some(k) = keys else {
        return Ok(Sampling::Grid);
    };
    let size = usize::try_from(k.latin_hypercube)
        .ok()
        .filter(|&n| (1..=MAX_SAMPLE).contains(&n))
        .ok_or_else(|| {
            SweepError::field(
                "sample.latin_hypercube",
                format!("= {}", k.latin_hypercube),
                format!(
                    "the sample size must be a whole number ≥ 1 and at most {MAX_SAMPLE} (its \
                     points are held in memory; a larger study is several sweeps with their own \
                     seeds)"
                ),
            )
        })?;
    let seed = u64::try_from(k.seed).map_err(|_| {
        SweepError::field(
            "sample.seed",
            format!("= {}", k.seed),
            "the seed must be a whole number ≥ 0",
        )
    })?;
    Ok(Sampling::LatinHypercube { size, seed })
}

fn grid_points(axes: &[AxisSpec]) -> Result<usize, SweepError> {
    axes.iter().try_fold(1usize, |total, a| {
        let n = a.grid_len().ok_or_else(|| {
            SweepError::field(
                format!("axes.{}.points", a.axis.name()),
                "is missing",
                "a full grid needs `points = N` (N ≥ 2) for every range (or a Latin-hypercube \
                 `sample`)",
            )
        })?;
        total.checked_mul(n).ok_or_else(|| {
            SweepError::field(
                "axes",
                "give too many points",
                format!("a sweep has at most {MAX_BEDS} beds"),
            )
        })
    })
}

/// The points of a Latin hypercube: for each axis a random permutation of the `size` strata
/// (Fisher–Yates) and a uniform place in each.
fn latin_hypercube(axes: &[AxisSpec], size: usize, seed: u64) -> Vec<Vec<Value>> {
    let mut rng = SplitMix64::new(seed);
    let columns: Vec<Vec<Value>> = axes
        .iter()
        .map(|a| {
            let mut strata: Vec<usize> = (0..size).collect();
            for i in (1..size).rev() {
                let j = (rng.next_u64() % (i as u64 + 1)) as usize;
                strata.swap(i, j);
            }
            strata
                .iter()
                .map(|&s| a.sample_value((s as f64 + rng.uniform()) / size as f64))
                .collect()
        })
        .collect();
    (0..size)
        .map(|p| columns.iter().map(|c| c[p].clone()).collect())
        .collect()
}
