//! Study files with their data CSV: the input is split at the first NUL byte into the study
//! file and the data file `d.csv` it may name; loading never panics, and an accepted study
//! obeys the rules of measured data (heights strictly increasing, n and T finite and > 0) and
//! gives finite start parameters.
#![no_main]

use granhydro_fit::data::ProfileData;
use granhydro_fit::study::Study;
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("granhydro-fuzz-study-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

fn check_data(d: &ProfileData) {
    assert!(d.z.len() >= 2);
    assert!(d.z.windows(2).all(|w| w[0] < w[1]), "heights {:?}", d.z);
    assert!(d.n.iter().chain(&d.t).all(|v| v.is_finite() && *v > 0.0));
    for e in [&d.n_err, &d.t_err].into_iter().flatten() {
        assert!(e.iter().all(|v| v.is_finite() && *v > 0.0));
    }
}

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let (study, csv) = (&data[..split], data.get(split + 1..).unwrap_or(&[]));
    if let Ok(text) = std::str::from_utf8(csv) {
        if let Ok(d) = ProfileData::parse(text, "d.csv") {
            check_data(&d);
        }
    }
    let dir = dir();
    std::fs::write(dir.join("study.toml"), study).unwrap();
    std::fs::write(dir.join("d.csv"), csv).unwrap();
    let Ok(s) = Study::load(&dir.join("study.toml")) else {
        return;
    };
    assert!(s.tolerance.is_finite() && s.tolerance > 0.0);
    for d in &s.datasets {
        check_data(&d.data);
        assert!(d.floor.is_finite());
    }
    if let Ok(p) = s.parameters() {
        assert!(p.iter().all(|p| p.value.is_finite()), "{p:?}");
    }
});
