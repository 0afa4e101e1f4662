//! The fits and predictions of `granhydro report`, all through the study fit of
//! `granhydro_fit::study` (the same residuals `granhydro fit` minimizes):
//!
//! - a group's joint fit per closure: per bed z0 and q0*, one shared ε (free, or fixed at the
//!   simulation's value);
//! - each bed's share of χ² at the fitted parameters (the residuals of its own heights), so
//!   closures can be ranked bed by bed: with the same two parameters per bed, the per-bed AIC
//!   χ²_b + 2·2 orders closures as χ²_b does;
//! - the prediction: the profile at the true ε and the simulated heat input q0* (summary.json),
//!   no parameter fitted, with the model's floor z0 = 1/2 (a grain centre on the floor's mean
//!   surface), and again with z0 alone chosen to minimize the bed's χ² (one parameter).

use crate::bed::SimBed;
use granhydro_closures::closure_by_name;
use granhydro_fit::data::ProfileData;
use granhydro_fit::study::{Dataset, Study, StudyFit, StudyModel, fit_study};
use granhydro_fit::synth::model_state_at;
use granhydro_integrator::{
    Bed, Drive, ModelProfile, ProfileOptions, Sinks, TwoTemperatureOptions, solve_floor,
    solve_floor_two_temperature, solve_two_temperature, solve_with_sinks,
};
use granhydro_lsq::Model;

/// The variants of the height rule the report tries: (lower cut above the floor's reach in d,
/// bound on the local Knudsen number).
pub const RULE_VARIANTS: [(f64, f64); 7] = [
    (0.0, 0.1),
    (0.0, 0.2),
    (0.0, 0.5),
    (0.0, 1.0),
    (0.0, 2.0),
    (1.0, 0.5),
    (2.0, 0.5),
];

/// One closure's joint fit (ε free) of `beds` with the heights of one rule variant.
pub struct VariantFit {
    /// (margin, Kn bound).
    pub rule: (f64, f64),
    /// Per closure: the fit, or why it failed.
    pub fits: Vec<Result<VariantResult, String>>,
}

/// What the report shows of a rule variant's fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariantResult {
    /// The fitted ε and its standard error.
    pub restitution: f64,
    pub stderr: Option<f64>,
    /// χ²/dof.
    pub reduced_chi2: f64,
    /// Residuals (two per height).
    pub residuals: usize,
}

/// The study of `beds` with the heights of rule (`margin`, `knudsen_max`), ε free from `start`.
fn variant_study(
    beds: &[SimBed],
    margin: f64,
    knudsen_max: f64,
    start: f64,
) -> Result<Study, String> {
    let mut datasets = Vec::new();
    for b in beds {
        let text = b.fit_csv(&b.bins_between(margin, knudsen_max));
        let data = ProfileData::parse(&text, &b.name).map_err(|e| e.to_string())?;
        if data.z.len() < 3 {
            return Err(format!("{}: fewer than 3 heights", b.name));
        }
        let bed = Bed::new(b.area_density(), Drive::HeatInput(b.floor.heat_input))
            .map_err(|e| e.to_string())?;
        datasets.push(Dataset {
            name: b.name.clone(),
            bed,
            floor: PREDICTED_FLOOR,
            normalize: false,
            data,
        });
    }
    Ok(Study {
        closure: closure_by_name("garzo-dufty", Some(start), None).map_err(|e| e.to_string())?,
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets,
    })
}

/// The joint fits (ε free) of every closure under every rule of [`RULE_VARIANTS`].
pub fn rule_variants(beds: &[SimBed], closures: &[String], start: f64) -> Vec<VariantFit> {
    RULE_VARIANTS
        .iter()
        .map(|&(margin, kn)| {
            let fits = match variant_study(beds, margin, kn, start) {
                Ok(study) => closures
                    .iter()
                    .map(|c| {
                        let f = fit_study(&study, Some(c), None).map_err(|e| e.to_string())?;
                        let e = &f.result.parameters[0];
                        Ok(VariantResult {
                            restitution: e.value,
                            stderr: e.stderr,
                            reduced_chi2: f.result.reduced_chi2,
                            residuals: f.result.dof + f.result.parameters.len(),
                        })
                    })
                    .collect(),
                Err(e) => vec![Err(e); closures.len()],
            };
            VariantFit {
                rule: (margin, kn),
                fits,
            }
        })
        .collect()
}

