//! Ensembles: independent runs of one bed (the same spec, different seeds) combined into one
//! profile whose error bars come from the spread between the runs as well as from the blocks
//! within each.
//!
//! Each run r has, per height bin, an estimate x_r over B_r blocks and its block error σ_r, so
//! its block means y_rb scatter about x_r by Σ_b (y_rb − x_r)² = σ_r² B_r (B_r − 1)
//! ([`crate::observe::blocks`]). The ensemble treats all N = Σ B_r blocks as one set of block
//! means: x̄ = Σ B_r x_r / N and
//!
//!   σ² = [Σ_r σ_r² B_r (B_r − 1) + Σ_r B_r (x_r − x̄)²] / (N (N − 1)),
//!
//! the blocking estimate of Flyvbjerg & Petersen (J. Chem. Phys. 91, 461 (1989)) over the
//! pooled blocks: a systematic difference between runs (a run not yet steady, a seed-dependent
//! state) widens the error instead of hiding in the per-run bars. Exact when every block holds
//! the same number of samples (the runs' sampling is regular), as the per-run errors are.

use crate::observe::{Profiles, ThermalBin};

/// One run's value in a bin: the estimate, its block error and the blocks behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunValue {
    /// The run's estimate (`None`: the run has none in this bin, e.g. no grain visited it).
    pub value: Option<f64>,
    /// Its block error (`None` with fewer than two blocks with data).
    pub error: Option<f64>,
    /// Complete blocks behind the estimate.
    pub blocks: usize,
}

/// The pooled estimate and error of the runs that have a value (module docs), each weighted by
/// its blocks; the error is `None` unless every such run has one and the pool has two blocks.
pub fn pool(runs: &[RunValue]) -> (Option<f64>, Option<f64>) {
    let with: Vec<&RunValue> = runs.iter().filter(|r| r.value.is_some()).collect();
    let n: f64 = with.iter().map(|r| r.blocks as f64).sum();
    if with.is_empty() || n <= 0.0 {
        return (None, None);
    }
    let value = |r: &RunValue| r.value.unwrap_or(0.0);
    let mean = with.iter().map(|r| r.blocks as f64 * value(r)).sum::<f64>() / n;
    let mut squares = 0.0;
    for r in &with {
        let b = r.blocks as f64;
        let Some(e) = r.error else {
            return (Some(mean), None);
        };
        squares += e * e * b * (b - 1.0) + b * (value(r) - mean).powi(2);
    }
    let error = (n > 1.0).then(|| (squares / (n * (n - 1.0))).sqrt());
    (Some(mean), error)
}

/// Why runs cannot be combined.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EnsembleError {
    /// No run given.
    #[error("an ensemble needs at least one run")]
    Empty,
    /// The runs' height bins differ (another bin width, area or floor: not one bed).
    #[error(
        "the runs are not of one bed: their height bins or cross-sections differ (bin width \
         {first} d against {other} d, or another floor or area)"
    )]
    Bins {
        /// The first run's bin width.
        first: f64,
        /// The differing run's.
        other: f64,
    },
}

/// A run's bin k as a value: beyond its last bin a run saw no grain there (n = 0, exactly, over
/// all its blocks; no temperature).
fn at(values: &[f64], errors: &[Option<f64>], k: usize, blocks: usize) -> RunValue {
    RunValue {
        value: Some(values.get(k).copied().unwrap_or(0.0)),
        error: errors.get(k).copied().unwrap_or(Some(0.0)),
        blocks,
    }
}

fn at_option(values: &[Option<f64>], errors: &[Option<f64>], k: usize, blocks: usize) -> RunValue {
    RunValue {
        value: values.get(k).copied().flatten(),
        error: errors.get(k).copied().flatten(),
        blocks,
    }
}

