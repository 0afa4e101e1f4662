//! The vertical cylindrical side wall of a tube of inner diameter D: grain centres stay within
//! radius R = (D − d)/2 of the axis. Only the horizontal motion, which is free, enters, so contact
//! is the root of a quadratic.

/// A cylinder confining grain centres to x² + y² ≤ R².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Radius R = (D − d)/2 available to grain centres, d.
    pub radius: f64,
    /// Normal restitution ε_sw of grain–wall collisions.
    pub restitution: f64,
}

impl Cylinder {
    /// Time from now until a grain at horizontal position (x, y) with horizontal velocity
    /// (v_x, v_y) reaches radius R moving outward, or `None` if it never does.
    ///
    /// |ρ + v s|² = R² is a s² + 2 b s + c = 0 with a = |v|², b = ρ·v, c = |ρ|² − R²; the
    /// outward crossing is the larger root (−b + √(b² − a c))/a, written as −c/(b + √(b² − a c))
    /// when b > 0 (no cancellation). A grain on or outside the wall by round-off that moves outward
    /// collides at once; one that moves inward (just bounced) gets the crossing on the far side.
    #[inline]
    pub fn contact_time(&self, x: f64, y: f64, vx: f64, vy: f64) -> Option<f64> {
        let a = vx * vx + vy * vy;
        if a == 0.0 {
            return None;
        }
        let b = x * vx + y * vy;
        let c = x * x + y * y - self.radius * self.radius;
        if c >= 0.0 && b > 0.0 {
            return Some(0.0);
        }
        let disc = b * b - a * c;
        if disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let s = if b > 0.0 {
            -c / (b + root)
        } else {
            (root - b) / a
        };
        Some(s.max(0.0))
    }

    /// Inward unit normal at horizontal position (x, y): −(x, y)/|(x, y)|, or `None` on the axis.
    #[inline]
    pub fn inward_normal(x: f64, y: f64) -> Option<[f64; 2]> {
        let r = (x * x + y * y).sqrt();
        (r > 0.0).then(|| [-x / r, -y / r])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_times() {
        let c = Cylinder {
            radius: 2.0,
            restitution: 0.9,
        };
        // from the axis at unit speed: reaches the wall after 2
        assert!((c.contact_time(0.0, 0.0, 1.0, 0.0).unwrap() - 2.0).abs() < 1e-15);
        // just bounced at (2, 0) moving inward at 1: crosses the diameter and hits after 4
        assert!((c.contact_time(2.0, 0.0, -1.0, 0.0).unwrap() - 4.0).abs() < 1e-14);
        // outside by round-off moving out: now
        assert_eq!(c.contact_time(2.0 + 1e-15, 0.0, 1.0, 0.0), Some(0.0));
        assert_eq!(c.contact_time(1.0, 1.0, 0.0, 0.0), None);
        let t = c.contact_time(0.5, -0.3, 0.7, 0.9).unwrap();
        let (x, y) = (0.5 + 0.7 * t, -0.3 + 0.9 * t);
        assert!(((x * x + y * y).sqrt() - 2.0).abs() < 1e-14);
    }
}
