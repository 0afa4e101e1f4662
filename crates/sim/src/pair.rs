//! Grain–grain events (DynamO's `interactions/` role): the exact contact time of two smooth hard
//! spheres and the inelastic collision rule with constant normal restitution.
//!
//! Gravity acts on both grains alike, so their relative motion is free and contact is the root of
//! a quadratic. Units: d = m = 1; velocities in d per time unit.

/// Dot product of two 3-vectors.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Time from now until two spheres of unit diameter touch while approaching, given their relative
/// position Δr = r_i − r_j and relative velocity Δv = v_i − v_j now; `None` if they never do.
///
/// Contact is |Δr + Δv s| = 1, i.e. |Δv|² s² + 2 b s + c = 0 with b = Δr·Δv, c = |Δr|² − 1
/// (Alder & Wainwright, J. Chem. Phys. 31, 459 (1959), the hard-sphere collision condition).
/// Approaching requires b < 0; the earlier root is written as c/(−b + √(b² − |Δv|² c)), which has
/// no cancellation. A pair already touching or overlapping by round-off (c ≤ 0) that approaches
/// collides at once (s = 0), so an overlap can never grow; one that separates has no event.
#[inline]
pub fn contact_time(dr: [f64; 3], dv: [f64; 3]) -> Option<f64> {
    let t = contact_time_or_never(dr, dv);
    t.is_finite().then_some(t)
}

/// [`contact_time`] for the prediction loop: +∞ stands for "never" so that the hot loop can run
/// without unpredictable branches (the final choice is a bit-mask select). Crate-internal;
/// every public result is an `Option`.
#[inline(always)]
pub(crate) fn contact_time_or_never(dr: [f64; 3], dv: [f64; 3]) -> f64 {
    let (b, c, v2) = contact_terms(dr, dv);
    time_from_terms(b, c, v2)
}

/// The coefficients of the contact quadratic of [`contact_time`]: b = Δr·Δv, c = |Δr|² − 1,
/// |Δv|².
#[inline(always)]
pub(crate) fn contact_terms(dr: [f64; 3], dv: [f64; 3]) -> (f64, f64, f64) {
    (dot(dr, dv), dot(dr, dr) - 1.0, dot(dv, dv))
}

/// The contact time from the coefficients of [`contact_terms`], +∞ for "never"; free of
/// branches, so that a loop over candidates vectorizes.
#[inline(always)]
pub(crate) fn time_from_terms(b: f64, c: f64, v2: f64) -> f64 {
    let disc = b * b - v2 * c;
    let root = c / (disc.max(0.0).sqrt() - b);
    let touching = c <= 0.0;
    let s = if touching { 0.0 } else { root };
    let hits = (b < 0.0) & (touching | (disc > 0.0));
    // select by bit mask: a data-dependent branch here would be mispredicted half the time
    let mask = (hits as u64).wrapping_neg();
    f64::from_bits((s.to_bits() & mask) | (f64::INFINITY.to_bits() & !mask))
}

/// What one grain–grain collision did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairOutcome {
    /// Normal approach speed |v_ij·k̂| before the collision (enters the collision virial).
    pub approach_speed: f64,
    /// Kinetic energy dissipated, m g d (or m d²/time²).
    pub dissipated: f64,
}

/// Applies the smooth inelastic collision rule to grains i and j in contact, with k̂ = Δr/|Δr|
/// and v_ij = v_i − v_j: v_i' = v_i − ½(1+ε)(v_ij·k̂) k̂, v_j' = v_j + ½(1+ε)(v_ij·k̂) k̂.
/// This is the unique rule for equal masses that conserves momentum, leaves the tangential
/// relative velocity alone and sets v_ij'·k̂ = −ε v_ij·k̂ (the constant-restitution model of
/// Brilliantov & Pöschel, *Kinetic Theory of Granular Gases* (2004), ch. 2). Subtracting the
/// kinetic energies gives the loss ¼ m (1 − ε²)(v_ij·k̂)².
/// Returns `None` and changes nothing when the grains are not approaching (v_ij·k̂ ≥ 0), which
/// round-off can produce for a grazing contact.
#[inline]
pub fn collide(
    vi: &mut [f64; 3],
    vj: &mut [f64; 3],
    dr: [f64; 3],
    restitution: f64,
) -> Option<PairOutcome> {
    let dist = dot(dr, dr).sqrt();
    if dist == 0.0 {
        return None;
    }
    let k = [dr[0] / dist, dr[1] / dist, dr[2] / dist];
    let dv = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
    let vn = dot(dv, k);
    if vn >= 0.0 {
        return None;
    }
    let f = 0.5 * (1.0 + restitution) * vn;
    for a in 0..3 {
        vi[a] -= f * k[a];
        vj[a] += f * k[a];
    }
    Some(PairOutcome {
        approach_speed: -vn,
        dissipated: 0.25 * (1.0 - restitution * restitution) * vn * vn,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_contact_time() {
        // centres 3 apart closing at 1: touch after 2
        let t = contact_time([3.0, 0.0, 0.0], [-1.0, 0.0, 0.0]).unwrap();
        assert!((t - 2.0).abs() < 1e-15);
        assert_eq!(contact_time([3.0, 0.0, 0.0], [1.0, 0.0, 0.0]), None);
        // miss: offset 1.5 sideways
        assert_eq!(contact_time([3.0, 1.5, 0.0], [-1.0, 0.0, 0.0]), None);
        // overlapping by round-off and approaching: now
        assert_eq!(
            contact_time([1.0 - 1e-14, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            Some(0.0)
        );
        assert_eq!(contact_time([1.0 - 1e-14, 0.0, 0.0], [1.0, 0.0, 0.0]), None);
    }

    #[test]
    fn oblique_contact_lands_at_unit_distance() {
        let dr = [2.0, 0.3, -0.2];
        let dv = [-1.3, 0.1, 0.25];
        let t = contact_time(dr, dv).unwrap();
        let r = [dr[0] + dv[0] * t, dr[1] + dv[1] * t, dr[2] + dv[2] * t];
        assert!((dot(r, r).sqrt() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn rule_conserves_momentum_and_loses_the_stated_energy() {
        let dr = [0.6, 0.8, 0.0];
        let (mut vi, mut vj) = ([-1.0, 0.2, 0.3], [0.5, -0.4, 0.1]);
        let e0 = 0.5 * (dot(vi, vi) + dot(vj, vj));
        let p0: Vec<f64> = (0..3).map(|a| vi[a] + vj[a]).collect();
        let out = collide(&mut vi, &mut vj, dr, 0.8).unwrap();
        let e1 = 0.5 * (dot(vi, vi) + dot(vj, vj));
        for (a, p) in p0.iter().enumerate() {
            assert!((vi[a] + vj[a] - p).abs() < 1e-15);
        }
        assert!((e0 - e1 - out.dissipated).abs() < 1e-14);
        // normal relative velocity reversed and scaled by ε
        let vn_after = dot(
            [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]],
            [0.6, 0.8, 0.0],
        );
        assert!((vn_after - 0.8 * out.approach_speed).abs() < 1e-14);
        // separating: nothing happens
        let (mut a, mut b) = ([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        assert_eq!(collide(&mut a, &mut b, [1.0, 0.0, 0.0], 0.5), None);
        assert_eq!(a, [1.0, 0.0, 0.0]);
    }
}
