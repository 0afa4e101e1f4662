//! One bed of a sweep: its scene built from the base and the point, its solve, and its row:
//! the axis values, the outcome, the summary and the numbers a parameter study derives.

use crate::axis::{Axis, Value};
use crate::spec::Sweep;
use granhydro_closures::Closure;
use granhydro_experiment::derived::{
    STUDY_PACKING_FRACTION, area_density_of_layers, fluidization_number, layers,
};
use granhydro_experiment::mfp::knudsen_number;
use granhydro_integrator::{Bed, Drive, ModelProfile, ProfileError, ProfileOptions};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Where a bed lies on a phase map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Region {
    /// A profile with a temperature minimum (the temperature inversion above it).
    FluidizedInversion,
    /// A profile whose temperature falls monotonically with height.
    Fluidized,
    /// The bed reaches its densest fluid state (`ReachesPacking`).
    Packing,
    /// The closure's dilute limit has no steady free surface (`NoFreeSurface`).
    NoFreeSurface,
    /// The profile fails its identity checks (`Unresolved`).
    Unresolved,
    /// Any other failure (collapse, flux underflow, no dissipation, …; the outcome names it).
    Failed,
}

impl Region {
    /// Every region, in legend order.
    pub const ALL: [Region; 6] = [
        Region::FluidizedInversion,
        Region::Fluidized,
        Region::Packing,
        Region::NoFreeSurface,
        Region::Unresolved,
        Region::Failed,
    ];

    /// The name in the `region` column.
    pub fn name(self) -> &'static str {
        match self {
            Region::FluidizedInversion => "fluidized-inversion",
            Region::Fluidized => "fluidized",
            Region::Packing => "packing",
            Region::NoFreeSurface => "no-free-surface",
            Region::Unresolved => "unresolved",
            Region::Failed => "failed",
        }
    }

    /// A legend label.
    pub fn label(self) -> &'static str {
        match self {
            Region::FluidizedInversion => "fluidized, temperature inversion",
            Region::Fluidized => "fluidized, no inversion",
            Region::Packing => "reaches close packing",
            Region::NoFreeSurface => "no free surface",
            Region::Unresolved => "unresolved",
            Region::Failed => "other failure",
        }
    }

    /// The region of a `region` cell.
    pub fn from_name(name: &str) -> Option<Region> {
        Region::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The region of an outcome: a profile by its temperature minimum, an error by its kind.
    pub fn of(result: &Result<ModelProfile, ProfileError>) -> Region {
        match result {
            Ok(p) if p.summary().temperature_min.is_some() => Region::FluidizedInversion,
            Ok(_) => Region::Fluidized,
            Err(ProfileError::ReachesPacking { .. }) => Region::Packing,
            Err(ProfileError::NoFreeSurface { .. }) => Region::NoFreeSurface,
            Err(ProfileError::Unresolved { .. }) => Region::Unresolved,
            Err(_) => Region::Failed,
        }
    }
}

/// A number of a solved profile (dimensionless, m = d = g = 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// n*(0) \[d^-3\].
    BottomDensity,
    /// T*(0) \[m g d\].
    BottomTemperature,
    /// The largest density \[d^-3\].
    PeakDensity,
    /// Its height \[d\].
    PeakHeight,
    /// φ = (π/6) × the peak density.
    MaxSolidFraction,
    /// n*(0)/n*_peak: 1 when the density is largest at the floor.
    BottomToPeak,
    /// The interior temperature minimum \[m g d\] (empty without an inversion).
    TemperatureMin,
    /// Its height \[d\].
    TemperatureMinHeight,
    /// ⟨z*⟩ = (1/n_A) ∫ p dz \[d\] (empty where it diverges).
    CenterOfMass,
    /// Kn = λ*/H_p at the floor (mfp::knudsen_number: eq. (B1) over p/n).
    KnudsenFloor,
    /// Kn = λ*/H_p at the density peak.
    KnudsenPeak,
    /// |∫n dz + s_top − n_A|/n_A.
    MassResidual,
    /// |∫P_c dz + q_top − q0|/q0.
    EnergyResidual,
    /// The height up to which the profile is resolved \[d\].
    ResolvedTopHeight,
    /// T_z*(0), two temperatures only \[m g d\].
    BottomVerticalTemperature,
    /// T_x*(0), two temperatures only \[m g d\].
    BottomHorizontalTemperature,
}

