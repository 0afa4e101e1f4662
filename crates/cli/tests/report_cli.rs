//! `granhydro report` end to end on a reduced pipeline: a short simulation of the study's N60
//! Γ15 bed (`simulate`), the report on it (height rule, joint fits with ε free and fixed,
//! predictions, figures, the NMR chain), and `granhydro fit` on the study file the report wrote.

mod common;
use common::{granhydro, granhydro_json};
use std::path::{Path, PathBuf};

fn tmp_dir(tag: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("granhydro-report-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sim")).unwrap();
    dir
}

/// The report's N60 Γ15 simulation file, shortened to 2 s of warm-up and 20 s averaged.
fn short_spec(dir: &Path) {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/report/sim/n60g15.toml"
    );
    let text = std::fs::read_to_string(file).unwrap();
    let text: String = text
        .lines()
        .map(|l| match l.split(' ').next() {
            Some("warmup_s") => "warmup_s = 2.0".to_owned(),
            Some("duration_s") => "duration_s = 20.0".to_owned(),
            Some("blocks") => "blocks = 10".to_owned(),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("sim/n60g15.toml"), text).unwrap();
}

const REPORT: &str = "closures = [\"garzo-dufty\", \"elastic-enskog\"]\n\
    [[group]]\nname = \"one\"\nbeds = [\"n60g15\"]\n[nmr]\nbeds = [\"n60g15\"]\n";

