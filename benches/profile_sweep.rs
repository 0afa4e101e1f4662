//! The robustness sweep of the profile solver with timings: 8 × 8 × 8 = 512 beds per closure,
//! ε = 1 - ω with ω log-spaced in [1e-3, 0.7], n_A* ∈ [0.05, 20], q0* ∈ [0.05, 100] log-spaced.
//! Prints per closure the count of each outcome and the median and largest time per bed (the
//! assertions live in crates/integrator/tests/profile.rs). A profile is counted as "valid" when it
//! stays inside the closure's declared range of validity (`Profile::warnings` empty) and as
//! "outside" when it does not: a dilute theory's profile at φ ≈ 0.4 is a solved equation, not a
//! success of the theory.
//!
//! Run: `cargo bench --bench profile_sweep`.

use granhydro_closures::{closure_by_name, registered};
use granhydro_integrator::{ProfileError, ProfileOptions, solve};
use std::collections::BTreeMap;
use std::time::Instant;

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

fn main() {
    let opts = ProfileOptions::default();
    println!(
        "{:<24} {:>8} {:>8} {:>9} {:>10} {:>11} {:>9} {:>9}",
        "closure", "valid", "outside", "packing", "no surface", "unresolved", "median ms", "max ms"
    );
    for info in registered() {
        let mut outcomes: BTreeMap<&str, usize> = BTreeMap::new();
        let mut times = Vec::new();
        for omega in logspace(1e-3, 0.7, 8) {
            for n_a in logspace(0.05, 20.0, 8) {
                for q0 in logspace(0.05, 100.0, 8) {
                    let c = closure_by_name(info.name, Some(1.0 - omega), None).unwrap();
                    let t = Instant::now();
                    let key = match solve(c.as_ref(), n_a, q0, &opts) {
                        Ok(p) if p.warnings.is_empty() => "valid",
                        Ok(_) => "outside",
                        Err(ProfileError::ReachesPacking { .. }) => "packing",
                        Err(ProfileError::NoFreeSurface { .. }) => "no surface",
                        Err(ProfileError::Unresolved { .. }) => "unresolved",
                        Err(_) => "other error",
                    };
                    times.push(t.elapsed().as_secs_f64() * 1e3);
                    *outcomes.entry(key).or_default() += 1;
                }
            }
        }
        times.sort_by(f64::total_cmp);
        let get = |k: &str| outcomes.get(k).copied().unwrap_or(0);
        println!(
            "{:<24} {:>8} {:>8} {:>9} {:>10} {:>11} {:>9.3} {:>9.2}{}",
            info.name,
            get("valid"),
            get("outside"),
            get("packing"),
            get("no surface"),
            get("unresolved"),
            times[times.len() / 2],
            times[times.len() - 1],
            if get("other error") > 0 {
                format!("  other errors: {}", get("other error"))
            } else {
                String::new()
            }
        );
    }
}
