//! Throughput of `granhydro sweep`, whole process: the 2560-bed robustness sweep of
//! `benches/profile_sweep.rs` (every closure × ε = 1 - ω, ω log-spaced in [1e-3, 0.7] × n_A* ∈
//! [0.05, 20] × q0* ∈ [0.05, 100], 8 values each) on 1 and 2 threads, and the same box at 4 times
//! the beds (16 values of n_A* and q0*), with the largest resident set size from
//! `/usr/bin/time -v` where it exists: streamed rows keep it flat in the number of beds.
//!
//! Run: `cargo bench -p granhydro-cli --bench sweep_throughput`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const BASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/n60g15.toml");

fn sweep_file(dir: &Path, name: &str, points: usize) -> PathBuf {
    let restitution: Vec<String> = (0..8)
        .map(|i| {
            let omega = (1e-3f64.ln() + (0.7f64 / 1e-3).ln() * i as f64 / 7.0).exp();
            format!("{}", 1.0 - omega)
        })
        .collect();
    let text = format!(
        "base = \"{BASE}\"\n\
         closures = [\"garzo-dufty\", \"lun\", \"sela-goldhirsch\", \"elastic-enskog\", \
         \"brey-dufty-kim-santos\"]\n[axes]\nrestitution = [{}]\n\
         area_density = {{ log = [0.05, 20.0], points = {points} }}\n\
         heat_input = {{ log = [0.05, 100.0], points = {points} }}\n",
        restitution.join(", ")
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs the sweep; returns (seconds, max RSS in MiB if measured).
fn run(sweep: &Path, out: &Path, threads: usize) -> (f64, Option<f64>) {
    let time = Path::new("/usr/bin/time");
    let bin = env!("CARGO_BIN_EXE_granhydro");
    let mut cmd = if time.exists() {
        let mut c = Command::new(time);
        c.arg("-v").arg(bin);
        c
    } else {
        Command::new(bin)
    };
    cmd.args([
        "sweep",
        sweep.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ])
    .args(["--threads", &threads.to_string()]);
    let start = Instant::now();
    let output = cmd.output().unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{err}");
    let rss = err
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("Maximum resident set size (kbytes): ")
        })
        .and_then(|v| v.trim().parse::<f64>().ok())
        .map(|kb| kb / 1024.0);
    (seconds, rss)
}

fn main() {
    let dir = std::env::temp_dir().join(format!("granhydro-sweep-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [("robustness 2560", 8), ("4 × the beds, 10240", 16)];
    println!(
        "{:<22} {:>7} {:>9} {:>9} {:>12}",
        "sweep", "threads", "seconds", "beds/s", "max RSS MiB"
    );
    for (label, points) in cases {
        let sweep = sweep_file(&dir, &format!("sweep{points}.toml"), points);
        let beds = 5 * 8 * points * points;
        let mut outputs = Vec::new();
        for threads in [1, 2] {
            let out = dir.join(format!("out{points}-{threads}.csv"));
            let (seconds, rss) = run(&sweep, &out, threads);
            println!(
                "{label:<22} {threads:>7} {seconds:>9.2} {:>9.0} {:>12}",
                beds as f64 / seconds,
                rss.map_or("-".to_owned(), |r| format!("{r:.1}"))
            );
            outputs.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(
            outputs[0], outputs[1],
            "the rows depend on the thread count"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
