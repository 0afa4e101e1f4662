//! NMR tables (q-space data) and the generic numeric table: parsing never panics, an accepted
//! table holds only finite numbers, and reducing an accepted slice gives finite results or a
//! typed error.
#![no_main]

use granhydro_experiment::nmr::{displacement_grid, parse_qspace, propagator, reduce_slice};
use granhydro_experiment::table::Table;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(t) = Table::parse(text, "fuzz.csv", &["x", "p"], &["p_err"]) {
        for r in 0..t.rows() {
            assert!(t.get(r, "x").is_finite() && t.get(r, "p").is_finite());
        }
    }
    let Ok(slices) = parse_qspace(text, "fuzz.csv") else {
        return;
    };
    for s in slices.iter().take(4) {
        assert!(s.v.is_finite());
        assert!(s.q.iter().chain(&s.re).chain(&s.im).all(|x| x.is_finite()));
        if let Ok(r) = reduce_slice(s, None, 2, Some(1.0), Some(1.84)) {
            assert!(r.density.is_finite() && r.du_rms_mm.is_finite(), "{r:?}");
            assert!(
                r.density_err.is_finite() && r.du_rms_err_mm.is_finite(),
                "{r:?}"
            );
        }
        // a slice whose q values do not span a range has no grid (an error, not NaN)
        if let Ok(du) = displacement_grid(s, 9) {
            assert!(du.iter().all(|u| u.is_finite()), "{du:?}");
            let p = propagator(s, &du);
            assert_eq!(p.len(), du.len());
        }
    }
});
