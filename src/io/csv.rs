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
        let e = write_csv(&path, &["a"], &rows).unwrap_err();
        assert!(e.to_string().contains("row 0 has 2 values"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
