//! Special functions the statistics of a fit need: Γ, ln Γ, and the χ² distribution's survival
//! function (the p-value of a fit).

/// The Lanczos approximation's pieces at x ≥ 0.5 (g = 7, 9 coefficients; relative error below
/// 1e-15 on the positive axis; C. Lanczos, SIAM J. Numer. Anal. B 1, 86 (1964)):
/// Γ(x) = √(2π) t^{x - 1/2} e^{-t} A with t = x - 1/2 + g; returns (t, A).
fn lanczos(x: f64) -> (f64, f64) {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (x + G + 0.5, a)
}

/// Γ(x) for x > 0 (Lanczos; below 1/2 by the reflection Γ(x) Γ(1 - x) = π / sin(πx)).
pub fn gamma(x: f64) -> f64 {
    let pi = std::f64::consts::PI;
    if x < 0.5 {
        return pi / ((pi * x).sin() * gamma(1.0 - x));
    }
    let (t, a) = lanczos(x);
    (2.0 * pi).sqrt() * t.powf(x - 0.5) * (-t).exp() * a
}

/// ln Γ(x) for x > 0, without overflow for large x.
pub fn ln_gamma(x: f64) -> f64 {
    let pi = std::f64::consts::PI;
    if x < 0.5 {
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let (t, a) = lanczos(x);
    0.5 * (2.0 * pi).ln() + (x - 0.5) * t.ln() - t + a.ln()
}

/// The regularized upper incomplete gamma function Q(a, x) = Γ(a, x)/Γ(a), a > 0, x ≥ 0: by
/// its power series for P = 1 - Q where x < a + 1, else by its continued fraction (modified
/// Lentz); both converge to double precision (Abramowitz & Stegun 6.5.29 and 6.5.31).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let prefactor = (a * x.ln() - x - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        (1.0 - sum * prefactor).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        prefactor * h
    }
}

/// P(X ≥ χ²) for X ~ χ² with `dof` degrees of freedom: the p-value of a weighted fit's χ².
pub fn chi2_survival(chi2: f64, dof: usize) -> f64 {
    gamma_q(0.5 * dof as f64, 0.5 * chi2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_survival_matches_tabulated_quantiles() {
        // 95 % and 99.9 % quantiles of χ² (computed to 30 digits with mpmath)
        for (dof, q95, q999) in [
            (1, 3.841_458_820_694_124, 10.827_566_170_662_733),
            (10, 18.307_038_053_275_147, 29.588_298_445_074_419),
            (100, 124.342_113_404_004_08, 149.449_252_779_038_71),
        ] {
            assert!((chi2_survival(q95, dof) - 0.05).abs() < 1e-12, "{dof}");
            assert!((chi2_survival(q999, dof) - 1e-3).abs() < 1e-14, "{dof}");
        }
        // the mean of χ²_2 is 2, and Q(1, x) = e^{-x}
        assert!((chi2_survival(2.0, 2) - (-1f64).exp()).abs() < 1e-15);
        assert_eq!(chi2_survival(0.0, 5), 1.0);
        assert!(chi2_survival(1e4, 10) < 1e-300 || chi2_survival(1e4, 10) == 0.0);
    }

    #[test]
    fn ln_gamma_of_integers_and_halves() {
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-14);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
        assert!((ln_gamma(100.0) - 359.134_205_369_575_4).abs() < 1e-10);
        assert!((gamma(5.0) - 24.0).abs() < 1e-13);
        assert!((gamma(0.5) - std::f64::consts::PI.sqrt()).abs() < 1e-14);
    }
}
