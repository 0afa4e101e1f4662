//! Bad input accepted, wrong exit codes and bad messages (issue 13, items 8–11): each case
//! exits 2 with a message that says what is wrong, where, and what is valid.

mod common;

use common::{granhydro, temp_path};

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

/// Runs `granhydro ARGS`, asserts exit code 2 and that stderr holds every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) {
    let (code, out, err) = granhydro(args);
    assert_eq!(code, 2, "granhydro {args:?}: stdout {out}, stderr {err}");
    for n in needles {
        assert!(err.contains(n), "granhydro {args:?}: `{n}` not in: {err}");
    }
}

/// A study of one data set at `data` (a file written next to it), with `extra` lines in the
/// top table and `dataset` lines in the data set's.
fn study(tag: &str, data: &str, top: &str, dataset: &str) -> String {
    let csv = temp_path(&format!("{tag}.csv"));
    std::fs::write(&csv, data).unwrap();
    let toml = temp_path(&format!("{tag}.toml"));
    std::fs::write(
        &toml,
        format!(
            "closure = {{ type = \"garzo-dufty\", restitution = 0.78 }}\nfit = [\"restitution\"]\n\
             {top}\n[[dataset]]\nname = \"A\"\nfile = \"{tag}.csv\"\narea_density = 2.56\n\
             heat_input = 3.8\nfloor = 0.5\n{dataset}\n"
        ),
    )
    .unwrap();
    toml.to_str().unwrap().to_owned()
}

fn good_data() -> String {
    std::fs::read_to_string(format!("{EXAMPLES}/study/n45g15.csv")).unwrap()
}

/// The example data with row `row` (1-based after the header) rewritten by `f`.
fn with_row(row: usize, f: impl Fn(&str) -> String) -> String {
    good_data()
        .lines()
        .enumerate()
        .map(|(i, l)| if i == row { f(l) } else { l.to_owned() })
        .collect::<Vec<_>>()
        .join("\n")
}

fn cell(line: &str, k: usize, v: &str) -> String {
    let mut c: Vec<&str> = line.split(',').collect();
    c[k] = v;
    c.join(",")
}

#[test]
fn item8_bad_data_files_exit_2_with_file_line_and_column() {
    let bom = format!("\u{feff}{}", good_data());
    let s = study("bom", &bom, "", "");
    let (code, _, err) = granhydro(&["fit", &s]);
    assert_eq!(code, 0, "a byte-order mark is stripped: {err}");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "neg-n",
            with_row(2, |l| cell(l, 1, "-0.3")),
            vec!["line 3", "column `n`", "a density must be > 0"],
        ),
        (
            "zero-t",
            with_row(2, |l| cell(l, 2, "0")),
            vec!["line 3", "column `T`", "a temperature must be > 0"],
        ),
        (
            "extra-cell",
            with_row(2, |l| format!("{l},7")),
            vec!["line 3", "row has 6 cells, the header 5"],
        ),
        (
            "decimal-comma",
            with_row(2, |l| l.replacen('.', ",", 1)),
            vec!["line 3", "decimal point"],
        ),
        (
            "repeated-name",
            with_row(0, |_| "z,n,T,n_err,n".into()),
            vec!["line 1", "column `n`", "repeated column name"],
        ),
        (
            "repeated-z",
            with_row(2, |l| cell(l, 0, "8.0e-1")),
            vec!["line 3", "column `z`", "heights must increase strictly"],
        ),
        (
            "reversed-z",
            {
                let d = good_data();
                let mut l: Vec<&str> = d.lines().collect();
                l[1..].reverse();
                l.join("\n")
            },
            vec!["line 3", "column `z`", "heights must increase strictly"],
        ),
        (
            "equal-z",
            good_data()
                .lines()
                .enumerate()
                .map(|(i, l)| {
                    if i == 0 {
                        l.to_owned()
                    } else {
                        cell(l, 0, "1.0")
                    }
                })
                .collect::<Vec<_>>()
                .join("\n"),
            vec!["line 3", "heights must increase strictly"],
        ),
    ];
    for (tag, data, needles) in &cases {
        let s = study(tag, data, "", "");
        let mut all = vec![format!("{tag}.csv")];
        all.extend(needles.iter().map(|n| n.to_string()));
        refused(
            &["fit", &s],
            &all.iter().map(String::as_str).collect::<Vec<_>>(),
        );
    }
    // normalize = true with densities whose integral is 0: refused before the fitter sees NaN.
    let zero = good_data()
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                l.to_owned()
            } else {
                cell(l, 1, "0")
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let s = study("zero-mass", &zero, "", "normalize = true");
    refused(
        &["fit", &s],
        &["zero-mass.csv", "line 2", "a density must be > 0"],
    );
}

