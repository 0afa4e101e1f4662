//! The energy a vibrating floor gives the grains that strike it: a floor condition that predicts
//! the heat input q0 from the drive and the bed's state at the floor, instead of fitting it.
//!
//! # The model
//!
//! The floor moves as z_f = A sin ωt (velocity u = Aω cos ωt, peak V = Aω) and is much heavier
//! than a grain; a grain with vertical velocity c < u reaches it with approach speed w = u − c > 0
//! and leaves with c' = u + ε_w w (normal restitution ε_w). Its kinetic energy changes by
//!
//!   ΔE = m/2 (c'² − c²) = (1 + ε_w) m u w − (1 − ε_w²) m w²/2.
//!
//! With the grains next to the floor a gas at contact density n_c and temperature T whose
//! vertical velocities are Maxwellian and uncorrelated with the floor's phase (molecular chaos
//! at the wall; the kinetic picture behind the floor conditions of McNamara & Luding, Phys.
//! Rev. E 58, 813 (1998) and Kumaran, Phys. Rev. E 59, 4188 (1999)), grains of approach speed
//! in (w, w + dw) strike a unit area at the rate n_c g(u − w) w dw, g the one-dimensional
//! Maxwellian of variance T/m. The net energy flux into the bed, averaged over the phase, is
//! (derived here from that collision integral; the simulation is the arbiter)
//!
//!   q0 = ⟨ n_c ∫_0^∞ g(u − w) w [(1 + ε_w) m u w − (1 − ε_w²) m w²/2] dw ⟩_φ,
//!
//! the floor's work less its own inelastic loss: the quantity `granhydro simulate` reports as
//! `heat_input`. Its limits (tests): a static floor (V = 0) takes q0 = −(1 − ε_w²) n_c
//! (2/π)^{1/2} T^{3/2}/2, its inelastic loss; an elastic floor at small amplitude gives q0 =
//! n_c V² (2T/π)^{1/2}, the energy input ∝ V² of the dilute theories. No small-amplitude expansion is made here: the integrals are
//! evaluated as they stand, so the condition holds at Γ = 15, where V is comparable to T^{1/2}.
//!
//! For hard spheres at a hard wall the contact theorem gives n_c = p/T, p the normal pressure:
//! in a bed at rest on average, the weight of the grains above (the column mass, p* = n_A* at
//! the floor). Units: m = d = g = 1; T in m g d, velocities in (g d)^{1/2}, q0 in m (g/d)^{3/2}.
//! The derivation, its limits and its record against the simulation: docs/physics/floor.md.
//!
//! # The small-amplitude form
//!
//! Expanding the collision integral to second order in the floor's velocity (g(u − w) = g(w) −
//! u g'(w) + u² g''(w)/2, ⟨u⟩ = 0, ⟨u²⟩ = V²/2, and ∫_0^∞ g w dw = (T/2π)^{1/2}, ∫_0^∞ g w³ dw =
//! 2 T (T/2π)^{1/2} with their derivatives integrated by parts) gives
//!
//!   q0 ≈ n_c (T/2π)^{1/2} [ (1 + ε_w) (1 − ¾ (1 − ε_w)) V² − (1 − ε_w²) T ],
//!
//! the energy input ∝ V² T^{1/2} of the dilute theories of vibrated beds (McNamara & Luding
//! 1998, Kumaran 1999) less the floor's inelastic loss: [`small_amplitude_floor_flux`]. It is
//! exact as V/T^{1/2} → 0 (a test against the full integral) and a model beyond.
//!
//! # Floor conditions in the model layer
//!
//! A [`FloorCondition`] gives the heat input from the bed's state at the floor, registered by
//! name like a closure: [`SineFloor`] (the full integral, `"sine-floor"`) and
//! [`SmallAmplitudeFloor`] (its V² form, `"small-amplitude-floor"`). [`solve_floor`] makes a
//! condition self-consistent with a model's own profile: the q0* for which the input from the
//! profile's floor state (T(0), n_c = n_A*/T(0)) is q0* itself. Nothing is fitted.

