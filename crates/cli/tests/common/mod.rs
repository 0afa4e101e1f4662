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
