//! `granhydro simulate` end to end: a short run of the study's N60 G15 bed writes a profile the
//! fit reads and a q-space file `nmr reduce` reads, a JSON summary whose balances close, and a
//! checkpoint that resumes to the same result; bad input exits 2 naming the field.

mod common;
use common::{granhydro, granhydro_json, temp_path};

const BED: &str = r#"particles = 60
grain_diameter_mm = 1.84
grain_mass_mg = 4.98
restitution = 0.87
[container]
tube_diameter_mm = 9.0
wall_restitution = 0.9
[floor]
waveform = "sine"
frequency_hz = 50.0
gamma = 15.0
restitution = 0.9
[run]
warmup_s = 0.5
duration_s = 2.0
bin_width = 0.27
seed = 3
[nmr]
interval_ms = 1.38
q_max = 20.0
q_points = 41
slice_width = 0.5
"#;

fn spec_file(name: &str, text: &str) -> String {
    let path = temp_path(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn a_short_bed_run_feeds_the_fit_and_the_nmr_reduction() {
    let spec = spec_file("bed.toml", BED);
    let out = temp_path("bed-out");
    let out_s = out.to_string_lossy().into_owned();
    let v = granhydro_json(&["simulate", &spec, "--output", &out_s, "--format", "json"]);
    for key in [
        "power_input",
        "heat_input",
        "impact_velocity",
        "impulse_rate",
        "dissipation",
        "collisions",
        "events",
        "simulated_time",
        "impulse_balance_error",
        "energy_balance_error",
    ] {
        assert!(!v[key].is_null(), "missing {key}: {v}");
    }
    // 2 s of a 60-grain bed: the balances close to a few per cent (they are exact in the limit)
    assert!(
        v["impulse_balance_error"].as_f64().unwrap().abs() < 0.05,
        "{v}"
    );
    assert!(
        v["energy_balance_error"].as_f64().unwrap().abs() < 0.05,
        "{v}"
    );
    let data = granhydro_fit::data::ProfileData::read(&out.join("profile.csv")).unwrap();
    assert!(data.z.len() > 10 && data.n_err.is_some() && data.t_err.is_some());
    assert!(
        data.n
            .iter()
            .chain(&data.t)
            .all(|x| x.is_finite() && *x > 0.0)
    );
    let nmr = out.join("nmr_z.csv").to_string_lossy().into_owned();
    let reduced = granhydro_json(&[
        "nmr",
        "reduce",
        &nmr,
        "--dt-ms",
        "1.38",
        "--grain-diameter-mm",
        "1.84",
        "--format",
        "json",
    ]);
    let rows = reduced.as_array().unwrap();
    assert!(rows.len() >= 5, "{reduced}");
    assert!(
        rows.iter()
            .any(|r| r["temperature"].as_f64().is_some_and(|t| t > 0.0))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["collisions"], v["collisions"]);
}

#[test]
fn a_checkpoint_resumes_to_the_same_result_and_refuses_another_spec() {
    let spec = spec_file("ck.toml", BED);
    let ck = temp_path("ck.json");
    let _ = std::fs::remove_file(&ck);
    let ck_s = ck.to_string_lossy().into_owned();
    let whole = granhydro_json(&["simulate", &spec, "--format", "json"]);
    let first = granhydro_json(&["simulate", &spec, "--checkpoint", &ck_s, "--format", "json"]);
    assert!(ck.exists());
    // the checkpoint holds the end state: resuming runs nothing more and reports the same
    let again = granhydro_json(&["simulate", &spec, "--checkpoint", &ck_s, "--format", "json"]);
    for key in ["collisions", "events", "power_input", "heat_input"] {
        assert_eq!(whole[key], first[key], "{key}");
        assert_eq!(first[key], again[key], "{key}");
    }
    let (code, _, err) = granhydro(&["simulate", &spec, "--checkpoint", &ck_s, "--seed", "9"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("another simulation file or seed"), "{err}");
}

#[test]
fn bad_input_exits_2_naming_what_is_wrong() {
    let unknown = spec_file(
        "bad1.toml",
        &BED.replace("seed = 3", "seed = 3\ncolour = 1"),
    );
    let (code, _, err) = granhydro(&["simulate", &unknown]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("colour"), "{err}");
    let bad = spec_file(
        "bad2.toml",
        &BED.replace("restitution = 0.87", "restitution = 1.5"),
    );
    let (code, _, err) = granhydro(&["simulate", &bad]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("restitution"), "{err}");
    let spec = spec_file("ok.toml", BED);
    let file = spec_file("not-a-dir", "x");
    let (code, _, err) = granhydro(&["simulate", &spec, "--output", &file]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a directory"), "{err}");
}

/// A run whose end, warm-up 1 s + 2 s averaged of examples/sim/n60g15.toml, once made a chunk
/// boundary round below the time's resolution: `simulate` looped forever at 3.0 s. It ends
/// now, in a fraction of a second; the test gives it a minute before it fails.
#[test]
fn a_run_ending_at_three_seconds_finishes() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/sim/n60g15.toml"
    );
    let text: String = std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .map(|l| match l.split(' ').next() {
            Some("warmup_s") => "warmup_s = 1.0".to_owned(),
            Some("duration_s") => "duration_s = 2.0".to_owned(),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let spec = spec_file("three-seconds.toml", &text);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(["simulate", &spec, "--format", "json"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            panic!("simulate did not finish a 3 s run within a minute");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(status.success());
}

/// One frame of an extended XYZ file, read by the format's published rules (the number of
/// atoms; a comment line of key=value pairs, values optionally in double quotes, with
/// `Properties` naming the columns as name:type:count; one line per atom), independently of
/// the writer.
struct Frame {
    keys: std::collections::HashMap<String, String>,
    /// (name, type, count) of each property.
    properties: Vec<(String, String, usize)>,
    rows: Vec<Vec<String>>,
}

fn parse_pairs(line: &str) -> std::collections::HashMap<String, String> {
    let mut out = std::collections::HashMap::new();
    let mut rest = line.trim();
    while !rest.is_empty() {
        let (key, after) = rest.split_once('=').expect("key=value");
        let (value, tail) = match after.strip_prefix('"') {
            Some(q) => {
                let (v, t) = q.split_once('"').expect("closing quote");
                (v.to_owned(), t)
            }
            None => match after.split_once(' ') {
                Some((v, t)) => (v.to_owned(), t),
                None => (after.to_owned(), ""),
            },
        };
        out.insert(key.trim().to_owned(), value);
        rest = tail.trim_start();
    }
    out
}

fn read_xyz(text: &str) -> Vec<Frame> {
    let mut lines = text.lines();
    let mut frames = Vec::new();
    while let Some(count) = lines.next() {
        let n: usize = count.trim().parse().expect("atom count");
        let keys = parse_pairs(lines.next().expect("comment line"));
        let spec: Vec<&str> = keys["Properties"].split(':').collect();
        let properties = spec
            .chunks(3)
            .map(|c| (c[0].to_owned(), c[1].to_owned(), c[2].parse().unwrap()))
            .collect();
        let rows = (0..n)
            .map(|_| {
                let l = lines.next().expect("atom line");
                l.split_whitespace().map(str::to_owned).collect()
            })
            .collect();
        frames.push(Frame {
            keys,
            properties,
            rows,
        });
    }
    frames
}

/// Issue 32, item 3: `--trajectory FILE --every DT` writes extended XYZ snapshots from t = 0 to
/// the end, which a reader of the published format reads back: every grain inside the tube and
/// above the floor, times DT apart; the run itself is the same as without snapshots; a
/// trajectory beyond the size limit is refused before the run.
#[test]
fn trajectories_read_back_as_extended_xyz() {
    let text = BED
        .replace("warmup_s = 0.5", "warmup_s = 0.05")
        .replace("duration_s = 2.0", "duration_s = 0.2");
    let spec = spec_file("traj.toml", &text);
    let xyz = temp_path("traj.xyz");
    let with = granhydro_json(&[
        "simulate",
        &spec,
        "--trajectory",
        xyz.to_str().unwrap(),
        "--every",
        "0.01",
        "--format",
        "json",
    ]);
    let without = granhydro_json(&["simulate", &spec, "--format", "json"]);
    assert_eq!(with["collisions"], without["collisions"]);
    assert_eq!(with["power_input"], without["power_input"]);
    let frames = read_xyz(&std::fs::read_to_string(&xyz).unwrap());
    assert_eq!(frames.len(), 26, "t = 0, 0.01, …, 0.25 s");
    let radius_max = 0.5 * (9.0 / 1.84 - 1.0);
    for (k, f) in frames.iter().enumerate() {
        let names: Vec<_> = f.properties.iter().map(|p| (p.0.as_str(), p.2)).collect();
        assert_eq!(
            names,
            [("species", 1), ("pos", 3), ("velo", 3), ("radius", 1)]
        );
        assert_eq!(f.properties[1].1, "R");
        let time: f64 = f.keys["Time"].parse().unwrap();
        assert!((time - 0.01 * k as f64).abs() < 1e-9, "{k}: {time}");
        let floor: f64 = f.keys["floor_height"].parse().unwrap();
        assert_eq!(f.keys["pbc"], "F F F");
        assert_eq!(f.rows.len(), 60);
        for r in &f.rows {
            let v: Vec<f64> = r[1..].iter().map(|x| x.parse().unwrap()).collect();
            assert_eq!(r[0], "G");
            assert!(v.iter().all(|x| x.is_finite()));
            assert!(
                v[0].hypot(v[1]) <= radius_max + 1e-9,
                "outside the tube: {r:?}"
            );
            assert!(
                v[2] >= floor + 0.5 - 1e-9,
                "below the floor: {r:?} (floor {floor})"
            );
            assert_eq!(v[6], 0.5);
        }
    }
    // too many snapshots for the limit: refused, nothing written
    let big = temp_path("traj-big.xyz");
    let (code, _, err) = granhydro(&[
        "simulate",
        &spec,
        "--trajectory",
        big.to_str().unwrap(),
        "--every",
        "1e-9",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("grain-snapshots"), "{err}");
    assert!(!big.exists());
    let (code, _, err) = granhydro(&["simulate", &spec, "--trajectory", "x.xyz"]);
    assert_eq!(code, 2, "{err}");
}

/// Issue 31, item 10: at a hard drive grains fly far up and the height bins followed the
/// highest one, in every block (at Γ = 1e4: 598 MB after 1.2 s). Γ is at most 100 now, and the
/// bins stop at `MAX_HEIGHT_BINS` (82 d of 0.01 d bins): the grains above are counted in
/// `profile_fraction_above` and named in a warning, the profile ends at the last bin.
#[test]
fn a_hard_drive_keeps_its_profiles_within_the_bin_bound() {
    let text = BED
        .replace("gamma = 15.0", "gamma = 100.0")
        .replace("warmup_s = 0.5", "warmup_s = 0.1")
        .replace("duration_s = 2.0", "duration_s = 0.5")
        .replace("bin_width = 0.27", "bin_width = 0.01");
    let spec = spec_file("hard.toml", &text);
    let out = temp_path("hard-out");
    let out_s = out.to_string_lossy().into_owned();
    let (code, stdout, err) =
        granhydro(&["simulate", &spec, "--output", &out_s, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let above = v["profile_fraction_above"].as_f64().unwrap();
    assert!(above > 0.0 && above < 1.0, "{v}");
    assert!(
        err.contains("above the highest of the 8192 height bins"),
        "{err}"
    );
    let profile = std::fs::read_to_string(out.join("profile.csv")).unwrap();
    assert!(profile.lines().count() <= 1 + 8192);
    let too_hard = spec_file(
        "too-hard.toml",
        &text.replace("gamma = 100.0", "gamma = 1e4"),
    );
    let (code, _, err) = granhydro(&["simulate", &too_hard]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("gamma"), "{err}");
}

/// Issue 32, item 2: an ensemble of 8 seeds of the N60 Γ15 bed on two threads; every run
/// equals its serial self bit for bit (every output file; the summary but its wall time), and
/// the combined profile pools the runs (errors near 1/√8 of one run's).
#[test]
fn an_ensemble_of_eight_seeds_equals_the_eight_serial_runs() {
    let spec = spec_file(
        "ensemble.toml",
        &BED.replace("duration_s = 2.0", "duration_s = 1.0"),
    );
    let out = temp_path("ensemble-out");
    let out_s = out.to_string_lossy().into_owned();
    let (code, stdout, err) = granhydro(&[
        "simulate",
        &spec,
        "--seeds",
        "1..8",
        "--threads",
        "2",
        "--output",
        &out_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("ensemble: 8 runs, heat input q0* ="),
        "{stdout}"
    );
    let without_wall_time = |path: &std::path::Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("wall_seconds");
        v
    };
    for seed in 1..=8 {
        let serial = temp_path(&format!("ensemble-serial-{seed}"));
        let serial_s = serial.to_string_lossy().into_owned();
        let (code, _, err) = granhydro(&[
            "simulate",
            &spec,
            "--seed",
            &seed.to_string(),
            "--output",
            &serial_s,
        ]);
        assert_eq!(code, 0, "{err}");
        let member = out.join(format!("ensemble-seed{seed}"));
        for file in [
            "profile.csv",
            "phases.csv",
            "wall.csv",
            "velocities.csv",
            "nmr_z.csv",
        ] {
            let a = std::fs::read(serial.join(file)).unwrap();
            let b = std::fs::read(member.join(file)).unwrap();
            assert!(a == b, "seed {seed}: {file} differs from the serial run");
        }
        assert_eq!(
            without_wall_time(&serial.join("summary.json")),
            without_wall_time(&member.join("summary.json"))
        );
    }
    let combined = without_wall_time(&out.join("ensemble/summary.json"));
    assert_eq!(combined["seeds"].as_array().unwrap().len(), 8);
    assert!(combined["heat_input_err"].as_f64().unwrap() > 0.0);
    // the pooled errors against one run's, in the bins both have: about 1/√8
    let errors = |path: std::path::PathBuf| -> Vec<(String, f64)> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                (cells[0].to_owned(), cells[4].parse().unwrap())
            })
            .collect()
    };
    let one: std::collections::HashMap<_, _> = errors(out.join("ensemble-seed1/profile.csv"))
        .into_iter()
        .collect();
    let ratios: Vec<f64> = errors(out.join("ensemble/profile.csv"))
        .into_iter()
        .filter_map(|(z, e)| one.get(&z).map(|e1| e / e1))
        .collect();
    let mut sorted = ratios.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!((0.2..0.55).contains(&median), "median error ratio {median}");
}

#[test]
fn an_ensemble_refuses_what_it_cannot_do() {
    let spec = spec_file("ens-bad.toml", BED);
    let out = temp_path("ens-bad-out");
    let out_s = out.to_string_lossy().into_owned();
    for (args, says) in [
        (vec!["--seeds", "8..1"], "--seeds 8..1"),
        (vec!["--seeds", "1,1"], "--seeds 1,1"),
        (vec!["--seeds", "0..5000"], "at most 1024"),
        (
            vec!["--seeds", "1..2", "--threads", "100000"],
            "--threads 100000",
        ),
    ] {
        let mut all = vec!["simulate", spec.as_str(), "--output", out_s.as_str()];
        all.extend(args);
        let (code, _, err) = granhydro(&all);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(says), "{err}");
    }
    for ensemble in [["--threads", "2"], ["--seeds", "1..2"]] {
        let (code, _, err) = granhydro(&["simulate", &spec, ensemble[0], ensemble[1]]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--output DIR"), "{err}");
    }
    // what belongs to a single run is refused, not ignored, with several files
    let other = spec_file("ens-other.toml", BED);
    for single in [["--seed", "4"], ["--checkpoint", "state.json"]] {
        let (code, _, err) = granhydro(&[
            "simulate", &spec, &other, "--output", &out_s, single[0], single[1],
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("belongs to a single run"), "{err}");
    }
    // ens-bad.toml at its seed 3 writes ens-bad-seed3/, the combination of ens-bad-seed3.toml too
    let clash = spec_file("ens-bad-seed3.toml", BED);
    let (code, _, err) = granhydro(&["simulate", &spec, &clash, "--output", &out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("would write into"), "{err}");
    let (code, _, err) = granhydro(&["simulate", &spec, &spec, "--output", &out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("two simulation files are named"), "{err}");
}
