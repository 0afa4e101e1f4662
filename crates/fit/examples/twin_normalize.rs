//! Measures the normalization twin experiments of `tests/normalize.rs` for any closure, mass
//! coverage and normalization, and prints the mean pull of ε and the 2σ coverage of every
//! parameter (ε, then q0*, z0 and the density scale per bed).
//!
//! `cargo run --release -p granhydro-fit --example twin_normalize -- CLOSURE FRACTION MODE`
//! with FRACTION the part of the bed's mass the heights cover (0.999: the whole bed; 0.667: the
//! lower two thirds) and MODE `fitted` (normalize = true), `trapezoid` (the old rescaling) or
//! `exact` (densities in the model's units).

#[path = "../tests/common/twin.rs"]
mod twin;

use twin::{Normalization, campaign, report};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: twin_normalize CLOSURE FRACTION fitted|trapezoid|exact";
    let (Some(name), Some(fraction), Some(mode)) = (args.get(1), args.get(2), args.get(3)) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let Ok(fraction) = fraction.parse::<f64>() else {
        eprintln!("{usage}: FRACTION must be a number in (0, 1)");
        std::process::exit(2);
    };
    let how = match mode.as_str() {
        "fitted" => Normalization::Fitted,
        "trapezoid" => Normalization::Trapezoid,
        "exact" => Normalization::Exact,
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    let r = campaign(name, fraction, how);
    report(&format!("{name}, mass fraction {fraction}, {mode}"), &r);
    let cov: Vec<String> = r.1.iter().map(|c| format!("{:.0}", 100.0 * c)).collect();
    println!("2σ coverage per parameter [%]: {}", cov.join(" "));
}
