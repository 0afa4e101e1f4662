//! The sweep library: sweep files and their errors, grids and Latin hypercubes, rows, shards.

use granhydro_sweep::{
    Axis, Cell, Format, Region, Sampling, Shard, Sweep, SweepError, Value, merge, split_csv,
};
use std::path::PathBuf;

const BED: &str = "closure = { type = \"garzo-dufty\", restitution = 0.87 }\n\
                   area_density = 3.42\nheat_input = 3.4\n";

/// A directory with the base scene `bed.toml`.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("granhydro-sweep-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("bed.toml"), BED).unwrap();
    d
}

/// A sweep of `text` in a directory of its own (tests run in parallel).
fn sweep(text: &str) -> Result<Sweep, SweepError> {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    Sweep::from_toml(text, &dir(&format!("t{n}")).join("sweep.toml"))
}

fn error(axes: &str) -> String {
    sweep(&format!("base = \"bed.toml\"\n[axes]\n{axes}\n"))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_axes_are_errors_naming_the_field_and_what_is_valid() {
    let cases = [
        (
            "density = [1.0]",
            "unknown axis `density`",
            "valid axes are restitution",
        ),
        (
            "heat_input = []",
            "`axes.heat_input` is an empty list",
            "at least one value",
        ),
        (
            "heat_input = { linear = [2.0, 2.0], points = 3 }",
            "empty range",
            "low < high",
        ),
        (
            "heat_input = { log = [0.0, 2.0], points = 3 }",
            "non-positive end",
            "0 < low < high",
        ),
        (
            "heat_input = { log = [1.0, 2.0], points = 0 }",
            "`axes.heat_input.points` = 0",
            "≥ 2",
        ),
        (
            "heat_input = { log = [1.0, 2.0] }",
            "`axes.heat_input.points` is missing",
            "points = N",
        ),
        (
            "heat_input = { log = [1.0], points = 3 }",
            "not two finite numbers",
            "[low, high]",
        ),
        (
            "heat_input = { lin = [1.0, 2.0], points = 3 }",
            "`axes.heat_input.lin`",
            "`linear` or `log`",
        ),
        ("heat_input = 3.0", "is a float", "give a list"),
        (
            "restitution = [0.8, 1.5]",
            "`axes.restitution` has 1.5",
            "restitution",
        ),
        ("heat_input = [-1.0]", "`axes.heat_input` has -1", "> 0"),
        (
            "tolerance = [1.0]",
            "`axes.tolerance` has 1",
            "between 1e-14 and 1e-2",
        ),
        (
            "pair_correlation = [\"hard\"]",
            "unknown pair correlation `hard`",
            "carnahan-starling",
        ),
        (
            "pair_correlation = [1.0]",
            "not a name",
            "pair-correlation names",
        ),
        (
            "layers = [1.0]\narea_density = [2.0]",
            "`area_density` and `layers`",
            "only one",
        ),
        (
            "heat_input = [1.0]\ntemperature = [2.0]",
            "`heat_input` and `temperature`",
            "the drive",
        ),
    ];
    for (axes, what, valid) in cases {
        let e = error(axes);
        assert!(e.contains(what) && e.contains(valid), "{axes}: {e}");
    }
}

#[test]
fn bad_files_closures_and_samples_are_errors() {
    let e = sweep("base = \"missing.toml\"\n").unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::Read {
                what: "base scene",
                ..
            }
        ),
        "{e}"
    );
    let e = sweep("base = \"bed.toml\"\nclosures = [\"garzo\"]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`closures` has `garzo`") && e.contains("garzo-dufty"),
        "{e}"
    );
    let e = sweep("base = \"bed.toml\"\nclosures = []\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`closures` is empty"), "{e}");
    let e = sweep("base = \"bed.toml\"\nbogus = 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bogus"), "{e}");
    let e = sweep("base = \"bed.toml\"\nsample = { latin_hypercube = 0, seed = 1 }\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`sample.latin_hypercube` = 0") && e.contains("≥ 1"),
        "{e}"
    );
    // issue 31, item 9: a sample too large to hold is refused before a point is drawn
    let e = sweep("base = \"bed.toml\"\nsample = { latin_hypercube = 1000000000000, seed = 1 }\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 1000000"), "{e}");
    let d = dir("badbase");
    std::fs::write(d.join("broken.toml"), "area_density = 3.0\n").unwrap();
    let e = Sweep::from_toml("base = \"broken.toml\"\n", &d.join("s.toml")).unwrap_err();
    assert!(matches!(e, SweepError::Base { .. }), "{e}");
}

