//! A theory comparison a physicist can trust: on the example study (synthetic data from
//! Garzó–Dufty at ε = 0.87 on the study's four dense beds), the two dilute theories are flagged
//! with their reasons, Garzó–Dufty has no warning and a p-value that does not reject it.

use granhydro_fit::study::{REJECTING_P_VALUE, Study, fit_study};
use std::path::Path;

fn study() -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/study/study.toml");
    Study::load(&path).unwrap()
}

#[test]
fn garzo_dufty_fits_its_own_data_without_warnings() {
    let s = study();
    let fit = fit_study(&s, None, None).unwrap();
    let p = fit.result.p_value.expect("a weighted fit has a p-value");
    println!("garzo-dufty: p = {p:.3}, warnings {:?}", fit.warnings);
    assert!(fit.warnings.is_empty(), "{:?}", fit.warnings);
    assert!(p > REJECTING_P_VALUE, "p = {p}");
}

#[test]
fn dilute_theories_on_dense_beds_are_flagged_with_their_reasons() {
    let s = study();
    for name in ["sela-goldhirsch", "brey-dufty-kim-santos"] {
        let fit = fit_study(&s, Some(name), None).unwrap();
        println!("{name}: {:?}", fit.warnings);
        let all = fit.warnings.join("\n");
        assert!(all.contains("above its range φ ≤ 0.1"), "{name}: {all}");
        assert!(all.contains("rejects the model"), "{name}: {all}");
        assert!(fit.result.p_value.unwrap() < REJECTING_P_VALUE);
    }
}