use crate::{Profile, ProfileError, ProfileOptions, Sinks};
use granhydro_closures::Closure;
use granhydro_ode::{Sample, brent_with_ftol};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Phase points of the average over the floor's cycle (trapezoidal rule, spectrally accurate
/// for the periodic integrand).
const PHASES: usize = 128;
/// Points of the composite Simpson rule over the approach speed (an even number of intervals;
/// 1e-10 relative on the static floor's loss, the tests' bound).
const SPEEDS: usize = 1200;
/// The approach-speed integral runs to u + this many thermal speeds (the Maxwellian's tail
/// beyond is below 1e-20 of its peak).
const TAIL: f64 = 10.0;

/// The net energy flux from a sinusoidally vibrating floor into the grains per unit area (the
/// module's formula): contact density `n_c` (per d³), temperature `temperature` (m g d), floor
/// velocity amplitude `v` = Aω ((g d)^{1/2}) and restitution `restitution` ε_w ∈ [0, 1].
pub fn vibrating_floor_flux(n_c: f64, temperature: f64, v: f64, restitution: f64) -> f64 {
    let e = restitution;
    let sigma = temperature.sqrt();
    let g = |c: f64| (-c * c / (2.0 * temperature)).exp() / (2.0 * PI * temperature).sqrt();
    let mut total = 0.0;
    for k in 0..PHASES {
        let u = v * (2.0 * PI * k as f64 / PHASES as f64).cos();
        let top = (u + TAIL * sigma).max(TAIL * sigma);
        let h = top / SPEEDS as f64;
        let f = |w: f64| g(u - w) * w * ((1.0 + e) * u * w - 0.5 * (1.0 - e * e) * w * w);
        let mut s = f(0.0) + f(top);
        for j in 1..SPEEDS {
            s += f(j as f64 * h) * if j % 2 == 1 { 4.0 } else { 2.0 };
        }
        total += s * h / 3.0;
    }
    n_c * total / PHASES as f64
}

/// The small-amplitude form of [`vibrating_floor_flux`] (the module's formula, second order in
/// V): n_c (T/2π)^{1/2} [(1 + ε_w)(1 − ¾(1 − ε_w)) V² − (1 − ε_w²) T], same arguments and units.
pub fn small_amplitude_floor_flux(n_c: f64, temperature: f64, v: f64, restitution: f64) -> f64 {
    let e = restitution;
    let drive = (1.0 + e) * (1.0 - 0.75 * (1.0 - e)) * v * v;
    n_c * (temperature / (2.0 * PI)).sqrt() * (drive - (1.0 - e * e) * temperature)
}

/// A floor condition: the heat input q0* (m (g/d)^{3/2}) a floor gives a bed whose state next
/// to it is the contact density `n_c` (per d³) and temperature `temperature` (m g d).
#[typetag::serde(tag = "type")]
pub trait FloorCondition: std::fmt::Debug + Send + Sync {
    /// q0*(n_c, T).
    fn heat_input(&self, n_c: f64, temperature: f64) -> f64;

    /// One line for titles and tables, e.g. "sine floor (V = 3.49, ε_w = 0.9)".
    fn describe(&self) -> String;

    /// The registered name (the `type` key of its table).
    fn name(&self) -> &'static str {
        self.typetag_name()
    }
}

/// The keys of a vibrating floor: its velocity amplitude V = Aω = Γ g/ω, in (g d)^{1/2} (for
/// Γ = 15 at 50 Hz with 1.84 mm grains: V = 15/ω* with ω* = 2π · 50 Hz · (d/g)^{1/2} = 4.30, so
/// V = 3.49), and its restitution ε_w.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FloorKeys {
    velocity_amplitude: f64,
    restitution: f64,
}

impl FloorKeys {
    fn checked(self) -> Result<FloorKeys, ProfileError> {
        if !(self.velocity_amplitude.is_finite() && self.velocity_amplitude >= 0.0) {
            return Err(ProfileError::InvalidInput {
                name: "floor velocity amplitude V",
                value: self.velocity_amplitude,
                expected: "finite and ≥ 0 (V = Aω = Γ g/ω, in (g d)^(1/2))",
            });
        }
        crate::solve::check_restitution("floor restitution ε_w", self.restitution)?;
        Ok(self)
    }

    fn describe(&self, what: &str) -> String {
        format!(
            "{what} (V = {}, ε_w = {})",
            crate::short_number(self.velocity_amplitude),
            crate::short_number(self.restitution)
        )
    }
}

