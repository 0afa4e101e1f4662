//! Shared by the CLI tests: run the built binary.

use std::process::Command;

/// Runs `granhydro ARGS`; returns (exit code, stdout, stderr).
pub fn granhydro(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Runs `granhydro ARGS`, asserts success and parses stdout as one JSON value.
#[allow(dead_code)]
pub fn granhydro_json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = granhydro(args);
    assert_eq!(code, 0, "granhydro {args:?} failed: {err}");
    serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

/// A path in a per-process temporary directory.
#[allow(dead_code)]
pub fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("granhydro-cli-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