#[test]
fn item9_meaningless_options_are_refused() {
    let qspace = format!("{EXAMPLES}/nmr/qspace.csv");
    refused(&["ivp", "rober", "--plot", "x.svg"], &["--sweep"]);
    refused(
        &["solve", "--example", "n45g15", "--z-max", "5"],
        &["--z-max", "--output or --plot"],
    );
    refused(
        &["solve", "--example", "n45g15", "--points", "50"],
        &["--points", "--output"],
    );
    for dt in ["0", "-1", "nan", "inf"] {
        refused(
            &[
                "nmr",
                "reduce",
                &qspace,
                "--dt-ms",
                dt,
                "--grain-diameter-mm",
                "1.84",
            ],
            &["dt-ms", "finite and > 0"],
        );
    }
    let prop = temp_path("prop.csv");
    let (code, _, err) = granhydro(&[
        "nmr",
        "propagator",
        &qspace,
        "--output",
        prop.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    refused(
        &["nmr", "alpha", prop.to_str().unwrap(), "--dt-ms", "-1"],
        &["dt-ms", "> 0"],
    );
    refused(
        &[
            "mean-free-path",
            "--packing-fraction",
            "1",
            "--density",
            "0.3",
        ],
        &["packing fraction", "0.7405"],
    );
    refused(&["ivp", "rober", "--rtol", "10"], &["rtol must be below 1"]);
    let out = temp_path("synth.csv");
    let out = out.to_str().unwrap();
    fn synth<'a>(heights: &'a str, noise: &'a str, out: &'a str) -> Vec<&'a str> {
        vec![
            "synth",
            "--example",
            "n45g15",
            "--heights",
            heights,
            "--noise",
            noise,
            "--output",
            out,
        ]
    }
    refused(
        &synth("0.5,1000", "0.03", out),
        &["height 1000", "outside the profile"],
    );
    refused(&synth("0.5,1", "0", out), &["noise = 0", "(0, 0.2]"]);
    refused(&synth("0.5,1", "0.99", out), &["noise = 0.99"]);
    let data = good_data();
    for (tag, name, why) in [
        ("empty-name", "", "not empty"),
        ("slash-name", "a/b", "without `/`"),
    ] {
        let s = study(tag, &data, "", "");
        let text = std::fs::read_to_string(&s)
            .unwrap()
            .replace("name = \"A\"", &format!("name = \"{name}\""));
        std::fs::write(&s, text).unwrap();
        refused(&["fit", &s], &["dataset name", why]);
    }
    let s = study("twice", &data, "", "");
    let text = std::fs::read_to_string(&s).unwrap();
    let dataset = &text[text.find("[[dataset]]").unwrap()..];
    std::fs::write(&s, format!("{text}{dataset}")).unwrap();
    refused(&["fit", &s], &["dataset name \"A\" is given twice"]);
    let s = study("lunlun", &data, "", "");
    refused(&["fit", &s, "--closures", "lun,lun"], &["`lun` twice"]);
    refused(
        &["compare", "--example", "n45g15", "--closures", "lun,lun"],
        &["`lun` twice"],
    );
    let s = study("far-floor", &data, "", "");
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("floor = 0.5", "floor = 1e300");
    std::fs::write(&s, text).unwrap();
    refused(
        &["fit", &s],
        &["floor = 1e300", "below the highest measured height"],
    );
}

