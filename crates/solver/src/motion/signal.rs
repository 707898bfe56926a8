//! Scalars of a prescribed motion that are constant or follow a table of (time, value) rows,
//! with their exact time integrals (a position from a velocity table, an angle from an ω
//! table), so a pose is a closed-form function of time: no drift, and a restart or another
//! rank computes the same bits.

use std::sync::Arc;

/// How a table is read between its rows (MFiX's `kf_interp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interp {
    /// Straight lines between rows (MFiX's LINEAR, the default).
    #[default]
    Linear,
    /// The row's value until the next row's time (MFiX's STEP).
    Step,
}

/// Why a table is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// No rows.
    #[error("the table has no rows")]
    Empty,
    /// Times and values of different lengths.
    #[error("{times} times but {values} values")]
    Length {
        /// Number of times.
        times: usize,
        /// Number of values.
        values: usize,
    },
    /// A time or value that is NaN or infinite.
    #[error("row {row}: a time or value is not finite")]
    NotFinite {
        /// 0-based data row.
        row: usize,
    },
    /// Time going backwards.
    #[error("row {row}: time {time} is before the previous row's {previous}")]
    Decreasing {
        /// 0-based data row.
        row: usize,
        /// Its time, s.
        time: f64,
        /// The previous row's time, s.
        previous: f64,
    },
}

/// One column of a table: values at times, clamped outside the time range (MFiX's keyframes:
/// the first value before the first row, the last after the last).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    times: Vec<f64>,
    values: Vec<f64>,
    interp: Interp,
    /// ∫ from the first row's time to each row's time.
    cumulative: Vec<f64>,
    /// ∫ from the first row's time to t = 0 (subtracted, so integrals start at t = 0).
    at_zero: f64,
}

impl Table {
    /// A table of `values` at non-decreasing `times` (two rows at one time are a jump).
    pub fn new(times: Vec<f64>, values: Vec<f64>, interp: Interp) -> Result<Self, TableError> {
        if times.len() != values.len() {
            return Err(TableError::Length {
                times: times.len(),
                values: values.len(),
            });
        }
        if times.is_empty() {
            return Err(TableError::Empty);
        }
        for (row, (t, v)) in times.iter().zip(&values).enumerate() {
            if !(t.is_finite() && v.is_finite()) {
                return Err(TableError::NotFinite { row });
            }
            if row > 0 && *t < times[row - 1] {
                return Err(TableError::Decreasing {
                    row,
                    time: *t,
                    previous: times[row - 1],
                });
            }
        }
        let mut table = Self {
            times,
            values,
            interp,
            cumulative: Vec::new(),
            at_zero: 0.0,
        };
        let mut c = vec![0.0; table.times.len()];
        for k in 1..c.len() {
            c[k] = c[k - 1] + table.segment_integral(k - 1, table.times[k]);
        }
        table.cumulative = c;
        table.at_zero = table.antiderivative(0.0);
        Ok(table)
    }

    /// The rows' times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The rows' values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The interpolation.
    pub fn interp(&self) -> Interp {
        self.interp
    }

    /// The row whose segment holds `t` (the last row at or before it), or None before the
    /// first row.
    fn segment(&self, t: f64) -> Option<usize> {
        // The first row strictly after t, less one.
        let after = self.times.partition_point(|&x| x <= t);
        after.checked_sub(1)
    }

    /// ∫ of segment `k` (from row k's time) up to `t` (within the segment).
    fn segment_integral(&self, k: usize, t: f64) -> f64 {
        let (t0, y0) = (self.times[k], self.values[k]);
        let dt = t - t0;
        match (self.interp, self.times.get(k + 1)) {
            (Interp::Linear, Some(&t1)) if t1 > t0 => {
                let slope = (self.values[k + 1] - y0) / (t1 - t0);
                dt * y0 + 0.5 * slope * dt * dt
            }
            _ => dt * y0,
        }
    }

    /// ∫ from the first row's time to `t` (negative before it).
    fn antiderivative(&self, t: f64) -> f64 {
        match self.segment(t) {
            None => (t - self.times[0]) * self.values[0],
            Some(k) => self.cumulative[k] + self.segment_integral(k, t),
        }
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self.segment(t) {
            None => self.values[0],
            Some(k) => match (self.interp, self.times.get(k + 1)) {
                (Interp::Linear, Some(&t1)) if t1 > self.times[k] => {
                    let (t0, y0) = (self.times[k], self.values[k]);
                    y0 + (self.values[k + 1] - y0) * ((t - t0) / (t1 - t0))
                }
                _ => self.values[k],
            },
        }
    }

    /// ∫₀ᵗ value, exactly (piecewise quadratic for linear tables, piecewise linear for steps).
    pub fn integral(&self, t: f64) -> f64 {
        self.antiderivative(t) - self.at_zero
    }
}

