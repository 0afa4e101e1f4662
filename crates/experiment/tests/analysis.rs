//! The analysis toolkit against the study's tables and synthetic inputs of known answer.

use granhydro_experiment::derived::Experiment;
use granhydro_experiment::mfp::{coefficients, crossover_time_ms, knudsen_number, mean_free_path};
use granhydro_experiment::nmr::{Slice, displacement_grid, propagator, reduce_slice};
use granhydro_experiment::rng::SplitMix64;
use granhydro_experiment::shapes::{
    Curve, cylinder_profile, fit_cylinder, fit_stretched_exponential, gamma_fn, stretched_rms,
};
use std::f64::consts::PI;

fn study(particles: f64, gamma: f64) -> Experiment {
    Experiment {
        particles,
        grain_diameter_mm: 1.84,
        grain_mass_mg: 4.98,
        tube_diameter_mm: 8.7,
        frequency_hz: 50.0,
        gamma,
        restitution: 0.87,
        packing_fraction: 0.60,
    }
}

fn printed(x: f64, decimals: i32) -> f64 {
    let s = 10f64.powi(decimals);
    (x * s).round() / s
}

#[test]
fn reproduces_table_ntable() {
    for (n, na, layers, x) in [
        (45.0, 2.56, 2.2, 0.29),
        (60.0, 3.42, 3.0, 0.39),
        (80.0, 4.56, 4.0, 0.52),
    ] {
        let d = study(n, 15.0).derive(None).unwrap();
        assert_eq!(printed(d.area_density, 2), na, "{n}");
        assert_eq!(printed(d.layers, 1), layers, "{n}");
        assert_eq!(printed(d.fluidization_number, 2), x, "{n}");
        assert_eq!(printed(d.omega_star, 1), 4.3);
        assert!(d.power_w.is_none());
    }
}

/// Whether a printed value is what the formulas give, allowing half a unit of its last digit
/// plus the spread from the rounding of the printed input q0* (two significant digits, ±0.05).
fn consistent(printed_value: f64, unit: f64, f: impl Fn(f64) -> f64, q0: f64) -> bool {
    let (a, b) = (f(q0 - 0.05), f(q0 + 0.05));
    let (lo, hi) = (a.min(b) - 0.5 * unit, a.max(b) + 0.5 * unit);
    (lo..=hi).contains(&printed_value)
}

#[test]
fn reproduces_table_qtable_with_its_one_misprint() {
    // (N, Γ, q0*, <v_i> printed [cm/s], ratio printed)
    let table = [
        (45.0, 15.0, 3.3, 8.7, 0.185),
        (60.0, 15.0, 3.4, 6.7, 0.143),
        (80.0, 15.0, 3.5, 5.3, 0.110),
        (60.0, 18.0, 4.8, 9.4, 0.168),
    ];
    for (n, gamma, q0, vi, ratio) in table {
        let e = study(n, gamma);
        let v = |q: f64| e.derive(Some(q)).unwrap().impact_velocity_cm_s.unwrap();
        let r = |q: f64| e.derive(Some(q)).unwrap().impact_velocity_ratio.unwrap();
        println!(
            "N = {n}, Γ = {gamma}: <v_i> = {:.3} cm/s (printed {vi}), ratio {:.4} (printed {ratio})",
            v(q0),
            r(q0)
        );
        // Ratios: to the printed digit at the printed q0*.
        assert_eq!(printed(r(q0), 3), ratio, "N = {n}, Γ = {gamma}");
        if n == 80.0 {
            // The printed 5.3 cm/s for N_ℓ = 4.0 is a misprint (docs/physics/model.md §3.8): it disagrees
            // with its own ratio (0.110 × 46.8 = 5.16) and with any q0* that rounds to 3.5.
            assert!(!consistent(vi, 0.1, v, q0));
            assert_eq!(printed(v(q0), 1), 5.2);
        } else {
            assert!(
                consistent(vi, 0.1, v, q0),
                "N = {n}, Γ = {gamma}: {} vs {vi}",
                v(q0)
            );
        }
    }
    let v0 = study(60.0, 15.0)
        .derive(None)
        .unwrap()
        .peak_base_velocity_cm_s;
    assert_eq!(printed(v0, 1), 46.8);
}

#[test]
fn invalid_experiments_are_rejected() {
    let mut e = study(60.0, 15.0);
    e.restitution = 1.2;
    assert!(
        e.derive(None)
            .unwrap_err()
            .to_string()
            .contains("restitution")
    );
    let mut e = study(60.0, 15.0);
    e.tube_diameter_mm = -1.0;
    assert!(e.derive(None).is_err());
    assert!(study(60.0, 15.0).derive(Some(f64::NAN)).is_err());
}