/// The predicted floor height of the model, d above the floor's mean surface (grain centres).
pub const PREDICTED_FLOOR: f64 = 0.5;

/// Where the best z0 of a prediction is searched: from the first (d) to the floor's reach plus
/// the second. A best z0 at the lower end means the data want the model's floor lower still.
pub const BEST_FLOOR_RANGE: (f64, f64) = (-5.0, 1.0);

/// One closure's joint fit of a group.
pub struct ClosureFit {
    /// The closure's registry name.
    pub closure: String,
    /// The fit, or why it failed.
    pub outcome: Result<FittedGroup, String>,
}

/// A successful joint fit.
pub struct FittedGroup {
    /// The study fit.
    pub fit: StudyFit,
    /// χ² of each bed's residuals at the fitted parameters.
    pub bed_chi2: Vec<f64>,
}

/// The residual count of each data set of `study` (n and T at every height).
pub fn residual_counts(study: &Study) -> Vec<usize> {
    study.datasets.iter().map(|d| 2 * d.data.z.len()).collect()
}

/// χ² of each data set at parameters `x` (the study's layout) for closure `name`.
pub fn bed_chi2(study: &Study, name: &str, x: &[f64]) -> Result<Vec<f64>, String> {
    let model = StudyModel::new(study, Some(name)).map_err(|e| e.to_string())?;
    let mut r = vec![0.0; model.residual_count()];
    model.residuals(x, &mut r).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut at = 0;
    for n in residual_counts(study) {
        out.push(r[at..at + n].iter().map(|v| v * v).sum());
        at += n;
    }
    Ok(out)
}

/// Fits `study` with every closure of `closures`.
pub fn fit_closures(study: &Study, closures: &[String]) -> Vec<ClosureFit> {
    closures
        .iter()
        .map(|name| {
            let outcome = fit_study(study, Some(name), None)
                .map_err(|e| e.to_string())
                .and_then(|fit| {
                    let x: Vec<f64> = fit.result.parameters.iter().map(|p| p.value).collect();
                    let bed_chi2 = bed_chi2(study, name, &x)?;
                    Ok(FittedGroup { fit, bed_chi2 })
                });
            ClosureFit {
                closure: name.clone(),
                outcome,
            }
        })
        .collect()
}

/// One bed's prediction by one closure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    /// χ² with z0 = [`PREDICTED_FLOOR`].
    pub chi2: f64,
    /// The z0 that minimizes the bed's χ², d.
    pub best_floor: f64,
    /// χ² there.
    pub best_chi2: f64,
}

/// The predictions of closure `name` for every bed of `study` (whose ε must be the true one and
/// whose start heat inputs the simulated q0*): per bed, or why it failed.
pub fn predict(study: &Study, name: &str, beds: &[SimBed]) -> Vec<Result<Predicted, String>> {
    let layout = study.layout();
    let mut x: Vec<f64> = match study.parameters() {
        Ok(p) => p.iter().map(|p| p.value).collect(),
        Err(e) => return vec![Err(e.to_string()); beds.len()],
    };
    for at in &layout {
        x[at.floor] = PREDICTED_FLOOR;
    }
    let at_floor = match bed_chi2(study, name, &x) {
        Ok(c) => c,
        Err(e) => return vec![Err(e); beds.len()],
    };
    layout
        .iter()
        .zip(beds)
        .enumerate()
        .map(|(i, (at, bed))| {
            let mut y = x.clone();
            let mut chi2 = |z0: f64| {
                y[at.floor] = z0;
                bed_chi2(study, name, &y).map(|c| c[i])
            };
            let (best_floor, best_chi2) = golden_minimum(
                &mut chi2,
                BEST_FLOOR_RANGE.0,
                bed.floor_reach() + BEST_FLOOR_RANGE.1,
            )?;
            Ok(Predicted {
                chi2: at_floor[i],
                best_floor,
                best_chi2,
            })
        })
        .collect()
}