/// A scalar of a motion: a constant or a table column (scaled, e.g. rev/s to rad/s).
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// The same value at every time.
    Const(f64),
    /// A table's value times `scale`.
    Table {
        /// The column.
        table: Arc<Table>,
        /// Factor applied to every value (and so to the integral).
        scale: f64,
    },
}

impl Signal {
    /// The value at `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Const(v) => *v,
            Signal::Table { table, scale } => scale * table.value(t),
        }
    }

    /// ∫₀ᵗ of the value.
    pub fn integral(&self, t: f64) -> f64 {
        match self {
            Signal::Const(v) => v * t,
            Signal::Table { table, scale } => scale * table.integral(t),
        }
    }

    /// Whether the value is zero at every time.
    pub fn is_zero(&self) -> bool {
        match self {
            Signal::Const(v) => *v == 0.0,
            Signal::Table { table, scale } => {
                *scale == 0.0 || table.values.iter().all(|v| *v == 0.0)
            }
        }
    }

    /// Whether the signal is finite everywhere (tables are checked when built).
    pub fn is_finite(&self) -> bool {
        match self {
            Signal::Const(v) => v.is_finite(),
            Signal::Table { scale, .. } => scale.is_finite(),
        }
    }
}

impl From<f64> for Signal {
    fn from(v: f64) -> Self {
        Signal::Const(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drum() -> Table {
        // MFiX 25.2.1's rotating_drum_3d keyframe: 0 → 2 rev/s at 0.5 s → 0 at 1 s → −2 at 1.5 s.
        Table::new(
            vec![0.0, 0.5, 1.0, 1.5],
            vec![0.0, 2.0, 0.0, -2.0],
            Interp::Linear,
        )
        .unwrap()
    }

    #[test]
    fn linear_values_and_clamping() {
        let t = drum();
        assert_eq!(t.value(-1.0), 0.0);
        assert_eq!(t.value(0.25), 1.0);
        assert_eq!(t.value(0.5), 2.0);
        assert_eq!(t.value(1.25), -1.0);
        assert_eq!(t.value(1.5), -2.0);
        assert_eq!(t.value(9.0), -2.0);
    }

    #[test]
    fn linear_integral_is_the_area() {
        let t = drum();
        // Triangles: 0.5 rev up to 1 s, then −0.5 rev to 1.5 s, then −2 rev/s flat.
        assert!((t.integral(0.5) - 0.5).abs() < 1e-15);
        assert!((t.integral(1.0) - 1.0).abs() < 1e-15);
        assert!((t.integral(1.5) - 0.5).abs() < 1e-15);
        assert!((t.integral(2.0) - (0.5 - 1.0)).abs() < 1e-15);
        // Inside a segment: ∫₀^0.25 4τ dτ = 0.125.
        assert!((t.integral(0.25) - 0.125).abs() < 1e-15);
        // Midpoint rule against the exact integral over a fine grid.
        let n = 200_000;
        let h = 2.0 / n as f64;
        let num: f64 = (0..n).map(|k| t.value((k as f64 + 0.5) * h) * h).sum();
        assert!((num - t.integral(2.0)).abs() < 1e-9);
    }

    #[test]
    fn step_holds_each_row() {
        let t = Table::new(vec![1.0, 2.0], vec![3.0, -1.0], Interp::Step).unwrap();
        assert_eq!(t.value(0.0), 3.0);
        assert_eq!(t.value(1.999), 3.0);
        assert_eq!(t.value(2.0), -1.0);
        // Before the first row the first value holds: ∫₀^1 3 = 3, then 3 more to t = 2.
        assert!((t.integral(1.0) - 3.0).abs() < 1e-15);
        assert!((t.integral(2.0) - 6.0).abs() < 1e-15);
        assert!((t.integral(3.0) - 5.0).abs() < 1e-15);
    }

    #[test]
    fn jumps_and_refusals() {
        let t = Table::new(vec![0.0, 1.0, 1.0], vec![0.0, 1.0, 5.0], Interp::Linear).unwrap();
        assert_eq!(t.value(1.0), 5.0);
        assert!((t.integral(2.0) - (0.5 + 5.0)).abs() < 1e-15);
        assert_eq!(
            Table::new(vec![0.0, -1.0], vec![0.0, 0.0], Interp::Linear),
            Err(TableError::Decreasing {
                row: 1,
                time: -1.0,
                previous: 0.0
            })
        );
        assert_eq!(
            Table::new(vec![], vec![], Interp::Step),
            Err(TableError::Empty)
        );
        assert!(matches!(
            Table::new(vec![0.0], vec![f64::NAN], Interp::Step),
            Err(TableError::NotFinite { row: 0 })
        ));
    }
}
