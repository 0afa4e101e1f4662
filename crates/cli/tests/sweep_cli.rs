//! `granhydro sweep`: shards merged into exactly the unsharded result, interrupted runs resumed,
//! bad input exiting 2, JSON Lines, phase maps.

mod common;

use common::{granhydro, svg_groups, temp_path};
use std::path::{Path, PathBuf};
use std::process::Command;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

/// A sweep file `name` with the given axes over the study's N60 G15 bed.
fn sweep_file(name: &str, body: &str) -> PathBuf {
    let path = temp_path(name);
    let text = format!("base = \"{EXAMPLES}/n60g15.toml\"\n{body}");
    std::fs::write(&path, text).unwrap();
    path
}

/// 2 closures × 3 × 5 = 30 beds, packing at the heavy, cold corner.
fn small(name: &str) -> PathBuf {
    sweep_file(
        name,
        "closures = [\"garzo-dufty\", \"lun\"]\n[axes]\n\
         layers = { linear = [1.0, 9.0], points = 3 }\n\
         heat_input = { log = [0.1, 50.0], points = 5 }\n",
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn run_ok(args: &[&str]) -> String {
    let (code, _, err) = granhydro(args);
    assert_eq!(code, 0, "granhydro {args:?}: {err}");
    err
}

#[test]
fn four_shards_merge_into_exactly_the_unsharded_result() {
    let sweep = small("shards.toml");
    let whole = temp_path("shards-whole.csv");
    let err = run_ok(&["sweep", s(&sweep), "--output", s(&whole), "--threads", "2"]);
    assert!(err.contains("30 beds") && err.contains("packing"), "{err}");
    let text = std::fs::read_to_string(&whole).unwrap();
    assert_eq!(text.lines().count(), 31);
    assert!(
        text.starts_with("bed,layers,heat_input,closure,outcome,"),
        "{text}"
    );
    // one thread writes the same bytes
    let single = temp_path("shards-single.csv");
    run_ok(&["sweep", s(&sweep), "--output", s(&single), "--threads", "1"]);
    assert_eq!(std::fs::read(&single).unwrap(), text.as_bytes());
    // four shards as separate processes, at once
    let parts: Vec<PathBuf> = (1..=4)
        .map(|i| temp_path(&format!("shard-{i}.csv")))
        .collect();
    let children: Vec<_> = parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Command::new(env!("CARGO_BIN_EXE_granhydro"))
                .args(["sweep", s(&sweep), "--shard", &format!("{}/4", i + 1)])
                .args(["--output", s(p), "--threads", "1"])
                .output()
                .unwrap()
        })
        .collect();
    assert!(children.iter().all(|c| c.status.success()));
    let merged = temp_path("shards-merged.csv");
    let mut args = vec!["sweep", "merge", s(&sweep), "--output", s(&merged)];
    // in any order
    args.extend(parts.iter().rev().map(|p| s(p)));
    run_ok(&args);
    assert_eq!(std::fs::read(&merged).unwrap(), text.as_bytes());
    // a missing part, or a merge over an input, is refused
    let (code, _, err) = granhydro(&[
        "sweep",
        "merge",
        s(&sweep),
        "--output",
        s(&merged),
        s(&parts[0]),
        s(&parts[1]),
    ]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = granhydro(&[
        "sweep",
        "merge",
        s(&sweep),
        "--output",
        s(&parts[0]),
        s(&parts[0]),
        s(&parts[1]),
    ]);
    assert!(code == 2 && err.contains("is an input"), "{err}");
    // a full disk is a failure of the write, not of the parts (issue 31, item 12)
    let mut full = vec!["sweep", "merge", s(&sweep), "--output", "/dev/full"];
    full.extend(parts.iter().map(|p| s(p)));
    let (code, _, err) = granhydro(&full);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("cannot write the merged results"), "{err}");
}

