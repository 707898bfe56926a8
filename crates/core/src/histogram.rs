//! Diameter histograms and their CSV form (design.md §5).
//!
//! Columns: `time_s,phase,bin_lo_m,bin_hi_m,count,expected,sum_d_m,sum_d2_m2`, one row per
//! bin per phase per output time. `time_s` is empty for a pure PSD sample. `expected` is the
//! exact expected count N·P(bin) when the distribution is known (empty otherwise);
//! `sum_d_m` and `sum_d2_m2` are Σd and Σd² of the particles in the bin, so the sample mean
//! and variance can be recovered exactly from the histogram alone.
//!
//! Values outside the histogram's range are never dropped: they are counted in an extra
//! underflow or overflow row spanning from the most extreme value to the range's edge, so
//! a checker sees them.

use std::io::Write;

use crate::csv_schema::push_f64;

/// CSV header of histogram files.
pub const HIST_HEADER: &str = "time_s,phase,bin_lo_m,bin_hi_m,count,expected,sum_d_m,sum_d2_m2";

/// A histogram of diameters over equal bins of [lo, hi].
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Lower edge of the range, m.
    pub lo: f64,
    /// Upper edge of the range, m.
    pub hi: f64,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Σd per bin.
    pub sum_d: Vec<f64>,
    /// Σd² per bin.
    pub sum_d2: Vec<f64>,
    /// Values below `lo`: (count, smallest value, Σd, Σd²).
    pub under: (u64, f64, f64, f64),
    /// Values above `hi`: (count, largest value, Σd, Σd²).
    pub over: (u64, f64, f64, f64),
}

impl Histogram {
    /// An empty histogram of `bins` equal bins over [lo, hi] (bins ≥ 1, lo < hi).
    pub fn new(lo: f64, hi: f64, bins: usize) -> Self {
        let bins = bins.max(1);
        Histogram {
            lo,
            hi,
            counts: vec![0; bins],
            sum_d: vec![0.0; bins],
            sum_d2: vec![0.0; bins],
            under: (0, f64::INFINITY, 0.0, 0.0),
            over: (0, f64::NEG_INFINITY, 0.0, 0.0),
        }
    }

    /// Number of regular bins.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Edges of bin `j`. The last edge is exactly `hi`.
    pub fn edges(&self, j: usize) -> (f64, f64) {
        let n = self.bins() as f64;
        let e = |k: usize| {
            if k == self.bins() {
                self.hi
            } else {
                self.lo + (self.hi - self.lo) * (k as f64 / n)
            }
        };
        (e(j), e(j + 1))
    }

    /// Add one value. A value equal to `hi` goes into the last bin.
    #[inline]
    pub fn add(&mut self, d: f64) {
        if d < self.lo {
            self.under.0 += 1;
            self.under.1 = self.under.1.min(d);
            self.under.2 += d;
            self.under.3 += d * d;
            return;
        }
        if d > self.hi {
            self.over.0 += 1;
            self.over.1 = self.over.1.max(d);
            self.over.2 += d;
            self.over.3 += d * d;
            return;
        }
        let n = self.bins();
        let mut j = (((d - self.lo) / (self.hi - self.lo)) * n as f64) as usize;
        j = j.min(n - 1);
        // Floating-point edges: make sure d lies in [lo_j, hi_j).
        let (a, b) = self.edges(j);
        if d < a && j > 0 {
            j -= 1;
        } else if d >= b && j + 1 < n {
            j += 1;
        }
        self.counts[j] += 1;
        self.sum_d[j] += d;
        self.sum_d2[j] += d * d;
    }

    /// Total count, including under- and overflow.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.under.0 + self.over.0
    }

    /// Append this histogram's rows to `out`. `expected(lo, hi)` gives the exact expected
    /// count of a bin, when known.
    pub fn write_rows(
        &self,
        out: &mut Vec<u8>,
        time_s: Option<f64>,
        phase: u32,
        expected: Option<&dyn Fn(f64, f64) -> f64>,
    ) {
        let mut row = |lo: f64, hi: f64, count: u64, sd: f64, sd2: f64| {
            if let Some(t) = time_s {
                push_f64(out, t);
            }
            out.push(b',');
            out.extend_from_slice(phase.to_string().as_bytes());
            out.push(b',');
            push_f64(out, lo);
            out.push(b',');
            push_f64(out, hi);
            out.push(b',');
            out.extend_from_slice(count.to_string().as_bytes());
            out.push(b',');
            if let Some(f) = expected {
                push_f64(out, f(lo, hi));
            }
            out.push(b',');
            push_f64(out, sd);
            out.push(b',');
            push_f64(out, sd2);
            out.push(b'\n');
        };
        if self.under.0 > 0 {
            row(
                self.under.1,
                self.lo,
                self.under.0,
                self.under.2,
                self.under.3,
            );
        }
        for j in 0..self.bins() {
            let (a, b) = self.edges(j);
            row(a, b, self.counts[j], self.sum_d[j], self.sum_d2[j]);
        }
        if self.over.0 > 0 {
            row(self.hi, self.over.1, self.over.0, self.over.2, self.over.3);
        }
    }

    /// Write a whole CSV file holding this one histogram (header included).
    pub fn write_csv<W: Write>(
        &self,
        mut w: W,
        time_s: Option<f64>,
        phase: u32,
        expected: Option<&dyn Fn(f64, f64) -> f64>,
    ) -> std::io::Result<()> {
        let mut out = Vec::with_capacity(64 * (self.bins() + 3));
        out.extend_from_slice(HIST_HEADER.as_bytes());
        out.push(b'\n');
        self.write_rows(&mut out, time_s, phase, expected);
        w.write_all(&out)?;
        w.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_range_and_nothing_is_dropped() {
        let mut h = Histogram::new(1.0, 2.0, 10);
        for d in [1.0, 1.05, 1.1, 1.999, 2.0, 0.5, 2.5, 2.7] {
            h.add(d);
        }
        assert_eq!(h.total(), 8);
        assert_eq!(h.counts[0], 2);
        assert_eq!(
            h.counts[1], 1,
            "1.1 lies on an edge and goes to the upper bin"
        );
        assert_eq!(h.counts[9], 2, "hi goes into the last bin");
        assert_eq!((h.under.0, h.over.0), (1, 2));
        let mut out = Vec::new();
        h.write_rows(&mut out, None, 1, None);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 12);
        assert_eq!(lines[0], ",1,0.5,1.0,1,,0.5,0.25");
        assert!(lines[11].starts_with(",1,2.0,2.7,2,,"));
        assert_eq!(h.edges(9).1, 2.0);
    }
}
