//! The comparison as a library gives the committed report of `examples/report/` byte for byte
//! (`.ci/check-figures` proves on every CI run that the committed files are what `granhydro
//! report` writes), and what it computes is there as typed values too.

use granhydro_compare::{ReportSpec, compare};
use std::path::{Path, PathBuf};

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/report")
}

#[test]
fn the_library_report_is_the_committed_report() {
    let root = example();
    let spec = ReportSpec::load(&root.join("report.toml")).unwrap();
    let mut lines = Vec::new();
    let report = compare(&spec, &mut |l| lines.push(l.to_owned())).unwrap();
    // one line per group and one for its thermal twin
    assert_eq!(lines.len(), 2 * spec.groups.len(), "{lines:?}");
    let outputs = report.outputs().unwrap();
    let mut figures = 0;
    for (path, bytes) in &outputs {
        let committed = std::fs::read(root.join(path)).unwrap();
        assert!(
            committed == *bytes,
            "{} differs from the committed file",
            path.display()
        );
        figures += usize::from(path.starts_with("figures"));
    }
    let on_disk = std::fs::read_dir(root.join("figures")).unwrap().count();
    assert_eq!(
        figures, on_disk,
        "every committed figure is made, and no other"
    );
    // the typed report serializes to report.json
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("report.json")).unwrap()).unwrap();
    assert_eq!(serde_json::to_value(&report).unwrap(), json);
    // the study group: its beds' fitted heights obey the rule
    let study = &report.groups[0];
    for (b, fitted) in study.beds.iter().zip(&study.fitted) {
        assert!(fitted.len() >= 3);
        for &i in fitted {
            let bin = &b.bins[i];
            assert!(bin.z - 0.5 * b.bin_width >= b.floor_reach());
            assert!(bin.knudsen.is_some_and(|k| k <= report.knudsen_max));
        }
    }
}

#[test]
fn a_missing_bed_names_its_file() {
    let root = example();
    let text = "[[group]]\nname = \"g\"\nbeds = [\"no-such-bed\"]\n";
    let spec = ReportSpec::from_toml(text, &root.join("report.toml")).unwrap();
    let e = compare(&spec, &mut |_| {}).err().unwrap();
    assert!(e.to_string().contains("no-such-bed"), "{e}");
    assert!(matches!(e, granhydro_compare::CompareError::Input(_)));
}

/// The thermal view of a bed swaps T_z and its errors for the thermal ones and keeps the rest;
/// the committed report has a thermal twin of every group, with its own study files.
#[test]
fn the_thermal_view_replaces_the_vertical_temperature_only() {
    let root = example();
    let bed = granhydro_compare::SimBed::read(
        "n60g15",
        &root.join("sim/n60g15.toml"),
        &root.join("data/n60g15"),
    )
    .unwrap();
    use granhydro_compare::Observable;
    let all = bed.observed(Observable::AllPhase).unwrap();
    let th = bed.observed(Observable::Thermal).unwrap();
    assert_eq!(all.bins, bed.bins);
    let mut lower = 0;
    for (a, t) in bed.bins.iter().zip(&th.bins) {
        let x = a.thermal.unwrap();
        assert_eq!((t.t_z, t.t_z_err, t.t_err), (x.t_z, x.t_z_err, x.t_err));
        assert_eq!(
            (t.z, t.n, t.t_x, t.n_err, t.t_x_err),
            (a.z, a.n, a.t_x, a.n_err, a.t_x_err)
        );
        // the variance about the phase means is at most the mean square
        assert!(
            t.t_z <= a.t_z * (1.0 + 1e-12),
            "{} > {} at {}",
            t.t_z,
            a.t_z,
            a.z
        );
        lower += usize::from(t.t_z < 0.9 * a.t_z);
    }
    // the compression wave: the thermal T_z is more than 10 % lower somewhere near the floor
    assert!(lower >= 3, "{lower}");
    let text = std::fs::read_to_string(root.join("fits/study/thermal/study.toml")).unwrap();
    assert!(text.contains("on the thermal temperature"), "{text}");
}
