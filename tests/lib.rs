//! Helpers for the cross-crate pipeline tests: locating the workspace's binaries.
//!
//! `cargo test --workspace` builds every binary of a package that has integration tests
//! (each bin package has its own CLI tests), into the same `target/<profile>/` folder as
//! this test executable's parent, before any test runs.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding the workspace's binaries (`target/<profile>`).
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test-exe>
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .expect("target/<profile>")
}

/// A command for workspace binary `name`; panics with a clear message if it was not built.
pub fn bin(name: &str) -> Command {
    let p = bin_dir().join(name);
    assert!(
        p.exists(),
        "{} is not built; run the tests with `cargo test --release --workspace`",
        p.display()
    );
    Command::new(p)
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = bin_dir().join("tmp-pipeline").join(name);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}
