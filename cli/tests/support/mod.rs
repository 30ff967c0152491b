//! Helpers shared by the tests of the command line.
// Each test binary compiles this module and uses some of its helpers, not all.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// What every refusal must be, shared with the core's tests.
#[path = "../../../tests/support/sentence.rs"]
pub mod sentence;

/// The repository's root (this crate is `cli/` in it).
pub fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ is a folder of the repository")
}

/// Runs `attitude args` to its end: (success, stdout, stderr).
pub fn attitude(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_attitude"))
        .args(args)
        .output()
        .expect("attitude runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The Python with FMPy: `$ATTITUDE_PYTHON`, else `target/venv/bin/python` (tests/run.sh
/// installs FMPy there); without one the test fails rather than passing silently.
pub fn python() -> PathBuf {
    let p = std::env::var_os("ATTITUDE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target/venv/bin/python"));
    assert!(
        p.exists(),
        "no Python with FMPy at {}; run `bash tests/run.sh`, which installs it",
        p.display()
    );
    p
}

/// The FMU library built beside the `attitude` binary (by `cargo build --release
/// --workspace`, or into deps/ as the command line's dependency).
pub fn fmu_library() -> PathBuf {
    let dir = Path::new(env!("CARGO_BIN_EXE_attitude"))
        .parent()
        .unwrap()
        .to_path_buf();
    [dir.join("libattitude_fmu.so"), dir.join("deps/libattitude_fmu.so")]
        .into_iter()
        .find(|p| p.exists())
        .unwrap_or_else(|| {
            panic!(
                "no libattitude_fmu.so in {}; run `cargo build --release --workspace` (tests/run.sh does)",
                dir.display()
            )
        })
}