#[test]
fn mean_free_path_limits_and_the_papers_numbers() {
    let (a, b) = coefficients(0.60);
    assert!((a - 0.5479785165).abs() < 1e-9 && (b - 2.7898511398).abs() < 1e-9);
    let n0 = 6.0 / PI * 0.6;
    // Dilute limit 1/(π√2 n) and dense limit (1 - n/n0)/3.
    let n = 1e-7;
    assert!((mean_free_path(n, 0.6).unwrap() * PI * 2f64.sqrt() * n - 1.0).abs() < 1e-6);
    let n = n0 * (1.0 - 1e-7);
    assert!((mean_free_path(n, 0.6).unwrap() / ((1.0 - n / n0) / 3.0) - 1.0).abs() < 1e-6);
    // λ* ≈ 0.10 at n* = 0.85 (0.0983) checks out ...
    assert_eq!(printed(mean_free_path(0.85, 0.6).unwrap(), 4), 0.0983);
    // ... while appendix B's 6.3 ms at n* = 0.41, T* = 0.5 is 8.5 ms by its own formulas.
    let l = mean_free_path(0.41, 0.6).unwrap();
    assert_eq!(printed(l, 3), 0.413);
    assert_eq!(printed(crossover_time_ms(l, 0.5, 1.84).unwrap(), 1), 8.5);
    assert!(mean_free_path(n0, 0.6).is_err() && mean_free_path(-1.0, 0.6).is_err());
}

#[test]
fn knudsen_number_is_the_mean_free_path_over_the_pressure_scale_height() {
    // H_p = p/n: at n* = 0.41, p* = 2 it is 4.878 d, so Kn = 0.413/4.878 = 0.0847.
    let kn = knudsen_number(0.41, 2.0, 0.6).unwrap();
    assert!((kn - mean_free_path(0.41, 0.6).unwrap() * 0.41 / 2.0).abs() < 1e-15);
    assert_eq!(printed(kn, 4), 0.0847);
    // no scale height without pressure, no λ* at contact
    assert!(knudsen_number(0.41, 0.0, 0.6).is_err());
    assert!(knudsen_number(6.0 / PI * 0.6, 1.0, 0.6).is_err());
}

#[test]
fn layers_and_fluidization_number_follow_table_ii() {
    use granhydro_experiment::derived::{
        STUDY_PACKING_FRACTION, area_density_of_layers, fluidization_number, layers,
    };
    // N60: n_A* = 3.42 is N_ℓ = 2.98 layers at φ0 = 0.60, X = 0.39 at ε = 0.87
    let l = layers(3.42, STUDY_PACKING_FRACTION);
    assert_eq!(printed(l, 2), 2.98);
    assert_eq!(printed(fluidization_number(l, 0.87), 2), 0.39);
    assert!((area_density_of_layers(l, STUDY_PACKING_FRACTION) - 3.42).abs() < 1e-14);
}

/// q-space slice of a propagator p(Δu) known in closed form through h(q) = ∫ p e^{iqΔu}.
fn slice_from(v: f64, q: &[f64], h: impl Fn(f64) -> f64) -> Slice {
    Slice {
        v,
        q: q.to_vec(),
        re: q.iter().map(|&x| h(x)).collect(),
        im: vec![0.0; q.len()],
        err: None,
        lines: vec![],
    }
}

fn q_grid(qmax: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| -qmax + 2.0 * qmax * i as f64 / (n - 1) as f64)
        .collect()
}

#[test]
fn gaussian_propagator_gives_back_density_and_rms_displacement() {
    // p(Δu) = n/(√(2π) s) exp(-Δu²/2s²)  ⇒  h(q) = n exp(-s² q²/2), Δu_rms = s.
    let (n, s) = (0.43, 0.12); // mm
    let q = q_grid(40.0, 81);
    let slice = slice_from(5.0, &q, |x| n * (-(s * x).powi(2) / 2.0).exp());
    let r = reduce_slice(&slice, None, 3, Some(1.38), Some(1.84)).unwrap();
    println!(
        "gaussian: n {:.3e} rel, du {:.3e} rel",
        r.density / n - 1.0,
        r.du_rms_mm / s - 1.0
    );
    assert!((r.density / n - 1.0).abs() < 1e-5);
    assert!((r.du_rms_mm / s - 1.0).abs() < 5e-4);
    // T* = (Δu_rms/Δt)²/(g d).
    let t = (s / 1.38).powi(2) / (9.80665 * 1.84e-3);
    assert!((r.temperature.unwrap() / t - 1.0).abs() < 1e-3);
    // The propagator by Fourier transform.
    let du = displacement_grid(&slice, 201).unwrap();
    let p = propagator(&slice, &du);
    for (u, pu) in du.iter().zip(&p) {
        let exact = n / ((2.0 * PI).sqrt() * s) * (-(u / s).powi(2) / 2.0).exp();
        assert!((pu - exact).abs() < 1e-6 * n / s, "{u}: {pu} vs {exact}");
    }
}

