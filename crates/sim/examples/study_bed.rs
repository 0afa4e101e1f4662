//! Runs the study's reference bed (N = 60, 9 mm tube, 50 Hz, Γ = 15) from a spec file or the
//! built-in reference and prints the floor balance and the profiles.
//!
//! ```text
//! cargo run --release --example study_bed               # built-in: 1 s warm-up, 5 s measured
//! cargo run --release --example study_bed -- SIM.toml   # any spec
//! ```

use granhydro_sim::{SimSpec, Simulation, reference};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = match std::env::args().nth(1) {
        Some(path) => SimSpec::from_toml_str(&std::fs::read_to_string(path)?)?,
        None => reference::study_bed(1.0, 5.0, 1),
    };
    let mut sim = Simulation::new(&spec)?;
    let mut report = |p: &granhydro_sim::Progress| {
        eprint!(
            "\rt = {:.1} of {:.1}, {} collisions",
            p.time, p.target, p.collisions
        );
    };
    sim.run_to_end(Some(&mut report))?;
    eprintln!();
    let r = sim.results()?;
    let s = &r.summary;
    println!(
        "measured {:.1} time units: {} collisions ({} events, {:.2} per collision)",
        s.measured_time,
        s.collisions.total,
        s.events.total,
        s.events.per_collision.unwrap_or(0.0)
    );
    if let Some(b) = &s.bed {
        println!(
            "power input {:.3}, heat input q0* {:.3}, impact velocity {:.4}, impulse rate {:.3} (weight {})",
            b.power_input,
            b.heat_input,
            b.impact_velocity.unwrap_or(0.0),
            b.impulse_rate,
            b.weight
        );
        println!(
            "dissipation: grain {:.3}, side wall {:.3}, floor {:.3}; balance errors: energy {:+.2e}, impulse {:+.2e}",
            s.dissipation.grain,
            s.dissipation.side_wall,
            s.dissipation.floor,
            b.energy_balance_error.unwrap_or(0.0),
            b.impulse_balance_error
        );
    }
    if let Some(p) = &r.profiles {
        println!("{:>6} {:>8} {:>8} {:>8} {:>8}", "z", "n", "T_z", "T_x", "T");
        for k in 0..p.z.len() {
            let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
            println!(
                "{:>6.2} {:>8.4} {:>8} {:>8} {:>8}",
                p.z[k],
                p.n[k],
                f(p.t_z[k]),
                f(p.t_x[k]),
                f(p.t[k])
            );
        }
    }
    Ok(())
}
