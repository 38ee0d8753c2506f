//! Plain CSV tables: a header row and rows of numbers, written with full round-trip precision.

use super::IoError;
use std::fmt::Write as _;
use std::path::Path;

/// Writes `header` and `rows` (each as long as the header) to `path`, creating its folder.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<(), IoError> {
    if let Some(k) = rows.iter().position(|r| r.len() != header.len()) {
        return Err(IoError::new(
            path,
            format!(
                "row {k} has {} values for {} columns",
                rows[k].len(),
                header.len()
            ),
        ));
    }
    let mut text = header.join(",");
    text.push('\n');
    for r in rows {
        for (i, v) in r.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            // `{:?}` prints the shortest string that reads back to the same f64.
            let _ = write!(text, "{v:?}");
        }
        text.push('\n');
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(path, e))?;
    }
    std::fs::write(path, text).map_err(|e| IoError::new(path, e))
}

/// A table read back: the header's names and the rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The index of column `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name`'s values.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.index(name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// Column `name`'s values, or an error naming it and `path`, the file read.
    pub fn require(&self, name: &str, path: &Path) -> Result<Vec<f64>, IoError> {
        self.column(name)
            .ok_or_else(|| IoError::new(path, format!("no column {name}")))
    }
}

/// Reads a table that [`write_csv`] wrote (a header row, then rows of numbers as long).
pub fn read_csv(path: &Path) -> Result<Table, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::new(path, e))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| IoError::new(path, "empty file: no header"))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
        let row = row.map_err(|e| IoError::new(path, format!("row {k}: {e}")))?;
        if row.len() != header.len() {
            return Err(IoError::new(
                path,
                format!(
                    "row {k} has {} values for {} columns",
                    row.len(),
                    header.len()
                ),
            ));
        }
        rows.push(row);
    }
    Ok(Table { header, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_read_back_exactly_and_bad_rows_are_refused() {
        let dir = std::env::temp_dir().join(format!("quicksand-csv-{}", std::process::id()));
        let path = dir.join("t.csv");
        let rows = vec![vec![0.1, 1.0 / 3.0], vec![-2.5e-17, 1e300]];
        write_csv(&path, &["a", "b"], &rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let back: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(back, rows);
        let t = read_csv(&path).unwrap();
        assert_eq!(t.rows, rows);
        assert_eq!(t.column("b").unwrap(), vec![1.0 / 3.0, 1e300]);
        let e = write_csv(&path, &["a"], &rows).unwrap_err();
        assert!(e.to_string().contains("row 0 has 2 values"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
