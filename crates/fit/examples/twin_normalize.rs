//! Measures the normalization twin experiments of `tests/normalize.rs` for any closure, mass
//! coverage and normalization, and prints the mean pull of ε and the 2σ coverage of every
//! parameter (ε, then q0*, z0 and the density scale per bed).
//!
//! `cargo run --release -p granhydro-fit --example twin_normalize -- CLOSURE FRACTION MODE`
//! with FRACTION the part of the bed's mass the heights cover (0.999: the whole bed; 0.667: the
//! lower two thirds) and MODE `fitted` (normalize = true), `trapezoid` (the old rescaling) or
//! `exact` (densities in the model's units); a fourth argument `profile` has the fits find
//! 2σ profile-likelihood intervals and measures with those as well as with standard errors;
//! `ratio` measures the same intervals' coverage by the likelihood ratio at the truth (one
//! constrained fit per parameter instead of a search; see `Uncertainty::LikelihoodRatio`).

#[path = "../tests/common/twin.rs"]
mod twin;

use twin::{Normalization, Uncertainty, pulls, report, summarize};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: twin_normalize CLOSURE FRACTION fitted|trapezoid|exact [profile|ratio]";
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
    let by = match args.get(4).map(String::as_str) {
        None => Uncertainty::Standard,
        Some("profile") => Uncertainty::ProfileIntervals,
        Some("ratio") => Uncertainty::LikelihoodRatio,
        Some(_) => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    let draws = pulls(name, fraction, how, by, twin::DRAWS);
    let standard: Vec<Vec<f64>> = draws.iter().map(|d| d.standard.clone()).collect();
    print_pulls(
        &format!("{name}, mass fraction {fraction}, {mode}, standard errors"),
        &standard,
    );
    if by != Uncertainty::Standard {
        let profiled: Vec<Vec<f64>> = draws.iter().filter_map(|d| d.profile.clone()).collect();
        print_pulls(
            &format!("{name}, mass fraction {fraction}, {mode}, profile likelihood ({by:?})"),
            &profiled,
        );
    }
}

/// The summary, the coverage per parameter and the mean and spread of each parameter's pulls.
fn print_pulls(label: &str, all: &[Vec<f64>]) {
    let r = summarize(all);
    report(label, &r);
    let cov: Vec<String> = r.1.iter().map(|c| format!("{:.0}", 100.0 * c)).collect();
    println!("2σ coverage per parameter [%]: {}", cov.join(" "));
    let n = all.len() as f64;
    let stats: Vec<String> = (0..all[0].len())
        .map(|k| {
            let mean = all.iter().map(|p| p[k]).sum::<f64>() / n;
            let var = all.iter().map(|p| (p[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
            format!("{mean:+.2}/{:.2}", var.sqrt())
        })
        .collect();
    println!("pull mean/spread per parameter: {}", stats.join(" "));
}