/// A sinusoidally vibrating floor with the full collision integral ([`vibrating_floor_flux`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FloorKeys", into = "FloorKeys")]
pub struct SineFloor(FloorKeys);

/// A vibrating floor in the small-amplitude form ([`small_amplitude_floor_flux`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FloorKeys", into = "FloorKeys")]
pub struct SmallAmplitudeFloor(FloorKeys);

macro_rules! floor_keys {
    ($t:ty) => {
        impl TryFrom<FloorKeys> for $t {
            type Error = ProfileError;
            fn try_from(k: FloorKeys) -> Result<$t, ProfileError> {
                k.checked().map(Self)
            }
        }
        impl From<$t> for FloorKeys {
            fn from(f: $t) -> FloorKeys {
                f.0
            }
        }
        impl $t {
            /// A floor of velocity amplitude V ≥ 0 ((g d)^{1/2}) and restitution ε_w ∈ [0, 1].
            pub fn new(velocity_amplitude: f64, restitution: f64) -> Result<$t, ProfileError> {
                FloorKeys {
                    velocity_amplitude,
                    restitution,
                }
                .checked()
                .map(Self)
            }
        }
    };
}
floor_keys!(SineFloor);
floor_keys!(SmallAmplitudeFloor);

#[typetag::serde(name = "sine-floor")]
impl FloorCondition for SineFloor {
    fn heat_input(&self, n_c: f64, temperature: f64) -> f64 {
        vibrating_floor_flux(
            n_c,
            temperature,
            self.0.velocity_amplitude,
            self.0.restitution,
        )
    }

    fn describe(&self) -> String {
        self.0.describe("sine floor")
    }
}

#[typetag::serde(name = "small-amplitude-floor")]
impl FloorCondition for SmallAmplitudeFloor {
    fn heat_input(&self, n_c: f64, temperature: f64) -> f64 {
        small_amplitude_floor_flux(
            n_c,
            temperature,
            self.0.velocity_amplitude,
            self.0.restitution,
        )
    }

    fn describe(&self) -> String {
        self.0.describe("small-amplitude floor")
    }
}

/// The bracket of q0* [`solve_floor`] searches, and the root's tolerance in ln q0* (Brent's
/// method, at most [`FLOOR_ITERATIONS`] evaluations: bisection's 45 is its worst case).
const FLOOR_BRACKET: (f64, f64) = (1e-3, 1e4);
const FLOOR_TOLERANCE: f64 = 3e-13;
const FLOOR_ITERATIONS: usize = 100;

/// The profile of a bed (closure, sinks, n_A*) whose heat input is the floor condition's,
/// self-consistent with the profile's own floor state: q0* = F(n_A*/T(0; q0*), T(0; q0*)), n_c
/// = p(0)/T(0) by the contact theorem. F falls as T(0) rises and T(0) rises with q0*, so the
/// root is unique; it is found by Brent's method on ln q0* in [1e-3, 1e4] to 3e-13 relative (a
/// solve that packs is a bed too cold: the floor's input exceeds q0* there), and
/// checked: the floor's input from the root's profile equals its q0* to 1e-6 (a jump of the
/// sign where the beds pack is no root).
pub fn solve_floor(
    closure: &dyn Closure,
    sinks: &Sinks,
    area_density: f64,
    floor: &dyn FloorCondition,
    options: &ProfileOptions,
) -> Result<Profile, ProfileError> {
    let solve = |q: f64| crate::solve_with_sinks(closure, sinks, area_density, q, options, None);
    let q = balance(floor, area_density, None, |q| match solve(q) {
        Ok(p) => Ok(Some(p.summary.bottom_temperature)),
        Err(ProfileError::ReachesPacking { .. }) => Ok(None),
        Err(e) => Err(e),
    })?;
    solve(q)
}