#[test]
fn a_short_simulation_goes_through_the_whole_report() {
    let dir = tmp_dir("pipeline");
    short_spec(&dir);
    let data = dir.join("data/n60g15");
    let sim = dir.join("sim/n60g15.toml");
    let summary = granhydro_json(&[
        "simulate",
        sim.to_str().unwrap(),
        "--output",
        data.to_str().unwrap(),
        "--format",
        "json",
    ]);
    std::fs::write(dir.join("report.toml"), REPORT).unwrap();
    let (code, _, err) = granhydro(&["report", dir.join("report.toml").to_str().unwrap()]);
    assert_eq!(code, 0, "report failed: {err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let g = &report["groups"][0];
    // the measured heat input is the simulation's, unchanged
    assert_eq!(g["beds"][0]["heat_input"], summary["heat_input"]);
    let residuals = g["residuals"][0].as_u64().unwrap();
    for (key, parameters) in [("fits_free", 3), ("fits_fixed", 2)] {
        for f in g[key].as_array().unwrap() {
            let chi2 = f["chi2"].as_f64().unwrap_or_else(|| panic!("{key}: {f}"));
            assert!(chi2.is_finite() && chi2 > 0.0);
            assert_eq!(f["dof"].as_u64().unwrap(), residuals - parameters, "{key}");
            // the per-bed split adds up to the joint χ² (one bed: it is the joint χ²)
            let split: f64 = f["bed_chi2"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_f64().unwrap())
                .sum();
            assert!(
                (split - chi2).abs() < 1e-8 * chi2,
                "{key}: {split} against {chi2}"
            );
            let e = f["parameters"][0]["value"].as_f64().unwrap();
            if key == "fits_fixed" {
                assert_eq!(e, 0.87, "ε fixed at the simulation's");
            } else {
                assert!(e > 0.5 && e < 1.0, "fitted ε = {e}");
            }
        }
    }
    // the best floor of a prediction is no worse than z0 = 1/2
    for p in g["predictions"].as_array().unwrap() {
        let bed = &p["beds"][0];
        let (at_half, best) = (
            bed["chi2"].as_f64().unwrap(),
            bed["best_chi2"].as_f64().unwrap(),
        );
        assert!(best.is_finite() && best <= at_half * (1.0 + 1e-9), "{p}");
    }
    // the fitted heights keep the rule: above the floor's reach A* + 1/2 (A* = Γ/ω*²)
    let omega = 2.0 * std::f64::consts::PI * 50.0 * (1.84e-3 / 9.80665f64).sqrt();
    let reach = 15.0 / (omega * omega) + 0.5;
    let fitted = std::fs::read_to_string(dir.join("fits/one/n60g15.csv")).unwrap();
    let heights: Vec<f64> = fitted
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        heights.len() >= 3 && heights.iter().all(|z| z - 0.135 >= reach - 1e-9),
        "{heights:?}"
    );
    // `granhydro fit` on the written study file gives the report's χ²
    let fit = granhydro_json(&[
        "fit",
        dir.join("fits/one/study.toml").to_str().unwrap(),
        "--format",
        "json",
    ]);
    let chi2 = g["fits_free"][0]["chi2"].as_f64().unwrap();
    assert!((fit["chi2"].as_f64().unwrap() - chi2).abs() < 1e-9 * chi2);
    // the predictive mode solves the bed from the simulation's summary, nothing fitted
    let solved = granhydro_json(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.87",
        "--from-simulation",
        data.join("summary.json").to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(solved["heat_input"], summary["heat_input"]);
    let area_density = solved["area_density"].as_f64().unwrap();
    assert!((area_density - 60.0 / summary["bed"]["area"].as_f64().unwrap()).abs() < 1e-12);
    let (code, _, err) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.87",
        "--from-simulation",
        data.join("profile.csv").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not the summary.json"), "{err}");
    let md = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for section in [
        "## The beds",
        "joint fits",
        "impact velocity",
        "virtual NMR",
        "## Findings",
    ] {
        assert!(md.contains(section), "REPORT.md lacks {section}");
    }
    for figure in [
        "fit-one.svg",
        "nmr.svg",
        "alpha.svg",
        "knudsen.svg",
        "predicted-n60g15-temperature.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join("figures").join(figure)).unwrap();
        assert!(svg.starts_with("<svg") && md.contains(figure), "{figure}");
    }
    assert!(
        !md.contains("NaN") && !md.contains("inf "),
        "non-finite numbers in REPORT.md"
    );
}

#[test]
fn a_group_of_beds_with_different_restitutions_is_refused() {
    let dir = tmp_dir("mixed");
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/report");
    std::fs::write(
        dir.join("report.toml"),
        format!(
            "simulations = \"{src}/sim\"\ndata = \"{src}/data\"\n\
             [[group]]\nname = \"mixed\"\nbeds = [\"n60g15\", \"n60g15e95\"]\n"
        ),
    )
    .unwrap();
    let (code, _, err) = granhydro(&["report", dir.join("report.toml").to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same true ε"), "{err}");
}

/// A report file on the committed simulation outputs of one bed (the dilute N = 20 bed, the
/// quickest to fit), with `extra` lines at the top and groups `groups`.
fn committed_report(dir: &Path, extra: &str, group: &str) -> PathBuf {
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/report");
    let path = dir.join("report.toml");
    std::fs::write(
        &path,
        format!(
            "simulations = \"{src}/sim\"\ndata = \"{src}/data\"\nclosures = [\"garzo-dufty\"]\n\
             {extra}[[group]]\nname = \"{group}\"\nbeds = [\"n20g15\"]\n"
        ),
    )
    .unwrap();
    path
}

/// Issue 31, item 2: a group name that is no plain file name would put the study files
/// outside `--output`: refused (exit 2) before anything is written.
#[test]
fn report_group_names_must_be_plain_file_names() {
    let dir = tmp_dir("names");
    for name in ["../../../escape", "/tmp/abs", "", ".."] {
        let spec = committed_report(&dir, "", name);
        let (code, _, err) = granhydro(&["report", spec.to_str().unwrap()]);
        assert_eq!(code, 2, "{name:?}: {err}");
        assert!(err.contains("plain file name"), "{name:?}: {err}");
        assert!(!dir.join("fits").exists(), "{name:?}: fits/ was written");
        assert!(!dir.join("REPORT.md").exists());
    }
}

/// Issue 31, item 3: the notes file is an input, so a report whose REPORT.md would overwrite
/// it is refused; and every output is checked before any is written (a read-only REPORT.md
/// leaves no fits/ or figures/ behind).
#[test]
fn report_checks_every_output_before_writing_and_never_overwrites_an_input() {
    let dir = tmp_dir("inputs");
    std::fs::write(dir.join("REPORT.md"), "# notes by hand\n").unwrap();
    let spec = committed_report(&dir, "notes = \"REPORT.md\"\n", "g");
    let (code, _, err) = granhydro(&["report", spec.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is an input of this command"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("REPORT.md")).unwrap(),
        "# notes by hand\n"
    );
    assert!(!dir.join("report.json").exists() && !dir.join("figures/fit-g.svg").exists());

    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let dir = tmp_dir("readonly");
        let spec = committed_report(&dir, "", "g");
        let md = dir.join("REPORT.md");
        std::fs::write(&md, "old\n").unwrap();
        std::fs::set_permissions(&md, std::fs::Permissions::from_mode(0o444)).unwrap();
        let (code, _, err) = granhydro(&["report", spec.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert_eq!(std::fs::read_to_string(&md).unwrap(), "old\n");
        assert!(
            !dir.join("report.json").exists(),
            "report.json was written: {err}"
        );
        assert!(
            !dir.join("fits/g/study.toml").exists(),
            "fits/ was written: {err}"
        );
        let figures = std::fs::read_dir(dir.join("figures")).map_or(0, |d| d.count());
        assert_eq!(figures, 0, "figures were written: {err}");
    }
}
