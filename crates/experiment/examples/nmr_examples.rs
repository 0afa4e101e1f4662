//! Writes the example NMR inputs in examples/nmr/ (synthetic, of known answer):
//! `qspace.csv`: h(q_z, z) for 15 heights z = 1..15 mm, from stretched-exponential
//! propagators p(Δz) ∝ exp(-|Δz/σ|^α) with α rising from 1.6 at the bottom to 1.95 at the top
//! and σ from 0.10 to 0.14 mm, density ∝ a bed-like profile, noise 0.002 (column h_err);
//! `horizontal.csv`: p(x) of a cylinder of diameter D = 8.7 mm seen through signal spheres of
//! δ = 1.84 mm, 2 % noise (column p_err).
//!
//! Run: `cargo run --release -p granhydro-experiment --example nmr_examples`.

use granhydro_experiment::rng::SplitMix64;
use granhydro_experiment::shapes::{cylinder_profile, gamma_fn};
use std::fmt::Write as _;

fn main() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/nmr");
    let mut rng = SplitMix64::new(2004);
    let mut out = String::from(
        "# synthetic PFG data: see crates/experiment/examples/nmr_examples.rs\nv [mm],q [rad/mm],h_re,h_im,h_err\n",
    );
    for k in 1..=15 {
        let z = k as f64;
        let frac = (z - 1.0) / 14.0;
        let alpha = 1.6 + 0.35 * frac;
        let sigma = 0.10 + 0.04 * frac;
        let density = 0.3 + 0.7 * (-((z - 5.0) / 4.0).powi(2)).exp();
        let norm = 2.0 * sigma * gamma_fn(1.0 + 1.0 / alpha);
        let noise = 0.002;
        for i in 0..121 {
            let q = -150.0 + 300.0 * i as f64 / 120.0;
            // h(q) = ∫ p(Δz) cos(q Δz) dΔz for the symmetric propagator (trapezoid, fine grid).
            let (m, umax) = (6000, 2.0);
            let du = umax / m as f64;
            let h: f64 = (0..=m)
                .map(|j| {
                    let u = j as f64 * du;
                    let w = if j == 0 || j == m { 1.0 } else { 2.0 };
                    w * (-(u / sigma).abs().powf(alpha)).exp() / norm * (q * u).cos()
                })
                .sum::<f64>()
                * du
                * density;
            let _ = writeln!(
                out,
                "{z},{q:.4},{:.6e},{:.6e},{noise}",
                h + noise * rng.normal(),
                noise * rng.normal()
            );
        }
    }
    std::fs::write(format!("{dir}/qspace.csv"), out).unwrap();
    let mut out = String::from(
        "# synthetic horizontal profile: D = 8.7 mm, δ = 1.84 mm, 2 % noise\nx [mm],p,p_err\n",
    );
    for i in 0..81 {
        let x = -6.0 + 12.0 * i as f64 / 80.0;
        let p = cylinder_profile(x, 1.0, 8.7, 0.1, 1.84);
        let _ = writeln!(out, "{x:.4},{:.6e},0.02", p + 0.02 * rng.normal());
    }
    std::fs::write(format!("{dir}/horizontal.csv"), out).unwrap();
    println!("wrote {dir}/qspace.csv and {dir}/horizontal.csv");
}
