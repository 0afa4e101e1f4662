//! Radau IIA of order 5 (3 stages) as data, and the quantities the RADAU5 design derives from
//! it: the eigen-decomposition of A⁻¹ that decouples the Newton system into one real and one
//! complex n×n system, and the embedded error-estimate weights.
//!
//! Sources: Hairer & Wanner, *Solving Ordinary Differential Equations II*, 2nd ed. (1996),
//! §IV.5 Table 5.6 (the tableau), §IV.8 eqs. (8.15)–(8.20) (transformation and error
//! estimate). Everything but the tableau is computed here from it, not transcribed.

use nalgebra::{Complex, Matrix3, Vector3};
use std::sync::LazyLock;

/// The Butcher tableau of Radau IIA, s = 3, order 5, stage order 3, stiffly accurate
/// (b = last row of A), L-stable.
#[derive(Clone, Debug)]
pub struct RadauTableau {
    /// Nodes c = ((4-√6)/10, (4+√6)/10, 1).
    pub c: Vector3<f64>,
    /// Coefficients a_ij.
    pub a: Matrix3<f64>,
    /// Weights b (= third row of A).
    pub b: Vector3<f64>,
}

impl RadauTableau {
    /// Hairer & Wanner II, Table IV.5.6.
    pub fn new() -> Self {
        let s6 = 6f64.sqrt();
        let a = Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        );
        RadauTableau {
            c: Vector3::new((4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0),
            b: a.row(2).transpose(),
            a,
        }
    }
}

impl Default for RadauTableau {
    fn default() -> Self {
        Self::new()
    }
}

/// Constants the solver uses, derived from the tableau.
#[derive(Clone, Debug)]
pub struct RadauConstants {
    /// The tableau.
    pub tableau: RadauTableau,
    /// Real eigenvalue γ̂ of A⁻¹ (≈ 3.6378).
    pub gamma: f64,
    /// Complex eigenvalues α ± iβ of A⁻¹ (≈ 2.6811 ± 3.0504 i).
    pub alpha: f64,
    /// See `alpha`.
    pub beta: f64,
    /// T with A⁻¹ T = T Λ, Λ = diag(γ̂, [[α, -β], [β, α]]).
    pub t: Matrix3<f64>,
    /// T⁻¹.
    pub t_inv: Matrix3<f64>,
    /// Error-estimate weights: err = (γ̂/h I - J)⁻¹ (f(t0, y0) + Σ dd_j z_j / h).
    pub dd: Vector3<f64>,
    /// Embedded weights b̂ (with b̂₀ = 1/γ̂ on f(t0, y0)), order 3; the solver uses them through
    /// `dd`, the tests check their order conditions.
    #[cfg_attr(not(test), allow(dead_code))]
    pub b_hat: Vector3<f64>,
}

