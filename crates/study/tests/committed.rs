//! The committed default-grid study: its CSV reads back into points whose summary is the
//! committed summary, and its charts draw.

use std::path::PathBuf;

use polydem_study::{Status, output, report};

fn docs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/study")
}

#[test]
fn committed_csv_gives_the_committed_summary_and_charts() {
    let points = output::read_csv(&docs().join("study_default.csv")).unwrap();
    // 1 984 lines: the header and 6 rows per binary point, 5 per settle and hopper point.
    let rows: usize = points.iter().map(|p| p.metrics.len()).sum();
    assert_eq!(rows, 1983);
    let unstable = points
        .iter()
        .filter(|p| p.status == Status::Unstable)
        .count();
    assert!(unstable > 0 && unstable < points.len());
    let summary = std::fs::read_to_string(docs().join("summary_default.md")).unwrap();
    assert_eq!(report::summary(&points), summary);

    let dir = std::env::temp_dir().join(format!("polydem-study-committed-{}", std::process::id()));
    let charts = report::write_charts(&points, &dir).unwrap();
    assert_eq!(charts.pareto.len(), 3);
    for p in charts
        .pareto
        .iter()
        .map(|(_, p)| p)
        .chain([&charts.stability])
    {
        let bytes = std::fs::read(p).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", p.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