impl Quantity {
    /// Every quantity, in column order.
    pub const ALL: [Quantity; 14] = [
        Quantity::BottomDensity,
        Quantity::BottomTemperature,
        Quantity::PeakDensity,
        Quantity::PeakHeight,
        Quantity::MaxSolidFraction,
        Quantity::BottomToPeak,
        Quantity::TemperatureMin,
        Quantity::TemperatureMinHeight,
        Quantity::CenterOfMass,
        Quantity::KnudsenFloor,
        Quantity::KnudsenPeak,
        Quantity::MassResidual,
        Quantity::EnergyResidual,
        Quantity::ResolvedTopHeight,
    ];

    /// The column key.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::BottomDensity => "bottom_density",
            Quantity::BottomTemperature => "bottom_temperature",
            Quantity::PeakDensity => "peak_density",
            Quantity::PeakHeight => "peak_height",
            Quantity::MaxSolidFraction => "max_solid_fraction",
            Quantity::BottomToPeak => "bottom_to_peak",
            Quantity::TemperatureMin => "temperature_min",
            Quantity::TemperatureMinHeight => "temperature_min_height",
            Quantity::CenterOfMass => "center_of_mass",
            Quantity::KnudsenFloor => "knudsen_floor",
            Quantity::KnudsenPeak => "knudsen_peak",
            Quantity::MassResidual => "mass_residual",
            Quantity::EnergyResidual => "energy_residual",
            Quantity::ResolvedTopHeight => "resolved_top_height",
            Quantity::BottomVerticalTemperature => "bottom_vertical_temperature",
            Quantity::BottomHorizontalTemperature => "bottom_horizontal_temperature",
        }
    }

    /// The unit.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::BottomDensity | Quantity::PeakDensity => "d^-3",
            Quantity::BottomTemperature
            | Quantity::TemperatureMin
            | Quantity::BottomVerticalTemperature
            | Quantity::BottomHorizontalTemperature => "m g d",
            Quantity::PeakHeight
            | Quantity::TemperatureMinHeight
            | Quantity::CenterOfMass
            | Quantity::ResolvedTopHeight => "d",
            _ => "1",
        }
    }

    /// The value for a profile of a bed of n_A* = `area_density`, or why there is none (a note
    /// for the row's message; `None` when the region says it, as for a missing inversion).
    fn value(self, p: &ModelProfile, area_density: f64) -> Result<f64, Option<String>> {
        let s = p.summary();
        let v = match self {
            Quantity::BottomDensity => s.bottom_density,
            Quantity::BottomTemperature => s.bottom_temperature,
            Quantity::PeakDensity => s.peak_density,
            Quantity::PeakHeight => s.peak_height,
            Quantity::MaxSolidFraction => s.max_solid_fraction,
            Quantity::BottomToPeak => s.bottom_density / s.peak_density,
            Quantity::TemperatureMin => s.temperature_min.ok_or(None)?,
            Quantity::TemperatureMinHeight => s.temperature_min_height.ok_or(None)?,
            Quantity::CenterOfMass => s.center_of_mass.ok_or_else(|| {
                Some("center_of_mass diverges (slowly decaying dilute top)".to_owned())
            })?,
            Quantity::KnudsenFloor => knudsen(s.bottom_density, area_density, self)?,
            Quantity::KnudsenPeak => {
                let pressure = p.column_mass_at(s.peak_height).unwrap_or(area_density);
                knudsen(s.peak_density, pressure, self)?
            }
            Quantity::MassResidual => s.mass_residual,
            Quantity::EnergyResidual => s.energy_residual,
            Quantity::ResolvedTopHeight => s.resolved_top_height,
            Quantity::BottomVerticalTemperature | Quantity::BottomHorizontalTemperature => {
                let ModelProfile::Two(two) = p else {
                    return Err(Some(format!("{} needs two temperatures", self.key())));
                };
                let floor = &two.points()[0];
                if self == Quantity::BottomVerticalTemperature {
                    floor.vertical_temperature
                } else {
                    floor.horizontal_temperature
                }
            }
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Some(format!("{} is not finite", self.key())))
        }
    }
}

/// Kn = λ*/H_p with φ0 = 0.60, or why it has no value (eq. (B1) holds below contact).
fn knudsen(density: f64, pressure: f64, q: Quantity) -> Result<f64, Option<String>> {
    knudsen_number(density, pressure, STUDY_PACKING_FRACTION)
        .map_err(|e| Some(format!("{}: no mean free path: {e}", q.key())))
}