fn cross(a: [Complex<f64>; 3], b: [Complex<f64>; 3]) -> [Complex<f64>; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A null vector of the rank-2 matrix M - λI (cross product of its two best-conditioned rows).
fn eigenvector(m: &Matrix3<f64>, lambda: Complex<f64>) -> [Complex<f64>; 3] {
    let row = |i: usize| -> [Complex<f64>; 3] {
        let mut r = [
            Complex::new(m[(i, 0)], 0.0),
            Complex::new(m[(i, 1)], 0.0),
            Complex::new(m[(i, 2)], 0.0),
        ];
        r[i] -= lambda;
        r
    };
    let candidates = [
        cross(row(0), row(1)),
        cross(row(0), row(2)),
        cross(row(1), row(2)),
    ];
    let norm = |v: &[Complex<f64>; 3]| v.iter().map(|z| z.norm_sqr()).sum::<f64>();
    let best = candidates
        .into_iter()
        .max_by(|a, b| norm(a).total_cmp(&norm(b)))
        .unwrap_or([Complex::new(1.0, 0.0); 3]);
    let scale = 1.0 / norm(&best).sqrt();
    best.map(|z| z * scale)
}

impl RadauConstants {
    fn derive() -> Self {
        let tableau = RadauTableau::new();
        let a_inv = tableau
            .a
            .try_inverse()
            .expect("the Radau IIA matrix is invertible");
        // Eigenvalues of A⁻¹ in closed form (HW II §IV.8): γ̂ = 3 + 3^{2/3} - 3^{1/3},
        // α ± iβ = 3 + (3^{1/3} - 3^{2/3})/2 ± i (√3/2)(3^{1/3} + 3^{2/3}).
        let c1 = 3f64.cbrt();
        let c2 = c1 * c1;
        let gamma = 3.0 + c2 - c1;
        let alpha = 3.0 + 0.5 * (c1 - c2);
        let beta = 0.5 * 3f64.sqrt() * (c1 + c2);
        let v1 = eigenvector(&a_inv, Complex::new(gamma, 0.0));
        // RADAU5's normalization of T (HW II §IV.8): the real eigenvector has unit length and the
        // complex one has third component 1. The simplified Newton iteration measures its
        // increments in these transformed coordinates, so the scaling of T is part of the
        // method: RADAU5's convergence test (FNEWT) and Jacobian-reuse rule (THET) compare norms
        // taken with this T. A unit-length complex eigenvector instead makes the increment norm
        // up to |v₂| = 1.0996 times larger (on ROBER at rtol 1e-2 that cost two Jacobians).
        let v2 = eigenvector(&a_inv, Complex::new(alpha, beta));
        let v2 = v2.map(|z| z / v2[2]);
        // Make the real eigenvector real (it is, up to a complex phase).
        let phase = v1
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .map(|z| z.conj() / z.norm())
            .unwrap();
        let v1 = v1.map(|z| z * phase);
        let mut t = Matrix3::zeros();
        for i in 0..3 {
            t[(i, 0)] = v1[i].re;
            t[(i, 1)] = v2[i].re;
            t[(i, 2)] = -v2[i].im;
        }
        let t_inv = t.try_inverse().expect("eigenvector matrix is invertible");
        // Embedded method of order 3 with b̂₀ = γ0 = 1/γ̂: Σ b̂_i c_i^{k-1} = 1/k - γ0 δ_{k1}.
        let gamma0 = 1.0 / gamma;
        let c = tableau.c;
        let vander = Matrix3::new(
            1.0,
            1.0,
            1.0,
            c[0],
            c[1],
            c[2],
            c[0] * c[0],
            c[1] * c[1],
            c[2] * c[2],
        );
        let rhs = Vector3::new(1.0 - gamma0, 0.5, 1.0 / 3.0);
        let b_hat = vander.lu().solve(&rhs).expect("distinct nodes");
        // ŷ - y = γ0 h f0 + Σ_j e_j z_j with e = A⁻ᵀ (b̂ - b); RADAU5 scales by 1/γ0.
        let e = a_inv.transpose() * (b_hat - tableau.b);
        let dd = e / gamma0;
        RadauConstants {
            tableau,
            gamma,
            alpha,
            beta,
            t,
            t_inv,
            dd,
            b_hat,
        }
    }
}

/// The constants, computed once.
pub static RADAU5: LazyLock<RadauConstants> = LazyLock::new(RadauConstants::derive);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableau_is_consistent_and_of_order_5() {
        let tab = RadauTableau::new();
        // row sums = c (consistency), Σ b = 1
        for i in 0..3 {
            assert!((tab.a.row(i).sum() - tab.c[i]).abs() < 1e-15);
        }
        assert!((tab.b.sum() - 1.0).abs() < 1e-15);
        // B(5): Σ b_i c_i^{k-1} = 1/k, k = 1..5
        for k in 1..=5 {
            let s: f64 = (0..3).map(|i| tab.b[i] * tab.c[i].powi(k - 1)).sum();
            assert!((s - 1.0 / k as f64).abs() < 1e-15, "B({k})");
        }
        // C(3): Σ_j a_ij c_j^{k-1} = c_i^k / k, k = 1..3 (stage order 3)
        for k in 1..=3 {
            for i in 0..3 {
                let s: f64 = (0..3).map(|j| tab.a[(i, j)] * tab.c[j].powi(k - 1)).sum();
                assert!(
                    (s - tab.c[i].powi(k) / k as f64).abs() < 1e-15,
                    "C({k}) row {i}"
                );
            }
        }
    }

    #[test]
    fn transformation_diagonalizes_a_inverse() {
        let k = &*RADAU5;
        let a_inv = k.tableau.a.try_inverse().unwrap();
        let lambda = Matrix3::new(
            k.gamma, 0.0, 0.0, 0.0, k.alpha, -k.beta, 0.0, k.beta, k.alpha,
        );
        let residual = a_inv * k.t - k.t * lambda;
        assert!(residual.abs().max() < 1e-13, "{residual}");
        assert!((k.t * k.t_inv - Matrix3::identity()).abs().max() < 1e-14);
        // the eigenvalues' product and sum match det and trace of A⁻¹
        let det = k.gamma * (k.alpha * k.alpha + k.beta * k.beta);
        assert!((det - a_inv.determinant()).abs() < 1e-11 * det);
        assert!((k.gamma + 2.0 * k.alpha - a_inv.trace()).abs() < 1e-12);
    }

    #[test]
    #[allow(clippy::excessive_precision)] // the constants as published, to 20 digits
    fn transformation_has_radau5_normalization() {
        // Hairer's RADAU5 (radau5.f, constants T11..T31; T32 = 1, T33 = 0): the Newton
        // convergence test is taken in these coordinates, so the scaling must match.
        let t = RADAU5.t;
        let want_real = [
            9.1232394870892942792e-02,
            0.24171793270710701896,
            0.96604818261509293619,
        ];
        let want_re = [-0.14125529502095420843, 0.20412935229379993199, 1.0];
        let want_im: [f64; 3] = [-3.0029194105147424492e-02, 0.38294211275726193779, 0.0];
        // the sign of the imaginary column follows the sign convention of Λ
        let sign = t[(1, 2)].signum() * want_im[1].signum();
        for i in 0..3 {
            assert!(
                (t[(i, 0)] - want_real[i]).abs() < 1e-15,
                "T[{i}, 0] = {}",
                t[(i, 0)]
            );
            assert!(
                (t[(i, 1)] - want_re[i]).abs() < 1e-15,
                "T[{i}, 1] = {}",
                t[(i, 1)]
            );
            assert!(
                (t[(i, 2)] - sign * want_im[i]).abs() < 1e-15,
                "T[{i}, 2] = {}",
                t[(i, 2)]
            );
        }
    }

    #[test]
    fn embedded_weights_are_of_order_3_and_match_the_literature() {
        let k = &*RADAU5;
        let g0 = 1.0 / k.gamma;
        let c = k.tableau.c;
        for p in 1..=3 {
            let s: f64 = g0 * if p == 1 { 1.0 } else { 0.0 }
                + (0..3).map(|i| k.b_hat[i] * c[i].powi(p - 1)).sum::<f64>();
            assert!((s - 1.0 / p as f64).abs() < 1e-14);
        }
        // HW II eq. (8.20): dd = (-(13 + 7√6)/3, (-13 + 7√6)/3, -1/3)
        let s6 = 6f64.sqrt();
        let want = Vector3::new(
            -(13.0 + 7.0 * s6) / 3.0,
            (-13.0 + 7.0 * s6) / 3.0,
            -1.0 / 3.0,
        );
        assert!((k.dd - want).abs().max() < 1e-12, "{} vs {}", k.dd, want);
    }
}
