//! The vibrating floor: its waveforms and the earliest contact of a grain with it.
//!
//! The floor surface is at z_f(t); a grain of diameter d touches it when its centre is d/2 above,
//! so contact is a root of the gap F(t) = z + v_z s − ½ g s² − z_f(t) − d/2 (s = t − t_now).
//!
//! - **Sine**, z_f = A sin ωt: F is transcendental. Its second derivative is bounded,
//!   |F''| = |−g + Aω² sin ωt| ≤ M = g + Aω², so F(t + s) ≥ F + F' s − ½ M s² and F has no root
//!   before the positive root of that quadratic. Repeating the step advances a *lower bound* on
//!   the earliest root that never passes it and converges to it quadratically at a simple root —
//!   the root search with quadratic bounds of Frenkel & Maguire (Mol. Phys. 49, 503 (1983)) as
//!   used for DynamO's oscillating plate (Bannerman, Sargant & Lue, J. Comput. Chem. 32, 3329
//!   (2011)). Right after a contact (F = 0, F' > 0) the same step jumps by 2F'/M, beyond the root
//!   just handled, so a contact is never found twice and the next one is never skipped.
//! - **Sawtooth** and **triangle** are piecewise linear, so F is a quadratic on each piece; the
//!   pieces are searched in order and each is solved exactly.
//! - **Static**: one quadratic.
//!
//! Phases: every waveform starts at z_f(0) = 0 moving up and has mean height 0, so heights are
//! measured from the floor's mean surface. Sawtooth: a slow rise from −A to +A over a whole period
//! at constant velocity 2A/T, then an instantaneous drop (the drop moves the floor away from the
//! grains, so it never causes a collision; every collision meets the floor rising at 2A/T — the
//! idealisation of a fast-return sawtooth). Triangle: rise and fall at ±4A/T, each half a period.
//! A contact is accepted when the gap is below [`CONTACT_TOLERANCE`] and closing; grains never
//! end up below the floor.

use crate::dynamics::Dynamics;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Gap (in d) below which a closing grain is taken to touch the floor. Far above the round-off of
/// F (about 1e-15 for heights of order 10 d) and far below any physical length.
pub const CONTACT_TOLERANCE: f64 = 1e-12;

/// Upper bound on the iterations of one root search; reached only at an exactly tangent contact
/// with zero relative velocity, which is reported as [`FloorSearchStalled`].
const MAX_ITERATIONS: usize = 100_000;

/// The floor's motion z_f(t). Amplitude A in d, angular frequency ω in rad per time unit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Waveform {
    /// z_f = 0.
    Static,
    /// z_f = A sin ωt.
    Sine {
        /// Amplitude A, d.
        amplitude: f64,
        /// Angular frequency ω.
        angular_frequency: f64,
    },
    /// Rise from −A to +A at 2A/T over a period T = 2π/ω, then an instant drop (z_f(0) = 0).
    Sawtooth {
        /// Amplitude A (half the peak-to-peak travel), d.
        amplitude: f64,
        /// Angular frequency ω.
        angular_frequency: f64,
    },
    /// Rise and fall at ±4A/T between −A and +A, each half a period (z_f(0) = 0, rising).
    Triangle {
        /// Amplitude A, d.
        amplitude: f64,
        /// Angular frequency ω.
        angular_frequency: f64,
    },
}

/// One linear piece of a piecewise-linear waveform: z_f = height + velocity (t − origin) on
/// [start, end).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    origin: f64,
    start: f64,
    end: f64,
    height: f64,
    velocity: f64,
}

impl Waveform {
    /// Amplitude A (0 for a static floor), d: |z_f| ≤ A at all times.
    pub fn amplitude(&self) -> f64 {
        match *self {
            Waveform::Static => 0.0,
            Waveform::Sine { amplitude, .. }
            | Waveform::Sawtooth { amplitude, .. }
            | Waveform::Triangle { amplitude, .. } => amplitude,
        }
    }

