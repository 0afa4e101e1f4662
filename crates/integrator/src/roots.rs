//! Bracketing scalar root finding (Brent's method: inverse quadratic interpolation and secant
//! steps safeguarded by bisection; R. P. Brent, *Algorithms for Minimization without
//! Derivatives*, 1973, ch. 4).

/// Outcome of a bracketing root search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The root estimate.
    pub x: f64,
    /// f there.
    pub fx: f64,
    /// Function evaluations used (excluding the two at the bracket ends).
    pub evaluations: usize,
}

/// Finds x in [a, b] with f(x) = 0 given f(a) = fa and f(b) = fb of opposite signs (or one of
/// them zero), to |Δx| ≤ xtol + 4 ε_mach |x|. Returns None if the bracket is invalid or f
/// returns NaN.
pub fn brent(
    f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
    max_iter: usize,
) -> Option<Root> {
    brent_with_ftol(f, a, b, fa, fb, xtol, 0.0, max_iter)
}

/// [`brent`] that also stops as soon as |f(x)| ≤ `ftol` (for functions known only to a
/// tolerance, such as a shooting miss computed by an adaptive integrator).
#[allow(clippy::too_many_arguments)]
pub fn brent_with_ftol(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
    ftol: f64,
    max_iter: usize,
) -> Option<Root> {
    if fa.is_nan() || fb.is_nan() || fa.signum() == fb.signum() && fa != 0.0 && fb != 0.0 {
        return None;
    }
    if fa == 0.0 {
        return Some(Root {
            x: a,
            fx: fa,
            evaluations: 0,
        });
    }
    if fb == 0.0 {
        return Some(Root {
            x: b,
            fx: fb,
            evaluations: 0,
        });
    }
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for it in 0..max_iter {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb.abs() <= ftol {
            return Some(Root {
                x: b,
                fx: fb,
                evaluations: it,
            });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if fb.is_nan() {
            return None;
        }
    }
    Some(Root {
        x: b,
        fx: fb,
        evaluations: max_iter,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_to_tolerance() {
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 1e-14, 100).unwrap();
        assert!((r.x - 2f64.sqrt()).abs() < 1e-14);
        assert!(r.evaluations < 12, "{}", r.evaluations);
        let r = brent(
            |x: f64| x.exp() - 10.0,
            0.0,
            5.0,
            -9.0,
            5f64.exp() - 10.0,
            1e-13,
            100,
        );
        assert!((r.unwrap().x - 10f64.ln()).abs() < 1e-12);
        assert!(brent(|x| x, 1.0, 2.0, 1.0, 2.0, 1e-12, 50).is_none());
    }
}
