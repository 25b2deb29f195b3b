//! The crate's one CSV reader: a header row of column names, then rows of
//! finite numbers. Both kinds of measured-curve file are read by it and add
//! only their own header rules: a force-deformation curve
//! ([`crate::MeasuredCurve`], `p_m2,force_n` or `c_m,force_n`) and a file
//! of unit-tagged channels ([`crate::CurveFile`], `t_ms,ay_g,...`).
//!
//! The rules, the same for every file: a byte-order mark is ignored; blank
//! lines and lines starting with `#` are skipped; cells are separated by
//! commas and trimmed; a header name may be quoted (`"p_m2"`); every data
//! row has as many cells as the header, each a finite number; at least one
//! data row follows the header. Every error is an [`NhtsaError::Csv`]
//! naming the file, the 1-based line (as `file:line:`), the column and the
//! value found.

use std::path::Path;

use crate::NhtsaError;

/// A CSV file split into its header and its data lines, before the data
/// are parsed: the file kind checks the names first ([`CsvText::error`]
/// for what it refuses), then takes the rows ([`CsvText::rows`]).
pub(crate) struct CsvText<'a> {
    file: &'a Path,
    /// 1-based line of the header.
    pub line: usize,
    /// The header's names, trimmed and unquoted, in file order.
    pub names: Vec<String>,
    /// The data lines: (1-based line, text trimmed).
    body: Vec<(usize, &'a str)>,
}

/// One data row: its 1-based line and a value per column.
pub(crate) struct CsvRow {
    /// 1-based line of the file.
    pub line: usize,
    /// The values, in the header's order.
    pub values: Vec<f64>,
}

impl<'a> CsvText<'a> {
    /// Splits `text`, the contents of `file`. `expected` describes the
    /// header the file kind wants (e.g. `p_m2,force_n or c_m,force_n`),
    /// for the error of a file without one.
    pub fn split(file: &'a Path, text: &'a str, expected: &str) -> Result<Self, NhtsaError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_start_matches('\u{feff}').trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((line, header)) = lines.next() else {
            return Err(csv_error(
                file,
                None,
                None,
                format!("empty, expected a header {expected}"),
            ));
        };
        Ok(CsvText {
            file,
            line,
            names: cells(header)
                .map(|s| s.trim_matches('"').to_owned())
                .collect(),
            body: lines.collect(),
        })
    }

    /// An error at the header line, about `column` if it concerns one.
    pub fn error(&self, column: Option<&str>, message: String) -> NhtsaError {
        csv_error(self.file, Some(self.line), column, message)
    }

    /// The data rows, each as long as the header and all finite numbers;
    /// an error names the line, the column and the cell, and a file with
    /// no data rows is refused.
    pub fn rows(&self) -> Result<Vec<CsvRow>, NhtsaError> {
        let mut rows = Vec::with_capacity(self.body.len());
        for &(line, text) in &self.body {
            let cells: Vec<&str> = cells(text).collect();
            if cells.len() != self.names.len() {
                return Err(csv_error(
                    self.file,
                    Some(line),
                    self.names.get(cells.len()).map(String::as_str),
                    format!(
                        "{text:?} has {} fields, expected {} ({})",
                        cells.len(),
                        self.names.len(),
                        self.names.join(",")
                    ),
                ));
            }
            let values = cells
                .iter()
                .zip(&self.names)
                .map(|(cell, name)| self.number(line, name, cell))
                .collect::<Result<_, _>>()?;
            rows.push(CsvRow { line, values });
        }
        if rows.is_empty() {
            return Err(csv_error(
                self.file,
                None,
                None,
                "no data rows after the header".into(),
            ));
        }
        Ok(rows)
    }

    /// The cell of `column` on `line` as a finite number.
    fn number(&self, line: usize, column: &str, cell: &str) -> Result<f64, NhtsaError> {
        let problem = match cell.parse::<f64>() {
            Ok(v) if v.is_finite() => return Ok(v),
            Ok(_) => "is not finite",
            Err(_) => "is not a number",
        };
        Err(csv_error(
            self.file,
            Some(line),
            Some(column),
            format!("{column} {cell:?} {problem}"),
        ))
    }
}

/// The cells of one line: comma-separated, trimmed.
fn cells(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(str::trim)
}

/// An [`NhtsaError::Csv`] of `file` at `line` (`None`: the file as a whole)
/// and `column` (if one).
pub(crate) fn csv_error(
    file: &Path,
    line: Option<usize>,
    column: Option<&str>,
    message: String,
) -> NhtsaError {
    NhtsaError::Csv {
        file: file.to_path_buf(),
        line,
        column: column.map(str::to_owned),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(text: &str) -> Result<(Vec<String>, Vec<CsvRow>), NhtsaError> {
        let csv = CsvText::split(Path::new("t.csv"), text, "a,b")?;
        Ok((csv.names.clone(), csv.rows()?))
    }

    #[test]
    fn comments_blanks_marks_and_quotes_are_skipped_and_lines_kept() {
        let (names, rows) =
            rows("\u{feff}# made by hand\n\"a\", b\n\n1, 2\n# mid\n3,4e-3\n").unwrap();
        assert_eq!(names, ["a", "b"]);
        let lines: Vec<usize> = rows.iter().map(|r| r.line).collect();
        assert_eq!(lines, [4, 6]);
        assert_eq!(rows[1].values, [3.0, 4e-3]);
    }

    #[test]
    fn an_error_names_file_line_column_and_value() {
        for (text, phrase, column) in [
            (
                "a,b\n1,2\n1,x\n",
                "t.csv:3: b \"x\" is not a number",
                Some("b"),
            ),
            (
                "a,b\nNaN,2\n",
                "t.csv:2: a \"NaN\" is not finite",
                Some("a"),
            ),
            (
                "a,b\n1\n",
                "t.csv:2: \"1\" has 1 fields, expected 2 (a,b)",
                Some("b"),
            ),
            ("a,b\n1,2,3\n", "t.csv:2: \"1,2,3\" has 3 fields", None),
            ("# only\n\n", "t.csv: empty, expected a header a,b", None),
            ("a,b\n", "t.csv: no data rows after the header", None),
        ] {
            let e = rows(text).err().unwrap();
            assert!(e.to_string().starts_with(phrase), "{text:?}: {e}");
            let NhtsaError::Csv { column: c, .. } = &e else {
                panic!("{e:?}")
            };
            assert_eq!(c.as_deref(), column, "{text:?}");
        }
    }
}
