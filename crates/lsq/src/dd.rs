//! Double-double arithmetic: a value hi + lo with |lo| ≤ ulp(hi)/2, about 32 significant digits
//! (T. J. Dekker, Numer. Math. 18, 224 (1971); D. E. Knuth, TAOCP vol. 2, §4.2.2; the error-free
//! transformations two-sum and two-product, the latter by fused multiply-add). The `+` and `*`
//! here are the fast variants; a chain of them, such as [`Dd::exp`], keeps about 30 digits.
//!
//! Used for residuals that lie far below the rounding of the data (NIST's Lanczos1: residuals of
//! 1e-13 on data of order 1), where f64 evaluation leaves only a few correct digits of χ².

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A double-double number hi + lo.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd {
    /// Leading part.
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

impl Dd {
    /// An f64 as a double-double.
    pub const fn from_f64(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// Rounded to f64.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// e^x: x = k ln 2 + r, e^r from its Taylor series at r/32, squared five times.
    pub fn exp(self) -> Dd {
        const LN2: Dd = Dd {
            hi: std::f64::consts::LN_2,
            lo: 2.319_046_813_846_299_6e-17,
        };
        if self.hi > 709.0 {
            return Dd::from_f64(f64::INFINITY);
        }
        if self.hi < -745.0 {
            return Dd::from_f64(0.0);
        }
        let k = (self.hi / LN2.hi).round();
        let r = (self - LN2 * Dd::from_f64(k)) * Dd::from_f64(1.0 / 32.0);
        // Σ r^j/j! to j = 18: |r| ≤ 0.011, the tail is below 1e-50.
        let mut term = Dd::from_f64(1.0);
        let mut sum = Dd::from_f64(1.0);
        for j in 1..=18 {
            term = term * r / Dd::from_f64(j as f64);
            sum = sum + term;
        }
        for _ in 0..5 {
            sum = sum * sum;
        }
        let scale = 2f64.powi(k as i32);
        Dd {
            hi: sum.hi * scale,
            lo: sum.lo * scale,
        }
    }
}

impl Dd {
    /// A decimal literal (`[+-]digits[.digits][(e|E)[+-]digits]`) to double-double precision,
    /// so that data such as `2.513400000000E+00` keep their exact decimal value beyond f64.
    pub fn parse(s: &str) -> Option<Dd> {
        let s = s.trim();
        let (neg, body) = match s.as_bytes().first()? {
            b'-' => (true, &s[1..]),
            b'+' => (false, &s[1..]),
            _ => (false, s),
        };
        let (mant, exp) = match body.find(['e', 'E']) {
            Some(i) => (&body[..i], body[i + 1..].parse::<i32>().ok()?),
            None => (body, 0),
        };
        let mut v = Dd::default();
        let mut scale = exp;
        let mut seen_dot = false;
        let mut digits = 0;
        for c in mant.chars() {
            match c {
                '0'..='9' => {
                    v = v * Dd::from_f64(10.0) + Dd::from_f64(f64::from(c as u8 - b'0'));
                    digits += 1;
                    if seen_dot {
                        scale -= 1;
                    }
                }
                '.' if !seen_dot => seen_dot = true,
                _ => return None,
            }
        }
        if digits == 0 || digits > 30 {
            return None;
        }
        while scale > 0 {
            let k = scale.min(22);
            v = v * Dd::from_f64(10f64.powi(k));
            scale -= k;
        }
        while scale < 0 {
            let k = (-scale).min(22);
            v = v / Dd::from_f64(10f64.powi(k));
            scale += k;
        }
        Some(if neg { -v } else { v })
    }
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd::from_f64(x)
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, b: Dd) -> Dd {
        let p = self.hi * b.hi;
        let e = self.hi.mul_add(b.hi, -p);
        let e = e + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Div for Dd {
    type Output = Dd;
    #[inline]
    fn div(self, b: Dd) -> Dd {
        let q1 = self.hi / b.hi;
        let r = self - b * Dd::from_f64(q1);
        let q2 = r.hi / b.hi;
        let r = r - b * Dd::from_f64(q2);
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::from_f64(q3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_and_exp_carry_about_30_digits() {
        // (1 + 2^-60)² - 1 = 2^-59 (+ 2^-120, below double-double precision), invisible in f64.
        let a = Dd::from_f64(1.0) + Dd::from_f64(2f64.powi(-60));
        assert_eq!((a.hi, a.lo), (1.0, 2f64.powi(-60)));
        let d = a * a - Dd::from_f64(1.0);
        assert_eq!(d.hi, 2f64.powi(-59));
        assert!(d.lo.abs() < 1e-32);
        let third = Dd::from_f64(1.0) / Dd::from_f64(3.0);
        let back = third * Dd::from_f64(3.0) - Dd::from_f64(1.0);
        assert!(back.to_f64().abs() < 1e-31);
        // e^1 = 2.71828182845904523536028747135266…
        let e = Dd::from_f64(1.0).exp();
        assert_eq!(e.hi, std::f64::consts::E);
        // (a series of ~40 double-double operations: about 30 digits, not the nominal 32)
        assert!(
            (e.lo - 1.445_646_891_729_250_1e-16).abs() < 1e-29 * e.hi,
            "{}",
            e.lo
        );
        // 0.1 exactly: 0.1 - f64(0.1) = -5.551115123125783e-18 (f64(0.1) is above 1/10).
        let tenth = Dd::parse("1.0E-01").unwrap();
        assert_eq!(tenth.hi, 0.1);
        assert!((tenth.lo + 5.551_115_123_125_783e-18).abs() < 1e-33);
        assert_eq!(Dd::parse("-2.5134").unwrap().to_f64(), -2.5134);
        assert!(Dd::parse("1.2.3").is_none() && Dd::parse("").is_none());
        // e^x e^-x = 1 to ~1e-30
        for x in [0.1, 2.5, -7.3, 30.0] {
            let p = Dd::from_f64(x).exp() * Dd::from_f64(-x).exp() - Dd::from_f64(1.0);
            assert!(p.to_f64().abs() < 1e-29, "{x}: {p:?}");
        }
    }
}