/// [`solve_floor`] for the two-temperature model (docs/physics/two-temperature.md): the floor
/// meets the vertical motion, so its input is F(n_c, T_z(0)) with n_c = P_zz(0)/T_z(0) = n_A/T_z(0)
/// by the contact theorem for the momentum flux of the vertical velocities; the same root search
/// (Brent's method) and check, bracketed by factors of 2 from the one-temperature model's root
/// (the extremes of the full bracket, beds at q0* = 1e4, are beyond the collocation's first
/// guess). Each trial starts from the last one's collocation solution (continuation in q0*; from
/// the one-temperature guess where that fails), and the root's solve is the search's own.
pub fn solve_floor_two_temperature(
    closure: &dyn Closure,
    sinks: &Sinks,
    area_density: f64,
    floor: &dyn FloorCondition,
    options: &ProfileOptions,
    two: &crate::TwoTemperatureOptions,
) -> Result<crate::TwoTemperatureProfile, ProfileError> {
    let last: std::cell::RefCell<Option<crate::TwoTemperatureProfile>> = Default::default();
    let solve = |q: f64| {
        let mut last = last.borrow_mut();
        if let Some(p) = last.as_ref().filter(|p| p.heat_input == q) {
            return Ok(p.clone());
        }
        let solved = match last.as_ref() {
            Some(near) => crate::solve_two_temperature(
                closure,
                sinks,
                area_density,
                q,
                options,
                two,
                Some(near),
            )
            .or_else(|_| {
                crate::solve_two_temperature(closure, sinks, area_density, q, options, two, None)
            }),
            None => {
                crate::solve_two_temperature(closure, sinks, area_density, q, options, two, None)
            }
        };
        if let Ok(p) = &solved {
            *last = Some(p.clone());
        }
        solved
    };
    let start = solve_floor(closure, sinks, area_density, floor, options)?.heat_input;
    let q = balance(floor, area_density, Some(start), |q| match solve(q) {
        Ok(p) => Ok(Some(p.points()[0].vertical_temperature)),
        Err(ProfileError::ReachesPacking { .. }) => Ok(None),
        Err(e) => Err(e),
    })?;
    solve(q)
}

/// The heat input q0* at which `floor`'s input from the model's floor temperature T0(q0*)
/// (`bottom`: None where the model packs, a bed too cold) equals q0*: the root in ln q0* in
/// [`FLOOR_BRACKET`] (or, from `start`, in the first bracket of factors of 2 around it inside
/// that one) by Brent's method, then the check at the root.
fn balance(
    floor: &dyn FloorCondition,
    area_density: f64,
    start: Option<f64>,
    mut bottom: impl FnMut(f64) -> Result<Option<f64>, ProfileError>,
) -> Result<f64, ProfileError> {
    let mut excess = |q: f64| -> Result<f64, ProfileError> {
        Ok(match bottom(q)? {
            Some(t0) => floor.heat_input(area_density / t0, t0) - q,
            None => f64::INFINITY,
        })
    };
    let unbalanced = |why: &'static str| ProfileError::FloorUnbalanced {
        floor: floor.describe(),
        low: FLOOR_BRACKET.0,
        high: FLOOR_BRACKET.1,
        why,
    };
    let (lo, hi) = match start {
        Some(q) => bracket(&mut excess, q)?,
        None => (FLOOR_BRACKET.0.ln(), FLOOR_BRACKET.1.ln()),
    };
    let (f_lo, f_hi) = (excess(lo.exp())?, excess(hi.exp())?);
    if f_lo <= 0.0 || f_hi >= 0.0 {
        return Err(unbalanced(
            "at the ends the floor's input from the model's own floor state does not change \
             sign (a bed the floor cannot fluidize, or one it heats beyond the solver's range)",
        ));
    }
    // a bed that packs is known only to lie on the cold side (+)
    let sample = |v: f64| {
        if v.is_finite() {
            Sample::Value(v)
        } else {
            Sample::Sign(1.0)
        }
    };
    let root = brent_with_ftol(
        |x| excess(x.exp()).map(sample),
        (lo, hi),
        // a packed end takes the other end's magnitude: a finite value on its known side
        (if f_lo.is_finite() { f_lo } else { f_hi.abs() }, f_hi),
        FLOOR_TOLERANCE,
        0.0,
        FLOOR_ITERATIONS,
    )?
    .ok_or_else(|| unbalanced("the root search on ln q0* did not converge"))?;
    let q = root.x.exp();
    // The search also closes on a jump of the sign, where the beds below q pack: that is no
    // balance (a floor at rest, say, whose input is a loss at every q).
    if (excess(q)? / q).abs() > FLOOR_BALANCE {
        return Err(unbalanced(
            "the sign changes only where the beds below pack, and the floor's input there is \
             not the heat input (a floor that cannot fluidize the bed)",
        ));
    }
    Ok(q)
}

