//! A flat, fixed lid: grain centres stay at or below H − d/2, with H the lid's height above the
//! floor's mean surface.

use crate::dynamics::Dynamics;

/// A fixed horizontal lid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lid {
    /// Highest centre height, H − d/2, d.
    pub level: f64,
    /// Normal restitution of grain–lid collisions.
    pub restitution: f64,
}

impl Lid {
    /// Time from now until a grain at height z with vertical velocity v_z touches the lid while
    /// rising, or `None` ([`Dynamics::rise_to`]; a grain just bounced down never rises to it).
    #[inline]
    pub fn contact_time(&self, dynamics: &Dynamics, z: f64, vz: f64) -> Option<f64> {
        dynamics.rise_to(z, vz, self.level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lid_contact() {
        let lid = Lid {
            level: 4.5,
            restitution: 1.0,
        };
        let d = Dynamics { gravity: 1.0 };
        // from z = 0 at 3: z = 3s − s²/2 = 4.5 at s = 3 − 0 = 3 (double root: just grazes)
        let t = lid.contact_time(&d, 0.0, 3.0).unwrap();
        assert!((t - 3.0).abs() < 1e-7);
        assert_eq!(lid.contact_time(&d, 0.0, 2.0), None);
        assert_eq!(lid.contact_time(&d, 4.5, -1.0), None);
    }
}