    /// Period 2π/ω, or `None` for a static floor.
    pub fn period(&self) -> Option<f64> {
        match *self {
            Waveform::Static => None,
            Waveform::Sine {
                angular_frequency, ..
            }
            | Waveform::Sawtooth {
                angular_frequency, ..
            }
            | Waveform::Triangle {
                angular_frequency, ..
            } => Some(TAU / angular_frequency),
        }
    }

    /// Floor height z_f(t) and velocity dz_f/dt at time t (for the piecewise-linear waveforms the
    /// velocity of the piece that contains t, right-continuous at corners).
    pub fn motion(&self, t: f64) -> (f64, f64) {
        match *self {
            Waveform::Static => (0.0, 0.0),
            Waveform::Sine {
                amplitude,
                angular_frequency: w,
            } => {
                let (s, c) = (w * t).sin_cos();
                (amplitude * s, amplitude * w * c)
            }
            Waveform::Sawtooth { .. } | Waveform::Triangle { .. } => {
                let k = self.piece_index(t);
                let p = self.piece(k);
                (p.height + p.velocity * (t - p.origin), p.velocity)
            }
        }
    }

    /// Index of the linear piece containing t (sawtooth: whole periods centred on kT; triangle:
    /// half periods centred on kT/2).
    fn piece_index(&self, t: f64) -> i64 {
        match *self {
            Waveform::Sawtooth {
                angular_frequency, ..
            } => (t * angular_frequency / TAU + 0.5).floor() as i64,
            Waveform::Triangle {
                angular_frequency, ..
            } => (2.0 * t * angular_frequency / TAU + 0.5).floor() as i64,
            Waveform::Static | Waveform::Sine { .. } => 0,
        }
    }

    /// The k-th linear piece. Sawtooth piece k: [(k − ½)T, (k + ½)T), z_f = 2A(t − kT)/T.
    /// Triangle piece k: [(k/2 − ¼)T, (k/2 + ¼)T), z_f = ±4A(t − kT/2)/T, rising for even k.
    fn piece(&self, k: i64) -> Piece {
        match *self {
            Waveform::Sawtooth {
                amplitude,
                angular_frequency,
            } => {
                let period = TAU / angular_frequency;
                let centre = k as f64 * period;
                let velocity = 2.0 * amplitude / period;
                Piece {
                    origin: centre - 0.5 * period,
                    start: centre - 0.5 * period,
                    end: centre + 0.5 * period,
                    height: -amplitude,
                    velocity,
                }
            }
            Waveform::Triangle {
                amplitude,
                angular_frequency,
            } => {
                let period = TAU / angular_frequency;
                let centre = 0.5 * k as f64 * period;
                let sign = if k.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
                let velocity = sign * 4.0 * amplitude / period;
                Piece {
                    origin: centre - 0.25 * period,
                    start: centre - 0.25 * period,
                    end: centre + 0.25 * period,
                    height: -sign * amplitude,
                    velocity,
                }
            }
            Waveform::Static | Waveform::Sine { .. } => Piece {
                origin: 0.0,
                start: f64::NEG_INFINITY,
                end: f64::INFINITY,
                height: 0.0,
                velocity: 0.0,
            },
        }
    }
}

/// The root search gave up: the grain rests on the floor with zero relative velocity at a tangent
/// contact, a state an event-driven model cannot advance (a form of inelastic collapse).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "floor root search stalled at t = {time} (a grain at rest in tangent contact with the floor)"
)]
pub struct FloorSearchStalled {
    /// Time at which the search stopped.
    pub time: f64,
}

/// The floor: waveform, restitution ε_w, gravity and the contact offset d/2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    /// Motion of the floor surface.
    pub waveform: Waveform,
    /// Normal restitution ε_w of grain–floor collisions.
    pub restitution: f64,
    /// Free flight of the grains (gravity).
    pub dynamics: Dynamics,
    /// Height of a touching grain's centre above the surface (d/2 = 0.5).
    pub contact_offset: f64,
}