/// The profiles of runs of one bed combined bin by bin ([`pool`]): n, T_z, T_x, T and their
/// errors; ⟨v_z⟩ pooled without error; `blocks` the pooled count; `fraction_above` weighted by
/// blocks. The bins run to the highest any run reached.
pub fn combine_profiles(runs: &[&Profiles]) -> Result<Profiles, EnsembleError> {
    let first = runs.first().ok_or(EnsembleError::Empty)?;
    let same = |p: &Profiles| {
        p.bin_width == first.bin_width
            && p.area == first.area
            && p.z.first().zip(first.z.first()).is_none_or(|(a, b)| a == b)
    };
    if let Some(p) = runs.iter().find(|p| !same(p)) {
        return Err(EnsembleError::Bins {
            first: first.bin_width,
            other: p.bin_width,
        });
    }
    let longest = runs
        .iter()
        .max_by_key(|p| p.z.len())
        .copied()
        .unwrap_or(first);
    let blocks: usize = runs.iter().map(|p| p.blocks).sum();
    let mut out = Profiles::empty(first.bin_width, first.area, blocks);
    out.z = longest.z.clone();
    out.fraction_above = runs
        .iter()
        .map(|p| p.fraction_above * p.blocks as f64)
        .sum::<f64>()
        / (blocks.max(1) as f64);
    for k in 0..out.z.len() {
        let n = pool(
            &runs
                .iter()
                .map(|p| at(&p.n, &p.n_err, k, p.blocks))
                .collect::<Vec<_>>(),
        );
        out.n.push(n.0.unwrap_or(0.0));
        out.n_err.push(n.1);
        let column = |v: fn(&Profiles) -> &[Option<f64>], e: fn(&Profiles) -> &[Option<f64>]| {
            pool(
                &runs
                    .iter()
                    .map(|p| at_option(v(p), e(p), k, p.blocks))
                    .collect::<Vec<_>>(),
            )
        };
        let (tz, tze) = column(|p| &p.t_z, |p| &p.t_z_err);
        let (tx, txe) = column(|p| &p.t_x, |p| &p.t_x_err);
        let (t, te) = column(|p| &p.t, |p| &p.t_err);
        let (vz, _) = column(|p| &p.v_z_mean, |_| &[]);
        out.t_z.push(tz);
        out.t_z_err.push(tze);
        out.t_x.push(tx);
        out.t_x_err.push(txe);
        out.t.push(t);
        out.t_err.push(te);
        out.v_z_mean.push(vz);
    }
    Ok(out)
}

/// The thermal temperatures of runs of one bed combined bin by bin over `bins` bins (the
/// combined profile's; [`pool`] with each run's `blocks`): T_z,th and T_th with errors, the
/// all-phase T_z and T_x pooled without error.
pub fn combine_thermal(
    runs: &[(&[Option<ThermalBin>], usize)],
    bins: usize,
) -> Vec<Option<ThermalBin>> {
    (0..bins)
        .map(|k| {
            let at: Vec<(Option<ThermalBin>, usize)> = runs
                .iter()
                .map(|(t, b)| (t.get(k).copied().flatten(), *b))
                .collect();
            let field = |f: fn(&ThermalBin) -> (f64, Option<f64>)| {
                pool(
                    &at.iter()
                        .map(|(t, b)| RunValue {
                            value: t.map(|t| f(&t).0),
                            error: t.and_then(|t| f(&t).1),
                            blocks: *b,
                        })
                        .collect::<Vec<_>>(),
                )
            };
            let (t_z_th, t_z_th_err) = field(|t| (t.t_z_th, t.t_z_th_err));
            let (t_th, t_th_err) = field(|t| (t.t_th, t.t_th_err));
            let (t_z, _) = field(|t| (t.t_z, None));
            let (t_x, _) = field(|t| (t.t_x, None));
            Some(ThermalBin {
                t_z: t_z?,
                t_z_th: t_z_th?,
                t_x: t_x?,
                t_th: t_th?,
                t_z_th_err,
                t_th_err,
            })
        })
        .collect()
}

/// One run as an ensemble takes it: its seed, its summary ([`crate::Results::summary_json`]),
/// its profiles and, on a vibrating floor, its thermal temperatures per height bin.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Its summary object.
    pub summary: &'a serde_json::Value,
    /// Its profiles (a bed).
    pub profiles: Option<&'a Profiles>,
    /// Its thermal temperatures, aligned with the profiles' bins.
    pub thermal: Option<&'a [Option<ThermalBin>]>,
}

/// An ensemble's combined result: the summary (`seeds`, every run's summary as `runs`, the
/// mean and standard error of the mean over the runs of `heat_input`, `power_input` and
/// `impact_velocity` as `KEY` and `KEY_err`, the pooled `blocks` and
/// `profile_fraction_above`), the pooled profiles and thermal temperatures.
#[derive(Clone, Debug, PartialEq)]
pub struct Combined {
    /// The summary object.
    pub summary: serde_json::Value,
    /// The pooled profiles (when every run has some).
    pub profiles: Option<Profiles>,
    /// The pooled thermal temperatures (when every run has them).
    pub thermal: Option<Vec<Option<ThermalBin>>>,
}

