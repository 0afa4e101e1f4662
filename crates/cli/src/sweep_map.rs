//! The phase map of a sweep's results: the slice of two axes (the others fixed), the region and
//! the contoured quantity of each bed, read back from the results file.

use crate::CliError;
use crate::sweep_cmd::MapArgs;
use granhydro_plot::{MapAxis, MapPanel, MapPoint, PhaseMap};
use granhydro_sweep::{
    Axis, Column, Region, ResultsReader, Sampling, Scale, Sweep, Value, number, parse_line,
};
use std::path::Path;

/// The axes of a map, the slice through the others, and the contoured column.
pub struct MapChoice {
    x: usize,
    y: usize,
    /// For a grid: (axis index, the cell text of its value on the slice).
    fixed: Vec<(usize, String)>,
    contour: Option<String>,
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Number(x) => number(*x),
        Value::Name(n) => n.clone(),
    }
}

impl MapChoice {
    /// Checks the map's choices against the sweep.
    pub fn new(sweep: &Sweep, args: &MapArgs) -> Result<MapChoice, CliError> {
        let varied: Vec<usize> = (0..sweep.axes.len())
            .filter(|&i| sweep.axes[i].axis.numeric() && sweep.axes[i].grid_len() != Some(1))
            .collect();
        let (x, y) = match &args.map {
            Some(names) => {
                let [a, b] = names.as_slice() else {
                    return Err(CliError::Input(
                        "--map takes two axes, X,Y (e.g. layers,heat_input)".into(),
                    ));
                };
                (map_axis(sweep, a)?, map_axis(sweep, b)?)
            }
            None => match varied.as_slice() {
                [a, b, ..] => (*a, *b),
                _ => {
                    return Err(CliError::Input(
                        "a phase map needs two numeric axes with several values; the sweep has \
                         fewer"
                            .into(),
                    ));
                }
            },
        };
        if x == y {
            return Err(CliError::Input("--map needs two different axes".into()));
        }
        let mut fixed = Vec::new();
        if sweep.sampling == Sampling::Grid {
            for i in (0..sweep.axes.len()).filter(|&i| i != x && i != y) {
                fixed.push((i, value_text(&sweep.axes[i].grid_value(0))));
            }
            for at in &args.at {
                let (name, value) = at.split_once('=').ok_or_else(|| {
                    CliError::Input(format!("--at {at}: give AXIS=VALUE, e.g. restitution=0.87"))
                })?;
                let axis = Axis::from_name(name.trim())?;
                let slot = fixed
                    .iter_mut()
                    .find(|(i, _)| sweep.axes[*i].axis == axis)
                    .ok_or_else(|| {
                        CliError::Input(format!(
                            "--at {at}: `{name}` is not an axis of the sweep off the map"
                        ))
                    })?;
                slot.1 = nearest(sweep, slot.0, value.trim())?;
            }
        }
        let contour = match args.contour.as_str() {
            "none" => None,
            key => Some(contour_key(sweep, key)?),
        };
        Ok(MapChoice {
            x,
            y,
            fixed,
            contour,
        })
    }
}

fn map_axis(sweep: &Sweep, name: &str) -> Result<usize, CliError> {
    let axis = Axis::from_name(name.trim())?;
    let i = sweep.axis_index(axis).ok_or_else(|| {
        let names: Vec<&str> = sweep.axes.iter().map(|a| a.axis.name()).collect();
        CliError::Input(format!(
            "--map: `{name}` is not an axis of this sweep (its axes: {})",
            names.join(", ")
        ))
    })?;
    if !axis.numeric() {
        return Err(CliError::Input(format!(
            "--map: `{name}` has names, not numbers: a map axis must be numeric"
        )));
    }
    Ok(i)
}

/// The cell text of the grid value of axis `i` nearest to `value`.
fn nearest(sweep: &Sweep, i: usize, value: &str) -> Result<String, CliError> {
    let spec = &sweep.axes[i];
    let n = spec.grid_len().unwrap_or(0);
    let values: Vec<Value> = (0..n).map(|k| spec.grid_value(k)).collect();
    if let Some(v) = values.iter().find(|v| value_text(v) == value) {
        return Ok(value_text(v));
    }
    let target: f64 = value.parse().map_err(|_| {
        let list: Vec<String> = values.iter().map(value_text).collect();
        CliError::Input(format!(
            "--at {}={value}: give one of {}",
            spec.axis.name(),
            list.join(", ")
        ))
    })?;
    let distance = |v: &Value| match v {
        Value::Number(x) if spec.scale() == Scale::Log => (x.ln() - target.ln()).abs(),
        Value::Number(x) => (x - target).abs(),
        Value::Name(_) => f64::INFINITY,
    };
    values
        .iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .map(value_text)
        .ok_or_else(|| CliError::Input(format!("--at: axis {} has no values", spec.axis.name())))
}

/// The contoured column's key: a number column of the sweep's rows.
fn contour_key(sweep: &Sweep, key: &str) -> Result<String, CliError> {
    let numbers: Vec<&str> = sweep
        .columns()
        .into_iter()
        .filter(|c| matches!(c, Column::Quantity(_) | Column::Param(_)))
        .map(|c| c.key(sweep))
        .collect();
    if numbers.contains(&key) {
        Ok(key.to_owned())
    } else {
        Err(CliError::Input(format!(
            "--contour {key}: give one of {}, or none",
            numbers.join(", ")
        )))
    }
}

