//! Helpers shared by the `dem-run` integration tests.

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn scratch(name: &str) -> PathBuf {
    // Per process: other test runs sharing the target folder cannot touch it.
    let d = std::env::temp_dir()
        .join(format!("polydem-dem-run-tests-{}", std::process::id()))
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn dem_run() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dem-run"));
    c.current_dir(repo());
    c
}

pub fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "exit {:?}\n{err}", o.status.code());
    err
}

pub fn rerun(args: &[&str]) -> Output {
    Command::new("rerun")
        .env("RERUN_ANALYTICS", "off")
        .args(args)
        .output()
        .expect("the `rerun` CLI is needed: pip install rerun-sdk==0.36.3 (scripts/test.sh does)")
}

/// The rows of a recording as printed by `rerun rrd print -vvv` (the independent reader):
/// (entity path, column name → printed cell), in logging order.
pub fn rrd_rows(path: &Path) -> Vec<(String, HashMap<String, String>)> {
    let o = rerun(&["rrd", "print", "-vvv", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let cells = |l: &str| -> Vec<String> {
        l.trim_matches(|c: char| c == '│' || c.is_whitespace())
            .split('┆')
            .map(|c| c.trim().to_owned())
            .collect()
    };
    let mut rows = Vec::new();
    for chunk in text.split("Chunk(").skip(1) {
        let head = chunk.lines().next().unwrap_or("");
        let entity = head.split(" - ").nth(1).unwrap_or("").trim().to_owned();
        let Some(h) = chunk
            .lines()
            .find(|l| l.contains("RowId") && l.contains('┆'))
        else {
            continue;
        };
        let names = cells(h);
        for l in chunk
            .lines()
            .filter(|l| l.trim_start_matches(['│', ' ']).starts_with("row_"))
        {
            rows.push((
                entity.clone(),
                names.iter().cloned().zip(cells(l)).collect(),
            ));
        }
    }
    rows
}

/// A sibling binary of the workspace (built by `cargo test --workspace`).
pub fn sibling(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_BIN_EXE_dem-run")).with_file_name(name);
    p.exists().then_some(p)
}
