//! A steady profile as a curve of the profile figure.

use crate::figure::Curve;
use granhydro_integrator::Profile;

/// Heights sampled per profile curve, evenly from the floor to the figure's top.
pub const PROFILE_SAMPLES: usize = 400;

/// A profile's curve for [`profiles_svg`](crate::profiles_svg): n* and T* at
/// [`PROFILE_SAMPLES`] heights from 0 to `z_max` (d; the dense output of the solver), marked
/// with the profile's warnings where it leaves its closure's range of validity. The usual top
/// is [`Profile::view_height`].
pub fn profile_curve(label: String, p: &Profile, z_max: f64) -> Curve {
    Curve {
        label,
        points: p
            .sample(PROFILE_SAMPLES, z_max)
            .iter()
            .map(|pt| (pt.height, pt.density, pt.temperature))
            .collect(),
        outside_validity: p.warnings.clone(),
    }
}
