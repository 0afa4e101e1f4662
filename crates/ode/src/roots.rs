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

/// One evaluation of the function whose root is sought.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sample {
    /// f(x).
    Value(f64),
    /// Only the sign of f(x) is known (+1 or -1): for example a shot that failed on a known side
    /// of the root. The point replaces the bracket end of that sign and takes over its value, so
    /// that the interpolation steps stay inside the bracket; the bisection safeguard keeps the
    /// convergence guarantee.
    Sign(f64),
}

/// Finds x in [a, b] with f(x) = 0 given f(a) = fa and f(b) = fb of opposite signs (or one of
/// them zero), to |Δx| ≤ xtol + 4 ε_mach |x|. Returns None if the bracket is invalid or f
/// returns NaN.
pub fn brent(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
    max_iter: usize,
) -> Option<Root> {
    let g = |x: f64| Ok::<_, std::convert::Infallible>(Sample::Value(f(x)));
    match brent_with_ftol(g, (a, b), (fa, fb), xtol, 0.0, max_iter) {
        Ok(root) => root,
        Err(never) => match never {},
    }
}

/// [`brent`] for a fallible function that may know only the sign of some of its values
/// ([`Sample::Sign`]), and that also stops as soon as |f(x)| ≤ `ftol` (for functions known only
/// to a tolerance, such as a shooting miss computed by an adaptive integrator). An error of f
/// ends the search with that error.
pub fn brent_with_ftol<E>(
    mut f: impl FnMut(f64) -> Result<Sample, E>,
    (a, b): (f64, f64),
    (fa, fb): (f64, f64),
    xtol: f64,
    ftol: f64,
    max_iter: usize,
) -> Result<Option<Root>, E> {
    if fa.is_nan() || fb.is_nan() || fa.signum() == fb.signum() && fa != 0.0 && fb != 0.0 {
        return Ok(None);
    }
    if fa == 0.0 {
        return Ok(Some(Root {
            x: a,
            fx: fa,
            evaluations: 0,
        }));
    }
    if fb == 0.0 {
        return Ok(Some(Root {
            x: b,
            fx: fb,
            evaluations: 0,
        }));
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
            return Ok(Some(Root {
                x: b,
                fx: fb,
                evaluations: it,
            }));
        }
        (d, e) = brent_step(
            BrentState {
                a,
                b,
                c,
                fa,
                fb,
                fc,
            },
            d,
            e,
            m,
            tol,
        );
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = match f(b)? {
            Sample::Value(v) => v,
            // a = the previous iterate and c the contrapoint have opposite signs: take over the
            // value of the one whose sign the new point has.
            Sample::Sign(s) if s.signum() == fa.signum() => fa,
            Sample::Sign(_) => fc,
        };
        if fb.is_nan() {
            return Ok(None);
        }
    }
    Ok(Some(Root {
        x: b,
        fx: fb,
        evaluations: max_iter,
    }))
}

/// Brent's iterate points: a the previous iterate, b the best, c the contrapoint.
struct BrentState {
    a: f64,
    b: f64,
    c: f64,
    fa: f64,
    fb: f64,
    fc: f64,
}

/// The next step (d, e) of Brent's method: inverse quadratic interpolation or a secant step if
/// it falls well inside the bracket and shrinks fast enough, else bisection (step m).
fn brent_step(s: BrentState, d: f64, e: f64, m: f64, tol: f64) -> (f64, f64) {
    let BrentState {
        a,
        b,
        c,
        fa,
        fb,
        fc,
    } = s;
    if e.abs() < tol || fa.abs() <= fb.abs() {
        return (m, m);
    }
    let sr = fb / fa;
    let (mut p, mut q);
    if a == c {
        p = 2.0 * m * sr;
        q = 1.0 - sr;
    } else {
        let qa = fa / fc;
        let r = fb / fc;
        p = sr * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (sr - 1.0);
    }
    if p > 0.0 {
        q = -q;
    } else {
        p = -p;
    }
    if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
        (p / q, d)
    } else {
        (m, m)
    }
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

    #[test]
    fn sign_only_samples_keep_the_bracket_and_converge() {
        // f(x) = x - 0.3 on [-1, 1], but below x = 0.2 only the sign is known
        let f = |x: f64| {
            Ok::<_, ()>(if x < 0.2 {
                Sample::Sign(-1.0)
            } else {
                Sample::Value(x - 0.3)
            })
        };
        let r = brent_with_ftol(f, (-1.0, 1.0), (-1.3, 0.7), 1e-13, 0.0, 200)
            .unwrap()
            .unwrap();
        assert!((r.x - 0.3).abs() < 1e-12, "{}", r.x);
        // a root next to the sign-only region comes back as a point with a value of its own
        let edge = |x: f64| {
            Ok::<_, ()>(if x < 0.3 {
                Sample::Sign(-1.0)
            } else {
                Sample::Value(x - 0.3)
            })
        };
        let r = brent_with_ftol(edge, (-1.0, 1.0), (-1.3, 0.7), 1e-10, 0.0, 200)
            .unwrap()
            .unwrap();
        assert!(r.x >= 0.3 && r.x - 0.3 < 1e-9, "{}", r.x);
        // an error of f ends the search with it
        let e = brent_with_ftol(
            |_| Err::<Sample, _>("boom"),
            (0.0, 1.0),
            (-1.0, 1.0),
            1e-12,
            0.0,
            9,
        );
        assert_eq!(e, Err("boom"));
    }
}
