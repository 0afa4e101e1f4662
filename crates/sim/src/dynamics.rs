//! Free flight between events (DynamO's `dynamics/` role): every grain moves on the parabola
//! r(t) = r₀ + v₀ (t − t₀) − ½ g (t − t₀)² ẑ, and grains are brought up to date lazily, only when
//! an event touches them.
//!
//! Units: lengths in grain diameters d, masses in grain masses m, and time in (d/g)^{1/2} with
//! gravity (g = 1), or in the gas's own unit d (m/T_unit)^{1/2} without (g = 0).

use serde::{Deserialize, Serialize};

/// A grain's state as of its last update: centre position, velocity and the time of the update.
/// Aligned to a 64-byte cache line, so reading a neighbour touches one line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C, align(64))]
pub struct Particle {
    /// Centre position (x, y, z), d.
    pub position: [f64; 3],
    /// Velocity (v_x, v_y, v_z) at `time`.
    pub velocity: [f64; 3],
    /// Time of the last update.
    pub time: f64,
}

/// Free flight under uniform gravity along −ẑ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    /// Gravitational acceleration (1 with gravity, 0 without), d per time unit².
    pub gravity: f64,
}

impl Dynamics {
    /// Position at time `t`: r₀ + v₀ s − ½ g s² ẑ with s = t − t₀ (Newton's second law under
    /// constant gravity).
    #[inline]
    pub fn position_at(&self, p: &Particle, t: f64) -> [f64; 3] {
        let s = t - p.time;
        [
            p.position[0] + p.velocity[0] * s,
            p.position[1] + p.velocity[1] * s,
            p.position[2] + (p.velocity[2] - 0.5 * self.gravity * s) * s,
        ]
    }

    /// Velocity at time `t`: v₀ − g (t − t₀) ẑ.
    #[inline]
    pub fn velocity_at(&self, p: &Particle, t: f64) -> [f64; 3] {
        [
            p.velocity[0],
            p.velocity[1],
            p.velocity[2] - self.gravity * (t - p.time),
        ]
    }

    /// Brings a grain up to time `t` (the lazy update).
    #[inline]
    pub fn advance(&self, p: &mut Particle, t: f64) {
        if t != p.time {
            let r = self.position_at(p, t);
            let v = self.velocity_at(p, t);
            *p = Particle {
                position: r,
                velocity: v,
                time: t,
            };
        }
    }

    /// Mechanical energy per unit mass at time `t`: ½|v|² + g z (kinetic plus gravitational
    /// potential, the potential measured from the floor's mean surface z = 0), m g d.
    pub fn energy_at(&self, p: &Particle, t: f64) -> f64 {
        let v = self.velocity_at(p, t);
        let z = self.position_at(p, t)[2];
        0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + self.gravity * z
    }

    /// Time until the height z + v_z s − ½ g s² reaches `level` while rising (the crossing with
    /// dz/ds > 0), or `None` if it never does. A level already passed while rising gives 0.
    /// The smaller root of ½ g s² − v_z s + (level − z) = 0, written as 2h/(v_z + √(v_z² − 2gh))
    /// to avoid cancellation (h = level − z).
    #[inline]
    pub fn rise_to(&self, z: f64, vz: f64, level: f64) -> Option<f64> {
        if vz <= 0.0 {
            return None;
        }
        let h = level - z;
        let g = self.gravity;
        let disc = vz * vz - 2.0 * g * h;
        if disc < 0.0 {
            return None;
        }
        Some((2.0 * h / (vz + disc.sqrt())).max(0.0))
    }

    /// Time until the height falls to `level` (the crossing with dz/ds < 0), or `None` if it
    /// never does. A grain already below the level (by round-off) that cannot climb back above it
    /// crosses at once. The larger root of −½ g s² + v_z s + h = 0 (h = z − level),
    /// (v_z + √(v_z² + 2gh))/g, written as 2h/(√(v_z² + 2gh) − v_z) when v_z < 0.
    #[inline]
    pub fn fall_to(&self, z: f64, vz: f64, level: f64) -> Option<f64> {
        let h = z - level;
        let g = self.gravity;
        if g == 0.0 {
            return (vz < 0.0).then(|| (h / -vz).max(0.0));
        }
        let disc = vz * vz + 2.0 * g * h;
        if disc < 0.0 {
            return Some(0.0);
        }
        let root = disc.sqrt();
        let s = if vz < 0.0 {
            2.0 * h / (root - vz)
        } else {
            (vz + root) / g
        };
        Some(s.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_matches_parabola_and_conserves_energy() {
        let dynamics = Dynamics { gravity: 1.0 };
        let mut p = Particle {
            position: [0.1, 0.2, 3.0],
            velocity: [0.5, -0.25, 2.0],
            time: 1.0,
        };
        let e0 = dynamics.energy_at(&p, 1.0);
        dynamics.advance(&mut p, 2.5);
        assert!((p.position[2] - (3.0 + 2.0 * 1.5 - 0.5 * 1.5 * 1.5)).abs() < 1e-15);
        assert!((p.velocity[2] - 0.5).abs() < 1e-15);
        assert!((dynamics.energy_at(&p, 2.5) - e0).abs() < 1e-14);
    }

    #[test]
    fn level_crossings() {
        let d = Dynamics { gravity: 1.0 };
        // thrown up at 2 from z = 0: reaches z = 1.5 at s = 1 (rising) and s = 3 (falling)
        assert!((d.rise_to(0.0, 2.0, 1.5).unwrap() - 1.0).abs() < 1e-15);
        assert!((d.fall_to(0.0, 2.0, 1.5).unwrap() - 3.0).abs() < 1e-15);
        assert!((d.fall_to(0.0, 2.0, 0.0).unwrap() - 4.0).abs() < 1e-15);
        assert_eq!(d.rise_to(0.0, 2.0, 2.5), None);
        assert_eq!(d.rise_to(0.0, -1.0, 0.5), None);
        // just below the level by round-off, moving down: crosses at once
        assert_eq!(d.fall_to(1.0 - 1e-16, -1.0, 1.0), Some(0.0));
        let free = Dynamics { gravity: 0.0 };
        assert_eq!(free.fall_to(2.0, -0.5, 1.0), Some(2.0));
        assert_eq!(free.fall_to(2.0, 0.5, 1.0), None);
        assert_eq!(free.rise_to(0.0, 0.5, 1.0), Some(2.0));
    }
}
