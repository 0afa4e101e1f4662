//! The study's vibrated bed in its steady state (N = 60, tube 9 mm, d = 1.84 mm, f = 50 Hz,
//! Γ = 15, ε = 0.87, ε_w = ε_sw = 0.9): the floor's impulse balances the weight and its power
//! input balances the dissipation.
//!
//! Both balances hold exactly up to the change of stored momentum or energy over the window,
//! which the simulation also reports: the residuals including storage are round-off (checked
//! to 1e-9), and without storage the balances are statistical. Over this 10 s window they come
//! out at −0.10 % (energy) and −0.07 % (impulse); 20 s windows of four other seeds gave at most
//! 0.04 %. The spread is thus about 0.1 % or less, and the 0.5 % tolerance is at least five
//! standard deviations.

use granhydro_sim::{Simulation, reference};

#[test]
fn impulse_and_power_balance_in_the_steady_state() {
    let spec = reference::study_bed(2.0, 10.0, 1);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let b = r.summary.bed.expect("a bed");
    let d = r.summary.dissipation;
    println!(
        "P = {:.4}, dissipation grain {:.4} + side {:.4} + floor {:.4} = {:.4}; impulse {:.4} vs N m g = {}",
        b.power_input, d.grain, d.side_wall, d.floor, d.total, b.impulse_rate, b.weight
    );
    println!(
        "q0* = {:.4}, ⟨v_i⟩ = {:.4}, N m g ⟨v_i⟩ = {:.4}, TC {:?}",
        b.heat_input,
        b.impact_velocity.unwrap_or(f64::NAN),
        b.power_from_weight.unwrap_or(f64::NAN),
        r.summary.tc
    );
    assert_eq!(b.weight, 60.0);
    assert!(
        b.impulse_balance_error.abs() < 5e-3,
        "impulse {:+e}",
        b.impulse_balance_error
    );
    let energy = b.energy_balance_error.expect("power flows");
    assert!(energy.abs() < 5e-3, "energy {energy:+e}");
    let exact_energy = b.energy_residual.expect("power flows");
    assert!(
        exact_energy.abs() < 1e-9,
        "energy residual {exact_energy:e}"
    );
    assert!(
        b.momentum_residual.abs() < 1e-9,
        "momentum residual {:e}",
        b.momentum_residual
    );
    // every dissipation channel is active and the split adds up
    assert!(d.grain > 0.0 && d.side_wall > 0.0 && d.floor > 0.0 && d.lid == 0.0);
    assert!((d.grain + d.side_wall + d.floor + d.lid - d.total).abs() < 1e-12 * d.total);
    // net heat into the grains is the floor's work less its own dissipation
    assert!((b.power_to_grains - (b.power_input - d.floor)).abs() < 1e-9 * b.power_input);
    // in a steady state the momentum balance makes P = N m g ⟨v_i⟩ (impulse-weighted ⟨v_i⟩)
    let from_weight = b.power_from_weight.expect("impacts");
    assert!((from_weight / b.power_input - 1.0).abs() < 5e-3);
}

#[test]
fn profiles_are_finite_and_hold_every_grain() {
    let spec = reference::study_bed(1.0, 4.0, 2);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let p = r.profiles.clone().expect("bed profiles");
    // ∫ n A dz = N
    let total: f64 = p.n.iter().sum::<f64>() * p.area * p.bin_width;
    assert!((total - 60.0).abs() < 1e-9, "grains in the profile {total}");
    assert_eq!(p.area, std::f64::consts::PI * (9.0f64 / 1.84).powi(2) / 4.0);
    for k in 0..p.z.len() {
        assert!(p.n[k].is_finite() && p.n[k] >= 0.0);
        if let (Some(tz), Some(tx), Some(t)) = (p.t_z[k], p.t_x[k], p.t[k]) {
            assert!(tz >= 0.0 && tx >= 0.0 && (t - (tz + 2.0 * tx) / 3.0).abs() < 1e-12);
        }
    }
    // the lowest bins are hot and vertically anisotropic (energy enters through v_z)
    let hottest = p
        .t_z
        .iter()
        .zip(&p.t_x)
        .filter_map(|(z, x)| z.zip(*x))
        .take(4)
        .any(|(z, x)| z > x);
    assert!(hottest, "T_z > T_x near the floor");
    let h = r.histograms.clone().expect("histograms");
    let grain_samples: u64 = h.slices.iter().map(|s| s.samples).sum();
    assert_eq!(grain_samples, 60 * r.summary.samples);
}
