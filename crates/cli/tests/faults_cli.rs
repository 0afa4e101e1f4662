//! Hostile targets and failing disks (README, "Reliability"): what the CLI does with a device,
//! a symbolic link, a FIFO, a read-only file, an output that is an input, a full disk.

mod common;

use common::{granhydro, temp_path};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;

/// `solve --example n45g15 --output PATH`.
fn solve_to(path: &Path) -> (i32, String, String) {
    granhydro(&[
        "solve",
        "--example",
        "n45g15",
        "--output",
        path.to_str().unwrap(),
    ])
}

#[test]
fn output_to_dev_null_leaves_the_device() {
    let (code, _, err) = solve_to(Path::new("/dev/null"));
    assert_eq!(code, 0, "{err}");
    let m = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(
        m.file_type().is_char_device(),
        "/dev/null is no longer a device"
    );
}

#[test]
fn output_through_a_symlink_writes_its_target() {
    let target = temp_path("link-target.csv");
    let link = temp_path("link.csv");
    std::fs::write(&target, "old").unwrap();
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (code, _, err) = solve_to(&link);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .starts_with("z [d]")
    );
}

#[test]
fn output_to_a_fifo_writes_through() {
    let fifo = temp_path("out.fifo");
    let _ = std::fs::remove_file(&fifo);
    let status = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(status.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let (code, _, err) = solve_to(&fifo);
    assert_eq!(code, 0, "{err}");
    assert!(reader.join().unwrap().starts_with("z [d]"));
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

#[test]
fn output_keeps_the_mode_of_the_file_it_replaces() {
    let path = temp_path("private.csv");
    std::fs::write(&path, "old").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
    let (code, _, err) = solve_to(&path);
    assert_eq!(code, 0, "{err}");
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("z [d]"));
}

#[test]
fn a_hard_linked_output_is_replaced_whole_and_its_other_links_keep_the_old_file() {
    let a = temp_path("hard-a.csv");
    let b = temp_path("hard-b.csv");
    let _ = std::fs::remove_file(&b);
    std::fs::write(&a, "old").unwrap();
    std::fs::hard_link(&a, &b).unwrap();
    let (code, _, err) = solve_to(&a);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&a).unwrap().starts_with("z [d]"));
    assert_eq!(std::fs::read_to_string(&b).unwrap(), "old");
    // a command that fails leaves both links as they were
    let before = std::fs::read(&a).unwrap();
    let (code, _, _) = granhydro(&[
        "solve",
        "--closure",
        "lun",
        "--restitution",
        "0.9",
        "--area-density",
        "-1",
        "--heat-input",
        "1",
        "--output",
        a.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read(&a).unwrap(), before);
}

#[test]
fn a_read_only_output_is_refused_untouched() {
    let path = temp_path("readonly.csv");
    let _ = std::fs::remove_file(&path);
    std::fs::write(&path, "keep").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o444)).unwrap();
    let (code, _, err) = solve_to(&path);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("read-only"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep");
}

#[test]
fn every_output_is_checked_before_any_is_written() {
    let keep = temp_path("keep.csv");
    std::fs::write(&keep, "keep").unwrap();
    let plot = temp_path("no-such-dir/x.svg");
    let (code, _, err) = granhydro(&[
        "solve",
        "--example",
        "n45g15",
        "--output",
        keep.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not exist"), "{err}");
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "keep");
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let scene = temp_path("self.toml");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/n60g15.toml");
    std::fs::copy(example, &scene).unwrap();
    let before = std::fs::read_to_string(&scene).unwrap();
    let s = scene.to_str().unwrap();
    let (code, _, err) = granhydro(&["solve", s, "--output", s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("input"), "{err}");
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), before);
}