#[test]
fn a_grid_varies_the_last_axis_fastest_and_the_closures_innermost() {
    let s = sweep(
        "base = \"bed.toml\"\nclosures = [\"garzo-dufty\", \"lun\"]\n[axes]\n\
         heat_input = { log = [1.0, 100.0], points = 3 }\nrestitution = [0.8, 0.9]\n",
    )
    .unwrap();
    assert_eq!(s.len(), 12);
    // axes in the canonical order: restitution before heat_input, whatever the file's order
    assert_eq!(s.axes[0].axis, Axis::Restitution);
    let (values, closure) = s.bed(3);
    assert_eq!(closure, 1);
    assert_eq!(values, vec![Value::Number(0.8), Value::Number(10.0)]);
    assert_eq!(s.bed(11).0, vec![Value::Number(0.9), Value::Number(100.0)]);
}

#[test]
fn a_latin_hypercube_uses_every_stratum_once_and_follows_its_seed() {
    let text = |seed: u64| {
        format!(
            "base = \"bed.toml\"\nsample = {{ latin_hypercube = 10, seed = {seed} }}\n[axes]\n\
             heat_input = {{ log = [1.0, 100.0] }}\nrestitution = {{ linear = [0.5, 1.0] }}\n"
        )
    };
    let s = sweep(&text(7)).unwrap();
    assert_eq!(s.sampling, Sampling::LatinHypercube { size: 10, seed: 7 });
    assert_eq!(s.len(), 10);
    let number = |v: &Value| match v {
        Value::Number(x) => *x,
        Value::Name(_) => f64::NAN,
    };
    let mut strata_e: Vec<usize> = (0..10)
        .map(|p| ((number(&s.point(p)[0]) - 0.5) / 0.05) as usize)
        .collect();
    let mut strata_q: Vec<usize> = (0..10)
        .map(|p| (number(&s.point(p)[1]).log10() / 0.2) as usize)
        .collect();
    strata_e.sort();
    strata_q.sort();
    assert_eq!(strata_e, (0..10).collect::<Vec<_>>());
    assert_eq!(strata_q, (0..10).collect::<Vec<_>>());
    assert_eq!(sweep(&text(7)).unwrap().point(3), s.point(3));
    assert_ne!(sweep(&text(8)).unwrap().point(3), s.point(3));
}

#[test]
fn rows_carry_the_outcome_the_summary_and_no_non_finite_number() {
    let s = sweep(
        "base = \"bed.toml\"\nclosures = [\"garzo-dufty\", \"sela-goldhirsch\"]\n[axes]\n\
         layers = [3.0, 40.0]\nheat_input = [0.05]\n",
    )
    .unwrap();
    let columns = s.columns();
    for index in 0..s.len() {
        let row = s.run(index);
        assert_eq!(row.cells.len(), columns.len());
        assert!(
            row.cells
                .iter()
                .all(|c| !matches!(c, Cell::Number(x) if !x.is_finite()))
        );
        let line = Format::Csv.render(&s, &row);
        assert!(
            line.starts_with(&Format::Csv.key_prefix(&s, index)),
            "{line}"
        );
        assert!(!line.contains("NaN") && !line.contains("inf"), "{line}");
        let json: serde_json::Value =
            serde_json::from_str(&Format::Jsonl.render(&s, &row)).unwrap();
        assert_eq!(json["bed"], index);
        assert_eq!(json["region"], row.region.name());
    }
    // 40 layers at q0* = 0.05 packs; its summary cells are empty and the message says why
    let packed = s.run(2);
    assert_eq!(packed.region, Region::Packing);
    let json: serde_json::Value = serde_json::from_str(&Format::Jsonl.render(&s, &packed)).unwrap();
    assert_eq!(json["outcome"], "reaches-packing");
    assert!(json["peak_density"].is_null());
    assert!(json["message"].as_str().unwrap().contains("close packing"));
    // the derived columns are the bed's: X = N_ℓ (1 - ε) with N_ℓ = 40
    assert!((json["fluidization_number"].as_f64().unwrap() - 40.0 * 0.13).abs() < 1e-12);
    assert!(
        (json["area_density"].as_f64().unwrap() - 40.0 * 3.6 / std::f64::consts::PI).abs() < 1e-12
    );
    let header = Format::Csv.header(&s);
    assert!(
        header.starts_with("bed,layers,heat_input,closure,outcome,region,"),
        "{header}"
    );
    assert!(header.contains("peak_density [d^-3]") && header.contains("knudsen_floor [1]"));
}