/// How far a prediction with nothing fitted lies from a simulated bed: the RMS relative
/// deviation of n and of T over the fitted heights (0.05 is 5 %).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionError {
    /// (Σ_i ((n_model − n_i)/n_i)² / M)^{1/2} over the M fitted heights.
    pub rms_n: f64,
    /// The same for T (the bed's observable: all-phase T or thermal T_th).
    pub rms_t: f64,
    /// For a two-temperature prediction, the same for T_z (all-phase or thermal, as the bed's
    /// observable) and for T_x.
    pub rms_t_z: Option<f64>,
    pub rms_t_x: Option<f64>,
    /// The heat input q0* the prediction was solved with.
    pub heat_input: f64,
}

/// Where a prediction takes its heat input from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloorCondition {
    /// The simulated q0* (the floor's measured input).
    Simulated,
    /// The kinetic floor condition of a sine floor (`granhydro_integrator::SineFloor`, the
    /// full collision integral), self-consistent with the model's own state at its floor
    /// (`granhydro_integrator::solve_floor`): predicted from the drive alone.
    Kinetic,
    /// Its small-amplitude (V²) form (`granhydro_integrator::SmallAmplitudeFloor`), made
    /// self-consistent the same way.
    SmallAmplitude,
}

/// Which energy sinks a prediction's model has besides the collisional cooling
/// (docs/physics/sinks.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SinkChoice {
    /// None: the study's model.
    None,
    /// The bed's tube ([`SimBed::sinks`]; sinks.md eq. (S5)).
    SideWall,
}

/// Which temperatures a prediction's model carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Temperatures {
    /// One isotropic T (the study's model).
    One,
    /// T_z and T_x apart, with their collisional exchange (docs/physics/two-temperature.md).
    Two,
}

/// A model variant of the predictions (the closure is chosen beside it): its sinks, its floor
/// condition and its temperature model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variant {
    /// The energy sinks.
    pub sink: SinkChoice,
    /// Where the heat input comes from.
    pub floor: FloorCondition,
    /// One temperature or two.
    pub temperatures: Temperatures,
}

/// The number of model variants: 2 sink choices × 3 floor conditions × 2 temperature models.
pub const VARIANT_COUNT: usize = 12;

/// The model variants a report predicts with, in its order: every temperature model with every
/// sink choice with every floor condition.
pub const VARIANTS: [Variant; VARIANT_COUNT] = {
    let temperatures = [Temperatures::One, Temperatures::Two];
    let sinks = [SinkChoice::None, SinkChoice::SideWall];
    let floors = [
        FloorCondition::Simulated,
        FloorCondition::Kinetic,
        FloorCondition::SmallAmplitude,
    ];
    let mut out = [Variant {
        sink: SinkChoice::None,
        floor: FloorCondition::Simulated,
        temperatures: Temperatures::One,
    }; VARIANT_COUNT];
    let mut i = 0;
    while i < VARIANT_COUNT {
        out[i] = Variant {
            sink: sinks[(i / 3) % 2],
            floor: floors[i % 3],
            temperatures: temperatures[i / 6],
        };
        i += 1;
    }
    out
};

/// The profile of a prediction with nothing fitted and the heat input it was solved with.
#[derive(Clone, Debug)]
pub struct PredictedProfile {
    /// The solved model.
    pub model: ModelProfile,
    /// q0*.
    pub heat_input: f64,
}

/// The tolerance of every prediction's solve.
const PREDICTION_TOLERANCE: f64 = 1e-10;

