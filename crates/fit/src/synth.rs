//! Synthetic profile data from the model, for twin experiments: the model profile at given
//! heights (data origin = floor height z0), with Gaussian relative noise of a given size and
//! matching one-sigma columns.

use crate::data::ProfileData;
use granhydro_experiment::rng::SplitMix64;
use granhydro_experiment::table::DataError;
use granhydro_integrator::{CONTINUATION_DEPTH, ColumnState, HeightProfile};

/// Checks the relative one-sigma noise of synthetic data: in (0, [`MAX_NOISE`]] (the one
/// place of the rule; [`synthesize`] applies it, and callers may check before solving).
pub fn check_noise(noise: f64) -> Result<(), SynthError> {
    if noise > 0.0 && noise <= MAX_NOISE {
        Ok(())
    } else {
        Err(SynthError::Noise(noise))
    }
}

/// Checks a floor height z0 in the data's origin (of synthetic data, or the start value of a
/// fit's): what is valid, when it is not.
pub fn check_floor(floor: f64) -> Result<(), &'static str> {
    if floor.is_finite() {
        Ok(())
    } else {
        Err("must be finite")
    }
}

/// Model n*, T* at data height z for floor z0: the profile at z − z0; below the floor its
/// smooth continuation ([`granhydro_integrator::Profile::below_floor`] or its two-temperature twin, clamped at
/// [`CONTINUATION_DEPTH`] below the floor), above the resolved top the top's state. The continuation keeps the model smooth in
/// z0 when a fitted floor rises above the lowest data points: a hard clamp there puts a kink
/// in every such residual, and least squares stalls on it in spurious minima with the floor
/// parked at a data height.
pub fn model_at<P: HeightProfile + ?Sized>(profile: &P, z: f64, floor: f64) -> Option<(f64, f64)> {
    model_state_at(profile, z, floor).map(|s| (s.density, s.temperature))
}

/// [`model_at`] with the model's whole state there (T_z*, T_x* of two temperatures).
pub fn model_state_at<P: HeightProfile + ?Sized>(
    profile: &P,
    z: f64,
    floor: f64,
) -> Option<ColumnState> {
    let zz = (z - floor).clamp(-CONTINUATION_DEPTH, profile.resolved_top_height());
    if zz < 0.0 {
        profile.state_below_floor(zz)
    } else {
        profile.state_at(zz)
    }
}

/// Why synthetic data could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// The noise is not a relative one-sigma size in (0, [`MAX_NOISE`]].
    #[error(
        "noise = {0}: give a relative one-sigma noise in (0, {MAX_NOISE}] (0 would write error \
         bars of 0, which no fit accepts)"
    )]
    Noise(f64),
    /// A height outside the profile: below the floor or above its resolved top.
    #[error(
        "height {z:?} is outside the profile, which spans [{floor:?}, {top:?}] in the data's \
         origin (floor z0 to the resolved top): give heights within it"
    )]
    OutsideProfile {
        /// The height, data origin.
        z: f64,
        /// The floor, data origin.
        floor: f64,
        /// The resolved top, data origin.
        top: f64,
    },
    /// The data break a rule of measured profiles ([`ProfileData::parse`]), e.g. a noise draw
    /// made a density negative; `line` is the line of the CSV [`to_csv`] writes.
    #[error("the synthetic data would be refused as data: {0}")]
    Data(#[from] DataError),
}

/// The largest relative noise [`synthesize`] accepts: at 0.2 a negative value is a 5σ draw.
pub const MAX_NOISE: f64 = 0.2;

