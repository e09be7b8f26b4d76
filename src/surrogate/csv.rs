//! A small reader for numeric CSV tables with a header row, as `derail rsm`
//! reads them (a `derail doe` design with a result column added, a sweep's
//! `grid.csv`, …).
//!
//! Format: comma-separated; whitespace around cells is ignored; blank lines and
//! lines whose first non-blank character is `#` are skipped; the first other
//! line is the header. Header names and cells may be wrapped in double quotes
//! (`"speed_kmh"`), which are removed; a quoted cell may not contain a comma.
//! Only the requested columns must be numeric: other columns may hold text. A
//! row with an empty cell in a requested column (a sweep's `max_dc` when the
//! wheel was never loaded) is skipped and counted, not an error.

use crate::error::{Error, Result};
use std::path::Path;

/// The requested columns of a CSV file, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The requested column names, in the order they were asked for.
    pub columns: Vec<String>,
    /// One entry per kept row: the requested columns' values, in `columns`
    /// order (units as in the file).
    pub rows: Vec<Vec<f64>>,
    /// 1-based line number in the file of each kept row.
    pub lines: Vec<usize>,
    /// Rows skipped because a requested column's cell was empty.
    pub skipped_empty: usize,
}

fn unquote(cell: &str) -> &str {
    let c = cell.trim();
    if c.len() >= 2 && c.starts_with('"') && c.ends_with('"') {
        c[1..c.len() - 1].trim()
    } else {
        c
    }
}

/// Read the `columns` of the CSV file at `path` (format in the module
/// documentation). Errors name the file and the column: the file cannot be
/// read, has no header, lacks a column or has it twice, a row has the wrong
/// number of cells, or a used cell is not a finite number (with its line).
pub fn read_table(path: &Path, columns: &[String]) -> Result<Table> {
    let what = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(&what, "-", format!("cannot read: {e}")))?;
    parse_table(&what, &text, columns)
}

/// Parse CSV `text` as [`read_table`] does; `what` names the source in errors.
pub fn parse_table(what: &str, text: &str, columns: &[String]) -> Result<Table> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err(Error::input(what, "-", "no header row"));
    };
    let names: Vec<&str> = header.split(',').map(unquote).collect();
    let mut index = Vec::with_capacity(columns.len());
    for col in columns {
        let at: Vec<usize> = (0..names.len()).filter(|&i| names[i] == col).collect();
        match at.as_slice() {
            [i] => index.push(*i),
            [] => {
                return Err(Error::input(
                    what,
                    col,
                    format!("no such column (header: {})", names.join(", ")),
                ))
            }
            _ => {
                return Err(Error::input(
                    what,
                    col,
                    "column appears twice in the header",
                ))
            }
        }
    }
    let mut table = Table {
        columns: columns.to_vec(),
        rows: Vec::new(),
        lines: Vec::new(),
        skipped_empty: 0,
    };
    'rows: for (line, l) in lines {
        let cells: Vec<&str> = l.split(',').map(unquote).collect();
        if cells.len() != names.len() {
            return Err(Error::input(
                what,
                "-",
                format!(
                    "line {line}: {} cells, the header has {}",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        let mut row = Vec::with_capacity(index.len());
        for (&i, col) in index.iter().zip(columns) {
            let cell = cells[i];
            if cell.is_empty() {
                table.skipped_empty += 1;
                continue 'rows;
            }
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ => {
                    return Err(Error::input(
                        what,
                        col,
                        format!("line {line}: {cell:?} is not a finite number"),
                    ))
                }
            }
        }
        table.rows.push(row);
        table.lines.push(line);
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(c: &[&str]) -> Vec<String> {
        c.iter().map(|s| s.to_string()).collect()
    }

    /// Contract: comments, blank lines, quotes, whitespace and text in unused
    /// columns are accepted; empty used cells skip the row; columns come back in
    /// the requested order with their line numbers.
    #[test]
    fn reads_mixed_table() {
        let text = "# comment\n\n \"b\" , a ,mode\n1, 2 ,none\n# mid\n3,,x\n5,6,\"jumping\"\n";
        let t = parse_table("t.csv", text, &cols(&["a", "b"])).unwrap();
        assert_eq!(t.rows, vec![vec![2.0, 1.0], vec![6.0, 5.0]]);
        assert_eq!(t.lines, vec![4, 7]);
        assert_eq!(t.skipped_empty, 1);
    }

    /// Contract: unknown or doubled columns, text in a used column, ragged rows
    /// and non-finite values are errors naming the file, the column and the line.
    #[test]
    fn errors_name_file_column_line() {
        let e = |text: &str, c: &[&str]| {
            parse_table("t.csv", text, &cols(c))
                .unwrap_err()
                .to_string()
        };
        assert!(e("a,b\n1,2\n", &["z"]).starts_with("t.csv: z: no such column"));
        assert!(e("a,a\n1,2\n", &["a"]).contains("appears twice"));
        assert_eq!(
            e("a,b\n1,2\n1,x\n", &["b"]),
            "t.csv: b: line 3: \"x\" is not a finite number"
        );
        assert!(e("a,b\n1,2,3\n", &["a"]).contains("line 2: 3 cells"));
        assert!(e("a\nNaN\n", &["a"]).contains("not a finite number"));
        assert!(e("# only\n", &["a"]).contains("no header"));
    }
}
