use granhydro_closures::closure_by_name;
use granhydro_integrator::profile::{ProfileOptions, solve};
use std::collections::BTreeMap;
fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}
fn main() {
    let o = ProfileOptions::default();
    for name in [
        "garzo-dufty",
        "lun",
        "sela-goldhirsch",
        "elastic-enskog",
        "brey-dufty-kim-santos",
    ] {
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut worst = 0.0f64;
        let mut tmax = 0.0f64;
        let mut tsum = 0.0;
        for om in logspace(1e-3, 0.7, 8) {
            for na in logspace(0.05, 20.0, 8) {
                for q0 in logspace(0.05, 100.0, 8) {
                    let e = 1.0 - om;
                    let c = closure_by_name(name, Some(e), None).unwrap();
                    let t = std::time::Instant::now();
                    let r = solve(c.as_ref(), na, q0, &o);
                    let dt = t.elapsed().as_secs_f64();
                    tmax = tmax.max(dt);
                    tsum += dt;
                    let key = match &r {
                        Ok(p) => {
                            worst =
                                worst.max(p.summary.mass_residual.max(p.summary.energy_residual));
                            if p.summary.energy_residual.max(p.summary.mass_residual) > 1e-6 {
                                println!(
                                    "  resid {name} e={e:.4} na={na:.3} q0={q0:.3}: {:e} {:e} nodes {} peak {}",
                                    p.summary.energy_residual,
                                    p.summary.mass_residual,
                                    p.len(),
                                    p.summary.peak_density
                                );
                            }
                            "ok".to_string()
                        }
                        Err(e) => {
                            let s = format!("{e}");
                            let k: String = s.split(':').next().unwrap().chars().take(40).collect();
                            if !k.starts_with("no steady free") {
                                println!("  {name} eps={:.4} e={e:?}", 1.0 - om);
                                println!("  {name} e={e:?} na={na:.3} q0={q0:.3}: {s}");
                            }
                            k
                        }
                    };
                    *counts.entry(key).or_default() += 1;
                }
            }
        }
        println!(
            "{name}: {counts:?} worst resid {worst:e} tmax {tmax:.4}s mean {:.5}s",
            tsum / 512.0
        );
    }
}