/// A work counter of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counter {
    /// Shooting iterations.
    Shots,
    /// Initial-value integrations.
    IvpSolves,
    /// Right-hand-side evaluations.
    RhsEvals,
    /// Jacobian evaluations.
    JacobianEvals,
    /// LU decompositions.
    LuDecompositions,
    /// Accepted steps.
    StepsAccepted,
    /// Rejected steps.
    StepsRejected,
}

impl Counter {
    /// Every counter, in column order.
    pub const ALL: [Counter; 7] = [
        Counter::Shots,
        Counter::IvpSolves,
        Counter::RhsEvals,
        Counter::JacobianEvals,
        Counter::LuDecompositions,
        Counter::StepsAccepted,
        Counter::StepsRejected,
    ];

    /// The column key.
    pub fn key(self) -> &'static str {
        match self {
            Counter::Shots => "shooting_iterations",
            Counter::IvpSolves => "ivp_solves",
            Counter::RhsEvals => "rhs_evals",
            Counter::JacobianEvals => "jacobian_evals",
            Counter::LuDecompositions => "lu_decompositions",
            Counter::StepsAccepted => "steps_accepted",
            Counter::StepsRejected => "steps_rejected",
        }
    }

    /// The count of a solve; a collocation solve (two temperatures) has right-hand sides and
    /// factorizations only.
    fn value(self, p: &ModelProfile) -> Option<usize> {
        let p = match p {
            ModelProfile::One(p) => p,
            ModelProfile::Two(p) => {
                return match self {
                    Counter::RhsEvals => Some(p.stats.rhs_evaluations),
                    Counter::LuDecompositions => Some(p.stats.factorizations),
                    _ => None,
                };
            }
        };
        let (s, i) = (&p.stats, &p.stats.integrator);
        Some(match self {
            Counter::Shots => s.shooting_iterations,
            Counter::IvpSolves => s.ivp_solves,
            Counter::RhsEvals => i.rhs_evals,
            Counter::JacobianEvals => i.jacobian_evals,
            Counter::LuDecompositions => i.lu_decompositions,
            Counter::StepsAccepted => i.steps_accepted,
            Counter::StepsRejected => i.steps_rejected,
        })
    }
}

/// A bed parameter that gets its own column when no axis sets it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    /// ε.
    Restitution,
    /// n_A* \[d^-2\].
    AreaDensity,
    /// N_ℓ = (π/(6 φ0)) n_A*, φ0 = 0.60.
    Layers,
    /// q0* \[m (g/d)^(3/2)\].
    HeatInput,
    /// T* \[m g d\].
    Temperature,
    /// X = N_ℓ (1 − ε).
    FluidizationNumber,
}

impl Param {
    /// The column key.
    pub fn key(self) -> &'static str {
        match self {
            Param::Restitution => "restitution",
            Param::AreaDensity => "area_density",
            Param::Layers => "layers",
            Param::HeatInput => "heat_input",
            Param::Temperature => "temperature",
            Param::FluidizationNumber => "fluidization_number",
        }
    }

    /// The unit.
    pub fn unit(self) -> &'static str {
        match self {
            Param::AreaDensity => "d^-2",
            Param::HeatInput => "m (g/d)^(3/2)",
            Param::Temperature => "m g d",
            _ => "1",
        }
    }

    /// The axis that sets this parameter, if any.
    fn axis(self) -> Option<Axis> {
        match self {
            Param::Restitution => Some(Axis::Restitution),
            Param::AreaDensity => Some(Axis::AreaDensity),
            Param::Layers => Some(Axis::Layers),
            Param::HeatInput => Some(Axis::HeatInput),
            Param::Temperature => Some(Axis::Temperature),
            Param::FluidizationNumber => None,
        }
    }
}

/// A column of a sweep's output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    /// The bed's index in the sweep (0-based; rows come out in this order).
    Bed,
    /// An axis (its index in `Sweep::axes`), named as the axis.
    Axis(usize),
    /// The closure's name.
    Closure,
    /// `profile`, or the error's kind (`ProfileError::kind`).
    Outcome,
    /// The phase-map region ([`Region`]).
    Region,
    /// A bed parameter no axis sets, or a derived one.
    Param(Param),
    /// A number of the profile.
    Quantity(Quantity),
    /// Whether the profile stays within its closure's range of validity.
    WithinValidity,
    /// A work counter.
    Counter(Counter),
    /// The error message, or the notes on a profile (empty cells, validity warnings).
    Message,
}

