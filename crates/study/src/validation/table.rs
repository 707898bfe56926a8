//! The one reader of the validation's results CSVs (`docs/validation/*.csv`, the snapshot
//! indexes and particle files the scripts write), on the `csv` crate: columns found by name,
//! fields parsed with an error naming the file, the line and the column.

use std::path::Path;
use std::str::FromStr;

use super::ValidationError;

/// A CSV read whole: its header and its records with their line numbers.
#[derive(Debug)]
pub struct Table {
    path: String,
    header: Vec<String>,
    rows: Vec<(usize, csv::StringRecord)>,
}

/// One record of a [`Table`].
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    table: &'a Table,
    line: usize,
    record: &'a csv::StringRecord,
}

impl Table {
    /// Read `path`, its first line the header.
    ///
    /// # Errors
    /// [`ValidationError::Open`] when the file cannot be opened, [`ValidationError::Read`]
    /// naming the line of a malformed record (a field count unlike the header's included).
    pub fn open(path: &Path) -> Result<Self, ValidationError> {
        let name = path.display().to_string();
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_path(path)
            .map_err(|e| ValidationError::Open {
                path: name.clone(),
                msg: e.to_string(),
            })?;
        let bad = |e: csv::Error| {
            let line = e
                .position()
                .map_or(1, |p| usize::try_from(p.line()).unwrap_or(usize::MAX));
            ValidationError::Read {
                path: name.clone(),
                line,
                msg: e.to_string(),
            }
        };
        let header = reader
            .headers()
            .map_err(bad)?
            .iter()
            .map(str::to_owned)
            .collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(bad)?;
            let line = record
                .position()
                .map_or(0, |p| usize::try_from(p.line()).unwrap_or(usize::MAX));
            rows.push((line, record));
        }
        Ok(Self {
            path: name,
            header,
            rows,
        })
    }

    /// Read `path` and require its header to be exactly `header` (comma-separated).
    ///
    /// # Errors
    /// As [`Table::open`], and [`ValidationError::Read`] at line 1 for another header.
    pub fn open_exact(path: &Path, header: &str) -> Result<Self, ValidationError> {
        let table = Self::open(path)?;
        let head = table.header.join(",");
        if head != header {
            return Err(ValidationError::Read {
                path: table.path,
                line: 1,
                msg: format!("header `{head}`, expected `{header}`"),
            });
        }
        Ok(table)
    }

    /// The index of the column `name`.
    ///
    /// # Errors
    /// [`ValidationError::Read`] at line 1 naming the missing column.
    pub fn column(&self, name: &str) -> Result<usize, ValidationError> {
        self.header
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| ValidationError::Read {
                path: self.path.clone(),
                line: 1,
                msg: format!("no column `{name}` in header `{}`", self.header.join(",")),
            })
    }

    /// The indices of the columns `names`, in that order.
    ///
    /// # Errors
    /// As [`Table::column`].
    pub fn columns<const N: usize>(&self, names: [&str; N]) -> Result<[usize; N], ValidationError> {
        let mut out = [0; N];
        for (o, n) in out.iter_mut().zip(names) {
            *o = self.column(n)?;
        }
        Ok(out)
    }

    /// The records in file order.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().map(move |(line, record)| Row {
            table: self,
            line: *line,
            record,
        })
    }
}

impl Row<'_> {
    /// The text of column `col` (an index from [`Table::column`]).
    ///
    /// # Errors
    /// [`ValidationError::Read`] naming the line and column when the record is short.
    pub fn text(&self, col: usize) -> Result<&str, ValidationError> {
        self.record
            .get(col)
            .ok_or_else(|| self.error(col, "missing"))
    }

    /// Column `col` parsed as `T`.
    ///
    /// # Errors
    /// [`ValidationError::Read`] naming the file, line, column and the text that did not parse.
    pub fn get<T: FromStr>(&self, col: usize) -> Result<T, ValidationError>
    where
        T::Err: std::fmt::Display,
    {
        let s = self.text(col)?;
        s.parse()
            .map_err(|e: T::Err| self.error(col, &format!("`{s}`: {e}")))
    }

    fn error(&self, col: usize, what: &str) -> ValidationError {
        let name = self.table.header.get(col).map_or("?", String::as_str);
        ValidationError::Read {
            path: self.table.path.clone(),
            line: self.line,
            msg: format!("{name} {what}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("polydem-table-{}-{name}", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn fields_parse_by_column_name_and_errors_name_file_line_and_column() {
        let p = file("ok.csv", "a,b\n1,2.5\n3,x\n");
        let t = Table::open_exact(&p, "a,b").unwrap();
        let [a, b] = t.columns(["a", "b"]).unwrap();
        let rows: Vec<_> = t.rows().collect();
        assert_eq!(rows[0].get::<u64>(a).unwrap(), 1);
        assert_eq!(rows[0].get::<f64>(b).unwrap(), 2.5);
        let e = rows[1].get::<f64>(b).unwrap_err().to_string();
        assert!(e.contains("ok.csv:3:") && e.contains("b `x`"), "{e}");
        let e = t.column("c").unwrap_err().to_string();
        assert!(e.contains(":1:") && e.contains("no column `c`"), "{e}");
        let e = Table::open_exact(&p, "a,c").unwrap_err().to_string();
        assert!(e.contains("expected `a,c`"), "{e}");
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_short_record_is_refused_with_its_line() {
        let p = file("short.csv", "a,b\n1,2\n3\n");
        let e = Table::open(&p).unwrap_err().to_string();
        assert!(e.contains("short.csv:3:"), "{e}");
        std::fs::remove_file(&p).unwrap();
        let e = Table::open(&p).unwrap_err().to_string();
        assert!(e.starts_with("cannot read"), "{e}");
    }
}