/// Mean and standard error of the mean (`None` for one value).
fn mean_and_error(values: &[f64]) -> (f64, Option<f64>) {
    let r = values.len() as f64;
    let mean = values.iter().sum::<f64>() / r;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (r - 1.0);
    (mean, (values.len() > 1).then(|| (var / r).sqrt()))
}

/// Runs of one bed combined (module docs): the one place the CLI's and Python's ensembles are
/// combined.
pub fn combine(runs: &[Run<'_>]) -> Result<Combined, EnsembleError> {
    if runs.is_empty() {
        return Err(EnsembleError::Empty);
    }
    let mut summary = serde_json::json!({
        "seeds": runs.iter().map(|r| r.seed).collect::<Vec<_>>(),
        "runs": runs.iter().map(|r| r.summary).collect::<Vec<_>>(),
    });
    for key in ["heat_input", "power_input", "impact_velocity"] {
        let values: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.summary[key].as_f64())
            .collect();
        if values.len() == runs.len() {
            let (mean, error) = mean_and_error(&values);
            summary[key] = mean.into();
            summary[format!("{key}_err")] = error.into();
        }
    }
    let profiles: Vec<&Profiles> = runs.iter().filter_map(|r| r.profiles).collect();
    if profiles.len() < runs.len() {
        return Ok(Combined {
            summary,
            profiles: None,
            thermal: None,
        });
    }
    let combined = combine_profiles(&profiles)?;
    let thermal: Vec<(&[Option<ThermalBin>], usize)> = runs
        .iter()
        .filter_map(|r| Some((r.thermal?, r.profiles?.blocks)))
        .collect();
    let thermal =
        (thermal.len() == runs.len()).then(|| combine_thermal(&thermal, combined.z.len()));
    summary["blocks"] = combined.blocks.into();
    summary["profile_fraction_above"] = combined.fraction_above.into();
    Ok(Combined {
        summary,
        profiles: Some(combined),
        thermal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_blocks_of_identical_runs_give_the_blocking_error() {
        // two runs of 4 blocks with block means 1, 2, 3, 4 each: pooled 8 blocks
        let means = [1.0, 2.0, 3.0, 4.0];
        let m = 2.5;
        let var: f64 = means.iter().map(|y| (y - m) * (y - m)).sum();
        let sigma = (var / (4.0 * 3.0)).sqrt();
        let run = RunValue {
            value: Some(m),
            error: Some(sigma),
            blocks: 4,
        };
        let (v, e) = pool(&[run, run]);
        assert_eq!(v, Some(2.5));
        let direct = (2.0 * var / (8.0 * 7.0)).sqrt();
        assert!((e.unwrap() - direct).abs() < 1e-15);
    }

    #[test]
    fn a_spread_between_runs_widens_the_error() {
        // blocks 1,2,3,4 and 11,12,13,14: the pooled set of eight block means
        let a = RunValue {
            value: Some(2.5),
            error: Some((5.0f64 / 12.0).sqrt()),
            blocks: 4,
        };
        let b = RunValue {
            value: Some(12.5),
            ..a
        };
        let (v, e) = pool(&[a, b]);
        assert_eq!(v, Some(7.5));
        let all = [1.0, 2.0, 3.0, 4.0, 11.0, 12.0, 13.0, 14.0];
        let var: f64 = all.iter().map(|y: &f64| (y - 7.5).powi(2)).sum();
        assert!((e.unwrap() - (var / 56.0).sqrt()).abs() < 1e-14);
        // the same blocks without the offset between the runs: 4.6 times narrower
        let same = pool(&[a, a]).1.unwrap();
        assert!(e.unwrap() > 4.0 * same);
    }

    #[test]
    fn runs_without_a_value_are_left_out_and_none_gives_none() {
        let a = RunValue {
            value: Some(1.0),
            error: Some(0.1),
            blocks: 10,
        };
        let empty = RunValue {
            value: None,
            error: None,
            blocks: 10,
        };
        assert_eq!(pool(&[a, empty]).0, Some(1.0));
        assert_eq!(pool(&[empty, empty]), (None, None));
        assert_eq!(pool(&[]), (None, None));
    }
}