/// Noisy data at `heights` (data origin) from a profile with floor `floor`: n and T each
/// multiplied by 1 + noise·N(0, 1), with n_err = noise·n, T_err = noise·T of the model. The
/// result obeys the rules of measured data ([`ProfileData::parse`]: heights increasing, values
/// positive), checked on the CSV it is written as, or the error says which rule it breaks.
pub fn synthesize<P: HeightProfile + ?Sized>(
    profile: &P,
    heights: &[f64],
    floor: f64,
    noise: f64,
    rng: &mut SplitMix64,
) -> Result<ProfileData, SynthError> {
    check_noise(noise)?;
    let top = floor + profile.resolved_top_height();
    if let Some(&z) = heights.iter().find(|&&z| !(z >= floor && z <= top)) {
        return Err(SynthError::OutsideProfile { z, floor, top });
    }
    let mut d = ProfileData {
        z: Vec::new(),
        n: Vec::new(),
        t: Vec::new(),
        n_err: Some(Vec::new()),
        t_err: Some(Vec::new()),
    };
    for &z in heights {
        let Some((n, t)) = model_at(profile, z, floor) else {
            continue;
        };
        d.z.push(z);
        d.n.push(n * (1.0 + noise * rng.normal()));
        d.t.push(t * (1.0 + noise * rng.normal()));
        d.n_err.as_mut().expect("set").push(noise * n);
        d.t_err.as_mut().expect("set").push(noise * t);
    }
    ProfileData::parse(&to_csv(&d), "the synthetic data")?;
    Ok(d)
}

/// The data as CSV with the header `z,n,T` and the error columns `n_err`, `T_err` the data has
/// (absent errors are left out, never written as NaN).
pub fn to_csv(d: &ProfileData) -> String {
    let mut out = String::from("z,n,T");
    for (name, e) in [("n_err", &d.n_err), ("T_err", &d.t_err)] {
        if e.is_some() {
            out.push(',');
            out.push_str(name);
        }
    }
    out.push('\n');
    for i in 0..d.z.len() {
        out.push_str(&format!("{:.10e},{:.10e},{:.10e}", d.z[i], d.n[i], d.t[i]));
        for e in [&d.n_err, &d.t_err].into_iter().flatten() {
            out.push_str(&format!(",{:.6e}", e[i]));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(errors: bool) -> ProfileData {
        let e = errors.then(|| vec![0.01, 0.02]);
        ProfileData {
            z: vec![0.5, 1.5],
            n: vec![0.3, 0.2],
            t: vec![2.0, 1.5],
            n_err: e.clone(),
            t_err: e,
        }
    }

    #[test]
    fn csv_round_trips_with_and_without_errors_and_never_writes_nan() {
        for errors in [true, false] {
            let text = to_csv(&data(errors));
            assert!(!text.contains("NaN"), "{text}");
            let header = text.lines().next().unwrap();
            assert_eq!(header, if errors { "z,n,T,n_err,T_err" } else { "z,n,T" });
            let back = ProfileData::parse(&text, "synth.csv").unwrap();
            assert_eq!(back.z, vec![0.5, 1.5]);
            assert_eq!(back.t, vec![2.0, 1.5]);
            assert_eq!(back.n_err.is_some(), errors);
            assert_eq!(back.t_err.is_some(), errors);
        }
    }

    /// The model is smooth in the floor z0 where z0 passes a data height: the one-sided
    /// derivatives of n* and T* with respect to z0 agree there (a clamp at the floor made them
    /// jump from −dn/dz to 0, and least squares stalled on that kink).
    #[test]
    fn the_model_is_smooth_in_the_floor_across_a_data_height() {
        let gd = granhydro_closures::closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
        let p = granhydro_integrator::solve(
            gd.as_ref(),
            3.42,
            3.4,
            &granhydro_integrator::ProfileOptions::with_tolerance(1e-10),
        )
        .unwrap();
        let (z, h) = (0.7, 1e-4);
        let at = |floor: f64| model_at(&p, z, floor).unwrap();
        let (below, mid, above) = (at(z - h), at(z), at(z + h));
        let left = [(mid.0 - below.0) / h, (mid.1 - below.1) / h];
        let right = [(above.0 - mid.0) / h, (above.1 - mid.1) / h];
        for k in 0..2 {
            let scale = left[k].abs().max(1e-3);
            assert!(
                (left[k] - right[k]).abs() < 1e-2 * scale,
                "component {k}: left {} right {}",
                left[k],
                right[k]
            );
        }
        assert!(
            left[0] < 0.0,
            "raising the floor lowers n* at a height below the peak"
        );
    }
}
