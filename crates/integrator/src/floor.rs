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
    fn the_flux_is_linear_in_the_contact_density_and_grows_with_the_drive() {
        let a = vibrating_floor_flux(1.0, 2.0, 3.0, 0.9);
        assert!((vibrating_floor_flux(2.5, 2.0, 3.0, 0.9) / a - 2.5).abs() < 1e-12);
        assert!(vibrating_floor_flux(1.0, 2.0, 4.0, 0.9) > a && a > 0.0);
    }
}