impl Floor {
    /// Gap F(t) and its rate F'(t) for a grain at height z with vertical velocity v_z at time
    /// `now` (see the module doc).
    pub fn gap(&self, z: f64, vz: f64, now: f64, t: f64) -> (f64, f64) {
        let s = t - now;
        let g = self.dynamics.gravity;
        let (zf, vf) = self.waveform.motion(t);
        (
            z + (vz - 0.5 * g * s) * s - zf - self.contact_offset,
            vz - g * s - vf,
        )
    }

    /// Earliest time ≥ `now` at which a grain at height z with vertical velocity v_z (both at
    /// `now`) touches the floor while closing, or `None` if that is not before `horizon`.
    /// A grain touching and separating (just bounced) is not in contact again until it has been
    /// away. Grains with a contact gap below [`CONTACT_TOLERANCE`] and closing collide at once.
    pub fn next_contact(
        &self,
        z: f64,
        vz: f64,
        now: f64,
        horizon: Option<f64>,
    ) -> Result<Option<f64>, FloorSearchStalled> {
        // The surface never rises above +A and the grain's height is concave in time, so if the
        // grain is clear of +A at both ends of the window it cannot touch inside it.
        if let Some(h) = horizon {
            let clear = self.contact_offset + self.waveform.amplitude() + CONTACT_TOLERANCE;
            let s = h - now;
            let z_end = z + (vz - 0.5 * self.dynamics.gravity * s) * s;
            if z > clear && z_end > clear {
                return Ok(None);
            }
        }
        let found = match self.waveform {
            Waveform::Sine {
                amplitude,
                angular_frequency,
            } => self.sine_contact(amplitude, angular_frequency, z, vz, now, horizon)?,
            Waveform::Static | Waveform::Sawtooth { .. } | Waveform::Triangle { .. } => {
                self.piecewise_contact(z, vz, now, horizon)?
            }
        };
        Ok(found.filter(|&t| horizon.is_none_or(|h| t <= h)))
    }

    /// Sine floor: the root search with quadratic lower bounds (module doc).
    fn sine_contact(
        &self,
        amplitude: f64,
        w: f64,
        z: f64,
        vz: f64,
        now: f64,
        horizon: Option<f64>,
    ) -> Result<Option<f64>, FloorSearchStalled> {
        let bound = self.dynamics.gravity + amplitude * w * w;
        let mut t = now;
        for _ in 0..MAX_ITERATIONS {
            let (f, fp) = self.gap(z, vz, now, t);
            if f <= CONTACT_TOLERANCE && fp < 0.0 {
                return Ok(Some(t));
            }
            // Positive root of F + F' s − ½ M s² (F clamped at 0 against round-off): no contact
            // can occur before t + step.
            let f = f.max(0.0);
            let step = (fp + (fp * fp + 2.0 * bound * f).sqrt()) / bound;
            let next = t + step;
            if next == t {
                if fp < 0.0 {
                    // The root is within one rounding step of t.
                    return Ok(Some(t));
                }
                return Err(FloorSearchStalled { time: t });
            }
            if horizon.is_some_and(|h| next > h) {
                return Ok(None);
            }
            t = next;
        }
        Err(FloorSearchStalled { time: t })
    }

    /// Static, sawtooth or triangle floor: exact solution on each linear piece, pieces in time
    /// order (a static floor is one piece without end).
    fn piecewise_contact(
        &self,
        z: f64,
        vz: f64,
        now: f64,
        horizon: Option<f64>,
    ) -> Result<Option<f64>, FloorSearchStalled> {
        let g = self.dynamics.gravity;
        let first = self.waveform.piece_index(now);
        for k in first..first.saturating_add(MAX_ITERATIONS as i64) {
            let piece = self.waveform.piece(k);
            let start = piece.start.max(now);
            if horizon.is_some_and(|h| start > h) {
                return Ok(None);
            }
            let s0 = start - now;
            let zf = piece.height + piece.velocity * (start - piece.origin);
            let f0 = z + (vz - 0.5 * g * s0) * s0 - zf - self.contact_offset;
            let u = vz - g * s0 - piece.velocity;
            match closing_root(f0, u, g) {
                Err(()) => return Err(FloorSearchStalled { time: start }),
                Ok(Some(s)) if start + s < piece.end => return Ok(Some(start + s)),
                Ok(_) if piece.end == f64::INFINITY => return Ok(None),
                Ok(_) => {}
            }
        }
        Err(FloorSearchStalled { time: now })
    }
}

