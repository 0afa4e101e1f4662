//! A smooth positive function on an interval as a Chebyshev interpolant, with its
//! antiderivative in closed form and the inverse of that antiderivative by Newton.
//!
//! The identity check integrates in height over pieces of the mesh on which e^{σ−ℓ} (= dz/dσ in
//! magnitude) changes by at most a factor e^{1/2}. On such a piece the interpolant at
//! [`NODES`] Chebyshev points of the first kind has coefficients falling faster than
//! (r/2)^m/m! with r = 1/4 the half-range of the exponent, below 1e-19 at m = 12 (Trefethen,
//! *Approximation Theory and Approximation Practice*, SIAM 2013, Theorem 8.2), so the height
//! z(σ) is a polynomial exact to round-off and each inversion z → σ costs a few polynomial
//! evaluations instead of a Gauss–Legendre quadrature with an exponential per node.
//!
//! Coefficients: c_m = (2/M) Σ_k g(x_k) T_m(x_k), x_k = cos(π(k + ½)/M), g ≈ c_0/2 + Σ c_m T_m
//! (Press et al., *Numerical Recipes*, 3rd ed., eqs. (5.8.7)–(5.8.8)); antiderivative
//! C_m = (c_{m−1} − c_{m+1})/(2m) (ibid. §5.9); evaluation by Clenshaw's recurrence (ibid.
//! eq. (5.4.22)).

use std::sync::LazyLock;

/// Interpolation points per piece.
pub(crate) const NODES: usize = 12;

/// The Chebyshev points x_k and T_m(x_k) for m, k < NODES.
static BASIS: LazyLock<([f64; NODES], [[f64; NODES]; NODES])> = LazyLock::new(|| {
    let mut points = [0.0; NODES];
    let mut t = [[0.0; NODES]; NODES];
    for (k, p) in points.iter_mut().enumerate() {
        let theta = std::f64::consts::PI * (k as f64 + 0.5) / NODES as f64;
        *p = theta.cos();
        for (m, row) in t.iter_mut().enumerate() {
            row[k] = (m as f64 * theta).cos();
        }
    }
    (points, t)
});

/// (Σ_m a_m T_m(x), Σ_m c_m T_m(x)) for the antiderivative's and the integrand's
/// coefficients, by Clenshaw's recurrence for both in one loop: two independent chains of
/// multiply-adds, which the processor overlaps (Newton needs both at every iterate).
#[inline]
fn clenshaw_pair(a: &[f64; NODES + 1], c: &[f64; NODES], x: f64) -> (f64, f64) {
    let (mut a1, mut a2) = (0.0, 0.0);
    let (mut c1, mut c2) = (0.0, 0.0);
    let two_x = 2.0 * x;
    let a0 = a[NODES] + two_x * a1 - a2;
    (a2, a1) = (a1, a0);
    for m in (1..NODES).rev() {
        let a0 = a[m] + two_x * a1 - a2;
        let c0 = c[m] + two_x * c1 - c2;
        (a2, a1) = (a1, a0);
        (c2, c1) = (c1, c0);
    }
    (a[0] + x * a1 - a2, c[0] + x * c1 - c2)
}

/// G(σ) = ∫_a^σ g(σ') dσ' on [a, b] for a positive smooth g, as Chebyshev series.
pub(crate) struct Antiderivative {
    a: f64,
    b: f64,
    /// The interpolant of g in x ∈ [−1, 1], first coefficient halved (a plain sum).
    g: [f64; NODES],
    /// G as a plain Chebyshev sum in x, G(a) = 0.
    big: [f64; NODES + 1],
}

impl Antiderivative {
    /// Interpolates g on [a, b] (a < b) at the Chebyshev points.
    pub(crate) fn new(a: f64, b: f64, mut g: impl FnMut(f64) -> f64) -> Self {
        let (points, t) = &*BASIS;
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let values = points.map(|x| g(mid + half * x));
        let mut c = [0.0; NODES];
        for (cm, row) in c.iter_mut().zip(t) {
            let sum: f64 = row.iter().zip(&values).map(|(tm, v)| tm * v).sum();
            *cm = 2.0 / NODES as f64 * sum;
        }
        let coefficient = |m: usize| if m < NODES { c[m] } else { 0.0 };
        let mut big = [0.0; NODES + 1];
        let mut at_minus_one = 0.0;
        for (m, bm) in big.iter_mut().enumerate().skip(1) {
            *bm = half * (coefficient(m - 1) - coefficient(m + 1)) / (2.0 * m as f64);
            at_minus_one += if m % 2 == 0 { *bm } else { -*bm };
        }
        big[0] = -at_minus_one;
        c[0] *= 0.5;
        Antiderivative { a, b, g: c, big }
    }

