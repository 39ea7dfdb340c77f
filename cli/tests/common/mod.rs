//! What every command-line test needs: run the release binary and keep what it said.

use std::process::Command;

/// Runs `delaystab ARGS…` and returns its exit code (−1 when killed by a signal), stdout and
/// stderr.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