#[test]
fn the_knudsen_numbers_and_density_ratio_of_the_study_bed() {
    let s = sweep("base = \"bed.toml\"\n").unwrap();
    let row = s.run(0);
    let json: serde_json::Value = serde_json::from_str(&Format::Jsonl.render(&s, &row)).unwrap();
    assert_eq!(json["region"], "fluidized-inversion");
    let n0 = json["bottom_density"].as_f64().unwrap();
    let peak = json["peak_density"].as_f64().unwrap();
    assert!((json["bottom_to_peak"].as_f64().unwrap() - n0 / peak).abs() < 1e-15);
    // at the floor p* = n_A*: Kn = λ*(n0) n0 / n_A
    let lambda = granhydro_experiment::mfp::mean_free_path(n0, 0.6).unwrap();
    assert!((json["knudsen_floor"].as_f64().unwrap() - lambda * n0 / 3.42).abs() < 1e-12);
    assert!(json["knudsen_peak"].as_f64().unwrap() > 0.0);
}

#[test]
fn shards_are_disjoint_and_cover_the_sweep() {
    for bad in ["0/4", "5/4", "1/0", "x", "1/2/3", "-1/4"] {
        let e = bad.parse::<Shard>().unwrap_err().to_string();
        assert!(e.contains(bad) && e.contains("1 ≤ I ≤ N"), "{e}");
    }
    let total = 10;
    let mut all: Vec<usize> = (1..=4)
        .flat_map(|i| {
            let s: Shard = format!("{i}/4").parse().unwrap();
            (0..s.len(total)).map(move |k| s.bed(k))
        })
        .collect();
    all.sort();
    assert_eq!(all, (0..total).collect::<Vec<_>>());
    assert!(Shard::new(4, 4).unwrap().is_empty(3));
}