/// Earliest s ≥ 0 at which the gap F(s) = f0 + u s − ½ g s² closes to zero (F' < 0 there), for a
/// grain that is clear (f0 > tolerance) or touching. Touching and closing: s = 0. Touching and
/// separating: the root after the flight, (u + √(u² + 2 g f0))/g ≈ 2u/g. Clear: the positive root,
/// 2 f0/(√(u² + 2 g f0) − u) when u < 0 (no cancellation). `Err` for a grain at rest in tangent
/// contact (u = 0, f0 ≤ 0), which has no next contact to find.
fn closing_root(f0: f64, u: f64, g: f64) -> Result<Option<f64>, ()> {
    if f0 <= CONTACT_TOLERANCE && u < 0.0 {
        return Ok(Some(0.0));
    }
    if g == 0.0 {
        return Ok((u < 0.0).then(|| f0.max(0.0) / -u));
    }
    let root = (u * u + 2.0 * g * f0).max(0.0).sqrt();
    let s = if u < 0.0 {
        2.0 * f0 / (root - u)
    } else {
        (u + root) / g
    };
    if s > 0.0 { Ok(Some(s)) } else { Err(()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor(waveform: Waveform) -> Floor {
        Floor {
            waveform,
            restitution: 0.9,
            dynamics: Dynamics { gravity: 1.0 },
            contact_offset: 0.5,
        }
    }

    #[test]
    fn waveforms_are_continuous_where_they_should_be_and_have_zero_mean() {
        let w = 4.3;
        let a = 0.8;
        for wf in [
            Waveform::Sine {
                amplitude: a,
                angular_frequency: w,
            },
            Waveform::Sawtooth {
                amplitude: a,
                angular_frequency: w,
            },
            Waveform::Triangle {
                amplitude: a,
                angular_frequency: w,
            },
        ] {
            let period = wf.period().unwrap();
            let n = 100_000;
            let mean: f64 = (0..n)
                .map(|i| wf.motion((i as f64 + 0.5) * period / n as f64).0)
                .sum::<f64>()
                / n as f64;
            assert!(mean.abs() < 1e-9, "{wf:?} mean {mean}");
            assert!(wf.motion(0.0).0.abs() < 1e-15);
            assert!(wf.motion(0.0).1 > 0.0);
            for i in 0..n {
                assert!(wf.motion(i as f64 * period / n as f64).0.abs() <= a * (1.0 + 1e-12));
            }
        }
        let tri = Waveform::Triangle {
            amplitude: a,
            angular_frequency: w,
        };
        let quarter = tri.period().unwrap() / 4.0;
        assert!((tri.motion(quarter - 1e-12).0 - tri.motion(quarter + 1e-12).0).abs() < 1e-10);
    }

    #[test]
    fn static_floor_bounce_times() {
        let f = floor(Waveform::Static);
        // dropped from rest at z = 2.5: centre reaches 0.5 after s = 2
        let t = f.next_contact(2.5, 0.0, 1.0, None).unwrap().unwrap();
        assert!((t - 3.0).abs() < 1e-14);
        // just bounced up at 1: back after 2
        let t = f.next_contact(0.5, 1.0, 0.0, None).unwrap().unwrap();
        assert!((t - 2.0).abs() < 1e-14);
        assert_eq!(f.next_contact(0.5, 1.0, 0.0, Some(1.0)).unwrap(), None);
    }

    #[test]
    fn sine_search_finds_a_root_with_closing_gap() {
        let f = floor(Waveform::Sine {
            amplitude: 0.81,
            angular_frequency: 4.3,
        });
        let t = f.next_contact(3.0, 1.0, 0.2, None).unwrap().unwrap();
        let (gap, rate) = f.gap(3.0, 1.0, 0.2, t);
        assert!((0.0..=CONTACT_TOLERANCE).contains(&gap), "gap {gap}");
        assert!(rate < 0.0);
    }
}
