//! The figures of `solve`, `compare` and `fit`: what they mark, their size, their ranges.
#![cfg(feature = "plot")]

mod common;
use common::{
    assert_finite_svg, granhydro, granhydro_json, svg_attr, svg_group_body, svg_groups, temp_path,
};

fn example(path: &str) -> String {
    format!("{}/../../examples/{path}", env!("CARGO_MANIFEST_DIR"))
}

/// The model groups of the closure `name`.
fn model_groups<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    svg_groups(svg, "model")
        .into_iter()
        .filter(|g| svg_attr(g, "data-closure") == Some(name))
        .collect()
}

#[test]
fn compare_marks_a_closure_outside_its_validity_in_the_table_the_json_and_the_plot() {
    let svg = temp_path("compare-validity.svg");
    let closures = "garzo-dufty,brey-dufty-kim-santos";
    let base = ["compare", "--example", "n60g15", "--closures", closures];
    let mut args = base.to_vec();
    args.extend(["--format", "json", "--plot", svg.to_str().unwrap()]);
    let v = granhydro_json(&args);
    let items = v.as_array().unwrap();
    assert_eq!(items[0]["validity"]["within"], true, "{}", items[0]);
    assert_eq!(items[1]["validity"]["within"], false, "{}", items[1]);
    assert_eq!(items[1]["validity"]["max_solid_fraction"], 0.1);
    assert!(items[1]["max_solid_fraction"].as_f64().unwrap() > 0.1);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_finite_svg(&text);
    // n* and T*: one group per panel, the dilute theory dashed and classed, Garzó–Dufty solid
    let (gd, bdks) = (
        model_groups(&text, "garzo-dufty"),
        model_groups(&text, "brey-dufty-kim-santos"),
    );
    assert_eq!((gd.len(), bdks.len()), (2, 2), "{gd:?} {bdks:?}");
    for g in &bdks {
        assert!(
            svg_attr(g, "class").unwrap().contains("outside-validity"),
            "{g}"
        );
        assert!(svg_attr(g, "stroke-dasharray").is_some(), "{g}");
    }
    for g in &gd {
        assert!(
            !g.contains("outside-validity") && !g.contains("stroke-dasharray"),
            "{g}"
        );
    }
    assert!(text.contains(">brey-dufty-kim-santos (!)</text>"));
    assert!(text.contains("outside the closure's range of validity"));
    assert!(text.contains("brey-dufty-kim-santos is used at φ = "));
    let (code, out, err) = granhydro(&base);
    assert_eq!(code, 0, "{err}");
    let row = out
        .lines()
        .find(|l| l.starts_with("brey-dufty-kim-santos"))
        .unwrap();
    assert!(row.contains("(!)") && row.contains("(≤0.1)"), "{row}");
}

#[test]
fn a_flagged_fit_is_dashed_and_the_data_have_error_bars() {
    let svg = temp_path("fit-flagged.svg");
    let v = granhydro_json(&[
        "fit",
        &example("study/study.toml"),
        "--closures",
        "garzo-dufty,brey-dufty-kim-santos",
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let items = v.as_array().unwrap();
    let flagged = |i: usize| !items[i]["warnings"].as_array().unwrap().is_empty();
    assert!(!flagged(0) && flagged(1), "{v}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_finite_svg(&text);
    // 4 data sets × (n*, T*) × (values, residuals)
    let (gd, bdks) = (
        model_groups(&text, "garzo-dufty"),
        model_groups(&text, "brey-dufty-kim-santos"),
    );
    assert_eq!((gd.len(), bdks.len()), (16, 16));
    assert!(
        bdks.iter()
            .all(|g| g.contains("flagged") && g.contains("stroke-dasharray"))
    );
    assert!(
        gd.iter()
            .all(|g| !g.contains("flagged") && !g.contains("stroke-dasharray"))
    );
    assert!(text.contains(">brey-dufty-kim-santos (flagged)</text>"));
    // every data panel: a marker and a capped error bar per point (33 points per data set)
    let data = svg_groups(&text, "data");
    assert_eq!(data.len(), 8);
    let body = svg_group_body(&text, data[0]);
    assert_eq!(body.matches("<circle").count(), 33);
    assert_eq!(body.matches("<polyline").count(), 3 * 33);
}

#[test]
fn plot_size_sets_the_figure_and_bad_sizes_are_input_errors() {
    let svg = temp_path("sized.svg");
    let base = [
        "solve",
        "--example",
        "n60g15",
        "--plot",
        svg.to_str().unwrap(),
    ];
    let mut args = base.to_vec();
    args.extend(["--plot-size", "1600x900"]);
    let (code, _, err) = granhydro(&args);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("width=\"1600\" height=\"900\""));
    for bad in ["1600", "0x900", "16.5x900", "axb", "99999x900"] {
        let mut args = base.to_vec();
        args.extend(["--plot-size", bad]);
        let (code, _, err) = granhydro(&args);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("WxH") && err.contains("320") && err.contains("8000"),
            "{err}"
        );
    }
    // a size the figure does not fit in says what it needs
    let fit = example("study/study.toml");
    let args = [
        "fit",
        &fit,
        "--plot",
        svg.to_str().unwrap(),
        "--plot-size",
        "600x400",
    ];
    let (code, _, err) = granhydro(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("too small") && err.contains("at least"),
        "{err}"
    );
    // without --plot it is refused
    let (code, _, err) = granhydro(&["solve", "--example", "n60g15", "--plot-size", "800x600"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn the_default_height_range_shows_the_temperature_inversion() {
    let csv = temp_path("n80g15.csv");
    let v = granhydro_json(&[
        "solve",
        &example("n80g15.toml"),
        "--points",
        "50",
        "--output",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let z_min = v["temperature_min_height"].as_f64().unwrap();
    let top = {
        let text = std::fs::read_to_string(&csv).unwrap();
        let last = text.lines().last().unwrap().to_owned();
        last.split(',')
            .next()
            .unwrap()
            .trim()
            .parse::<f64>()
            .unwrap()
    };
    assert!(top >= 1.5 * z_min - 1e-9, "top {top}, minimum at {z_min}");
}