impl Column {
    /// The key (the column name without its unit; the key of a JSONL row).
    pub fn key(self, sweep: &Sweep) -> &'static str {
        match self {
            Column::Bed => "bed",
            Column::Axis(i) => sweep.axes[i].axis.name(),
            Column::Closure => "closure",
            Column::Outcome => "outcome",
            Column::Region => "region",
            Column::Param(p) => p.key(),
            Column::Quantity(q) => q.key(),
            Column::WithinValidity => "within_validity",
            Column::Counter(c) => c.key(),
            Column::Message => "message",
        }
    }

    /// The unit of a number column (axis columns carry their axis's unit only in the JSONL
    /// header: in the CSV they are named as the axis).
    pub fn unit(self, sweep: &Sweep) -> Option<&'static str> {
        match self {
            Column::Axis(i) => sweep.axes[i].axis.unit(),
            Column::Param(p) => Some(p.unit()),
            Column::Quantity(q) => Some(q.unit()),
            _ => None,
        }
    }

    /// Whether the column is part of a row's identity (bed, axes, closure: the row's first
    /// cells, checked when a partial run is resumed or shards are merged).
    pub fn is_key(self) -> bool {
        matches!(self, Column::Bed | Column::Axis(_) | Column::Closure)
    }
}

/// One cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// No value (the outcome or the message says why).
    Empty,
    /// A whole number.
    Count(usize),
    /// A finite number.
    Number(f64),
    /// Text.
    Text(String),
    /// Yes or no.
    Bool(bool),
}

/// A bed's result: the row's cells in the order of [`Sweep::columns`], and its region.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The bed's index.
    pub index: usize,
    /// Its region.
    pub region: Region,
    /// Its cells.
    pub cells: Vec<Cell>,
}

/// The parameters of one bed.
struct Params {
    restitution: f64,
    area_density: f64,
    drive: Drive,
}

impl Sweep {
    /// The columns of every row.
    pub fn columns(&self) -> Vec<Column> {
        let mut columns = vec![Column::Bed];
        columns.extend((0..self.axes.len()).map(Column::Axis));
        columns.extend([Column::Closure, Column::Outcome, Column::Region]);
        let swept = |a: Axis| self.axis_index(a).is_some();
        let drive_swept = swept(Axis::HeatInput) || swept(Axis::Temperature);
        for p in [
            Param::Restitution,
            Param::AreaDensity,
            Param::Layers,
            Param::HeatInput,
            Param::Temperature,
        ] {
            // a base driven by a floor condition has no drive column: its q0* is a result
            let base_drive = match self.base.bed.drive() {
                Drive::HeatInput(_) => Some(Param::HeatInput),
                Drive::Temperature(_) => Some(Param::Temperature),
                _ => None,
            };
            let is_drive = matches!(p, Param::HeatInput | Param::Temperature);
            let wanted = if is_drive {
                !drive_swept && Some(p) == base_drive
            } else {
                p.axis().is_none_or(|a| !swept(a))
            };
            if wanted {
                columns.push(Column::Param(p));
            }
        }
        columns.push(Column::Param(Param::FluidizationNumber));
        columns.extend(Quantity::ALL.map(Column::Quantity));
        if !self.base.temperature_model.is_isotropic() {
            columns.extend(
                [
                    Quantity::BottomVerticalTemperature,
                    Quantity::BottomHorizontalTemperature,
                ]
                .map(Column::Quantity),
            );
        }
        columns.push(Column::WithinValidity);
        columns.extend(Counter::ALL.map(Column::Counter));
        columns.push(Column::Message);
        columns
    }

    fn params(&self, values: &[Value], closure: usize) -> Params {
        let mut p = Params {
            restitution: self.closures[closure].restitution(),
            area_density: self.base.bed.area_density(),
            drive: self.base.bed.drive(),
        };
        for (spec, value) in self.axes.iter().zip(values) {
            if let Value::Number(x) = *value {
                match spec.axis {
                    Axis::Restitution => p.restitution = x,
                    Axis::AreaDensity => p.area_density = x,
                    Axis::Layers => {
                        p.area_density = area_density_of_layers(x, STUDY_PACKING_FRACTION)
                    }
                    Axis::HeatInput => p.drive = Drive::HeatInput(x),
                    Axis::Temperature => p.drive = Drive::Temperature(x),
                    Axis::PairCorrelation | Axis::Tolerance => {}
                }
            }
        }
        p
    }