/// (ln q_lo, ln q_hi) with q_hi = 2 q_lo around a sign change of `excess` found by steps of 2
/// from q (inside [`FLOOR_BRACKET`]; the ends of that bracket where no change is found).
fn bracket(
    excess: &mut impl FnMut(f64) -> Result<f64, ProfileError>,
    q: f64,
) -> Result<(f64, f64), ProfileError> {
    let (lowest, highest) = (FLOOR_BRACKET.0.ln(), FLOOR_BRACKET.1.ln());
    let step = std::f64::consts::LN_2;
    let mut x = q.ln().clamp(lowest, highest);
    let up = excess(x.exp())? > 0.0;
    while (up && x < highest) || (!up && x > lowest) {
        let next = if up {
            (x + step).min(highest)
        } else {
            (x - step).max(lowest)
        };
        if (excess(next.exp())? > 0.0) != up {
            return Ok(if up { (x, next) } else { (next, x) });
        }
        x = next;
    }
    Ok((lowest, highest))
}

/// How closely the floor's input must equal the heat input at the root (the profile's own
/// tolerance is 1e-8 or tighter, and the root search fixes q0* to 3e-13).
const FLOOR_BALANCE: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_static_inelastic_floor_loses_the_kinetic_wall_loss() {
        for (t, e) in [(1.0, 0.9), (4.0, 0.5), (0.3, 0.0)] {
            let exact = -0.5 * (1.0f64 - e * e) * (2.0 / PI).sqrt() * t * f64::sqrt(t);
            let q = vibrating_floor_flux(1.0, t, 0.0, e);
            assert!((q / exact - 1.0).abs() < 1e-10, "{t} {e}: {q} vs {exact}");
        }
        assert!(vibrating_floor_flux(2.0, 1.0, 0.0, 1.0).abs() < 1e-14);
    }

    #[test]
    fn an_elastic_floor_at_small_amplitude_gives_the_second_order_input() {
        for t in [0.5, 2.0, 8.0] {
            let v = 1e-3 * f64::sqrt(t);
            let exact = v * v * (2.0 * t / PI).sqrt();
            let q = vibrating_floor_flux(1.0, t, v, 1.0);
            assert!((q / exact - 1.0).abs() < 1e-5, "{t}: {q} vs {exact}");
        }
    }

    #[test]
    fn the_small_amplitude_form_is_the_full_integral_at_small_amplitude() {
        // relative difference O(V²/T): falls a hundredfold for a tenfold smaller V
        for (t, e) in [(2.0, 0.9), (5.0, 0.6), (1.0, 1.0)] {
            let gap = |v: f64| {
                let full =
                    vibrating_floor_flux(1.0, t, v, e) - vibrating_floor_flux(1.0, t, 0.0, e);
                let small = small_amplitude_floor_flux(1.0, t, v, e)
                    - small_amplitude_floor_flux(1.0, t, 0.0, e);
                (small / full - 1.0).abs()
            };
            let (a, b) = (gap(0.1), gap(0.01));
            assert!(
                a < 1e-2 && b < 1e-3 * 1.5 && a / b > 50.0,
                "{t} {e}: {a} {b}"
            );
            // and the static floor's loss exactly (none for an elastic floor)
            let (small, full) = (
                small_amplitude_floor_flux(1.0, t, 0.0, e),
                vibrating_floor_flux(1.0, t, 0.0, e),
            );
            assert!((small - full).abs() <= 1e-9 * full.abs() + 1e-15, "{t} {e}");
        }
    }

    #[test]
    fn the_flux_is_linear_in_the_contact_density_and_grows_with_the_drive() {
        let a = vibrating_floor_flux(1.0, 2.0, 3.0, 0.9);
        assert!((vibrating_floor_flux(2.5, 2.0, 3.0, 0.9) / a - 2.5).abs() < 1e-12);
        assert!(vibrating_floor_flux(1.0, 2.0, 4.0, 0.9) > a && a > 0.0);
    }
}