#[test]
fn two_outputs_on_one_path_are_refused() {
    let both = temp_path("both.out");
    let _ = std::fs::remove_file(&both);
    let b = both.to_str().unwrap();
    let (code, _, err) = granhydro(&["solve", "--example", "n45g15", "--output", b, "--plot", b]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same file"), "{err}");
    assert!(!both.exists());
}

/// Runs `granhydro ARGS` with stdout (and, if `stderr_full`, stderr) on `/dev/full`.
fn on_full_device(args: &[&str], stderr_full: bool) -> (i32, String) {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"));
    cmd.args(args)
        .stdout(std::fs::File::create("/dev/full").unwrap());
    if stderr_full {
        cmd.stderr(std::fs::File::create("/dev/full").unwrap());
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    for args in [
        &["closure", "list"][..],
        &["solve", "--example", "n45g15"],
        &["solve", "--example", "n45g15", "--format", "json"],
    ] {
        let (code, err) = on_full_device(args, false);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("standard output"), "{args:?}: {err}");
    }
}

#[test]
fn a_full_stderr_does_not_panic() {
    let (code, _) = on_full_device(&["closure", "list"], true);
    assert_eq!(code, 1);
    let (code, _) = on_full_device(&["solve", "--no-such-flag"], true);
    assert_eq!(code, 2);
    let (code, _) = on_full_device(&["solve", "--example", "nope"], true);
    assert_eq!(code, 2);
}

#[test]
fn size_options_have_an_upper_bound() {
    let out = temp_path("sizes.csv");
    let o = out.to_str().unwrap();
    let qspace = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/nmr/qspace.csv");
    let cases: [&[&str]; 3] = [
        &[
            "solve",
            "--example",
            "n45g15",
            "--points",
            "100000000",
            "--output",
            o,
        ],
        &[
            "nmr",
            "propagator",
            qspace,
            "--points",
            "1000000000",
            "--output",
            o,
        ],
        &[
            "synth",
            "--example",
            "n45g15",
            "--heights",
            "0:1e-9:10",
            "--noise",
            "0",
            "--output",
            o,
        ],
    ];
    for args in cases {
        let (code, _, err) = granhydro(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("1000000"), "{args:?}: {err}");
    }
}

/// Runs `granhydro ARGS`, killing it (and failing) if it has not ended within 20 s.
fn granhydro_bounded(args: &[&str]) -> (i32, String) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("granhydro {args:?} still runs after 20 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn devices_and_fifos_are_not_read_as_inputs() {
    let fifo = temp_path("in.fifo");
    let _ = std::fs::remove_file(&fifo);
    let status = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(status.success());
    let f = fifo.to_str().unwrap();
    let cases: [&[&str]; 6] = [
        &["solve", "/dev/zero"],
        &["solve", f],
        &["fit", "/dev/zero"],
        &["sweep", "/dev/zero"],
        &["nmr", "reduce", "/dev/zero"],
        &["nmr", "cylinder", f],
    ];
    for args in cases {
        let (code, err) = granhydro_bounded(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("not a regular file"), "{args:?}: {err}");
    }
}

#[test]
fn an_oversized_input_is_refused() {
    // a data file: 256 MiB; a settings file (issue 31, item 9: parsing takes many times its
    // size): 4 MiB, checked before a byte is parsed
    for (name, size, args, limit) in [
        (
            "big.csv",
            (256u64 << 20) + 1,
            vec!["nmr", "reduce"],
            "256 MiB",
        ),
        (
            "big.toml",
            (4u64 << 20) + 1,
            vec!["solve"],
            "4 MiB a settings file",
        ),
    ] {
        let big = temp_path(name);
        let file = std::fs::File::create(&big).unwrap();
        file.set_len(size).unwrap(); // sparse: no disk space used
        let mut args = args;
        args.push(big.to_str().unwrap());
        let (code, err) = granhydro_bounded(&args);
        let _ = std::fs::remove_file(&big);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(limit), "{err}");
    }
}

#[test]
fn extreme_arguments_give_a_named_error_not_infinity() {
    let qspace = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/nmr/qspace.csv");
    let cases: [&[&str]; 3] = [
        &[
            "nmr",
            "reduce",
            qspace,
            "--dt-ms",
            "1e-300",
            "--grain-diameter-mm",
            "5",
        ],
        &["mean-free-path", "--density", "1e-320"],
        &[
            "derive",
            "--particles",
            "1000",
            "--grain-diameter-mm",
            "1e200",
            "--grain-mass-mg",
            "1",
            "--tube-diameter-mm",
            "1e-200",
            "--frequency-hz",
            "50",
            "--gamma",
            "2",
            "--restitution",
            "0.9",
        ],
    ];
    for args in cases {
        let (code, out, err) = granhydro(args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains("not a finite number"), "{args:?}: {err}");
        assert!(
            !out.contains("inf") && !out.contains("NaN"),
            "{args:?}: {out}"
        );
    }
}