#[test]
fn noisy_gaussian_rms_is_within_its_uncertainty() {
    let (n, s) = (1.0, 0.1);
    let q = q_grid(40.0, 81);
    let mut hits = 0;
    for seed in 0..40 {
        let mut rng = SplitMix64::new(seed);
        let noise = 0.01;
        let mut slice = slice_from(0.0, &q, |x| n * (-(s * x).powi(2) / 2.0).exp());
        for v in slice.re.iter_mut() {
            *v += noise * rng.normal();
        }
        slice.err = Some(vec![noise; q.len()]);
        let r = reduce_slice(&slice, None, 3, None, None).unwrap();
        if (r.du_rms_mm - s).abs() <= 2.0 * r.du_rms_err_mm {
            hits += 1;
        }
    }
    println!("noisy gaussian: Δu_rms within 2σ in {hits}/40");
    assert!(hits >= 36);
}

#[test]
fn stretched_exponential_propagator_gives_back_rms_and_alpha() {
    // p(Δu) ∝ exp(-|Δu/σ|^α), α = 1.5; h(q) = ∫ p cos(qΔu) dΔu by dense quadrature.
    let (sigma, alpha) = (0.1, 1.5);
    let norm = 2.0 * sigma * gamma_fn(1.0 + 1.0 / alpha);
    let p = |u: f64| (-(u / sigma).abs().powf(alpha)).exp() / norm;
    let h = |q: f64| {
        let (m, umax) = (20_000, 3.0);
        let du = umax / m as f64;
        (0..=m)
            .map(|k| {
                let u = k as f64 * du;
                let w = if k == 0 || k == m { 1.0 } else { 2.0 };
                w * p(u) * (q * u).cos()
            })
            .sum::<f64>()
            * du
    };
    let q = q_grid(160.0, 161);
    let slice = slice_from(1.0, &q, h);
    let r = reduce_slice(&slice, None, 3, None, None).unwrap();
    let rms = stretched_rms(sigma, alpha);
    println!(
        "stretched: Δu_rms {:.5} vs {:.5} ({:.2e})",
        r.du_rms_mm,
        rms,
        r.du_rms_mm / rms - 1.0
    );
    assert!((r.du_rms_mm / rms - 1.0).abs() < 1e-3);
    assert!((r.density - 1.0).abs() < 1e-3);
    // Back to the propagator and its stretching exponent.
    let du = displacement_grid(&slice, 241).unwrap();
    let prop = propagator(&slice, &du);
    let curve = Curve {
        x: du.clone(),
        y: prop,
        err: None,
    };
    let fit = fit_stretched_exponential(&curve).unwrap();
    let a = fit.value("alpha").unwrap();
    println!(
        "stretched: α = {a:.4} ± {:.4}",
        fit.stderr("alpha").unwrap()
    );
    assert!((a - alpha).abs() < 0.01, "{a}");
    assert!((fit.value("sigma").unwrap() / sigma - 1.0).abs() < 0.02);
}

#[test]
fn velocity_distribution_fit_recovers_alpha_with_noise() {
    let mut rng = SplitMix64::new(11);
    let (a, s, al) = (2.0, 0.3, 1.6);
    let x: Vec<f64> = (0..121).map(|i| -1.5 + 3.0 * i as f64 / 120.0).collect();
    let err = 0.01;
    let y = x
        .iter()
        .map(|&v| a * (-(v / s).abs().powf(al)).exp() + err * rng.normal())
        .collect();
    let fit = fit_stretched_exponential(&Curve {
        x,
        y,
        err: Some(vec![err; 121]),
    })
    .unwrap();
    let (v, e) = (fit.value("alpha").unwrap(), fit.stderr("alpha").unwrap());
    println!("velocity distribution: α = {v:.4} ± {e:.4} (true {al})");
    assert!((v - al).abs() < 3.0 * e && e < 0.05);
}

#[test]
fn cylinder_fit_recovers_the_tube_diameter() {
    let x: Vec<f64> = (0..121).map(|i| -6.0 + 12.0 * i as f64 / 120.0).collect();
    for delta in [0.0, 1.84] {
        // Noiseless: exact.
        let y = x
            .iter()
            .map(|&v| cylinder_profile(v, 1.3, 8.7, 0.2, delta))
            .collect();
        let fit = fit_cylinder(
            &Curve {
                x: x.clone(),
                y,
                err: None,
            },
            delta,
        )
        .unwrap();
        let d = fit.value("diameter").unwrap();
        println!("cylinder δ = {delta}: noiseless D = {d:.8}");
        assert!((d - 8.7).abs() < 1e-6, "{d}");
        // 2 % noise: within 2 standard errors in most of 30 draws.
        let mut hits = 0;
        for seed in 0..30 {
            let mut rng = SplitMix64::new(100 + seed);
            let y = x
                .iter()
                .map(|&v| cylinder_profile(v, 1.3, 8.7, 0.2, delta) + 0.02 * rng.normal())
                .collect();
            let fit = fit_cylinder(
                &Curve {
                    x: x.clone(),
                    y,
                    err: Some(vec![0.02; 121]),
                },
                delta,
            )
            .unwrap();
            let (d, e) = (
                fit.value("diameter").unwrap(),
                fit.stderr("diameter").unwrap(),
            );
            if (d - 8.7).abs() <= 2.0 * e {
                hits += 1;
            }
        }
        println!("cylinder δ = {delta}: D within 2σ in {hits}/30");
        assert!(hits >= 26);
    }
}