#[test]
fn item10_bad_input_exits_2_not_1() {
    let qspace = format!("{EXAMPLES}/nmr/qspace.csv");
    let horizontal = format!("{EXAMPLES}/nmr/horizontal.csv");
    for order in ["0", "5"] {
        refused(
            &["nmr", "reduce", &qspace, "--order", order],
            &["order", "1 to 4"],
        );
    }
    for q in ["0", "-1", "nan"] {
        refused(
            &["nmr", "reduce", &qspace, "--q-max", q],
            &["q-max", "finite and > 0"],
        );
    }
    for d in ["-1", "nan", "inf"] {
        refused(
            &["nmr", "cylinder", &horizontal, "--sphere-diameter-mm", d],
            &["horizontal.csv", "sphere diameter"],
        );
    }
    let data = good_data();
    for t in ["0", "nan", "1"] {
        let s = study(&format!("tol-{t}"), &data, &format!("tolerance = {t}"), "");
        refused(&["fit", &s], &["tolerance", "between 1e-14 and 1e-2"]);
    }
    let s = study("elastic", &data, "", "");
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("restitution = 0.78", "restitution = 1.0");
    std::fs::write(&s, text).unwrap();
    refused(&["fit", &s], &["restitution = 1", "[0.05, 0.9999]"]);
    let one: String = data.lines().take(2).collect::<Vec<_>>().join("\n");
    let s = study("one-row", &one, "", "");
    refused(
        &["fit", &s],
        &["one-row.csv", "line 2", "at least 2 heights"],
    );
    let prop = temp_path("prop10.csv");
    let (code, _, err) = granhydro(&[
        "nmr",
        "propagator",
        &qspace,
        "--output",
        prop.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for dt in ["0", "nan", "inf"] {
        refused(
            &["nmr", "alpha", prop.to_str().unwrap(), "--dt-ms", dt],
            &["dt-ms"],
        );
    }
}

#[test]
fn item11_messages_name_the_problem() {
    let scene = temp_path("string-closure.toml");
    std::fs::write(
        &scene,
        "closure = \"garzo-dufty\"\narea_density = 2.56\nheat_input = 3.3\n",
    )
    .unwrap();
    refused(
        &["solve", scene.to_str().unwrap()],
        &["closure = { type = \"garzo-dufty\"", "not the name alone"],
    );
    let named = temp_path("escape-name.toml");
    std::fs::write(
        &named,
        "name = \"a\\u001b[31mred\"\nclosure = { type = \"garzo-dufty\", restitution = 0.87 }\n\
         area_density = 2.56\nheat_input = 3.3\n",
    )
    .unwrap();
    refused(
        &["solve", named.to_str().unwrap()],
        &["without control characters"],
    );
    let closure = temp_path("bogus-key.toml");
    std::fs::write(&closure, "type = \"lun\"\nrestitution = 0.9\nbogus = 3\n").unwrap();
    refused(
        &[
            "closure",
            "eval",
            "--closure-file",
            closure.to_str().unwrap(),
            "--density",
            "0.3",
            "--temperature",
            "1",
        ],
        &["line 3, column 1", "unknown field `bogus`"],
    );
    let out = temp_path("negative-heights.csv");
    refused(
        &[
            "synth",
            "--example",
            "n45g15",
            "--heights",
            "-100,-5",
            "--noise",
            "0.03",
            "--output",
            out.to_str().unwrap(),
        ],
        &["height -100", "outside the profile"],
    );
    let s = study("empty-file", &good_data(), "", "");
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("file = \"empty-file.csv\"", "file = \"\"");
    std::fs::write(&s, text).unwrap();
    refused(&["fit", &s], &["`file` is empty"]);
    // A huge offending line is cut, and control characters are escaped.
    let huge = format!(
        "z,n,T\n1,0.3,2\n2,{}\u{1b}[31m\u{0},2\n",
        "9".repeat(100_000)
    );
    let s = study("huge-line", &huge, "", "");
    let (code, _, err) = granhydro(&["fit", &s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.len() < 2_000, "{} bytes of message", err.len());
    assert!(!err.contains('\u{1b}') && !err.contains('\u{0}'), "{err:?}");
    // Extreme values in scientific notation, not as 300-digit decimals.
    refused(
        &[
            "solve",
            "--closure",
            "garzo-dufty",
            "--restitution",
            "0.87",
            "--area-density",
            "1e-300",
            "--heat-input",
            "3",
        ],
        &["n_A* = 1e-300", "between 1e-30 and 1e6"],
    );
    // An isothermal bed that packs is told to raise its temperature, not its heat input.
    let (code, _, err) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "1",
        "--area-density",
        "100",
        "--temperature",
        "0.01",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("raise the temperature") && !err.contains("heat input"),
        "{err}"
    );
}

/// Issue 13, item 11: `nmr reduce` names the file, the line and the column of a slice's
/// problem (the point concerned, or the slice's first row) and exits 2; extreme values appear
/// in scientific notation, in messages and in the text table, not as 300-digit decimals or as
/// zeros.
#[test]
fn item11_nmr_reduce_names_file_line_and_column_and_prints_extremes_short() {
    let data = temp_path("reduce-negative-h0.csv");
    std::fs::write(&data, "v,q,h_re\n# a comment\n2,1,0.5\n2,0,-1\n2,2,0.4\n").unwrap();
    let name = data.to_str().unwrap();
    refused(
        &["nmr", "reduce", name],
        &[
            &format!("{name}, line 4, column `h_re`: slice v = 2 mm"),
            "Re h at the smallest |q| is -1, not > 0",
        ],
    );
    let few = temp_path("reduce-few.csv");
    std::fs::write(&few, "v,q,h_re\n\n1,0,1\n1,1,0.9\n1,2,0.8\n").unwrap();
    let name = few.to_str().unwrap();
    refused(
        &["nmr", "reduce", name, "--q-max", "5"],
        &[
            &format!("{name}, line 3, column `q`: slice v = 1 mm"),
            "only 3 of its 3 points",
            "need at least 5",
        ],
    );
    let tiny = temp_path("reduce-tiny.csv");
    std::fs::write(
        &tiny,
        "v,q,h_re\n1e-300,0,1e-300\n1e-300,1,1e-301\n1e-300,2,1e-302\n",
    )
    .unwrap();
    let (code, _, err) = granhydro(&["nmr", "reduce", tiny.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("slice v = 1e-300 mm") && err.contains("|q| ≤ 0") && !err.contains("0000"),
        "{err}"
    );
    // T_u* = (Δu_rms/Δt)²/(g d) ~ 1e-200 for Δt = 1e100 ms: shown, not "0.0000"
    let qspace = format!("{EXAMPLES}/nmr/qspace.csv");
    let (code, out, err) = granhydro(&[
        "nmr",
        "reduce",
        &qspace,
        "--dt-ms",
        "1e100",
        "--grain-diameter-mm",
        "1.84",
    ]);
    assert_eq!(code, 0, "{err}");
    let row = out.lines().nth(1).unwrap();
    let t: f64 = row.split_whitespace().nth(5).unwrap().parse().unwrap();
    assert!(t > 1e-205 && t < 1e-195, "{row}");
    assert!(!out.contains("0.0000 "), "{out}");
    // the summary of a bed of n_A* = 1e-29: n*(0) ~ 1e-147, T*(0) ~ 1e117, not 0.000000 and a
    // 118-digit decimal
    let (code, out, err) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.87",
        "--area-density",
        "1e-29",
        "--heat-input",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let value = |label: &str| -> f64 {
        let line = out.lines().find(|l| l.contains(label)).unwrap();
        line[line.find(')').unwrap() + 1..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let (n0, t0) = (value("bottom density"), value("bottom temperature"));
    assert!(
        n0 > 1e-150 && n0 < 1e-140 && t0 > 1e110 && t0 < 1e125,
        "{out}"
    );
    assert!(out.lines().all(|l| l.len() < 200), "{out}");
    // the same in compare's table: no column of zeros, no 118-digit temperature
    let (code, out, err) =
        granhydro(&["compare", "--example", "n45g15", "--area-density", "1e-29"]);
    assert_eq!(code, 0, "{err}");
    let row = out.lines().find(|l| l.starts_with("garzo-dufty")).unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    let (n0, phi): (f64, f64) = (cells[1].parse().unwrap(), cells[4].parse().unwrap());
    assert!(
        n0 > 1e-150 && n0 < 1e-140 && phi > 1e-150 && phi < 1e-140,
        "{row}"
    );
    assert!(row.len() < 200, "{row}");
}

/// Issue 31, item 13: the no-free-surface message of a very inelastic bed does not contradict
/// itself (m/k ≥ 1 makes ν = -m/(4(k − m)) positive, so "ν = 1.49 … needs ν > -1" was wrong),
/// and a tiny ε prints as a number, not as 300 digits.
#[test]
fn the_no_free_surface_message_is_consistent_and_short() {
    let (code, _, err) = granhydro(&["solve", "--example", "n60g15", "--restitution", "0.01"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("m/k = 1.2012 ≥ 1"), "{err}");
    assert!(!err.contains("ν = 1."), "{err}");
    let (_, _, err) = granhydro(&["solve", "--example", "n60g15", "--restitution", "1e-300"]);
    assert!(err.contains("at ε = 1e-300,"), "{err}");
    assert!(err.len() < 400, "{err}");
    // where ν is defined the message still quotes it
    let (_, _, err) = granhydro(&["solve", "--example", "n60g15", "--restitution", "0.3"]);
    assert!(
        err.contains("(ν = -1.6058); a heat flux that vanishes at the top needs ν > -1"),
        "{err}"
    );
}

/// Issue 31, item 13: a JSON scene with a UTF-8 byte-order mark reads like its TOML twin.
#[test]
fn a_json_scene_with_a_byte_order_mark_is_read() {
    let path = temp_path("bom.json");
    let text = "\u{feff}{\"closure\": {\"type\": \"garzo-dufty\", \"restitution\": 0.87}, \
                \"area_density\": 3.42, \"heat_input\": 3.4}";
    std::fs::write(&path, text).unwrap();
    let (code, out, err) = granhydro(&["solve", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("bottom temperature"), "{out}");
}

/// Issue 31, item 13: an unknown key or name in a settings file gets the nearest valid one.
#[test]
fn an_unknown_key_is_answered_with_the_nearest_valid_one() {
    for (text, near) in [
        (
            "closure = { type = \"lun\", restitutio = 0.9 }\narea_density = 3.0\nheat_input = 3.0\n",
            "did you mean `restitution`?",
        ),
        (
            "closure = { type = \"lun\", restitution = 0.9 }\narea_densty = 3.0\nheat_input = 3.0\n",
            "did you mean `area_density`?",
        ),
        (
            "closure = { type = \"garzo-duffy\", restitution = 0.9 }\narea_density = 3.0\n\
             heat_input = 3.0\n",
            "did you mean `garzo-dufty`?",
        ),
    ] {
        let path = temp_path("typo.toml");
        std::fs::write(&path, text).unwrap();
        refused(&["solve", path.to_str().unwrap()], &[near]);
    }
}