/// A sweep file of two beds in the test directory.
fn small_sweep() -> std::path::PathBuf {
    let path = temp_path("small-sweep.toml");
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/n60g15.toml");
    std::fs::write(
        &path,
        format!(
            "base = \"{base}\"\nclosures = [\"lun\"]\n[axes]\n\
             heat_input = {{ linear = [1.0, 2.0], points = 2 }}\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn sweep_results_go_through_devices_and_links() {
    let sweep = small_sweep();
    let (code, _, err) = granhydro(&["sweep", sweep.to_str().unwrap(), "--output", "/dev/null"]);
    assert_eq!(code, 0, "{err}");
    let m = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(
        m.file_type().is_char_device(),
        "/dev/null is no longer a device"
    );
    let target = temp_path("sweep-target.csv");
    let link = temp_path("sweep-link.csv");
    std::fs::write(&target, "old").unwrap();
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (code, _, err) = granhydro(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--output",
        link.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap().lines().count(), 3);
}

#[test]
fn a_closure_file_is_an_input_too() {
    let closure = temp_path("closure-in.toml");
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/closures/lun.toml"
    );
    std::fs::copy(example, &closure).unwrap();
    let before = std::fs::read_to_string(&closure).unwrap();
    let c = closure.to_str().unwrap();
    let args = [
        "solve",
        "--example",
        "n45g15",
        "--closure-file",
        c,
        "--output",
        c,
    ];
    let (code, _, err) = granhydro(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is an input"), "{err}");
    assert_eq!(std::fs::read_to_string(&closure).unwrap(), before);
}

#[test]
fn ivp_checks_its_plot_before_solving() {
    let plot = temp_path("no-such-dir/wp.svg");
    let (code, _, err) = granhydro(&["ivp", "rober", "--sweep", "--plot", plot.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not exist"), "{err}");
}

/// Runs `granhydro ARGS` and fails the test if it does not end within `seconds` (killing it):
/// a hang is a failure, not a slow test. Returns (exit code, stderr).
fn bounded(args: &[&str], seconds: u64) -> (i32, String) {
    use std::io::Read as _;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            return (status.code().unwrap_or(-1), err);
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("granhydro {args:?} did not end within {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Issue 13, item 5: a plot of data at ±1.7e308 is an error, not an endless loop.
#[test]
fn plots_of_absurd_values_are_refused_instead_of_hanging() {
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    let prop = temp_path("huge-prop.csv");
    let (code, _, err) = granhydro(&[
        "nmr",
        "propagator",
        &format!("{examples}/nmr/qspace.csv"),
        "--output",
        prop.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&prop).unwrap();
    for v in ["1.7e308", "-1.7e308"] {
        let huge: String = text
            .lines()
            .map(|l| match l.split_once(',') {
                Some(("1", rest)) => format!("{v},{rest}\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        let data = temp_path("huge-v.csv");
        std::fs::write(&data, huge).unwrap();
        let svg = temp_path("huge-alpha.svg");
        let (code, err) = bounded(
            &[
                "nmr",
                "alpha",
                data.to_str().unwrap(),
                "--plot",
                svg.to_str().unwrap(),
            ],
            20,
        );
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("cannot plot"), "{err}");
    }
    // fit --plot with a height at 1.7e308.
    let dir = temp_path("huge-fit");
    std::fs::create_dir_all(&dir).unwrap();
    let data = std::fs::read_to_string(format!("{examples}/study/n45g15.csv")).unwrap();
    let last = data.lines().count() - 1;
    let huge: String = data
        .lines()
        .enumerate()
        .map(|(i, l)| match (i == last, l.split_once(',')) {
            (true, Some((_, rest))) => format!("1.7e308,{rest}\n"),
            _ => format!("{l}\n"),
        })
        .collect();
    std::fs::write(dir.join("d.csv"), huge).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "closure = { type = \"garzo-dufty\", restitution = 0.87 }\n[[dataset]]\nname = \"A\"\n\
         file = \"d.csv\"\narea_density = 2.56\nheat_input = 3.3\nfloor = 0.5\n",
    )
    .unwrap();
    let svg = dir.join("fit.svg");
    let (code, err) = bounded(
        &[
            "fit",
            dir.join("s.toml").to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        60,
    );
    assert_ne!(code, 0, "{err}");
    assert!(!svg.exists(), "a plot was written: {err}");
}

/// Issue 13, item 5: a phase map over results whose contoured quantity holds ±1.7e308 (a
/// hand-edited or corrupted results file) is refused with exit 2 and no figure, where it was
/// drawn with its contours silently left out.
#[test]
fn a_phase_map_of_absurd_results_is_refused() {
    let dir = temp_path("huge-map");
    std::fs::create_dir_all(&dir).unwrap();
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    std::fs::write(
        dir.join("sweep.toml"),
        format!(
            "name = \"tiny\"\nbase = \"{examples}/n60g15.toml\"\nclosures = [\"garzo-dufty\"]\n\
             [axes]\nlayers = {{ linear = [1.0, 3.0], points = 3 }}\n\
             heat_input = {{ log = [1.0, 10.0], points = 3 }}\n"
        ),
    )
    .unwrap();
    let (sweep, results) = (dir.join("sweep.toml"), dir.join("results.csv"));
    let (sweep, results) = (sweep.to_str().unwrap(), results.to_str().unwrap());
    let (code, _, err) = granhydro(&["sweep", sweep, "--output", results]);
    assert_eq!(code, 0, "{err}");
    let good = std::fs::read_to_string(results).unwrap();
    let svg = dir.join("map.svg");
    let plot = |results: &str| {
        bounded(
            &[
                "sweep",
                "plot",
                sweep,
                results,
                "--plot",
                svg.to_str().unwrap(),
            ],
            20,
        )
    };
    assert_eq!(plot(results).0, 0);
    std::fs::remove_file(&svg).unwrap();
    let header: Vec<&str> = good.lines().next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|h| h.starts_with("bottom_to_peak"))
        .unwrap();
    let huge: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut cells: Vec<&str> = l.split(',').collect();
            if i > 0 {
                cells[column] = if i % 2 == 0 { "1.7e308" } else { "-1.7e308" };
            }
            format!("{}\n", cells.join(","))
        })
        .collect();
    let absurd = dir.join("absurd.csv");
    std::fs::write(&absurd, huge).unwrap();
    let (code, err) = plot(absurd.to_str().unwrap());
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("cannot plot") && err.contains("1.7e308"),
        "{err}"
    );
    assert!(!svg.exists(), "a figure was written: {err}");
}

/// Issue 13, the brief's item 4: `fit --plot` onto one of the study's data files is refused
/// before anything is computed or written.
#[test]
fn fit_refuses_to_plot_over_its_data_file() {
    let dir = temp_path("fit-over-data");
    std::fs::create_dir_all(&dir).unwrap();
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    let data = std::fs::read_to_string(format!("{examples}/study/n45g15.csv")).unwrap();
    std::fs::write(dir.join("d.csv"), &data).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "closure = { type = \"garzo-dufty\", restitution = 0.87 }\n[[dataset]]\nname = \"A\"\n\
         file = \"d.csv\"\narea_density = 2.56\nheat_input = 3.3\nfloor = 0.5\n",
    )
    .unwrap();
    let (code, _, err) = granhydro(&[
        "fit",
        dir.join("s.toml").to_str().unwrap(),
        "--plot",
        dir.join("d.csv").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is an input of this command"), "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("d.csv")).unwrap(), data);
}

/// Issue 31, item 6: a run killed while writing leaves `.NAME.tmp-PID`; the next write of NAME
/// removes it, and leaves a live run's temporary file alone.
#[test]
#[cfg(target_os = "linux")]
fn a_killed_runs_temporary_file_is_removed_by_the_next_write() {
    let out = temp_path("stale-tmp.csv");
    let dir = out.parent().unwrap();
    let name = out.file_name().unwrap().to_str().unwrap();
    // 4194305 is above Linux's largest pid (2^22): no such process runs
    let stale = dir.join(format!(".{name}.tmp-4194305"));
    let live = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&stale, "half a file").unwrap();
    std::fs::write(&live, "another run's file").unwrap();
    let (code, _, err) = solve_to(&out);
    assert_eq!(code, 0, "{err}");
    assert!(!stale.exists(), "the dead run's temporary file is removed");
    assert!(live.exists(), "a live run's temporary file stays");
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("z [d]"));
    std::fs::remove_file(&live).unwrap();
}

/// Issue 31, item 12: a full disk or a closed stdout is a failure (exit 1), not bad input and
/// not success; a report into a file that is not a directory is bad input (exit 2), refused
/// before the comparison runs.
#[test]
fn full_disks_and_closed_stdouts_exit_1_and_bad_targets_exit_2() {
    let run = |args: &[&str]| granhydro(args).0;
    // a full disk behind --output: the target opened, its writing failed
    assert_eq!(
        run(&["solve", "--example", "n45g15", "--output", "/dev/full"]),
        1
    );
    // --help and --version on a full stdout
    for flag in ["--help", "--version"] {
        let (code, err) = on_full_device(&[flag], false);
        assert_eq!(code, 1, "{flag}: {err}");
    }
    // a closed stdout (`>&-`): Rust would put it on /dev/null and the output would be lost
    let closed = |args: &[&str]| {
        let mut cmd = std::process::Command::new("sh");
        cmd.arg("-c")
            .arg("exec \"$0\" \"$@\" >&-")
            .arg(env!("CARGO_BIN_EXE_granhydro"))
            .args(args);
        let out = cmd.output().unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, err) = closed(&["solve", "--example", "n45g15"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("standard output: it is closed"), "{err}");
    assert_eq!(closed(&["--version"]).0, 1);
    // but /dev/null is a choice: the output is thrown away on purpose
    let (code, _, err) = granhydro(&["solve", "--example", "n45g15", "--output", "/dev/null"]);
    assert_eq!(code, 0, "{err}");
    // a report into a file that is not a directory
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/report/report.toml"
    );
    let (code, _, err) = granhydro(&["report", spec, "--output", "/dev/null"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a directory"), "{err}");
}

/// Issue 31, item 4: a sweep into a device keeps its partial results in a scratch file of the
/// temporary directory, never beside the device, and removes it when interrupted (so /dev gains
/// no `null.partial` and the next run starts); `--resume` into a device is refused; a symbolic
/// link planted where a regular output's partial file goes is refused, its target untouched.
#[cfg(unix)]
#[test]
fn a_sweep_never_creates_a_partial_file_beside_a_device_nor_writes_through_a_planted_link() {
    let big = temp_path("partial-big.toml");
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/n60g15.toml");
    std::fs::write(
        &big,
        format!(
            "base = \"{base}\"\nclosures = [\"garzo-dufty\", \"lun\"]\n[axes]\n\
             layers = {{ linear = [0.5, 8.0], points = 12 }}\n\
             heat_input = {{ log = [0.1, 100.0], points = 16 }}\n"
        ),
    )
    .unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(["sweep", big.to_str().unwrap(), "--output", "/dev/null"])
        .args(["--threads", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let prefix = format!("granhydro-sweep-{}-", child.id());
    let scratch_left = || {
        std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with(&prefix))
    };
    std::thread::sleep(std::time::Duration::from_millis(300));
    std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    if done.status.code() != Some(0) {
        assert!(err.contains("not kept"), "{err}");
    }
    assert!(!Path::new("/dev/null.partial").exists());
    assert!(!scratch_left(), "a scratch file {prefix}… was left");
    let sweep = small_sweep();
    let (code, _, err) = granhydro(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--output",
        "/dev/null",
        "--resume",
    ]);
    assert!(code == 2 && err.contains("device or FIFO"), "{err}");
    // a dangling link at OUT.partial
    let out = temp_path("planted.csv");
    let partial = temp_path("planted.csv.partial");
    let aim = temp_path("planted-aim.csv");
    let _ = std::fs::remove_file(&partial);
    let _ = std::fs::remove_file(&aim);
    let _ = std::fs::remove_file(&out);
    std::os::unix::fs::symlink(&aim, &partial).unwrap();
    for resume in [false, true] {
        let mut args = vec![
            "sweep",
            sweep.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ];
        if resume {
            args.push("--resume");
        }
        let (code, _, err) = granhydro(&args);
        assert!(code == 2 && err.contains("symbolic link"), "{err}");
        assert!(!aim.exists() && !out.exists());
    }
}

/// Issue 31, item 7: a FIFO that nobody reads cannot hang a command: the write waits at most
/// `FIFO_WAIT` (10 s) for a reader, then is refused with a message that says so (exit 2), for
/// a single file (`solve`) as for a sweep's results.
#[cfg(unix)]
#[test]
fn a_fifo_without_a_reader_is_refused_after_a_bounded_wait() {
    let fifo = temp_path("unread.fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let sweep = small_sweep();
    let runs: Vec<Vec<String>> = vec![
        vec![
            "solve".into(),
            "--example".into(),
            "n60g15".into(),
            "--output".into(),
            fifo.display().to_string(),
        ],
        vec![
            "sweep".into(),
            sweep.display().to_string(),
            "--output".into(),
            fifo.display().to_string(),
        ],
    ];
    let handles: Vec<_> = runs
        .into_iter()
        .map(|args| {
            std::thread::spawn(move || {
                let args: Vec<&str> = args.iter().map(String::as_str).collect();
                let start = std::time::Instant::now();
                let (code, err) = bounded(&args, 60);
                (code, err, start.elapsed().as_secs_f64())
            })
        })
        .collect();
    for h in handles {
        let (code, err, seconds) = h.join().unwrap();
        assert!(code == 2 && err.contains("no reader opened"), "{err}");
        assert!((9.0..40.0).contains(&seconds), "{seconds} s");
    }
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}
