//! Collision throughput on one core: N = 10⁴ elastic hard spheres in a periodic cube at
//! φ = 0.1, 0.3 and 0.45 (the densities of the comparison with Smallenburg's EDMD), and the
//! study's vibrated bed (N = 60, D = 9 mm, d = 1.84 mm, 50 Hz, Γ = 15).
//! Prints collisions per second, events per collision and memory per grain.
//!
//! Run with `cargo bench --bench collisions`.

use granhydro_sim::{SimSpec, Simulation};
use std::time::Instant;

fn cube(phi: f64) -> SimSpec {
    SimSpec::from_toml_str(&format!(
        "particles = 10000\nrestitution = 1.0\n[cube]\npacking_fraction = {phi}\n\
         [run]\nduration = 100000.0\nsample_interval = 1000.0\nseed = 3\n"
    ))
    .expect("bench spec")
}

fn bed() -> SimSpec {
    SimSpec::from_toml_str(
        "particles = 60\ngrain_diameter_mm = 1.84\ngrain_mass_mg = 4.98\nrestitution = 0.87\n\
         [container]\ntube_diameter_mm = 9.0\nwall_restitution = 0.9\n\
         [floor]\nwaveform = \"sine\"\nfrequency_hz = 50.0\ngamma = 15.0\nrestitution = 0.9\n\
         [run]\nwarmup_s = 1000.0\nduration_s = 100000.0\nsample_interval_s = 1000.0\nseed = 3\n",
    )
    .expect("bench spec")
}

/// CPU time of this process in seconds from /proc/self/stat (user + system, 10 ms ticks), when
/// available: on a shared machine it measures the work rather than the wait.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Runs until `collisions` more collisions have happened, in steps of `step` time units;
/// returns (collisions, events, wall seconds, CPU seconds).
fn measure(sim: &mut Simulation, collisions: u64, step: f64) -> (u64, u64, f64, Option<f64>) {
    let c0 = sim.event_counts();
    let start = Instant::now();
    let cpu0 = cpu_seconds();
    loop {
        sim.run_for(step, None).expect("bench run");
        let c = sim.event_counts();
        if c.collisions - c0.collisions >= collisions {
            return (
                c.collisions - c0.collisions,
                c.total - c0.total,
                start.elapsed().as_secs_f64(),
                cpu0.zip(cpu_seconds()).map(|(a, b)| b - a),
            );
        }
    }
}

fn main() {
    let cases: [(&str, SimSpec, f64, f64, u64); 4] = [
        (
            "periodic cube N=10^4 phi=0.1, elastic",
            cube(0.1),
            5.0,
            1.0,
            3_000_000,
        ),
        (
            "periodic cube N=10^4 phi=0.3, elastic",
            cube(0.3),
            5.0,
            1.0,
            5_000_000,
        ),
        (
            "periodic cube N=10^4 phi=0.45, elastic",
            cube(0.45),
            5.0,
            1.0,
            5_000_000,
        ),
        (
            "study bed N=60 D=9mm 50Hz Gamma=15",
            bed(),
            200.0,
            20.0,
            3_000_000,
        ),
    ];
    println!(
        "{:<40} {:>14} {:>14} {:>12} {:>12} {:>8}",
        "case", "coll/s (wall)", "coll/s (CPU)", "events/coll", "bytes/grain", "wall s"
    );
    for (name, spec, warmup, step, target) in cases {
        let mut sim = Simulation::new(&spec).expect("bench simulation");
        sim.run_for(warmup, None).expect("warm-up");
        let (c, e, s, cpu) = measure(&mut sim, target, step);
        let per_cpu = cpu
            .filter(|&x| x > 0.0)
            .map_or("n/a".to_string(), |x| format!("{:.3e}", c as f64 / x));
        println!(
            "{:<40} {:>14.3e} {:>14} {:>12.3} {:>12.1} {:>8.2}",
            name,
            c as f64 / s,
            per_cpu,
            e as f64 / c as f64,
            sim.memory_per_grain(),
            s
        );
    }
}