    /// The closure, bed and options of a bed. The pair correlation applies to the dense
    /// closures only, as in `closure_like`.
    fn build(
        &self,
        values: &[Value],
        closure: usize,
        p: &Params,
    ) -> Result<(Box<dyn Closure>, Bed, ProfileOptions), ProfileError> {
        let base = self.closures[closure].as_ref();
        let mut c = if self.axis_index(Axis::Restitution).is_some() {
            base.with_restitution(p.restitution)?
        } else {
            base.try_clone()?
        };
        let mut options = self.base.options.clone();
        for (spec, value) in self.axes.iter().zip(values) {
            match (spec.axis, value) {
                (Axis::PairCorrelation, Value::Name(m)) if c.pair_correlation().is_some() => {
                    c = c.with_parameter("pair_correlation", m.as_str())?;
                }
                (Axis::Tolerance, Value::Number(t)) => options.tolerance = *t,
                _ => {}
            }
        }
        options.validate()?;
        Ok((c, Bed::new(p.area_density, p.drive.clone())?, options))
    }

    /// Solves bed `index` and returns its row. Never fails: a numerical failure of the bed
    /// (and, defensively, a panic inside the solver) is the row's outcome.
    pub fn run(&self, index: usize) -> Row {
        let (values, closure) = self.bed(index);
        let p = self.params(&values, closure);
        let solved = catch_unwind(AssertUnwindSafe(|| {
            let (c, bed, options) = self.build(&values, closure, &p)?;
            self.base
                .temperature_model
                .solve(c.as_ref(), &self.base.sinks, &bed, &options)
        }));
        let result = solved.map_err(|payload| {
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_owned())
        });
        let region = match &result {
            Ok(r) => Region::of(r),
            Err(_) => Region::Failed,
        };
        let outcome = match &result {
            Ok(Ok(_)) => "profile",
            Ok(Err(e)) => e.kind(),
            Err(_) => "panic",
        };
        let name = self.closures[closure].name();
        let profile = result.as_ref().ok().and_then(|r| r.as_ref().ok());
        let mut notes = Vec::new();
        let cells = self
            .columns()
            .into_iter()
            .map(|col| match col {
                Column::Bed => Cell::Count(index),
                Column::Axis(i) => match &values[i] {
                    Value::Number(x) => Cell::Number(*x),
                    Value::Name(n) => Cell::Text(n.clone()),
                },
                Column::Closure => Cell::Text(name.to_owned()),
                Column::Outcome => Cell::Text(outcome.to_owned()),
                Column::Region => Cell::Text(region.name().to_owned()),
                Column::Param(q) => param_cell(q, &p),
                Column::Quantity(q) => match profile.map(|pr| q.value(pr, p.area_density)) {
                    Some(Ok(v)) => Cell::Number(v),
                    Some(Err(note)) => {
                        notes.extend(note);
                        Cell::Empty
                    }
                    None => Cell::Empty,
                },
                Column::WithinValidity => {
                    profile.map_or(Cell::Empty, |pr| Cell::Bool(pr.warnings().is_empty()))
                }
                Column::Counter(c) => profile
                    .and_then(|pr| c.value(pr))
                    .map_or(Cell::Empty, Cell::Count),
                Column::Message => Cell::Empty,
            })
            .collect::<Vec<_>>();
        let message = match (&result, profile) {
            (_, Some(pr)) => {
                notes.extend(pr.warnings().iter().cloned());
                notes.join("; ")
            }
            (Ok(Err(e)), None) => e.to_string(),
            (Err(panic), _) => format!("the solver panicked: {panic}"),
            (Ok(Ok(_)), None) => String::new(),
        };
        let mut cells = cells;
        if let Some(last) = cells.last_mut().filter(|_| !message.is_empty()) {
            *last = Cell::Text(message);
        }
        Row {
            index,
            region,
            cells,
        }
    }
}

/// A bed parameter's cell.
fn param_cell(q: Param, p: &Params) -> Cell {
    let n_layers = layers(p.area_density, STUDY_PACKING_FRACTION);
    let v = match (q, &p.drive) {
        (Param::Restitution, _) => p.restitution,
        (Param::AreaDensity, _) => p.area_density,
        (Param::Layers, _) => n_layers,
        (Param::HeatInput, Drive::HeatInput(x)) | (Param::Temperature, Drive::Temperature(x)) => *x,
        (Param::FluidizationNumber, _) => fluidization_number(n_layers, p.restitution),
        _ => return Cell::Empty,
    };
    if v.is_finite() {
        Cell::Number(v)
    } else {
        Cell::Empty
    }
}