#[test]
fn merge_refuses_a_missing_or_foreign_part() {
    let d = dir("merge");
    let path = d.join("sweep.toml");
    let s = Sweep::from_toml(
        "base = \"bed.toml\"\n[axes]\nheat_input = { log = [1.0, 4.0], points = 3 }\n",
        &path,
    )
    .unwrap();
    let part = |i: usize, n: usize| {
        let shard = Shard::new(i, n).unwrap();
        let mut text = Format::Csv.header(&s);
        for k in 0..shard.len(s.len()) {
            text += &Format::Csv.render(&s, &s.run(shard.bed(k)));
        }
        let p = d.join(format!("part{i}of{n}.csv"));
        std::fs::write(&p, text).unwrap();
        p
    };
    let (a, b) = (part(1, 2), part(2, 2));
    let mut out = Vec::new();
    assert_eq!(merge(&s, &[b.clone(), a.clone()], &mut out).unwrap(), 3);
    let merged = String::from_utf8(out).unwrap();
    let whole = part(1, 1);
    assert_eq!(merged, std::fs::read_to_string(whole).unwrap());
    let e = merge(&s, std::slice::from_ref(&a), &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not bed 1") || e.contains("no bed"), "{e}");
    let c = part(1, 3);
    let e = merge(&s, &[a, c], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("PARTS") || e.contains("bed"), "{e}");
    assert_eq!(
        split_csv("a,\"b,\"\"c\"\"\",,d"),
        vec!["a", "b,\"c\"", "", "d"]
    );
}

#[test]
fn a_sweep_over_a_scene_in_memory_has_the_rows_of_its_file() {
    let axes = "closures = [\"garzo-dufty\", \"lun\"]\n[axes]\nheat_input = { log = [1.0, 10.0], points = 3 }\n";
    let from_file = sweep(&format!("base = \"bed.toml\"\n{axes}")).unwrap();
    let base = granhydro_integrator::Scene::from_toml(BED).unwrap();
    let in_memory =
        Sweep::from_toml_with_base(axes, std::path::Path::new("in memory"), base).unwrap();
    assert_eq!(in_memory.len(), from_file.len());
    for k in 0..from_file.len() {
        assert_eq!(
            Format::Csv.render(&in_memory, &in_memory.run(k)),
            Format::Csv.render(&from_file, &from_file.run(k))
        );
    }
    let base = granhydro_integrator::Scene::from_toml(BED).unwrap();
    let e = Sweep::from_toml_with_base(
        &format!("base = \"bed.toml\"\n{axes}"),
        std::path::Path::new("in memory"),
        base,
    )
    .unwrap_err();
    assert!(e.to_string().contains("leave `base` out"), "{e}");
    let e = sweep(axes).unwrap_err();
    assert!(e.to_string().contains("`base` is missing"), "{e}");
}

#[test]
fn a_base_scene_with_a_side_wall_sweeps_every_bed_with_it() {
    // the base's energy sinks (docs/physics/sinks.md) apply to every bed of the sweep
    let wall = "\n[[sinks]]\ntype = \"side-wall\"\ndiameter = 4.891\nrestitution = 0.9\n";
    let axes = "[axes]\nheat_input = { log = [2.0, 8.0], points = 3 }\n";
    let base =
        |sinks: &str| granhydro_integrator::Scene::from_toml(&format!("{BED}{sinks}")).unwrap();
    let in_tube =
        Sweep::from_toml_with_base(axes, std::path::Path::new("in memory"), base(wall)).unwrap();
    let open =
        Sweep::from_toml_with_base(axes, std::path::Path::new("in memory"), base("")).unwrap();
    let columns = in_tube.columns();
    let t0 = columns
        .iter()
        .position(|c| c.key(&in_tube) == "bottom_temperature")
        .unwrap();
    for (k, q0) in [2.0, 4.0, 8.0f64].into_iter().enumerate() {
        let (row, plain) = (in_tube.run(k), open.run(k));
        let granhydro_sweep::Cell::Number(t) = row.cells[t0] else {
            panic!("row {k}: no bottom temperature");
        };
        let granhydro_sweep::Cell::Number(t_open) = plain.cells[t0] else {
            panic!("row {k}: no bottom temperature");
        };
        let mut scene = base(wall);
        scene.bed =
            granhydro_integrator::Bed::new(3.42, granhydro_integrator::Drive::HeatInput(q0))
                .unwrap();
        let direct = scene.solve().unwrap().summary.bottom_temperature;
        assert!(
            (t / direct - 1.0).abs() < 1e-12,
            "row {k}: {t} against {direct}"
        );
        // the wall takes heat: the floor of the same bed is colder in the tube
        assert!(t < t_open, "row {k}: {t} in the tube, {t_open} without");
    }
}

/// A base scene in the two-temperature model (docs/physics/two-temperature.md): every row is
/// that model's profile — its summary with the mean T, T_z(0) and T_x(0) in columns of their
/// own, the collocation's work in the counters it has — equal to a direct solve of the bed.
#[test]
fn a_two_temperature_base_sweeps_in_its_model() {
    let d = dir("two");
    std::fs::write(
        d.join("two.toml"),
        format!(
            "{BED}temperature_model = {{ type = \"two-temperature\" }}\n[[sinks]]\n\
             type = \"side-wall\"\ndiameter = 4.891\nrestitution = 0.9\n"
        ),
    )
    .unwrap();
    let s = Sweep::from_toml(
        "base = \"two.toml\"\n[axes]\nheat_input = [3.4, 7.6]\n",
        &d.join("sweep.toml"),
    )
    .unwrap();
    let header = Format::Csv.header(&s);
    assert!(
        header.contains("bottom_vertical_temperature [m g d]")
            && header.contains("bottom_horizontal_temperature [m g d]"),
        "{header}"
    );
    let closure = granhydro_closures::closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let wall = granhydro_integrator::SideWall::new(4.891, 0.9).unwrap();
    let sinks = granhydro_integrator::Sinks::new(vec![Box::new(wall)]);
    for (index, q0) in [(0, 3.4), (1, 7.6)] {
        let row = s.run(index);
        let json: serde_json::Value =
            serde_json::from_str(&Format::Jsonl.render(&s, &row)).unwrap();
        assert_eq!(json["outcome"], "profile", "{json}");
        let direct = granhydro_integrator::solve_two_temperature(
            closure.as_ref(),
            &sinks,
            3.42,
            q0,
            &granhydro_integrator::ProfileOptions::default(),
            &granhydro_integrator::TwoTemperatureOptions::default(),
            None,
        )
        .unwrap();
        let floor = direct.points()[0];
        let get = |k: &str| json[k].as_f64().unwrap_or_else(|| panic!("{k}: {json}"));
        // the rows print 16 significant digits
        let same = |k: &str, v: f64| assert!((get(k) / v - 1.0).abs() < 1e-15, "{k}: {json}");
        same("bottom_vertical_temperature", floor.vertical_temperature);
        same(
            "bottom_horizontal_temperature",
            floor.horizontal_temperature,
        );
        same("bottom_temperature", floor.temperature);
        same("peak_density", direct.summary.peak_density);
        assert!(get("bottom_vertical_temperature") > get("bottom_horizontal_temperature"));
        assert!(
            get("mass_residual") < 1e-7 && get("energy_residual") < 1e-6,
            "{json}"
        );
        assert!(json["rhs_evals"].as_u64().unwrap() > 0 && json["ivp_solves"].is_null());
    }
}
