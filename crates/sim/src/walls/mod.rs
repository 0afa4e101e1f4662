//! Fixed and moving boundaries (DynamO's `locals/` role): the vibrating floor with its waveforms
//! and guaranteed root search ([`floor`]), the cylindrical side wall ([`cylinder`]) and the flat
//! lid ([`lid`]). Periodic side walls are no objects at all: the cell list wraps them.
//!
//! Every boundary is infinitely massive and moves, if at all, along its own normal, so one rule
//! serves all of them ([`bounce`]).

pub mod cylinder;
pub mod floor;
pub mod lid;

pub use cylinder::Cylinder;
pub use floor::{Floor, FloorSearchStalled, Waveform};
pub use lid::Lid;

/// What one grain–wall collision did, per unit grain mass, along the wall's normal n̂ (pointing
/// from the wall into the container).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallOutcome {
    /// Normal velocity after the collision, v_n'.
    pub normal_velocity: f64,
    /// Impulse given to the grain along n̂, Δp = m (1 + ε_w)(V − v_n) > 0.
    pub impulse: f64,
    /// Work done by the wall, Δp V (the wall's force times its velocity).
    pub work: f64,
    /// Energy dissipated in the collision, ½ m (1 − ε_w²)(V − v_n)²; kinetic energy gained by the
    /// grain = `work − dissipated`.
    pub dissipated: f64,
}

/// The collision of a grain with an infinitely massive wall moving with velocity V along its
/// normal: v_n' = V − ε_w (v_n − V), tangential velocity unchanged (restitution relative to the
/// wall's frame; McNamara & Luding, Phys. Rev. E 58, 813 (1998), their wall rule). Returns `None`
/// when the grain is not approaching the wall (v_n − V ≥ 0).
///
/// Energy bookkeeping (derived here from the rule): the grain's kinetic energy changes by
/// ½ m (v_n'² − v_n²) = ½ Δp [(1 + ε_w) V + (1 − ε_w) v_n]; the wall does work Δp V; the
/// difference, ½ m (1 − ε_w²)(V − v_n)² ≥ 0, is the energy the collision dissipates. With this
/// split the wall's work equals the sum of all dissipations in a steady state.
#[inline]
pub fn bounce(normal_velocity: f64, wall_velocity: f64, restitution: f64) -> Option<WallOutcome> {
    let relative = normal_velocity - wall_velocity;
    if relative >= 0.0 {
        return None;
    }
    let after = wall_velocity - restitution * relative;
    let impulse = after - normal_velocity;
    Some(WallOutcome {
        normal_velocity: after,
        impulse,
        work: impulse * wall_velocity,
        dissipated: 0.5 * (1.0 - restitution * restitution) * relative * relative,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounce_energy_split_is_exact() {
        for &(v, wall, e) in &[(-2.0, 0.7, 0.9), (-0.3, 1.2, 0.5), (0.5, 1.0, 1.0)] {
            let out = bounce(v, wall, e).unwrap();
            assert!((out.normal_velocity - (wall - e * (v - wall))).abs() < 1e-15);
            let gain = 0.5 * (out.normal_velocity.powi(2) - v * v);
            assert!((gain - (out.work - out.dissipated)).abs() < 1e-14);
            let notes = 0.5 * out.impulse * ((1.0 + e) * wall + (1.0 - e) * v);
            assert!((gain - notes).abs() < 1e-14);
        }
        assert_eq!(bounce(1.0, 0.5, 0.9), None);
    }
}