#[test]
fn an_interrupted_run_resumes_into_the_same_result() {
    let sweep = small("resume.toml");
    let whole = temp_path("resume-whole.csv");
    run_ok(&["sweep", s(&sweep), "--output", s(&whole)]);
    let text = std::fs::read_to_string(&whole).unwrap();
    // a partial file as a killed run leaves it: 11 rows and a torn twelfth
    let out = temp_path("resume.csv");
    let partial = temp_path("resume.csv.partial");
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let torn = format!("{}{}", lines[..12].concat(), &lines[12][..20]);
    std::fs::write(&partial, torn).unwrap();
    // without --resume the partial run is not overwritten
    let (code, _, err) = granhydro(&["sweep", s(&sweep), "--output", s(&out)]);
    assert!(code == 2 && err.contains("--resume"), "{err}");
    let err = run_ok(&["sweep", s(&sweep), "--output", s(&out), "--resume"]);
    assert!(
        err.contains("19 beds") && err.contains("11 more from the partial run"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    assert!(!partial.exists());
    // a partial file of another sweep is refused
    std::fs::write(&partial, "bed,restitution\n").unwrap();
    let (code, _, err) = granhydro(&["sweep", s(&sweep), "--output", s(&out), "--resume"]);
    assert!(code == 2 && err.contains("another sweep"), "{err}");
    std::fs::remove_file(&partial).unwrap();
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_a_valid_partial_file_that_resume_completes() {
    let sweep = sweep_file(
        "interrupt.toml",
        "closures = [\"garzo-dufty\", \"lun\", \"elastic-enskog\"]\n[axes]\n\
         layers = { linear = [0.5, 8.0], points = 12 }\n\
         heat_input = { log = [0.1, 100.0], points = 16 }\n",
    );
    let out = temp_path("interrupt.csv");
    let partial = temp_path("interrupt.csv.partial");
    let child = Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(["sweep", s(&sweep), "--output", s(&out), "--threads", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(150));
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    if done.status.code() == Some(130) {
        assert!(
            err.contains("interrupted") && err.contains("--resume"),
            "{err}"
        );
        let kept = std::fs::read_to_string(&partial).unwrap();
        assert!(kept.ends_with('\n') && !out.exists(), "{kept}");
        let rows = kept.lines().count() - 1;
        assert!(rows < 576, "{rows}");
        run_ok(&["sweep", s(&sweep), "--output", s(&out), "--resume"]);
    } else {
        // the machine was fast enough to finish before the signal
        assert_eq!(done.status.code(), Some(0), "{err}");
    }
    let resumed = std::fs::read_to_string(&out).unwrap();
    let whole = temp_path("interrupt-whole.csv");
    run_ok(&["sweep", s(&sweep), "--output", s(&whole)]);
    assert_eq!(resumed, std::fs::read_to_string(&whole).unwrap());
}

#[test]
fn bad_input_exits_2_saying_what_is_valid() {
    let good = small("bad-good.toml");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![s(&sweep_file("bad1.toml", "[axes]\ndensity = [1.0]\n")).into()],
            "unknown axis `density`",
        ),
        (
            vec![
                s(&sweep_file(
                    "bad2.toml",
                    "[axes]\nheat_input = { log = [-1.0, 2.0], points = 4 }\n",
                ))
                .into(),
            ],
            "non-positive",
        ),
        (
            vec![
                s(&sweep_file(
                    "bad3.toml",
                    "[axes]\nheat_input = { linear = [1.0, 2.0], points = 0 }\n",
                ))
                .into(),
            ],
            "points",
        ),
        (
            vec![s(&good).into(), "--shard".into(), "0/4".into()],
            "1 ≤ I ≤ N",
        ),
        (
            vec![s(&good).into(), "--shard".into(), "5/4".into()],
            "1 ≤ I ≤ N",
        ),
        (
            vec![s(&good).into(), "--threads".into(), "0".into()],
            "--threads",
        ),
        // issue 31, item 8: thousands of threads would drive a shared machine to a standstill
        (
            vec![s(&good).into(), "--threads".into(), "10000".into()],
            "worker threads from 1 to",
        ),
        (
            vec![s(&good).into(), "--output".into(), s(&good).into()],
            "is an input",
        ),
        (
            vec![
                s(&good).into(),
                "--output".into(),
                format!("{EXAMPLES}/n60g15.toml"),
            ],
            "is an input",
        ),
        (
            vec![
                s(&good).into(),
                "--plot".into(),
                s(&temp_path("m.svg")).into(),
                "--contour".into(),
                "speed".into(),
            ],
            "--contour speed: give one of",
        ),
        (
            vec![
                s(&good).into(),
                "--plot".into(),
                s(&temp_path("m.svg")).into(),
                "--map".into(),
                "layers,restitution".into(),
            ],
            "not an axis",
        ),
        (
            vec!["/nonexistent/sweep.toml".into()],
            "cannot read sweep file",
        ),
    ];
    for (extra, what) in cases {
        let mut args = vec!["sweep".to_owned()];
        args.extend(extra);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = granhydro(&refs);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
    }
    let missing = temp_path("missing-base.toml");
    std::fs::write(&missing, "base = \"nowhere.toml\"\n").unwrap();
    let (code, _, err) = granhydro(&["sweep", s(&missing)]);
    assert!(code == 2 && err.contains("cannot read base scene"), "{err}");
}

#[test]
fn json_lines_and_a_phase_map_with_log_axes_regions_and_contours() {
    let sweep = small("map.toml");
    let out = temp_path("map.jsonl");
    let plot = temp_path("map.svg");
    run_ok(&[
        "sweep",
        s(&sweep),
        "--format",
        "jsonl",
        "--output",
        s(&out),
        "--plot",
        s(&plot),
        "--contour",
        "peak_density",
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(header["columns"][2]["name"], "heat_input");
    assert_eq!(header["columns"][2]["unit"], "m (g/d)^(3/2)");
    let rows: Vec<serde_json::Value> = lines.map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(rows.len(), 30);
    assert!(
        rows.iter()
            .any(|r| r["outcome"] == "reaches-packing" && r["peak_density"].is_null())
    );
    assert!(rows.iter().any(
        |r| r["region"] == "fluidized-inversion" && r["knudsen_floor"].as_f64().unwrap() > 0.0
    ));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(!svg_groups(&svg, "region").is_empty() && !svg_groups(&svg, "contour").is_empty());
    assert!(
        svg.contains(">garzo-dufty<") && svg.contains(">lun<"),
        "one panel per closure"
    );
    assert!(
        svg.contains(">0.1<") && svg.contains(">10<"),
        "log ticks on q0*"
    );
    // the same map from the finished results
    let again = temp_path("map-again.svg");
    run_ok(&[
        "sweep",
        "plot",
        s(&sweep),
        s(&out),
        "--plot",
        s(&again),
        "--contour",
        "peak_density",
    ]);
    assert_eq!(std::fs::read_to_string(&again).unwrap(), svg);
}

/// Issue 31, item 5: a row cut short but still ending in a newline (its first cells only) is
/// refused by `merge` and by `--resume`, in CSV and JSON Lines, instead of passing its identity
/// check and making a merged file that differs from the unsharded one.
#[test]
fn merge_and_resume_refuse_a_row_cut_short() {
    for (format, ext) in [("csv", "csv"), ("jsonl", "jsonl")] {
        let sweep = small(&format!("short-{ext}.toml"));
        let parts: Vec<PathBuf> = (1..=2)
            .map(|i| temp_path(&format!("short-{i}.{ext}")))
            .collect();
        for (i, p) in parts.iter().enumerate() {
            let shard = format!("{}/2", i + 1);
            run_ok(&[
                "sweep",
                s(&sweep),
                "--shard",
                &shard,
                "--format",
                format,
                "--output",
                s(p),
                "--threads",
                "1",
            ]);
        }
        // the third row of the first part keeps its first six cells and its newline
        let text = std::fs::read_to_string(&parts[0]).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        let cut: Vec<&str> = lines[3].split(',').take(6).collect();
        lines[3] = cut.join(",");
        std::fs::write(&parts[0], lines.join("\n") + "\n").unwrap();
        let merged = temp_path(&format!("short-merged.{ext}"));
        let _ = std::fs::remove_file(&merged);
        let (code, _, err) = granhydro(&[
            "sweep",
            "merge",
            s(&sweep),
            "--output",
            s(&merged),
            s(&parts[0]),
            s(&parts[1]),
        ]);
        assert_eq!(code, 2, "{format}: {err}");
        assert!(err.contains("cut short"), "{format}: {err}");
        assert!(!merged.exists(), "{format}: a merged file was written");
        // the same row in a partial file: --resume refuses to continue from it
        let partial = temp_path(&format!("short-resume.{ext}"));
        let whole = format!("{}.partial", s(&partial));
        std::fs::write(&whole, lines.join("\n") + "\n").unwrap();
        let (code, _, err) = granhydro(&[
            "sweep",
            s(&sweep),
            "--shard",
            "1/2",
            "--format",
            format,
            "--output",
            s(&partial),
            "--resume",
            "--threads",
            "1",
        ]);
        assert_eq!(code, 2, "{format}: {err}");
        assert!(err.contains("cut short"), "{format}: {err}");
    }
}