    fn x(&self, sigma: f64) -> f64 {
        (2.0 * sigma - self.a - self.b) / (self.b - self.a)
    }

    /// The interpolant of g at σ.
    #[cfg(test)]
    fn integrand(&self, sigma: f64) -> f64 {
        clenshaw_pair(&self.big, &self.g, self.x(sigma)).1
    }

    /// G(σ).
    #[cfg(test)]
    fn value(&self, sigma: f64) -> f64 {
        clenshaw_pair(&self.big, &self.g, self.x(sigma)).0
    }

    /// G(b), the integral over the whole interval.
    pub(crate) fn total(&self) -> f64 {
        self.big.iter().sum()
    }

    /// σ ∈ [a, b] with G(σ) = target, by Newton from `start` safeguarded by bisection (G
    /// increases, G' = g > 0). Newton converges quadratically with a constant of order
    /// |g'/g| ≤ 1/(b − a) on a piece where g changes by a bounded factor, so a step below
    /// 1e-9 (b − a) leaves an error below 1e-18 (b − a): that step is the last, and it stops
    /// too where G matches the target to round-off.
    pub(crate) fn solve(&self, target: f64, start: f64) -> f64 {
        let (mut lo, mut hi) = (self.a, self.b);
        let width = hi - lo;
        let round_off = 4.0 * f64::EPSILON * target.abs().max(self.total().abs());
        let mut sigma = start.clamp(lo, hi);
        for _ in 0..60 {
            let (value, integrand) = clenshaw_pair(&self.big, &self.g, self.x(sigma));
            let f = value - target;
            if f.abs() <= round_off {
                break;
            }
            if f < 0.0 {
                lo = sigma;
            } else {
                hi = sigma;
            }
            let step = f / integrand;
            if step.abs() <= 1e-9 * width {
                // the last step: its error is of order step² / (b − a)
                return (sigma - step).clamp(self.a, self.b);
            }
            sigma -= step;
            if !(sigma > lo && sigma < hi) {
                sigma = 0.5 * (lo + hi);
            }
        }
        sigma
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_antiderivative_of_an_exponential_is_exact_to_round_off() {
        // g = e^{σ/2} on [1, 2]: G(σ) = 2 (e^{σ/2} − e^{1/2}), a factor e^{1/2} over the piece.
        let g = Antiderivative::new(1.0, 2.0, |s| (0.5 * s).exp());
        let exact = |s: f64| 2.0 * ((0.5 * s).exp() - 0.5f64.exp());
        for i in 0..=20 {
            let s = 1.0 + i as f64 / 20.0;
            assert!(
                (g.value(s) - exact(s)).abs() < 4.0 * f64::EPSILON * exact(2.0),
                "G({s})"
            );
            // Clenshaw's round-off grows to about NODES ε at the ends of the interval
            let bound = NODES as f64 * f64::EPSILON * (0.5 * s).exp();
            assert!((g.integrand(s) - (0.5 * s).exp()).abs() < bound, "g({s})");
        }
        let scale = f64::EPSILON * exact(2.0);
        assert!(
            (g.total() - exact(2.0)).abs() < 4.0 * scale,
            "{:e}",
            g.total() - exact(2.0)
        );
        assert!(
            g.value(1.0).abs() < 4.0 * scale,
            "G(a) = {:e}",
            g.value(1.0)
        );
    }

    #[test]
    fn the_inverse_returns_the_point_whose_integral_was_asked_for() {
        let g = Antiderivative::new(-3.0, -2.5, |s| (s - 0.3 * s * s).exp());
        for i in 1..10 {
            let s = -3.0 + 0.05 * i as f64;
            let found = g.solve(g.value(s), -3.0);
            assert!((found - s).abs() < 1e-15 * 3.0, "{found} vs {s}");
        }
    }
}