/// The prediction of closure `name` (built like the study's closure `base`, at its ε: the true
/// one) for `bed` in model `variant`: the profile solved from the bed's n_A* and the heat input
/// of the variant's floor condition at tolerance 1e-10, nothing fitted.
pub fn predicted_profile(
    name: &str,
    base: &dyn granhydro_closures::Closure,
    bed: &SimBed,
    variant: Variant,
) -> Result<PredictedProfile, String> {
    let closure = granhydro_closures::closure_like(name, base).map_err(|e| e.to_string())?;
    let sinks = bed.sinks(variant.sink)?;
    let options = ProfileOptions::with_tolerance(PREDICTION_TOLERANCE);
    let (c, n_a) = (closure.as_ref(), bed.area_density());
    let floor = bed.floor_model(variant.floor)?;
    let two = TwoTemperatureOptions::default();
    let q0 = bed.floor.heat_input;
    let (heat_input, model) = match (variant.temperatures, floor) {
        (Temperatures::One, None) => solve_with_sinks(c, &sinks, n_a, q0, &options, None)
            .map(|p| (p.heat_input, ModelProfile::One(p))),
        (Temperatures::One, Some(f)) => solve_floor(c, &sinks, n_a, f.as_ref(), &options)
            .map(|p| (p.heat_input, ModelProfile::One(p))),
        (Temperatures::Two, None) => {
            solve_two_temperature(c, &sinks, n_a, q0, &options, &two, None)
                .map(|p| (p.heat_input, ModelProfile::Two(p)))
        }
        (Temperatures::Two, Some(f)) => {
            solve_floor_two_temperature(c, &sinks, n_a, f.as_ref(), &options, &two)
                .map(|p| (p.heat_input, ModelProfile::Two(p)))
        }
    }
    .map_err(|e| e.to_string())?;
    Ok(PredictedProfile { model, heat_input })
}

/// The prediction error of `predicted` against `bed` (as its observable sees it) over its
/// heights `bins`, the model compared at z − [`PREDICTED_FLOOR`].
pub fn prediction_error(
    predicted: &PredictedProfile,
    bed: &SimBed,
    bins: &[usize],
) -> Result<PredictionError, String> {
    let (mut sn, mut st, mut sz, mut sx) = (0.0, 0.0, 0.0, 0.0);
    let mut two = false;
    let sq = |model: f64, sim: f64| ((model - sim) / sim).powi(2);
    for &i in bins {
        let b = &bed.bins[i];
        let m = model_state_at(&predicted.model, b.z, PREDICTED_FLOOR)
            .ok_or_else(|| format!("no model value at z = {} d", b.z))?;
        sn += sq(m.density, b.n);
        st += sq(m.temperature, b.temperature());
        if let Some((t_z, t_x)) = m.components {
            two = true;
            sz += sq(t_z, b.t_z);
            sx += sq(t_x, b.t_x);
        }
    }
    let m = bins.len().max(1) as f64;
    let rms = |sum: f64| (sum / m).sqrt();
    Ok(PredictionError {
        rms_n: rms(sn),
        rms_t: rms(st),
        rms_t_z: two.then(|| rms(sz)),
        rms_t_x: two.then(|| rms(sx)),
        heat_input: predicted.heat_input,
    })
}

/// The minimum of f on [a, b] by golden-section search to 1e-4 (f unimodal there; a bed's χ²
/// against its floor height is, near its minimum).
fn golden_minimum(
    f: &mut dyn FnMut(f64) -> Result<f64, String>,
    mut a: f64,
    mut b: f64,
) -> Result<(f64, f64), String> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > 1e-4 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d)?;
        }
    }
    Ok(if fc < fd { (c, fc) } else { (d, fd) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_section_finds_a_parabolas_minimum() {
        let mut f = |x: f64| Ok((x - 0.3).powi(2) + 2.0);
        let (x, y) = golden_minimum(&mut f, -1.0, 2.0).expect("finite");
        assert!((x - 0.3).abs() < 1e-4 && (y - 2.0).abs() < 1e-8);
    }
}