/// How the contoured quantity is labelled.
fn contour_label(key: &str) -> String {
    match key {
        "peak_density" => "peak density n* [d⁻³]".into(),
        "bottom_to_peak" => "n*(0)/n*peak".into(),
        "knudsen_floor" => "Knudsen number at the floor λ*/H_p".into(),
        "knudsen_peak" => "Knudsen number at the density peak λ*/H_p".into(),
        "fluidization_number" => "fluidization number X = N_ℓ(1 − ε)".into(),
        other => other.replace('_', " "),
    }
}

fn axis_of(sweep: &Sweep, i: usize) -> MapAxis {
    let spec = &sweep.axes[i];
    let mut values: Vec<f64> = (0..spec.grid_len().unwrap_or(0))
        .filter_map(|k| match spec.grid_value(k) {
            Value::Number(x) => Some(x),
            Value::Name(_) => None,
        })
        .collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let extremes: Vec<f64> = spec
        .extremes()
        .iter()
        .filter_map(|v| match v {
            Value::Number(x) => Some(*x),
            Value::Name(_) => None,
        })
        .collect();
    let lo = extremes.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = extremes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    MapAxis {
        label: spec.axis.label().to_owned(),
        log: spec.scale() == Scale::Log,
        values: if sweep.sampling == Sampling::Grid {
            values
        } else {
            Vec::new()
        },
        range: (lo, hi),
    }
}

/// Reads the slice of the results into a phase map.
pub fn phase_map(sweep: &Sweep, choice: &MapChoice, results: &Path) -> Result<PhaseMap, CliError> {
    let mut reader = ResultsReader::open(sweep, results)?;
    let columns = sweep.columns();
    let keys: Vec<&str> = columns.iter().map(|c| c.key(sweep)).collect();
    let position = |key: &str| keys.iter().position(|k| *k == key);
    let (Some(closure), Some(region)) = (position("closure"), position("region")) else {
        return Err(CliError::Input(
            "the results have no closure or region column".into(),
        ));
    };
    let axis_column = |i: usize| position(sweep.axes[i].axis.name()).unwrap_or(0);
    let (xc, yc) = (axis_column(choice.x), axis_column(choice.y));
    let fixed: Vec<(usize, &str)> = choice
        .fixed
        .iter()
        .map(|(i, v)| (axis_column(*i), v.as_str()))
        .collect();
    let contour = choice.contour.as_deref().and_then(position);
    let mut panels: Vec<MapPanel> = sweep
        .closures
        .iter()
        .map(|c| MapPanel {
            closure: c.name().to_owned(),
            points: Vec::new(),
        })
        .collect();
    let number_at = |cells: &[Option<String>], k: usize| -> Option<f64> {
        cells
            .get(k)?
            .as_deref()?
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
    };
    while let Some(line) = reader.next_row()? {
        let Some(cells) = parse_line(reader.format(), &keys, line.trim_end_matches('\n')) else {
            continue;
        };
        if fixed.iter().any(|(k, v)| cells[*k].as_deref() != Some(*v)) {
            continue;
        }
        let name = cells[closure].as_deref().unwrap_or("");
        let (Some(x), Some(y), Some(r)) = (
            number_at(&cells, xc),
            number_at(&cells, yc),
            cells[region].as_deref().and_then(Region::from_name),
        ) else {
            continue;
        };
        if let Some(panel) = panels.iter_mut().find(|p| p.closure == name) {
            panel.points.push(MapPoint {
                x,
                y,
                region: r,
                value: contour.and_then(|k| number_at(&cells, k)),
            });
        }
    }
    Ok(PhaseMap {
        title: title(sweep),
        x: axis_of(sweep, choice.x),
        y: axis_of(sweep, choice.y),
        grid: sweep.sampling == Sampling::Grid,
        contour: choice.contour.as_deref().map(contour_label),
        panels,
        notes: notes(sweep, choice),
    })
}

fn title(sweep: &Sweep) -> String {
    sweep.name.clone().unwrap_or_else(|| {
        format!(
            "sweep of {}",
            sweep.base.name.as_deref().unwrap_or("the base scene")
        )
    })
}

fn notes(sweep: &Sweep, choice: &MapChoice) -> Vec<String> {
    let mut notes = Vec::new();
    let base = &sweep.base;
    let mut fixed: Vec<String> = choice
        .fixed
        .iter()
        .map(|(i, v)| format!("{} = {v}", sweep.axes[*i].axis.name()))
        .collect();
    let swept = |a: Axis| sweep.axis_index(a).is_some();
    if !swept(Axis::Restitution) {
        fixed.push(format!("ε = {}", base.closure.restitution()));
    }
    if !swept(Axis::AreaDensity) && !swept(Axis::Layers) {
        fixed.push(format!("n_A* = {}", base.bed.area_density()));
    }
    if !swept(Axis::HeatInput) && !swept(Axis::Temperature) {
        fixed.push(base.bed.drive().describe());
    }
    if sweep.sampling != Sampling::Grid {
        notes.push(format!(
            "Latin-hypercube sample of {} points: every point projected onto the map, no contours.",
            sweep.points()
        ));
    }
    if !fixed.is_empty() {
        notes.push(format!("Fixed: {}.", fixed.join(", ")));
    }
    if choice
        .contour
        .as_deref()
        .is_some_and(|k| k.starts_with("knudsen"))
    {
        notes.push(
            "λ* of Huan et al. 2004 eq. (B1) (φ0 = 0.60) over the pressure scale height H_p = p/n."
                .into(),
        );
    }
    notes
}
